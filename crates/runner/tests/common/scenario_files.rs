//! Shared helpers of the scenario-file tests (`check.rs`, `hostile.rs`): the loader through the
//! library, the `gtfdd` binary under a time limit, and the committed scenario files.

// Each test binary uses a subset of these helpers.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use runner::scenario::{Scenario, ScenarioError};

/// The fields of a [`ScenarioError::Invalid`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Invalid {
    /// File path as given.
    pub(crate) path: String,
    /// 1-based line.
    pub(crate) line: usize,
    /// 1-based column.
    pub(crate) column: usize,
    /// Key path as printed.
    pub(crate) key: String,
    /// What is wrong.
    pub(crate) message: String,
    /// The whole error as printed (`path:line:col: key: message`).
    pub(crate) shown: String,
}

/// Validates scenario text through the library, with the plant's parameter check.
pub(crate) fn parse(path: &str, text: &str) -> Result<Scenario, ScenarioError> {
    runner::scenario::parse(path, text)
}

/// The fields of an `Invalid` error, `None` for another variant.
pub(crate) fn fields(err: &ScenarioError) -> Option<Invalid> {
    match err {
        ScenarioError::Invalid {
            path,
            line,
            column,
            key,
            message,
        } => Some(Invalid {
            path: path.clone(),
            line: *line,
            column: *column,
            key: key.clone(),
            message: message.clone(),
            shown: err.to_string(),
        }),
        _ => None,
    }
}

/// The committed scenario files (`scenarios/*.toml`), sorted by path, with their text.
pub(crate) fn scenario_files() -> Vec<(PathBuf, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the scenarios directory")
        .map(|entry| entry.expect("a directory entry").path())
        .filter(|path| path.extension() == Some(OsStr::new("toml")))
        .collect();
    files.sort();
    assert!(
        files.len() >= 3,
        "expected the committed scenarios in {}",
        dir.display()
    );
    files
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).expect("a readable scenario");
            (path, text)
        })
        .collect()
}

/// The committed scenario files as this build can run them: without the `rrd` feature, with
/// `rrd = false` (their logged faults ask for recordings such a build cannot write).
pub(crate) fn scenario_files_for_this_build() -> Vec<(PathBuf, String)> {
    scenario_files()
        .into_iter()
        .map(|(path, text)| {
            if runner::recording::ENABLED {
                (path, text)
            } else {
                (path, text.replace("rrd = true", "rrd = false"))
            }
        })
        .collect()
}

/// What one `gtfdd` invocation did.
#[derive(Debug)]
pub(crate) struct Run {
    /// Exit code; `None` when killed at the time limit (or by a signal).
    pub(crate) code: Option<i32>,
    /// Standard output.
    pub(crate) stdout: String,
    /// Standard error.
    pub(crate) stderr: String,
    /// Wall time.
    pub(crate) elapsed: Duration,
    /// Whether it was killed at the time limit.
    pub(crate) timed_out: bool,
}

/// Runs the `gtfdd` binary in `cwd`, killing it after `limit`; the pipes are drained on threads so
/// that a large output cannot block the child.
pub(crate) fn gtfdd<S: AsRef<OsStr>>(args: &[S], cwd: &Path, limit: Duration) -> Run {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_gtfdd"))
        .args(args)
        .current_dir(cwd)
        .env_remove("RUST_BACKTRACE")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawning gtfdd");
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = pipe.read_to_end(&mut bytes);
            String::from_utf8_lossy(&bytes).into_owned()
        })
    };
    let stdout = drain(Box::new(child.stdout.take().expect("stdout")));
    let stderr = drain(Box::new(child.stderr.take().expect("stderr")));
    let mut timed_out = false;
    let status = loop {
        if let Some(status) = child.try_wait().expect("waiting for gtfdd") {
            break status;
        }
        if start.elapsed() > limit {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("waiting for the killed gtfdd");
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Run {
        code: status.code(),
        stdout: stdout.join().expect("stdout reader"),
        stderr: stderr.join().expect("stderr reader"),
        elapsed: start.elapsed(),
        timed_out,
    }
}

/// Splits a printed error `path:line:col: key: rest` after `path`: (line, column, text after
/// `line:col: `); `None` when it does not have that shape.
pub(crate) fn split_position<'a>(shown: &'a str, path: &str) -> Option<(usize, usize, &'a str)> {
    let rest = shown.strip_prefix(path)?.strip_prefix(':')?;
    let (line, rest) = rest.split_once(':')?;
    let (column, rest) = rest.split_once(':')?;
    let rest = rest.strip_prefix(' ')?;
    Some((line.parse().ok()?, column.parse().ok()?, rest))
}

/// The names of the files in `dir`, sorted.
pub(crate) fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("listing a directory")
        .map(|entry| {
            entry
                .expect("a directory entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    names.sort();
    names
}
