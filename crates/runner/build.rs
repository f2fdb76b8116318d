//! Build-time provenance for `summary.json` (read by `src/provenance.rs`).
//!
//! Exports, as `GTFDD_*` compile-time environment variables:
//! - `GTFDD_GIT_COMMIT`: `git rev-parse HEAD` of the checkout the workspace sits in, and
//!   `GTFDD_GIT_DIRTY` (`true`/`false`): whether the files compiled into the binary (the crates'
//!   `src/`, `build.rs`, `assets/`, their manifests, the workspace manifest, `Cargo.lock` and
//!   `.cargo/`) differ from that commit, untracked files included. Both are absent outside a git
//!   checkout of this workspace (a source tarball, no `git` installed): never a build failure.
//! - `GTFDD_RUSTC_VERSION` (`rustc -V` of the compiler cargo uses), `GTFDD_TARGET` (the target
//!   triple), `GTFDD_TARGET_FEATURES` (the enabled target features, comma-separated, as cargo
//!   reports them in `CARGO_CFG_TARGET_FEATURE`), `GTFDD_PROFILE` and `GTFDD_OPT_LEVEL`.
//!
//! The script is cheap (two or three `git` calls) and reruns only when the commit can have changed
//! (`HEAD`, the ref it points to, `packed-refs`) or when one of the inputs above changes, which
//! recompiles the crate anyway.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    let manifest_dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    // crates/runner -> the workspace root.
    let root = manifest_dir
        .parent()
        .and_then(Path::parent)
        .map_or_else(|| manifest_dir.clone(), Path::to_path_buf);
    println!("cargo:rerun-if-changed=build.rs");

    let inputs = build_inputs(&root);
    for input in &inputs {
        println!("cargo:rerun-if-changed={}", input.display());
    }
    if let Some(git) = git_state(&root, &inputs) {
        for watched in &git.watched {
            println!("cargo:rerun-if-changed={}", watched.display());
        }
        println!("cargo:rustc-env=GTFDD_GIT_COMMIT={}", git.commit);
        println!("cargo:rustc-env=GTFDD_GIT_DIRTY={}", git.dirty);
    }

    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let rustc_version = output(Command::new(rustc).arg("-V")).unwrap_or_default();
    println!("cargo:rustc-env=GTFDD_RUSTC_VERSION={rustc_version}");
    for (from, to) in [
        ("TARGET", "GTFDD_TARGET"),
        ("CARGO_CFG_TARGET_FEATURE", "GTFDD_TARGET_FEATURES"),
        ("PROFILE", "GTFDD_PROFILE"),
        ("OPT_LEVEL", "GTFDD_OPT_LEVEL"),
    ] {
        let value = std::env::var(from).unwrap_or_default();
        println!("cargo:rustc-env={to}={value}");
    }
}

/// The files and directories of the workspace that are compiled into the binary: the workspace
/// manifest, lock file and cargo configuration, and per crate its manifest, `src/`, `build.rs`
/// and `assets/` (tests, benches and `xtask` are not part of the binary). Only existing paths:
/// cargo reruns a script on every build when a watched path does not exist.
fn build_inputs(root: &Path) -> Vec<PathBuf> {
    let mut inputs: Vec<PathBuf> = ["Cargo.toml", "Cargo.lock", ".cargo"]
        .iter()
        .map(|name| root.join(name))
        .collect();
    if let Ok(entries) = std::fs::read_dir(root.join("crates")) {
        let mut crates: Vec<PathBuf> = entries.flatten().map(|entry| entry.path()).collect();
        crates.sort();
        for dir in crates {
            for name in ["Cargo.toml", "src", "build.rs", "assets"] {
                inputs.push(dir.join(name));
            }
        }
    }
    inputs.retain(|path| path.exists());
    inputs
}

struct GitState {
    commit: String,
    dirty: bool,
    /// `HEAD` and the files that hold the commit it points to.
    watched: Vec<PathBuf>,
}

/// The commit and dirty flag of the checkout, when `root` is the top level of a git working tree
/// (a workspace vendored inside another repository does not report that repository's commit).
fn git_state(root: &Path, inputs: &[PathBuf]) -> Option<GitState> {
    let git = |args: &[&str]| {
        let mut cmd = Command::new("git");
        cmd.current_dir(root).args(args);
        output(&mut cmd)
    };
    let toplevel = PathBuf::from(git(&["rev-parse", "--show-toplevel"])?);
    if toplevel.canonicalize().ok()? != root.canonicalize().ok()? {
        return None;
    }
    let commit = git(&["rev-parse", "HEAD"])?;
    let mut status = Command::new("git");
    status
        .current_dir(root)
        .args(["status", "--porcelain", "--untracked-files=normal", "--"])
        .args(inputs);
    let dirty = !output(&mut status)?.is_empty();

    // In a linked worktree HEAD lives in its own git dir and the refs in the common one.
    let git_dir = root.join(git(&["rev-parse", "--git-dir"])?);
    let common_dir = root.join(git(&["rev-parse", "--git-common-dir"])?);
    let mut watched = vec![git_dir.join("HEAD"), common_dir.join("packed-refs")];
    if let Some(reference) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watched.push(common_dir.join(reference));
    }
    watched.retain(|path| path.exists());
    Some(GitState {
        commit,
        dirty,
        watched,
    })
}

/// The trimmed standard output of a command that succeeded, `None` otherwise.
fn output(cmd: &mut Command) -> Option<String> {
    let out = cmd.output().ok()?;
    if !out.status.success() {
        return None;
    }
    String::from_utf8(out.stdout)
        .ok()
        .map(|text| text.trim().to_owned())
}
