//! `cargo xtask build-once`: every build of the workspace shares one feature resolution.
//!
//! After the test build (`cargo test --workspace --release --no-run`, the README's test command;
//! run first, and allowed to compile anything), each later build that CI and the README use must
//! compile workspace crates only: the binary (`cargo xtask reproduce`, `cargo run -p runner`), the
//! benches (`cargo xtask bench`), xtask itself and the release build of every target (what
//! `cargo xtask lint` builds, with clippy on the workspace crates). A dependency that compiles
//! again means a crate resolved with other features (see "Build once" in the workspace
//! manifest); the check names it, with cargo's reason.

use std::path::Path;
use std::process::Command;

use anyhow::bail;

use crate::cargo;

/// The builds that must reuse the test build's dependencies.
const LATER_BUILDS: &[&[&str]] = &[
    &["build", "--release", "--package", "runner"],
    &["bench", "--workspace", "--bench", "*", "--no-run"],
    &["build", "--release", "--package", "xtask"],
    &["build", "--release", "--workspace", "--all-targets"],
];

pub(crate) fn run(root: &Path) -> anyhow::Result<()> {
    let mut test_build = cargo();
    test_build
        .current_dir(root)
        .args(["test", "--workspace", "--release", "--locked", "--no-run"]);
    crate::run(test_build)?;

    let mut failures = Vec::new();
    for args in LATER_BUILDS {
        let mut cmd = cargo();
        cmd.current_dir(root).args(*args).args(["--locked", "-v"]);
        // Colour codes would hide the status words.
        cmd.env("CARGO_TERM_COLOR", "never");
        let shown = format!("cargo {}", args.join(" "));
        let out = output_of(cmd, &shown)?;
        let units = classify(&out, root);
        println!(
            "build-once: {shown}: {} dependencies fresh, {} compiled; {} workspace crates compiled",
            units.fresh_deps,
            units.compiled_deps.len(),
            units.compiled_workspace
        );
        if !units.compiled_deps.is_empty() {
            failures.push(format!(
                "{shown} compiled {} dependencies:\n{}",
                units.compiled_deps.len(),
                units
                    .compiled_deps
                    .iter()
                    .map(|d| format!("  {d}"))
                    .collect::<Vec<_>>()
                    .join("\n")
            ));
        }
    }
    if !failures.is_empty() {
        bail!(
            "builds after the test build recompiled dependencies (features differ; see \
             \"Build once\" in Cargo.toml):\n{}",
            failures.join("\n")
        );
    }
    println!("build-once: every later build reuses the test build's dependencies");
    Ok(())
}

/// Runs a cargo command and returns its standard error (where cargo reports its units).
fn output_of(mut cmd: Command, shown: &str) -> anyhow::Result<String> {
    let out = cmd.output()?;
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    if !out.status.success() {
        bail!("{shown} failed with {}:\n{stderr}", out.status);
    }
    Ok(stderr)
}

/// What one verbose cargo build did.
#[derive(Debug, Default, PartialEq)]
struct Units {
    fresh_deps: usize,
    /// `name version` of each dependency compiled, with cargo's reason when it gave one.
    compiled_deps: Vec<String>,
    compiled_workspace: usize,
}

/// Reads cargo's `-v` status lines: `Fresh name vX`, `Compiling name vX`, and
/// `Dirty name vX: reason`. A package is the workspace's when its status line ends with a
/// path inside `root` (`Compiling runner v0.1.0 (/path/crates/runner)`).
fn classify(stderr: &str, root: &Path) -> Units {
    let root = root.to_string_lossy();
    let mut units = Units::default();
    let mut reasons: Vec<(String, String)> = Vec::new();
    for line in stderr.lines() {
        let line = line.trim();
        let Some((status, rest)) = line.split_once(' ') else {
            continue;
        };
        let package = rest.split(" (").next().unwrap_or(rest);
        let workspace = rest.contains(&format!("({root}/")) || rest.ends_with(&format!("({root})"));
        match status {
            "Fresh" if !workspace => units.fresh_deps += 1,
            "Compiling" if workspace => units.compiled_workspace += 1,
            "Compiling" => units.compiled_deps.push(package.to_owned()),
            "Dirty" if !workspace => {
                if let Some((name, reason)) = rest.split_once(": ") {
                    reasons.push((name.to_owned(), reason.to_owned()));
                }
            }
            _ => {}
        }
    }
    for dep in &mut units.compiled_deps {
        if let Some((_, reason)) = reasons.iter().find(|(name, _)| name == dep) {
            dep.push_str(": ");
            dep.push_str(reason);
        }
    }
    units
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tells_compiled_dependencies_from_workspace_crates() {
        let log = "       Fresh serde v1.0.230
       Fresh unicode-ident v1.0.22
       Dirty rustix v1.1.6: the list of features changed
   Compiling rustix v1.1.6
     Running `rustc --crate-name rustix ...`
   Compiling fdd v0.1.0 (/ws/crates/fdd)
       Dirty runner v0.1.0 (/ws/crates/runner): the file `crates/runner/src/lib.rs` has changed
   Compiling runner v0.1.0 (/ws/crates/runner)
       Fresh xtask v0.1.0 (/ws/xtask)
    Finished `release` profile [optimized + debuginfo] target(s) in 1.0s
";
        let units = classify(log, Path::new("/ws"));
        assert_eq!(
            units,
            Units {
                fresh_deps: 2,
                compiled_deps: vec!["rustix v1.1.6: the list of features changed".to_owned()],
                compiled_workspace: 2,
            }
        );
        // A path dependency outside the workspace is a dependency.
        let outside = classify(
            "   Compiling vendored v1.0.0 (/elsewhere/vendored)\n",
            Path::new("/ws"),
        );
        assert_eq!(outside.compiled_deps, ["vendored v1.0.0"]);
    }
}
