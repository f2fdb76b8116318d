//! Project tasks, run as `cargo xtask <task>` (see <https://github.com/matklad/cargo-xtask/>).
//!
//! - `reproduce`: regenerate the paper's tables and figures by running the committed paper
//!   scenario through the `gtfdd` binary (release build); `--check` compares the quick protocol
//!   with the committed snapshot `results/quick/` (the drift guard), `--bless` rewrites it.
//! - `bench [--quick]`: run the criterion benches and print their figures.
//! - `build-once`: prove that every later build shares the dependencies of the test build.
//! - `lint`: clippy on the workspace crates, reusing the release build's dependencies.
//! - `cluster --slurm N | --parallel N SCENARIO`: write the script that runs a scenario as N
//!   shards on a Slurm cluster or with GNU parallel, and merges them.
//! - `tidy`: the architecture invariants (also run by `cargo test --workspace` as a test).

mod bench;
mod build_once;
mod cluster;
mod json;
mod lint;
mod reproduce;
mod shards;
mod snapshot;
mod tidy;

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, bail};

const USAGE: &str = "usage: cargo xtask <task>

tasks:
  reproduce [--quick] [--out DIR]   regenerate Tables 1-2, Figures 2-3 and the regime study
                                    (full protocol into results/, --quick into target/reproduce-quick/)
  reproduce --check [--rel-tol X]   run the quick protocol and compare its CSV and JSON files with the
                                    snapshot results/quick/: every value that moved, exact by default,
                                    numbers within relative difference X with --rel-tol
  reproduce --check --shards N      also run the quick protocol as N shards, merge them, and fail unless
                                    the merge gives the bytes of the unsharded run
  reproduce --quick --bless         run the quick protocol and make it the snapshot results/quick/
  bench [--quick]                   run the criterion benches and print each one's figures
  build-once                        after the test build, check that building the binary, the benches
                                    and xtask compiles workspace crates only
  lint                              clippy (-D warnings) on every workspace target, reusing the
                                    dependencies of the release build
  cluster (--slurm N | --parallel N) SCENARIO [--script FILE] [--parts DIR] [--out DIR] ...
                                    write the script that runs SCENARIO as N shards on a Slurm job array
                                    (and a dependent merge job) or with GNU parallel; --help for options
  tidy                              check the architecture invariants (ARCHITECTURE.md)";

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((task, rest)) = args.split_first() else {
        println!("{USAGE}");
        return Ok(());
    };
    let root = project_root();
    let no_options = |task: &str| {
        if rest.is_empty() {
            Ok(())
        } else {
            Err(anyhow::anyhow!(
                "unknown options {rest:?} for {task}\n\n{USAGE}"
            ))
        }
    };
    match task.as_str() {
        "reproduce" => reproduce::run(&root, rest),
        "bench" => bench::run(&root, rest),
        "cluster" => cluster::run(&root, rest),
        "build-once" => no_options(task).and_then(|()| build_once::run(&root)),
        "lint" => no_options(task).and_then(|()| lint::run(&root)),
        "tidy" => no_options(task).and_then(|()| tidy::run(&root)),
        "-h" | "--help" | "help" => {
            println!("{USAGE}");
            Ok(())
        }
        other => bail!("unknown task `{other}`\n\n{USAGE}"),
    }
}

fn project_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// The cargo that runs xtask (`$CARGO`), else the one on the `PATH`, without the variables
/// `cargo run` set for xtask itself (`CARGO_MANIFEST_DIR`, `CARGO_PKG_NAME`, ...). Some build
/// scripts (ring's) ask cargo to rerun them when those change, and cargo compares them with its
/// own environment: left in, they would make every build started from xtask rebuild ring and
/// everything above it (the Rerun SDK), and the next build from a shell rebuild it again.
fn cargo() -> Command {
    let mut cmd = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned()));
    for (key, _) in std::env::vars_os() {
        if key.to_str().is_some_and(set_by_cargo_run) {
            cmd.env_remove(&key);
        }
    }
    cmd
}

/// Whether `cargo run` sets this variable for the program it runs (and a user would not).
fn set_by_cargo_run(key: &str) -> bool {
    key.starts_with("CARGO_PKG_")
        || key.starts_with("CARGO_MANIFEST_")
        || matches!(
            key,
            "CARGO_CRATE_NAME"
                | "CARGO_BIN_NAME"
                | "CARGO_PRIMARY_PACKAGE"
                | "CARGO_TARGET_TMPDIR"
                | "CARGO_RUSTC_CURRENT_DIR"
                | "OUT_DIR"
        )
}

/// The target directory cargo uses: `$CARGO_TARGET_DIR`, else `<root>/target`.
fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from)
}

/// Runs a command with inherited output; an error if it cannot start or fails.
fn run(mut cmd: Command) -> anyhow::Result<()> {
    let shown = format!("{cmd:?}");
    let status = cmd.status().with_context(|| format!("starting {shown}"))?;
    if !status.success() {
        bail!("{shown} failed with {status}");
    }
    Ok(())
}

/// Runs a command and returns its standard output; an error (with its standard error) if it
/// fails.
fn output(mut cmd: Command) -> anyhow::Result<String> {
    let shown = format!("{cmd:?}");
    let out = cmd.output().with_context(|| format!("starting {shown}"))?;
    if !out.status.success() {
        bail!(
            "{shown} failed with {}:\n{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    String::from_utf8(out.stdout).with_context(|| format!("output of {shown}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_what_cargo_run_sets_and_keeps_the_user_configuration() {
        for set in [
            "CARGO_MANIFEST_DIR",
            "CARGO_PKG_NAME",
            "CARGO_PKG_VERSION_PRE",
            "OUT_DIR",
        ] {
            assert!(set_by_cargo_run(set), "{set}");
        }
        for kept in [
            "CARGO",
            "CARGO_TARGET_DIR",
            "CARGO_HOME",
            "CARGO_TERM_COLOR",
            "PATH",
        ] {
            assert!(!set_by_cargo_run(kept), "{kept}");
        }
    }
}
