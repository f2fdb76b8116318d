//! No partial results and honest exit codes (issue 5), through the `gtfdd` binary:
//!
//! - a run into a directory of previous results that is killed mid-way (during the computation, and
//!   again while it writes its staged files) leaves the previous files byte-identical and no
//!   temporary file among them; the next run removes the stale staging directory;
//! - an injected write failure (a file in the way of a directory, a directory in the way of a file)
//!   exits with code 1 and one line on stderr, with the previous results intact and no staging
//!   leftovers;
//! - exit code 0 on success, non-zero on every error, and never a panic message on stderr.

mod common;

use std::fs;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

use common::{
    STAGING_PREFIX, TINY, assert_no_panic, assert_no_temporary_files, assert_one_line_failure,
    assert_success, edit, entries_with_prefix, gtfdd, run_gtfdd, run_scenario, snapshot,
    write_scenario,
};

/// The tiny scenario with another master seed: its results differ from the previous ones.
fn other_seed() -> String {
    edit(TINY, "seed = 7", "seed = 8")
}

fn spawn_run(scenario: &Path, out: &Path) -> Child {
    gtfdd()
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(out)
        .arg("--quiet")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Whether `dir` holds a regular file at any depth (entries may vanish while we look).
fn holds_a_file(dir: &Path) -> bool {
    let Ok(entries) = fs::read_dir(dir) else {
        return false;
    };
    entries.filter_map(Result::ok).any(|entry| {
        let path = entry.path();
        match entry.file_type() {
            Ok(kind) if kind.is_dir() => holds_a_file(&path),
            Ok(kind) => kind.is_file(),
            Err(_) => false,
        }
    })
}

/// Polls until `ready(staging_dir)` holds for the child's staging directory, then kills the
/// child (SIGKILL) and checks that it was killed rather than finished. Returns the staging
/// directory.
fn kill_when(mut child: Child, out: &Path, ready: impl Fn(&Path) -> bool) -> PathBuf {
    let staging = out.join(format!("{STAGING_PREFIX}{}", child.id()));
    let start = Instant::now();
    loop {
        if ready(&staging) {
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be interrupted");
        }
        assert!(start.elapsed() < Duration::from_secs(120), "timed out");
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    let output = child.wait_with_output().unwrap();
    assert_eq!(
        output.status.signal(),
        Some(9),
        "the run was not killed: {}",
        output.status
    );
    assert_no_panic(&output, &["run (killed)"]);
    staging
}

/// A killed run leaves the previous results byte-identical, with no temporary file among them;
/// killed once during the computation (its staging directory just created) and once while it
/// writes its staged files. The next run removes the stale staging directory, and a run that
/// completes replaces every result.
#[test]
fn killed_run_leaves_previous_results_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let first = write_scenario(dir.path(), "first.toml", TINY);
    assert_success(&run_scenario(&first, &out, &[]));
    let previous = snapshot(&out, None);
    for expected in [
        "table1.md",
        "table1.csv",
        "table2.md",
        "table2.csv",
        "table2_detail.csv",
        "faults.csv",
        "summary.json",
        "models.json",
        "figures/fig2.png",
        "figures/fig3.png",
    ] {
        assert!(
            previous.contains_key(Path::new(expected)),
            "missing {expected}"
        );
    }
    assert_eq!(previous.len(), 10, "{:?}", previous.keys());
    let second = write_scenario(dir.path(), "second.toml", &other_seed());

    // Killed during the computation.
    let stale = kill_when(spawn_run(&second, &out), &out, Path::exists);
    assert!(stale.is_dir(), "a killed run leaves its staging directory");
    let visible = snapshot(&out, Some(STAGING_PREFIX));
    assert_eq!(visible, previous, "the killed run changed the results");
    assert_no_temporary_files(&visible);

    // Killed while writing its staged files; its start removed the stale staging directory.
    let stale_again = kill_when(spawn_run(&second, &out), &out, |staging| {
        holds_a_file(staging)
    });
    assert!(
        !stale.exists(),
        "the next run did not remove the stale {}",
        stale.display()
    );
    let visible = snapshot(&out, Some(STAGING_PREFIX));
    assert_eq!(
        visible, previous,
        "the run killed while writing changed the results"
    );
    assert_no_temporary_files(&visible);

    // A complete run: every result replaced, no staging leftover.
    assert_success(&run_scenario(&second, &out, &[]));
    assert!(!stale_again.exists());
    assert!(entries_with_prefix(&out, STAGING_PREFIX).is_empty());
    let now = snapshot(&out, None);
    assert_eq!(
        now.keys().collect::<Vec<_>>(),
        previous.keys().collect::<Vec<_>>()
    );
    for name in ["table1.md", "summary.json", "models.json"] {
        assert_ne!(
            now[Path::new(name)],
            previous[Path::new(name)],
            "{name} was not replaced by the new seed's"
        );
    }
    assert_no_temporary_files(&now);
}

/// A write failure at the end of a run (a regular file where the run needs the `figures`
/// directory; a directory where it needs `summary.json`) fails the run with exit code 1 and one
/// stderr line naming the path, before any result is replaced, and leaves no staging directory.
#[test]
fn write_failure_leaves_previous_results_intact() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results");
    let no_figures = edit(
        TINY,
        "figures = true\nfigure_fault = \"alpha_actuator\"",
        "figures = false",
    );
    let first = write_scenario(dir.path(), "first.toml", &no_figures);
    assert_success(&run_scenario(&first, &out, &[]));
    let second = write_scenario(dir.path(), "second.toml", &other_seed());

    // A file in the way of the figures directory.
    fs::write(out.join("figures"), b"in the way").unwrap();
    let previous = snapshot(&out, None);
    let line = assert_one_line_failure(&run_scenario(&second, &out, &[]));
    assert!(line.contains("figures"), "{line}");
    assert_eq!(
        snapshot(&out, None),
        previous,
        "results changed by a failed run"
    );
    assert!(entries_with_prefix(&out, STAGING_PREFIX).is_empty());
    assert_no_temporary_files(&previous);

    // A directory in the way of summary.json (written after the tables).
    fs::remove_file(out.join("figures")).unwrap();
    fs::rename(out.join("summary.json"), dir.path().join("summary.json")).unwrap();
    fs::create_dir(out.join("summary.json")).unwrap();
    fs::write(out.join("summary.json").join("keep"), b"keep").unwrap();
    let previous = snapshot(&out, None);
    let line = assert_one_line_failure(&run_scenario(&second, &out, &[]));
    assert!(line.contains("summary.json"), "{line}");
    assert_eq!(
        snapshot(&out, None),
        previous,
        "results changed by a failed run"
    );
    assert!(entries_with_prefix(&out, STAGING_PREFIX).is_empty());
}

/// Exit code 0 on success, non-zero with one stderr line on every error of gtfdd itself (clap's
/// own usage errors exit with 2), and never a panic message.
#[test]
fn exit_codes_and_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let tiny = write_scenario(dir.path(), "tiny.toml", TINY);
    let tiny_arg = tiny.to_str().unwrap();

    let output = run_gtfdd(&["check", tiny_arg], &[]);
    assert_success(&output);
    assert!(String::from_utf8_lossy(&output.stdout).contains("is valid"));
    assert_success(&run_gtfdd(&["params"], &[]));
    assert_success(&run_gtfdd(&["--help"], &[]));

    // A missing file.
    let missing = dir.path().join("missing.toml");
    let line = assert_one_line_failure(&run_gtfdd(&["check", missing.to_str().unwrap()], &[]));
    assert!(line.contains("missing.toml"), "{line}");

    // An invalid value: named with its file and key; `run` writes nothing.
    let broken = write_scenario(
        dir.path(),
        "broken.toml",
        &edit(TINY, "\nseeds = 20\n", "\nseeds = 0\n"),
    );
    let line = assert_one_line_failure(&run_gtfdd(&["check", broken.to_str().unwrap()], &[]));
    assert!(
        line.contains("broken.toml") && line.contains("records.test.seeds"),
        "{line}"
    );
    let out = dir.path().join("never");
    assert_one_line_failure(&run_scenario(&broken, &out, &[]));
    assert!(
        !out.exists(),
        "a rejected scenario created its output directory"
    );

    // The output directory is a regular file.
    let file = dir.path().join("a-file");
    fs::write(&file, b"keep").unwrap();
    assert_one_line_failure(&run_scenario(&tiny, &file, &[]));
    assert_eq!(fs::read(&file).unwrap(), b"keep");

    // `simulate` with an unknown fault.
    let csv = dir.path().join("record.csv");
    let line = assert_one_line_failure(&run_gtfdd(
        &[
            "simulate",
            tiny_arg,
            "--csv",
            csv.to_str().unwrap(),
            "--record",
            "test",
            "--fault",
            "nope",
        ],
        &[],
    ));
    assert!(line.contains("nope"), "{line}");
    assert!(!csv.exists());

    // A usage error (clap): non-zero, no panic.
    let output = run_gtfdd(&["frobnicate"], &[]);
    assert_eq!(output.status.code(), Some(2));
}
