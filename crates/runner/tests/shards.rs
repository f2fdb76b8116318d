//! Sharded runs (issue 16): the tiny protocol with a three-scale regime study (three cells) run
//! unsharded and as 3 shards (in the order 3, 1, 2, shard 2 run twice into the same directory)
//! merges to the bytes of the unsharded run, `summary.json`'s wall-clock `timing` member aside; a
//! missing shard, a shard of another scenario and a truncated part file are rejected with one
//! line naming the cause, and nothing is written.

mod common;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use common::{
    TINY, assert_one_line_failure, assert_success, edit, run_gtfdd, run_scenario, snapshot,
    write_scenario,
};

fn three_cells() -> String {
    edit(
        TINY,
        "[outputs]",
        "[regimes]\nnoise_scales = [0.5, 1.0, 2.0]\n\n[outputs]",
    )
}

fn shard(scenario: &Path, k: usize, parts: &Path) {
    let spec = format!("{k}/3");
    assert_success(&run_gtfdd(
        &[
            "run",
            scenario.to_str().unwrap_or_default(),
            "--shard",
            &spec,
            "--out",
            parts.to_str().unwrap_or_default(),
            "--quiet",
        ],
        &[],
    ));
}

fn merge(inputs: &[&Path], out: &Path) -> std::process::Output {
    let mut args = vec!["merge".to_owned()];
    args.extend(inputs.iter().map(|p| p.display().to_string()));
    args.extend([
        "--out".to_owned(),
        out.display().to_string(),
        "--quiet".to_owned(),
    ]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    run_gtfdd(&args, &[])
}

/// The files of an output directory, `summary.json` without its `timing` member.
fn comparable(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = snapshot(dir, None);
    if let Some(summary) = files.get_mut(Path::new("summary.json")) {
        let mut value: serde_json::Value = serde_json::from_slice(summary).unwrap_or_default();
        if let Some(object) = value.as_object_mut() {
            object.remove("timing");
        }
        *summary = serde_json::to_vec_pretty(&value).unwrap_or_default();
    }
    files
}

#[test]
fn three_shards_in_any_order_merge_to_the_bytes_of_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let source = three_cells();
    let scenario = write_scenario(dir.path(), "tiny.toml", &source);
    let whole = dir.path().join("whole");
    assert_success(&run_scenario(&scenario, &whole, &[]));
    let parts = dir.path().join("parts");
    for k in [3, 1, 2, 2] {
        shard(&scenario, k, &parts);
    }
    let n_parts = fs::read_dir(&parts).map_or(0, |d| d.count());
    assert_eq!(
        n_parts, 3,
        "one part file per shard, a rerun replaces its file"
    );
    let merged = dir.path().join("merged");
    assert_success(&merge(&[&parts], &merged));
    let expected = comparable(&whole);
    let found = comparable(&merged);
    assert_eq!(
        found.keys().collect::<Vec<_>>(),
        expected.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &expected {
        assert!(
            found[name] == *bytes,
            "{} differs after the merge",
            name.display()
        );
    }

    // A missing shard names the cells and the shard to run.
    let partial = dir.path().join("partial");
    fs::create_dir_all(&partial).unwrap();
    for entry in fs::read_dir(&parts).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if !name.contains("shard-2-of-3") {
            fs::copy(entry.path(), partial.join(&name)).unwrap();
        }
    }
    let out = dir.path().join("rejected");
    let line = assert_one_line_failure(&merge(&[&partial], &out));
    assert!(
        line.contains("missing cells") && line.contains("shard 2/3"),
        "{line}"
    );

    // A part of another scenario (another seed) is foreign.
    let other = write_scenario(
        dir.path(),
        "other.toml",
        &edit(&source, "seed = 7", "seed = 8"),
    );
    let foreign = dir.path().join("foreign");
    shard(&other, 2, &foreign);
    let line = assert_one_line_failure(&merge(&[&partial, &foreign], &out));
    assert!(line.contains("from another scenario"), "{line}");

    // A truncated part file is named as unreadable.
    let truncated = dir.path().join("truncated");
    fs::create_dir_all(&truncated).unwrap();
    for entry in fs::read_dir(&parts).unwrap().flatten() {
        let bytes = fs::read(entry.path()).unwrap();
        let keep = if entry.file_name().to_string_lossy().contains("shard-1-of-3") {
            bytes.len() / 2
        } else {
            bytes.len()
        };
        fs::write(truncated.join(entry.file_name()), &bytes[..keep]).unwrap();
    }
    let line = assert_one_line_failure(&merge(&[&truncated], &out));
    assert!(
        line.contains("shard-1-of-3") && line.contains("not a readable gtfdd part file"),
        "{line}"
    );
    assert!(
        !out.join("summary.json").exists(),
        "a rejected merge wrote results"
    );
}
