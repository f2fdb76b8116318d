//! `cargo xtask lint`: clippy on every workspace target without a second build of the dependencies.
//!
//! `cargo clippy` is `cargo check` with `clippy-driver` as the workspace wrapper: it builds every
//! dependency again in check mode (8.5 minutes cold on a 2-core machine) although the release
//! build has them already. This task runs the same driver the same way on the release build,
//! `cargo build --release --workspace --all-targets`, with `RUSTC_WORKSPACE_WRAPPER` set to
//! `clippy-driver` and its arguments in `CLIPPY_ARGS`, exactly as `cargo clippy -- -D warnings`
//! passes them. Only the workspace crates go through the driver; their artifacts get their own
//! hash (the wrapper is part of it), so the lint build and the normal build do not invalidate
//! each other, and the dependencies are those of the test build (`cargo xtask build-once`).
//! The lints are clippy's own (the same driver, the same arguments, the workspace's `[lints]`).
//! The lint artifacts are compiled without optimisation (see [`CLIPPY_ARGS`]). One side effect:
//! after this task, `target/release/gtfdd` is the lint build's binary until the next
//! `cargo build --release` or `cargo run --release` puts the normal one back.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::cargo;

/// The arguments clippy-driver appends to each workspace crate's rustc command line, in the
/// form `cargo clippy -- <args>` gives them (each followed by the separator): deny warnings, as CI
/// always has; and, since these artifacts only serve the lints, no optimisation or debug info
/// (much faster to compile), with debug assertions on, so that code under
/// `#[cfg(debug_assertions)]` is linted as `cargo clippy` lints it in the dev profile.
const CLIPPY_ARGS: &[&str] = &[
    "-D",
    "warnings",
    "-Copt-level=0",
    "-Cdebuginfo=0",
    "-Cdebug-assertions=on",
];

pub(crate) fn run(root: &Path) -> anyhow::Result<()> {
    let driver = clippy_driver()?;
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args([
            "build",
            "--release",
            "--workspace",
            "--all-targets",
            "--locked",
        ])
        .env("RUSTC_WORKSPACE_WRAPPER", &driver)
        .env("CLIPPY_ARGS", clippy_args(CLIPPY_ARGS));
    crate::run(cmd).context("clippy found warnings (denied), or the build failed")?;
    println!("lint: clippy -D warnings passed on every workspace target");
    Ok(())
}

/// `CLIPPY_ARGS` as `cargo clippy` writes it: every argument followed by `__CLIPPY_HACKERY__`.
fn clippy_args(args: &[&str]) -> String {
    args.iter()
        .map(|arg| format!("{arg}__CLIPPY_HACKERY__"))
        .collect()
}

/// `clippy-driver` of the toolchain in use: beside `rustc` in its sysroot (where rustup's clippy
/// component puts it), else on the `PATH`.
fn clippy_driver() -> anyhow::Result<PathBuf> {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let mut cmd = std::process::Command::new(rustc);
    cmd.args(["--print", "sysroot"]);
    let sysroot = crate::output(cmd)?;
    let name = format!("clippy-driver{}", std::env::consts::EXE_SUFFIX);
    let in_sysroot = Path::new(sysroot.trim()).join("bin").join(&name);
    if in_sysroot.is_file() {
        return Ok(in_sysroot);
    }
    let on_path = std::env::var_os("PATH")
        .map(|paths| {
            std::env::split_paths(&paths)
                .map(|dir| dir.join(&name))
                .collect::<Vec<_>>()
        })
        .unwrap_or_default()
        .into_iter()
        .find(|candidate| candidate.is_file());
    match on_path {
        Some(driver) => Ok(driver),
        None => bail!(
            "{name} not found in {} or on the PATH: install it with `rustup component add clippy`",
            in_sysroot.display()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_clippy_args_as_cargo_clippy_does() {
        assert_eq!(
            clippy_args(&["-D", "warnings"]),
            "-D__CLIPPY_HACKERY__warnings__CLIPPY_HACKERY__"
        );
    }
}
