//! Determinism (issue 5): the quick protocol (scenarios/paper_quick.toml with `outputs.rrd =
//! false`) run three times through the binary, twice with `RAYON_NUM_THREADS=2` and once with
//! `RAYON_NUM_THREADS=1`, gives byte-identical outputs: models.json, table1/table2/regimes/isolation/
//! detection md and csv, faults.csv and the PNG figures (the isolation confusion matrices and the
//! detection figures included) compare byte for byte; summary.json compares byte for byte
//! once its `timing` member is removed, because that member holds wall-clock times and the thread
//! count, which differ between runs by definition. The removal is textual (the member's lines of
//! the pretty-printed file), and the parsed JSON without `timing` is compared as well; the test
//! also checks that `timing.threads` is the requested thread count, so that the variable took
//! effect, and that `timing.plant_samples.simulated` (the work done) is the same in every run.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::{assert_no_temporary_files, assert_success, edit, run_scenario, snapshot};
use serde_json::Value;

const QUICK: &str = include_str!("../../../scenarios/paper_quick.toml");

/// The pretty-printed `summary.json` without its top-level `"timing": {...}` member (the lines
/// from `  "timing": {` to the closing `  }` at the same indent, and the comma it leaves behind
/// if it was the last member).
fn strip_timing(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines
        .iter()
        .position(|l| *l == r#"  "timing": {"#)
        .expect("summary.json has no timing member");
    let len = lines[start..]
        .iter()
        .position(|l| *l == "  }" || *l == "  },")
        .expect("unterminated timing member");
    let mut kept: Vec<String> = lines[..start].iter().map(|l| (*l).to_owned()).collect();
    let rest = &lines[start + len + 1..];
    if rest.first() == Some(&"}")
        && let Some(last) = kept.last_mut()
    {
        *last = last.trim_end_matches(',').to_owned();
    }
    kept.extend(rest.iter().map(|l| (*l).to_owned()));
    kept.join("\n")
}

fn run(scenario: &Path, out: &Path, threads: &str) -> BTreeMap<PathBuf, Vec<u8>> {
    assert_success(&run_scenario(
        scenario,
        out,
        &[("RAYON_NUM_THREADS", threads)],
    ));
    let files = snapshot(out, None);
    assert_no_temporary_files(&files);
    let summary: Value = serde_json::from_slice(&files[Path::new("summary.json")]).unwrap();
    assert_eq!(
        summary["timing"]["threads"].as_u64(),
        Some(threads.parse().unwrap()),
        "RAYON_NUM_THREADS={threads} did not take effect"
    );
    files
}

/// See the module documentation.
#[test]
fn quick_protocol_is_bit_identical_across_runs_and_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let source = edit(QUICK, "rrd = true", "rrd = false");
    // One scenario path for every run: summary.json records it.
    let scenario = common::write_scenario(dir.path(), "paper_quick.toml", &source);
    let reference = run(&scenario, &dir.path().join("two-threads"), "2");
    for expected in [
        "models.json",
        "summary.json",
        "table1.md",
        "table1.csv",
        "table2.md",
        "table2.csv",
        "regimes.md",
        "regimes.csv",
        "faults.csv",
        "figures/fig2.png",
        "figures/fig3.png",
        "figures/regimes.png",
        "detection.md",
        "detection.csv",
        "figures/roc.png",
        "figures/pd_curves.png",
        "figures/delays.png",
        "isolation.md",
        "isolation.csv",
        "figures/isolation_classical.png",
        "figures/isolation_decoupled.png",
        "figures/isolation_dead_beat.png",
    ] {
        assert!(
            reference.contains_key(Path::new(expected)),
            "missing {expected}: {:?}",
            reference.keys()
        );
    }
    let summary_of = |files: &BTreeMap<PathBuf, Vec<u8>>| {
        String::from_utf8(files[Path::new("summary.json")].clone()).unwrap()
    };
    let ref_summary = summary_of(&reference);
    let ref_stripped = strip_timing(&ref_summary);
    assert!(!ref_stripped.contains("\"timing\"") && !ref_stripped.contains("wall_time_secs"));
    let mut ref_value: Value = serde_json::from_str(&ref_summary).unwrap();
    ref_value.as_object_mut().unwrap().remove("timing");
    // The textual removal leaves valid JSON equal to the parsed removal.
    assert_eq!(
        serde_json::from_str::<Value>(&ref_stripped).unwrap(),
        ref_value
    );

    for (label, threads) in [("two-threads-again", "2"), ("one-thread", "1")] {
        let files = run(&scenario, &dir.path().join(label), threads);
        assert_eq!(
            files.keys().collect::<Vec<_>>(),
            reference.keys().collect::<Vec<_>>(),
            "{label}: other files"
        );
        for (rel, bytes) in &files {
            if rel == Path::new("summary.json") {
                continue;
            }
            assert!(
                *bytes == reference[rel],
                "{label}: {} differs from the first run",
                rel.display()
            );
        }
        let summary = summary_of(&files);
        assert_ne!(summary.len(), 0);
        assert_eq!(
            strip_timing(&summary),
            ref_stripped,
            "{label}: summary.json (without timing) differs"
        );
        let mut value: Value = serde_json::from_str(&summary).unwrap();
        // The work done does not depend on the threads either (every memoised trajectory is
        // simulated once), though it sits in `timing`.
        let simulated = |v: &Value| v["timing"]["plant_samples"]["simulated"].as_u64();
        let reference_value: Value = serde_json::from_str(&ref_summary).unwrap();
        assert!(simulated(&reference_value).is_some_and(|n| n > 0));
        assert_eq!(
            simulated(&value),
            simulated(&reference_value),
            "{label}: plant samples simulated"
        );
        value.as_object_mut().unwrap().remove("timing");
        assert_eq!(value, ref_value, "{label}: parsed summary.json differs");
    }
}

/// `strip_timing` removes exactly the `timing` member, in the middle or at the end of the object.
#[test]
fn strip_timing_removes_only_the_timing_member() {
    let middle =
        serde_json::json!({"a": 1, "timing": {"x": 2.5, "threads": 2}, "units": {"t": "s"}});
    let end = serde_json::json!({"a": 1, "timing": {"x": 2.5}});
    for (value, expected) in [
        (middle, serde_json::json!({"a": 1, "units": {"t": "s"}})),
        (end, serde_json::json!({"a": 1})),
    ] {
        let text = serde_json::to_string_pretty(&value).unwrap();
        let stripped = strip_timing(&text);
        assert_eq!(serde_json::from_str::<Value>(&stripped).unwrap(), expected);
        assert_eq!(stripped, serde_json::to_string_pretty(&expected).unwrap());
    }
}
