//! The partial result of a sharded run: the cells one shard computed, with what identifies the
//! scenario and the build, so that `gtfdd merge` can check the parts belong together.
//!
//! Written as MessagePack (`rmp-serde`): a self-describing binary encoding that keeps every `f64`
//! bit for bit (NaN included), which JSON does not, so that a merge renders exactly the bytes of
//! an unsharded run.

use serde::{Deserialize, Serialize};

use super::{CellResult, StageTime};

/// The format version of part files this build reads and writes.
pub const PART_FORMAT: u32 = 2;

/// The file extension of part files.
pub const PART_EXTENSION: &str = "gtfdd-part";

/// One shard's part of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartFile {
    /// Must equal [`PART_FORMAT`].
    pub format: u32,
    /// The build that computed the part (version, commit, compiler, target): parts of different
    /// builds are not merged, because their numbers need not agree to the bit.
    pub build: String,
    /// The scenario file as given on the command line.
    pub scenario_path: String,
    /// The scenario file's whole text: parts of different scenarios are not merged.
    pub scenario_text: String,
    /// This shard, 1-based.
    pub shard: usize,
    /// The number of shards.
    pub n_shards: usize,
    /// The number of cells of the whole run.
    pub n_cells: usize,
    /// The cells of this shard with their plan indices.
    pub cells: Vec<(usize, CellResult)>,
    /// Wall time of the shard's stages, s.
    pub timings: Vec<StageTime>,
}
