//! The sharded-run check of `cargo xtask reproduce --check --shards N`: the quick protocol run as
//! N shards (in reverse order, the last one twice) and merged must give the bytes of the
//! unsharded run, every file (tables, CSV, JSON, figures, recordings), `summary.json`'s wall-clock
//! `timing` member and the footers of the `.rrd` recordings aside (the chunk index the Rerun
//! SDK's encoder appends is built from hash maps; every message before it is compared).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::json::{self, Json};

/// Runs the shards of `scenario` into a fresh part directory, merges them, and compares the
/// merged outputs with the unsharded run in `whole`.
pub(crate) fn check(
    root: &Path,
    scenario: &str,
    whole: &Path,
    shards: usize,
    gtfdd: impl Fn(&[&str]) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let base = root.join("target").join("reproduce-shards");
    if base.exists() {
        std::fs::remove_dir_all(&base).with_context(|| format!("emptying {}", base.display()))?;
    }
    let parts = base.join("parts");
    let merged = base.join("merged");
    let parts_text = parts.display().to_string();
    let mut order: Vec<usize> = (1..=shards).rev().collect();
    order.push(shards);
    for k in order {
        let spec = format!("{k}/{shards}");
        println!("reproduce: shard {spec}");
        gtfdd(&[
            "run",
            scenario,
            "--shard",
            &spec,
            "--out",
            &parts_text,
            "--quiet",
        ])?;
    }
    gtfdd(&[
        "merge",
        &parts_text,
        "--out",
        &merged.display().to_string(),
        "--quiet",
    ])?;
    let differences = compare(whole, &merged)?;
    if differences.is_empty() {
        println!(
            "reproduce --check: {shards} shards merge to the bytes of the unsharded run ({})",
            whole.display()
        );
        return Ok(());
    }
    bail!(
        "the {shards} merged shards in {} differ from the unsharded run in {}:\n  {}",
        merged.display(),
        whole.display(),
        differences.join("\n  ")
    )
}

/// The files that differ between two output directories (or exist in one only).
fn compare(a: &Path, b: &Path) -> anyhow::Result<Vec<String>> {
    let (left, right) = (files(a)?, files(b)?);
    let mut differences = Vec::new();
    for name in left
        .keys()
        .chain(right.keys().filter(|k| !left.contains_key(*k)))
    {
        match (left.get(name), right.get(name)) {
            (Some(x), Some(y)) if x == y => {}
            (Some(_), Some(_)) => differences.push(format!("{name}: different contents")),
            (Some(_), None) => differences.push(format!("{name}: missing from the merge")),
            (None, _) => differences.push(format!("{name}: only in the merge")),
        }
    }
    Ok(differences)
}

/// The bytes of an `.rrd` file before its footer: the fixed-size stream footer at the end (20
/// bytes per entry: the footer payload's start and length as `u64` and its CRC as `u32`, little
/// endian, then `RRF2`, `FOOT` and the entry count as `u32`) points at the footer payload, which
/// follows its 16-byte message header. A file without that ending is kept whole.
fn rrd_without_footer(bytes: Vec<u8>) -> Vec<u8> {
    let n = bytes.len();
    let Some(tail) = n.checked_sub(32).and_then(|at| bytes.get(at..)) else {
        return bytes;
    };
    if tail.get(20..28) != Some(b"RRF2FOOT".as_slice()) {
        return bytes;
    }
    let start = tail
        .get(..8)
        .and_then(|b| <[u8; 8]>::try_from(b).ok())
        .map(u64::from_le_bytes)
        .and_then(|start| usize::try_from(start).ok())
        .and_then(|start| start.checked_sub(16))
        .filter(|&start| start <= n);
    match start {
        Some(start) => bytes.get(..start).map(<[u8]>::to_vec).unwrap_or(bytes),
        None => bytes,
    }
}

/// Every file under `dir` by relative path, `summary.json` without `timing`, `.rrd` files
/// without their footer.
fn files(dir: &Path) -> anyhow::Result<BTreeMap<String, Vec<u8>>> {
    let mut out = BTreeMap::new();
    let mut stack: Vec<PathBuf> = vec![dir.to_path_buf()];
    while let Some(current) = stack.pop() {
        for entry in
            std::fs::read_dir(&current).with_context(|| format!("reading {}", current.display()))?
        {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path
                .strip_prefix(dir)
                .unwrap_or(&path)
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect::<Vec<_>>()
                .join("/");
            let mut bytes =
                std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
            if name == "summary.json" {
                let text = String::from_utf8(bytes).context("summary.json is not UTF-8")?;
                let mut value = json::parse(&text).context("parsing summary.json")?;
                if let Json::Object(members) = &mut value {
                    members.retain(|(key, _)| key != "timing");
                }
                bytes = value.pretty().into_bytes();
            } else if name.ends_with(".rrd") {
                bytes = rrd_without_footer(bytes);
            }
            out.insert(name, bytes);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_rrd_footer_is_cut_at_its_message_header() {
        let body = b"RRF2....messages".to_vec();
        let mut file = body.clone();
        file.extend_from_slice(&[9; 16]); // the footer's message header
        let start = file.len() as u64;
        file.extend_from_slice(b"footer payload");
        file.extend_from_slice(&start.to_le_bytes());
        file.extend_from_slice(&14_u64.to_le_bytes());
        file.extend_from_slice(&[0; 4]);
        file.extend_from_slice(b"RRF2FOOT");
        file.extend_from_slice(&1_u32.to_le_bytes());
        assert_eq!(rrd_without_footer(file), body);
        // Anything else is kept whole.
        assert_eq!(rrd_without_footer(b"short".to_vec()), b"short");
        let other = vec![7_u8; 64];
        assert_eq!(rrd_without_footer(other.clone()), other);
    }

    #[test]
    fn finds_changed_missing_and_extra_files_and_ignores_the_timing() -> anyhow::Result<()> {
        let base = std::env::temp_dir().join(format!("xtask-shards-{}", std::process::id()));
        let (a, b) = (base.join("a"), base.join("b"));
        for dir in [&a, &b] {
            std::fs::create_dir_all(dir.join("figures"))?;
            std::fs::write(dir.join("table1.csv"), "x\n1\n")?;
        }
        std::fs::write(a.join("summary.json"), r#"{"a": 1, "timing": {"t": 1.5}}"#)?;
        std::fs::write(b.join("summary.json"), r#"{"a": 1, "timing": {"t": 2.5}}"#)?;
        assert!(compare(&a, &b)?.is_empty());
        std::fs::write(a.join("figures/f.png"), [1u8, 2])?;
        std::fs::write(b.join("figures/f.png"), [1u8, 3])?;
        std::fs::write(b.join("extra.md"), "x")?;
        std::fs::write(a.join("gone.md"), "x")?;
        let found = compare(&a, &b)?;
        std::fs::remove_dir_all(&base)?;
        assert_eq!(
            found,
            [
                "figures/f.png: different contents",
                "gone.md: missing from the merge",
                "extra.md: only in the merge"
            ]
        );
        Ok(())
    }
}
