//! `gtfdd view FILE.rrd`: opens a recording in the Rerun viewer found on `PATH`, after checking
//! that the viewer has the minor version the recordings are written with
//! ([`crate::recording::RERUN_VERSION`]): Rerun only guarantees compatibility across adjacent minor
//! versions.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::Context as _;

use crate::recording::RERUN_VERSION;

/// How to install the matching viewer (the text of the errors).
#[must_use]
pub fn install_hint() -> String {
    format!(
        "install the matching viewer with `pip install rerun-sdk=={RERUN_VERSION}` \
         (or `cargo install rerun-cli@{RERUN_VERSION} --locked`)"
    )
}

/// How `gtfdd view` opens a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ViewOptions {
    /// Serve the web viewer and open it in the browser (`rerun --web-viewer`) instead of the
    /// native viewer.
    pub web: bool,
    /// Open the file even if the viewer's minor version differs from the recordings'.
    pub any_version: bool,
}

/// The first executable named `rerun` on `path` (a `PATH`-style list of directories).
#[must_use]
pub fn find_on_path(path: Option<OsString>) -> Option<PathBuf> {
    let path = path?;
    std::env::split_paths(&path)
        .map(|dir| dir.join("rerun"))
        .find(|candidate| is_executable(candidate))
}

#[cfg(unix)]
fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt as _;
    path.metadata()
        .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

#[cfg(not(unix))]
fn is_executable(path: &Path) -> bool {
    path.is_file()
}

/// The `major.minor.patch` of a `rerun --version` line (`rerun-cli 0.36.3 (...)`).
#[must_use]
pub fn parse_version(text: &str) -> Option<(u64, u64, u64)> {
    text.split_whitespace().find_map(|word| {
        let mut parts = word.split('.').map(|p| p.parse::<u64>().ok());
        match (parts.next(), parts.next(), parts.next(), parts.next()) {
            (Some(Some(major)), Some(Some(minor)), Some(Some(patch)), None) => {
                Some((major, minor, patch))
            }
            _ => None,
        }
    })
}

/// The minor version `(major, minor)` of the recordings.
fn expected_minor() -> Option<(u64, u64)> {
    parse_version(RERUN_VERSION).map(|(major, minor, _)| (major, minor))
}

/// `gtfdd view`: opens `file` in the `rerun` viewer found on `PATH` and waits for it to close.
pub fn view(file: &Path, options: ViewOptions) -> anyhow::Result<()> {
    if !file.is_file() {
        anyhow::bail!("{}: no such recording", file.display());
    }
    let viewer = find_on_path(std::env::var_os("PATH"))
        .with_context(|| format!("no `rerun` viewer on PATH: {}", install_hint()))?;
    let output = Command::new(&viewer)
        .arg("--version")
        .output()
        .with_context(|| format!("running `{} --version`", viewer.display()))?;
    let text = String::from_utf8_lossy(&output.stdout);
    let found = parse_version(&text);
    let minor = found.map(|(major, minor, _)| (major, minor));
    if minor != expected_minor() && !options.any_version {
        let found = found.map_or_else(
            || "an unknown version".to_owned(),
            |(a, b, c)| format!("version {a}.{b}.{c}"),
        );
        anyhow::bail!(
            "{} is {found}, but the recordings are written by Rerun {RERUN_VERSION}: {} \
             (or pass --any-version to try it anyway)",
            viewer.display(),
            install_hint()
        );
    }
    let mut cmd = Command::new(&viewer);
    cmd.arg(file);
    if options.web {
        cmd.arg("--web-viewer");
    }
    let status = cmd
        .status()
        .with_context(|| format!("starting {}", viewer.display()))?;
    if !status.success() {
        anyhow::bail!("the viewer {} exited with {status}", viewer.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_are_read_from_the_cli_banner() {
        assert_eq!(
            parse_version("rerun-cli 0.36.3 (base lance) [rustc 1.95.0] x86_64"),
            Some((0, 36, 3))
        );
        assert_eq!(parse_version("rerun 0.37.0"), Some((0, 37, 0)));
        assert_eq!(parse_version("no version here"), None);
        assert_eq!(expected_minor(), Some((0, 36)));
    }

    #[test]
    fn a_missing_directory_on_path_is_skipped() {
        let dir = tempfile::tempdir().unwrap();
        let path =
            std::env::join_paths([dir.path().join("missing"), dir.path().to_path_buf()]).unwrap();
        assert_eq!(find_on_path(Some(path.clone())), None);
        let exe = dir.path().join("rerun");
        std::fs::write(&exe, "#!/bin/sh\n").unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            // Not executable: not a viewer.
            assert_eq!(find_on_path(Some(path.clone())), None);
            std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
        }
        assert_eq!(find_on_path(Some(path)), Some(exe));
        assert_eq!(find_on_path(None), None);
    }
}
