//! Sharded runs for clusters: `gtfdd run SCENARIO --shard K/N --out PART_DIR` computes the cells of
//! one shard and writes them as a part file; `gtfdd merge PART_DIR... --out DIR` checks that the
//! parts come from the same scenario and build and that every cell is present exactly once, then
//! writes exactly what `gtfdd run` writes.
//!
//! The unit of work is a cell of the run's plan (the protocol at one noise scale, identification
//! included). Cells are independent: the only shared stage (the plant and the reference means) is
//! cheap and deterministic, so every shard and the merge recompute it rather than passing it
//! between phases. Shard `K` of `N` takes the plan indices `i` with `i mod N = K - 1`.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use anyhow::Context as _;

use super::console::Console;
use crate::output::write_atomic;
use crate::pipeline::{self, Context, Progress};
use crate::results::{CellResult, PART_EXTENSION, PART_FORMAT, PartFile, StageTime};
use crate::scenario;

/// Shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, `1..=count`.
    pub index: usize,
    /// The number of shards.
    pub count: usize,
}

/// The most shards a run may be split into.
pub const MAX_SHARDS: usize = 100_000;

impl FromStr for Shard {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let (k, n) = text
            .split_once('/')
            .ok_or_else(|| format!("`{text}` is not K/N (e.g. 2/8)"))?;
        let parse = |part: &str| {
            part.trim()
                .parse::<usize>()
                .map_err(|_| format!("`{text}` is not K/N with whole numbers K and N"))
        };
        let (index, count) = (parse(k)?, parse(n)?);
        if count == 0 || count > MAX_SHARDS {
            return Err(format!(
                "the shard count N must lie in [1, {MAX_SHARDS}], got {count}"
            ));
        }
        if index == 0 || index > count {
            return Err(format!("the shard K must lie in [1, {count}], got {index}"));
        }
        Ok(Self { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The plan indices of this shard, given the shard of every cell
    /// ([`crate::scenario::plan::shard_of_cells`]).
    #[must_use]
    pub fn cells(self, assignment: &[usize]) -> Vec<usize> {
        (0..assignment.len())
            .filter(|&i| assignment[i] == self.index)
            .collect()
    }
}

/// What identifies the build that computed a part: parts of different builds are not merged.
#[must_use]
pub fn build_id() -> String {
    let build = crate::provenance::Provenance::current();
    let dirty = match build.git_dirty {
        Some(true) => ", modified",
        Some(false) | None => "",
    };
    format!(
        "gtfdd {} (commit {}{dirty}, {}, {} profile)",
        build.gtfdd_version,
        build.git_commit.as_deref().unwrap_or("unknown"),
        build.target_triple,
        build.profile
    )
}

/// `gtfdd run SCENARIO --shard K/N --out PART_DIR`: computes shard `shard` and writes its part
/// file into `part_dir` (atomically). Returns the part file's path.
pub fn run_shard(
    path: &Path,
    shard: Shard,
    part_dir: &Path,
    progress: bool,
) -> anyhow::Result<PathBuf> {
    let scn = super::load(path)?;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let console = Console::new(progress);
    let started = std::time::Instant::now();
    let ctx = Context::new(&scn)?;
    let plan = pipeline::plan(&scn);
    let selected = shard.cells(&crate::scenario::plan::shard_of_cells(
        &scn,
        &plan,
        shard.count,
    ));
    let cells = pipeline::run_cells(&ctx, &plan, &selected, &console)?;
    let part = PartFile {
        format: PART_FORMAT,
        build: build_id(),
        scenario_path: path.display().to_string(),
        scenario_text: text,
        shard: shard.index,
        n_shards: shard.count,
        n_cells: plan.len(),
        cells,
        timings: vec![StageTime {
            stage: format!("shard {shard}"),
            secs: started.elapsed().as_secs_f64(),
            plant_samples: 0,
        }],
    };
    let bytes = rmp_serde::to_vec_named(&part).context("encoding the part file")?;
    let file = part_dir.join(format!(
        "{}-shard-{}-of-{}.{PART_EXTENSION}",
        scn.name, shard.index, shard.count
    ));
    write_atomic(&file, &bytes).with_context(|| format!("writing {}", file.display()))?;
    console.note(&format!(
        "shard {shard}: {} of {} cells in {:.1} s, written to {}",
        selected.len(),
        plan.len(),
        started.elapsed().as_secs_f64(),
        file.display()
    ));
    Ok(file)
}

/// The part files named by `inputs`: files as given, directories for every `*.gtfdd-part` in them
/// (sorted by name).
fn part_files(inputs: &[PathBuf]) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(input)
                .with_context(|| format!("listing {}", input.display()))?
                .filter_map(Result::ok)
                .map(|entry| entry.path())
                .filter(|p| p.extension().is_some_and(|e| e == PART_EXTENSION))
                .collect();
            found.sort();
            if found.is_empty() {
                anyhow::bail!(
                    "{}: no *.{PART_EXTENSION} part files in this directory",
                    input.display()
                );
            }
            files.extend(found);
        } else {
            files.push(input.clone());
        }
    }
    Ok(files)
}

fn read_part(file: &Path) -> anyhow::Result<PartFile> {
    let bytes = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
    let part: PartFile = rmp_serde::from_slice(&bytes).map_err(|err| {
        anyhow::anyhow!(
            "{}: not a readable gtfdd part file (truncated, damaged or of another format): {err}",
            file.display()
        )
    })?;
    if part.format != PART_FORMAT {
        anyhow::bail!(
            "{}: part format {} (this gtfdd reads format {PART_FORMAT})",
            file.display(),
            part.format
        );
    }
    Ok(part)
}

/// Checks that the parts belong to one run and returns the cells in plan order.
fn check_parts(
    parts: &[(PathBuf, PartFile)],
    assignment: &[usize],
) -> anyhow::Result<Vec<CellResult>> {
    let Some((first_file, first)) = parts.first() else {
        anyhow::bail!("no part files to merge");
    };
    let ours = build_id();
    let mut slots: Vec<Option<(&Path, CellResult)>> = vec![None; first.n_cells];
    for (file, part) in parts {
        if part.build != ours {
            anyhow::bail!(
                "{}: computed by another build ({}); this gtfdd is {ours}: merge with the build that ran the shards",
                file.display(),
                part.build
            );
        }
        if part.scenario_text != first.scenario_text {
            anyhow::bail!(
                "{}: from another scenario than {} (the scenario files differ)",
                file.display(),
                first_file.display()
            );
        }
        if (part.n_shards, part.n_cells) != (first.n_shards, first.n_cells) {
            anyhow::bail!(
                "{}: shard {}/{} of {} cells does not match {} (shard {}/{} of {} cells)",
                file.display(),
                part.shard,
                part.n_shards,
                part.n_cells,
                first_file.display(),
                first.shard,
                first.n_shards,
                first.n_cells
            );
        }
        for (idx, cell) in &part.cells {
            let slot = slots.get_mut(*idx).with_context(|| {
                format!(
                    "{}: cell {idx} lies outside the run's {} cells",
                    file.display(),
                    first.n_cells
                )
            })?;
            if let Some((other, _)) = slot {
                anyhow::bail!(
                    "cell {idx} is in two parts: {} and {} (a shard was run twice into different files?)",
                    other.display(),
                    file.display()
                );
            }
            *slot = Some((file.as_path(), cell.clone()));
        }
    }
    let missing: Vec<String> = slots
        .iter()
        .enumerate()
        .filter(|(_, slot)| slot.is_none())
        .map(|(idx, _)| {
            format!(
                "{idx} (shard {}/{})",
                assignment.get(idx).copied().unwrap_or(0),
                first.n_shards
            )
        })
        .collect();
    if !missing.is_empty() {
        anyhow::bail!(
            "missing cells {}: run those shards and merge again",
            missing.join(", ")
        );
    }
    Ok(slots.into_iter().flatten().map(|(_, cell)| cell).collect())
}

/// `gtfdd merge PART... --out DIR`: checks the parts and writes exactly what `gtfdd run` writes.
pub fn merge(inputs: &[PathBuf], out_dir: &Path, progress: bool) -> anyhow::Result<()> {
    let started = std::time::Instant::now();
    let staging = crate::output::Staging::new(out_dir)?;
    let parts = part_files(inputs)?
        .into_iter()
        .map(|file| read_part(&file).map(|part| (file, part)))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let (_, first) = parts.first().context("no part files to merge")?;
    let scenario_path = PathBuf::from(&first.scenario_path);
    let scn = scenario::parse(&first.scenario_path, &first.scenario_text)?;
    let plan = pipeline::plan(&scn);
    let assignment = crate::scenario::plan::shard_of_cells(&scn, &plan, first.n_shards);
    let cells = check_parts(&parts, &assignment)?;
    let ctx = Context::new(&scn)?;
    let mut timings: Vec<StageTime> = parts.iter().flat_map(|(_, p)| p.timings.clone()).collect();
    timings.push(StageTime {
        stage: "merge: plant and signal means".to_owned(),
        secs: started.elapsed().as_secs_f64(),
        plant_samples: ctx.shared_plant_samples,
    });
    let results = pipeline::assemble(&ctx, cells, timings)?;
    super::write_results(
        &scn,
        &scenario_path,
        &results,
        staging,
        &Console::new(progress),
        started,
    )
}
