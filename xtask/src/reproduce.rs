//! `cargo xtask reproduce`: the paper's results, and the drift guard on the quick protocol.
//!
//! - `reproduce [--quick] [--out DIR]` runs `gtfdd run` on `scenarios/paper.toml` into
//!   `results/` (with `--quick`: `scenarios/paper_quick.toml` into `target/reproduce-quick/`).
//! - `reproduce --check [--rel-tol X]` runs the quick protocol into a fresh
//!   `target/reproduce-check/` and compares its CSV and JSON files with the snapshot
//!   `results/quick/` (see `snapshot.rs` for what is compared and how); it lists every value
//!   that moved and fails if any did, or if a file appeared or disappeared.
//!   With `--shards N` it then runs the quick protocol as N shards and merges them, and fails
//!   unless the merge gives the bytes of the unsharded run (`shards.rs`).
//! - `reproduce --quick --bless` runs the quick protocol the same way, lists what moved, and
//!   replaces the snapshot's CSV and JSON files with the run's (the other files of
//!   `results/quick/`, such as its README, stay).

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::json;
use crate::snapshot::{self, Tolerance};
use crate::{USAGE, cargo};

const PAPER: &str = "scenarios/paper.toml";
const QUICK: &str = "scenarios/paper_quick.toml";
/// The committed snapshot of the quick protocol, relative to the workspace root.
pub(crate) const SNAPSHOT: &str = "results/quick";

#[derive(Debug, PartialEq)]
enum Mode {
    Run { quick: bool, out: Option<PathBuf> },
    Check(Tolerance, Option<usize>),
    Bless,
}

fn parse(args: &[String]) -> anyhow::Result<Mode> {
    let (mut quick, mut check, mut bless) = (false, false, false);
    let mut out = None;
    let mut rel_tol = None;
    let mut shards = None;
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        match arg.as_str() {
            "--quick" => quick = true,
            "--check" => check = true,
            "--bless" => bless = true,
            "--out" => {
                out = Some(PathBuf::from(
                    iter.next().context("--out needs a directory")?,
                ))
            }
            "--rel-tol" => {
                let text = iter.next().context("--rel-tol needs a number")?;
                let tol: f64 = text
                    .parse()
                    .ok()
                    .filter(|t: &f64| t.is_finite() && *t >= 0.0)
                    .with_context(|| format!("--rel-tol {text}: not a number >= 0"))?;
                rel_tol = Some(tol);
            }
            "--shards" => {
                let text = iter.next().context("--shards needs a count")?;
                let count: usize = text
                    .parse()
                    .ok()
                    .filter(|n| (2..=64).contains(n))
                    .with_context(|| format!("--shards {text}: a whole number in [2, 64]"))?;
                shards = Some(count);
            }
            other => bail!("unknown option `{other}` for reproduce\n\n{USAGE}"),
        }
    }
    match (check, bless) {
        (true, true) => bail!("--check and --bless exclude each other"),
        (_, true) | (true, _) if out.is_some() => {
            bail!("--out is for a plain run; --check and --bless run into target/reproduce-check/")
        }
        (true, false) => Ok(Mode::Check(
            rel_tol.map_or(Tolerance::Exact, Tolerance::Relative),
            shards,
        )),
        _ if shards.is_some() => bail!("--shards goes with --check"),
        _ if rel_tol.is_some() => bail!("--rel-tol goes with --check"),
        (false, true) => Ok(Mode::Bless),
        (false, false) => Ok(Mode::Run { quick, out }),
    }
}

pub(crate) fn run(root: &Path, args: &[String]) -> anyhow::Result<()> {
    match parse(args)? {
        Mode::Run { quick, out } => {
            let (scenario, default_out) = if quick {
                (QUICK, root.join("target").join("reproduce-quick"))
            } else {
                (PAPER, root.join("results"))
            };
            let out = out.unwrap_or(default_out);
            gtfdd_run(root, scenario, &out)?;
            println!("reproduce: outputs written to {}", out.display());
            Ok(())
        }
        Mode::Check(tol, shards) => check(root, tol, shards),
        Mode::Bless => bless(root),
    }
}

fn gtfdd_run(root: &Path, scenario: &str, out: &Path) -> anyhow::Result<()> {
    gtfdd(
        root,
        &["run", scenario, "--out", &out.display().to_string()],
    )
}

/// `gtfdd ARGS` from the release build (built first if needed).
fn gtfdd(root: &Path, args: &[&str]) -> anyhow::Result<()> {
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args([
            "run",
            "--release",
            "--quiet",
            "--package",
            "runner",
            "--bin",
            "gtfdd",
        ])
        .arg("--")
        .args(args);
    crate::run(cmd)
}

/// Runs the quick protocol into an emptied `target/reproduce-check/` (the runner does not delete
/// files it no longer writes, so a reused directory could hide a file that disappeared).
fn fresh_quick_run(root: &Path) -> anyhow::Result<PathBuf> {
    let dir = root.join("target").join("reproduce-check");
    if dir.exists() {
        std::fs::remove_dir_all(&dir).with_context(|| format!("emptying {}", dir.display()))?;
    }
    gtfdd_run(root, QUICK, &dir)?;
    Ok(dir)
}

fn check(root: &Path, tol: Tolerance, shards: Option<usize>) -> anyhow::Result<()> {
    let snapshot_dir = root.join(SNAPSHOT);
    if snapshot::snapshot_files(&snapshot_dir)?.is_empty() {
        bail!("no snapshot in {SNAPSHOT}/: create it with `cargo xtask reproduce --quick --bless`");
    }
    let run_dir = fresh_quick_run(root)?;
    let other_platform = platform_note(&snapshot_dir, &run_dir, tol);
    let changes = snapshot::compare_dirs(&snapshot_dir, &run_dir, tol)?;
    let tol_text = match tol {
        Tolerance::Exact => "exact".to_owned(),
        Tolerance::Relative(t) => format!("relative tolerance {t:e}"),
    };
    if changes.is_empty() {
        println!("reproduce --check: the quick run matches {SNAPSHOT}/ ({tol_text})");
        if let Some(count) = shards {
            crate::shards::check(root, QUICK, &run_dir, count, |args| gtfdd(root, args))?;
        }
        return Ok(());
    }
    eprint!("{}", snapshot::report(&changes));
    if other_platform && tol == Tolerance::Exact {
        eprintln!(
            "reproduce --check: not failing: bit-identity is promised for the same build on the same platform only, \
             and the snapshot comes from another one (see the note above); rerun with --rel-tol to bound the drift"
        );
        if let Some(count) = shards {
            crate::shards::check(root, QUICK, &run_dir, count, |args| gtfdd(root, args))?;
        }
        return Ok(());
    }
    bail!(
        "the quick run differs from {SNAPSHOT}/ ({tol_text}); the run is in {}.\n\
         If the change is intended, update the snapshot: cargo xtask reproduce --quick --bless",
        run_dir.display()
    )
}

/// Says when the snapshot was written by another build or platform than this run, so that a
/// failure of the exact check is read for what it is (bit-identity is promised only for the same
/// build on the same platform).
fn platform_note(snapshot_dir: &Path, run_dir: &Path, tol: Tolerance) -> bool {
    let provenance = |dir: &Path| {
        let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
        json::parse(&text).ok()?.get("provenance").cloned()
    };
    let (Some(old), Some(new)) = (provenance(snapshot_dir), provenance(run_dir)) else {
        return false;
    };
    let fields = [
        "rustc_version",
        "target_triple",
        "target_features",
        "runtime_cpu_features",
    ];
    let differing: Vec<&str> = fields
        .iter()
        .copied()
        .filter(|f| old.get(f) != new.get(f))
        .collect();
    if !differing.is_empty() {
        eprintln!(
            "reproduce --check: note: the snapshot comes from another build or platform ({} differ){}",
            differing.join(", "),
            if tol == Tolerance::Exact {
                "; exact agreement is not promised there, see --rel-tol"
            } else {
                ""
            }
        );
    }
    !differing.is_empty()
}

fn bless(root: &Path) -> anyhow::Result<()> {
    let snapshot_dir = root.join(SNAPSHOT);
    let run_dir = fresh_quick_run(root)?;
    let changes = snapshot::compare_dirs(&snapshot_dir, &run_dir, Tolerance::Exact)?;

    // Build the new snapshot beside the old one, then swap them, so that an interrupted bless
    // leaves either snapshot whole.
    let parent = snapshot_dir
        .parent()
        .context("the snapshot has no parent")?;
    let pid = std::process::id();
    let staging = parent.join(format!(".quick-bless-{pid}"));
    let retired = parent.join(format!(".quick-old-{pid}"));
    for dir in [&staging, &retired] {
        if dir.exists() {
            std::fs::remove_dir_all(dir).with_context(|| format!("removing {}", dir.display()))?;
        }
    }
    std::fs::create_dir_all(&staging).with_context(|| format!("creating {}", staging.display()))?;
    for name in snapshot::snapshot_files(&run_dir)? {
        let text = std::fs::read_to_string(run_dir.join(&name))
            .with_context(|| format!("reading {name} of the run"))?;
        write(
            &staging.join(&name),
            &snapshot::snapshot_content(&name, &text)?,
        )?;
    }
    let compared = snapshot::snapshot_files(&snapshot_dir)?;
    keep_other_files(&snapshot_dir, &snapshot_dir, &staging, &compared)?;
    if snapshot_dir.exists() {
        std::fs::rename(&snapshot_dir, &retired)
            .with_context(|| format!("moving {} aside", snapshot_dir.display()))?;
    }
    std::fs::rename(&staging, &snapshot_dir)
        .with_context(|| format!("moving the new snapshot to {}", snapshot_dir.display()))?;
    if retired.exists() {
        std::fs::remove_dir_all(&retired)
            .with_context(|| format!("removing {}", retired.display()))?;
    }

    if changes.is_empty() {
        println!("reproduce --bless: no value moved; {SNAPSHOT}/ is unchanged");
    } else {
        print!("{}", snapshot::report(&changes));
        println!("reproduce --bless: {SNAPSHOT}/ updated; commit it with the change that moved it");
    }
    Ok(())
}

/// Copies the files of the old snapshot that are not compared (a README) into the new one.
fn keep_other_files(
    root: &Path,
    dir: &Path,
    staging: &Path,
    compared: &std::collections::BTreeSet<String>,
) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    for entry in entries {
        let path = entry?.path();
        let relative = path.strip_prefix(root).unwrap_or(&path);
        if path.is_dir() {
            keep_other_files(root, &path, staging, compared)?;
            continue;
        }
        let name = relative.to_string_lossy().replace('\\', "/");
        if !compared.contains(&name) {
            let to = staging.join(relative);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent)?;
            }
            std::fs::copy(&path, &to).with_context(|| format!("keeping {}", path.display()))?;
        }
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(list: &[&str]) -> Vec<String> {
        list.iter().map(|s| (*s).to_owned()).collect()
    }

    #[test]
    fn parses_the_modes() {
        assert_eq!(
            parse(&args(&[])).unwrap(),
            Mode::Run {
                quick: false,
                out: None
            }
        );
        assert_eq!(
            parse(&args(&["--check"])).unwrap(),
            Mode::Check(Tolerance::Exact, None)
        );
        assert_eq!(
            parse(&args(&["--check", "--rel-tol", "1e-9"])).unwrap(),
            Mode::Check(Tolerance::Relative(1e-9), None)
        );
        assert_eq!(parse(&args(&["--quick", "--bless"])).unwrap(), Mode::Bless);
        for bad in [
            &["--check", "--bless"][..],
            &["--rel-tol", "1e-9"],
            &["--check", "--rel-tol", "-1"],
            &["--check", "--rel-tol", "x"],
            &["--bless", "--out", "x"],
            &["--frobnicate"],
        ] {
            assert!(parse(&args(bad)).is_err(), "{bad:?}");
        }
    }
}
