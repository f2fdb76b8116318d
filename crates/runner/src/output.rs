//! Output files, all-or-nothing: a run writes every file into a staging directory inside the
//! output directory, and only when the whole run has succeeded moves them into place, each with an
//! atomic rename. An interrupted or failed run leaves the previous results untouched; a stale staging
//! directory of a killed run is removed by the next run.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::report::{Artifact, Content};

const STAGING_PREFIX: &str = ".gtfdd-staging-";

/// A set of output files being written; nothing is visible in the output directory until
/// [`Staging::commit`].
#[derive(Debug)]
pub struct Staging {
    out_dir: PathBuf,
    staging_dir: PathBuf,
    files: Vec<PathBuf>,
    /// Earlier outputs removed at the commit unless written this time.
    retired: Vec<PathBuf>,
    committed: bool,
}

impl Staging {
    /// Creates the output directory if needed, removes stale staging directories and opens a new one.
    pub fn new(out_dir: &Path) -> anyhow::Result<Self> {
        fs::create_dir_all(out_dir)
            .with_context(|| format!("creating the output directory {}", out_dir.display()))?;
        remove_stale(out_dir)?;
        let staging_dir = out_dir.join(format!("{STAGING_PREFIX}{}", std::process::id()));
        if staging_dir.exists() {
            fs::remove_dir_all(&staging_dir)
                .with_context(|| format!("removing {}", staging_dir.display()))?;
        }
        fs::create_dir_all(&staging_dir)
            .with_context(|| format!("creating the staging directory {}", staging_dir.display()))?;
        Ok(Self {
            out_dir: out_dir.to_path_buf(),
            staging_dir,
            files: Vec::new(),
            retired: Vec::new(),
            committed: false,
        })
    }

    /// The output directory the files are committed to.
    #[must_use]
    pub fn out_dir(&self) -> &Path {
        &self.out_dir
    }

    /// The final location of `relative` (for messages).
    #[must_use]
    pub fn final_path(&self, relative: &str) -> PathBuf {
        self.out_dir.join(relative)
    }

    /// A path inside the staging directory for a file that a library writes itself (a Rerun
    /// recording, a PNG); the file is registered for the commit.
    pub fn path_for(&mut self, relative: &str) -> anyhow::Result<PathBuf> {
        let path = self.staging_dir.join(relative);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).with_context(|| format!("creating {}", parent.display()))?;
        }
        let rel = PathBuf::from(relative);
        if !self.files.contains(&rel) {
            self.files.push(rel);
        }
        Ok(path)
    }

    /// Writes a whole file into the staging directory.
    pub fn write(&mut self, relative: &str, contents: &[u8]) -> anyhow::Result<()> {
        let path = self.path_for(relative)?;
        let mut file =
            fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        file.write_all(contents)
            .with_context(|| format!("writing {}", path.display()))?;
        file.sync_all()
            .with_context(|| format!("flushing {}", path.display()))?;
        Ok(())
    }

    /// Writes a file into the staging directory through `fill`, which writes its content in parts
    /// into a buffered writer (for a file too large to build in memory first).
    pub fn write_with(
        &mut self,
        relative: &str,
        fill: impl FnOnce(&mut dyn Write) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        let path = self.path_for(relative)?;
        let file =
            fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        let mut writer = std::io::BufWriter::with_capacity(1 << 20, file);
        fill(&mut writer).with_context(|| format!("writing {}", path.display()))?;
        let file = writer
            .into_inner()
            .map_err(|err| anyhow::anyhow!("writing {}: {}", path.display(), err.error()))?;
        file.sync_all()
            .with_context(|| format!("flushing {}", path.display()))?;
        Ok(())
    }

    /// Marks `relative` as an output of this command that the commit removes from the output
    /// directory unless it is written this time (an optional file a previous call wrote and this
    /// one was asked not to: left in place, it would describe another run).
    pub fn remove_on_commit(&mut self, relative: &str) {
        self.retired.push(PathBuf::from(relative));
    }

    /// Moves every staged file into the output directory (one atomic rename each), removes the
    /// retired files not written this time ([`Self::remove_on_commit`]) and the staging
    /// directory. Returns the final paths.
    ///
    /// Every check that can fail (a staged file missing, a destination directory that cannot be
    /// created, a directory in the way of a file) runs for all files before the first rename, so
    /// such a failure leaves every previous result in place.
    pub fn commit(mut self) -> anyhow::Result<Vec<PathBuf>> {
        for rel in &self.files {
            let from = self.staging_dir.join(rel);
            if !from.is_file() {
                anyhow::bail!(
                    "internal error: staged file {} was registered but not written",
                    rel.display()
                );
            }
            let to = self.out_dir.join(rel);
            if let Some(parent) = to.parent() {
                fs::create_dir_all(parent)
                    .with_context(|| format!("creating {}", parent.display()))?;
            }
            if to.is_dir() {
                anyhow::bail!(
                    "cannot write {}: a directory of that name is in the way",
                    to.display()
                );
            }
        }
        let mut written = Vec::with_capacity(self.files.len());
        for rel in &self.files {
            let from = self.staging_dir.join(rel);
            let to = self.out_dir.join(rel);
            fs::rename(&from, &to)
                .with_context(|| format!("moving {} to {}", from.display(), to.display()))?;
            written.push(to);
        }
        for rel in &self.retired {
            let stale = self.out_dir.join(rel);
            if !self.files.contains(rel) && stale.is_file() {
                fs::remove_file(&stale)
                    .with_context(|| format!("removing the earlier {}", stale.display()))?;
            }
        }
        self.committed = true;
        fs::remove_dir_all(&self.staging_dir)
            .with_context(|| format!("removing {}", self.staging_dir.display()))?;
        Ok(written)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: a failed run leaves nothing behind; a leftover is removed by the next run.
            let _ = fs::remove_dir_all(&self.staging_dir);
        }
    }
}

/// Stages every artifact of a run: bytes as they are, figures laid out and drawn as PNG,
/// recordings written by the Rerun SDK.
pub fn stage_all(staging: &mut Staging, artifacts: &[Artifact]) -> anyhow::Result<()> {
    use crate::figures;
    for artifact in artifacts {
        let layout = match &artifact.content {
            Content::Bytes(bytes) => {
                staging.write(&artifact.path, bytes)?;
                continue;
            }
            Content::Recording(run) => {
                let path = staging.path_for(&artifact.path)?;
                crate::recording::write(&path, run)?;
                continue;
            }
            Content::ResidualFigure(figure) => figures::residual_layout(figure),
            Content::RegimeFigure { title, plots } => figures::regime_layout(title, plots),
            Content::HeatMapFigure(figure) => figures::heat_map_layout(figure)?,
            Content::ConfusionFigure(figure) => figures::confusion_layout(figure)?,
            Content::RocFigure(figure) => figures::roc_layout(figure),
            Content::PdCurveFigure(figure) => figures::pd_curve_layout(figure),
            Content::DelayFigure(figure) => figures::delay_layout(figure),
        };
        let path = staging.path_for(&artifact.path)?;
        figures::draw(&path, &layout)?;
    }
    Ok(())
}

/// Writes one file atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| -> anyhow::Result<()> {
        let mut file =
            fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        file.write_all(contents)
            .with_context(|| format!("writing {}", tmp.display()))?;
        file.sync_all()
            .with_context(|| format!("flushing {}", tmp.display()))?;
        fs::rename(&tmp, path)
            .with_context(|| format!("moving {} to {}", tmp.display(), path.display()))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn remove_stale(out_dir: &Path) -> anyhow::Result<()> {
    let entries =
        fs::read_dir(out_dir).with_context(|| format!("listing {}", out_dir.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("listing {}", out_dir.display()))?;
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix(STAGING_PREFIX)) else {
            continue;
        };
        let alive = pid
            .parse::<u32>()
            .is_ok_and(|pid| Path::new(&format!("/proc/{pid}")).exists());
        if !alive || pid == std::process::id().to_string() {
            fs::remove_dir_all(entry.path()).with_context(|| {
                format!(
                    "removing the stale staging directory {}",
                    entry.path().display()
                )
            })?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_is_visible_before_commit() {
        let dir = tempfile::tempdir().unwrap();
        fs::write(dir.path().join("table1.md"), "old").unwrap();
        let mut staging = Staging::new(dir.path()).unwrap();
        staging.write("table1.md", b"new").unwrap();
        staging.write("figures/fig2.png", b"png").unwrap();
        assert_eq!(
            fs::read_to_string(dir.path().join("table1.md")).unwrap(),
            "old"
        );
        assert!(!dir.path().join("figures").exists());
        let written = staging.commit().unwrap();
        assert_eq!(written.len(), 2);
        assert_eq!(
            fs::read_to_string(dir.path().join("table1.md")).unwrap(),
            "new"
        );
        assert_eq!(
            fs::read(dir.path().join("figures/fig2.png")).unwrap(),
            b"png"
        );
        let leftovers: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().starts_with(STAGING_PREFIX))
            .collect();
        assert!(leftovers.is_empty());
    }

    #[test]
    fn dropped_staging_leaves_previous_results() {
        let dir = tempfile::tempdir().unwrap();
        fs::write(dir.path().join("summary.json"), "{}").unwrap();
        {
            let mut staging = Staging::new(dir.path()).unwrap();
            staging
                .write("summary.json", b"{\"partial\":true}")
                .unwrap();
        }
        assert_eq!(
            fs::read_to_string(dir.path().join("summary.json")).unwrap(),
            "{}"
        );
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn atomic_single_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        write_atomic(&path, b"x,y\n").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "x,y\n");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
