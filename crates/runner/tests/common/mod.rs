//! Shared helpers of the runner's integration tests: the tiny test scenario and edits of it, the
//! `gtfdd` binary with its exit code and stderr checks, and snapshots of output directories.

// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

pub(crate) mod diagnosis;
pub(crate) mod synthetic;

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The tiny protocol (tests/data/tiny.toml): one test load, short records, the fewest seeds the
/// validation allows. A whole run takes a few seconds in the dev profile.
pub(crate) const TINY: &str = include_str!("../data/tiny.toml");

/// `source` with `old` replaced by `new`; panics unless `old` occurs exactly once (so that an edit
/// of a test scenario can never silently not apply).
#[must_use]
pub(crate) fn edit(source: &str, old: &str, new: &str) -> String {
    assert_eq!(
        source.matches(old).count(),
        1,
        "`{old}` must occur exactly once in the scenario"
    );
    source.replacen(old, new, 1)
}

/// Writes `source` as `dir/name` and returns its path.
pub(crate) fn write_scenario(dir: &Path, name: &str, source: &str) -> PathBuf {
    let path = dir.join(name);
    fs::write(&path, source).unwrap();
    path
}

/// The `gtfdd` binary of this build.
#[must_use]
pub(crate) fn gtfdd() -> Command {
    Command::new(env!("CARGO_BIN_EXE_gtfdd"))
}

/// Runs `gtfdd` with `args` and checks that no panic message (nor the bug-report line of the
/// panic hook) reached stderr, whatever the outcome.
pub(crate) fn run_gtfdd(args: &[&str], envs: &[(&str, &str)]) -> Output {
    let mut cmd = gtfdd();
    cmd.args(args);
    for (key, value) in envs {
        cmd.env(key, value);
    }
    let output = cmd.output().unwrap();
    assert_no_panic(&output, args);
    output
}

/// `gtfdd run SCENARIO --out DIR --quiet`.
pub(crate) fn run_scenario(scenario: &Path, out: &Path, envs: &[(&str, &str)]) -> Output {
    run_gtfdd(
        &[
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
        envs,
    )
}

/// Asserts that stderr holds no Rust panic message and no bug report of the panic hook.
pub(crate) fn assert_no_panic(output: &Output, what: &[&str]) {
    let stderr = String::from_utf8_lossy(&output.stderr);
    for marker in ["panicked", "RUST_BACKTRACE", "internal error"] {
        assert!(
            !stderr.contains(marker),
            "`gtfdd {}` printed `{marker}` on stderr: {stderr}",
            what.join(" ")
        );
    }
}

/// Asserts a successful exit (code 0), printing stderr otherwise.
pub(crate) fn assert_success(output: &Output) {
    assert_eq!(
        output.status.code(),
        Some(0),
        "expected success, stderr: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// Asserts exit code 1 with exactly one line on stderr, `gtfdd: <cause>`, and returns the line.
pub(crate) fn assert_one_line_failure(output: &Output) -> String {
    let stderr = String::from_utf8(output.stderr.clone()).unwrap();
    assert_eq!(output.status.code(), Some(1), "stderr: {stderr}");
    assert!(
        stderr.ends_with('\n') && stderr.matches('\n').count() == 1,
        "stderr must be exactly one line, got {stderr:?}"
    );
    assert!(stderr.starts_with("gtfdd: "), "stderr: {stderr:?}");
    stderr.trim_end().to_owned()
}

/// Every regular file under `dir` (recursively) by its path relative to `dir`, with its bytes.
/// Entries whose first component starts with `skip_prefix` are left out (when given).
#[must_use]
pub(crate) fn snapshot(dir: &Path, skip_prefix: Option<&str>) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(current) = stack.pop() {
        for entry in fs::read_dir(&current).unwrap() {
            let entry = entry.unwrap();
            let path = entry.path();
            let rel = path.strip_prefix(dir).unwrap().to_path_buf();
            let first = rel
                .components()
                .next()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .unwrap_or_default();
            if skip_prefix.is_some_and(|prefix| first.starts_with(prefix)) {
                continue;
            }
            let kind = entry.file_type().unwrap();
            if kind.is_dir() {
                stack.push(path);
            } else {
                files.insert(rel, fs::read(&path).unwrap());
            }
        }
    }
    files
}

/// Names of the top-level entries of `dir` that start with `prefix`.
#[must_use]
pub(crate) fn entries_with_prefix(dir: &Path, prefix: &str) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.starts_with(prefix))
        .collect();
    names.sort();
    names
}

/// The staging-directory prefix of `runner::output`.
pub(crate) const STAGING_PREFIX: &str = ".gtfdd-staging-";

/// Asserts that no visible output is a temporary or hidden file (`.x.tmp-pid` of `write_atomic`,
/// any dot file) or a staging leftover.
pub(crate) fn assert_no_temporary_files(files: &BTreeMap<PathBuf, Vec<u8>>) {
    for rel in files.keys() {
        for component in rel.components() {
            let name = component.as_os_str().to_string_lossy();
            assert!(
                !name.starts_with('.') && !name.contains(".tmp"),
                "temporary or hidden file among the outputs: {}",
                rel.display()
            );
        }
    }
}
