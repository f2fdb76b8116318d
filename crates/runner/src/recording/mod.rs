//! Rerun recordings of logged runs: the one module of the workspace that talks to Rerun.
//!
//! The report builds a [`LoggedRun`] ([`content`]: series, state lanes, events, documents, name
//! and properties, and the [`layout`] the file opens on); [`write`] turns it into an `.rrd` file
//! with its default blueprint ([`blueprint`]), and [`inspect`] reads one back. Without the `rrd`
//! feature only the content model is built and [`write`] returns an error.
//!
//! Conventions of every gtfdd recording:
//! - one timeline, [`TIMELINE`], a duration in seconds counted from T0 (the first inspected
//!   sample, the end of the observer warm-up): a fault onset reads as `onset_secs` in
//!   `faults.csv`, and the uninspected warm-up is not logged;
//! - entities grouped by meaning: `fdi/<design>/<signal>/{residual,upper,lower,onset,alarm,..}`
//!   (one plot each), `plant/inputs/<input>/{commanded,actuated,measured}`,
//!   `plant/outputs/<output>/{true,measured}`, state lanes under `markers/`, the text log
//!   `events` and the Markdown `summary`;
//! - event levels for a diagnosis engineer ([`content::Level`]): the experiment's facts and
//!   correct detections are `INFO`, a miss or a false alarm is a `WARN` finding, a run without a
//!   verdict an `ERROR`;
//! - no wall-clock `log_time`, a stable recording id, and chunk and row ids from counters: the
//!   same run gives the same bytes up to the file's footer ([`inspect::without_footer`]), and
//!   recordings equal under `rerun rrd compare` ([`inspect::compare`]).

pub mod content;
pub mod layout;

#[cfg(feature = "rrd")]
pub mod blueprint;
#[cfg(feature = "rrd")]
pub mod inspect;
#[cfg(feature = "rrd")]
mod write;

use std::path::Path;

pub use self::content::{
    Document, EVENTS_ENTITY, Event, Lane, Level, LoggedRun, Marker, Property, PropertyValue,
    Series, StateStyle, Style,
};
pub use self::layout::{Arrangement, Block, Layout, ViewKind};

/// Application id of the recordings of logged runs.
pub const APPLICATION_ID: &str = "gtfdd";

/// Application id of the Table-2 recordings (their own layout, kept apart by the viewer).
pub const TABLE2_APPLICATION_ID: &str = "gtfdd-table2";

/// The timeline of every recording: simulation time in seconds from T0.
pub const TIMELINE: &str = "sim_time";

/// The Rerun SDK version the recordings are written with (open them with the same minor version).
pub const RERUN_VERSION: &str = "0.36.3";

/// Whether this build writes recordings (the `rrd` feature).
pub const ENABLED: bool = cfg!(feature = "rrd");

/// Without the `rrd` feature: an error saying how to get recordings.
#[cfg(not(feature = "rrd"))]
pub fn write(path: &Path, _run: &LoggedRun) -> anyhow::Result<()> {
    anyhow::bail!(
        "cannot write {}: this gtfdd was built without the `rrd` feature (set outputs.rrd = false or rebuild with default features)",
        path.display()
    )
}

/// Writes `run` to the `.rrd` file at `path`, with its default blueprint.
#[cfg(feature = "rrd")]
pub fn write(path: &Path, run: &LoggedRun) -> anyhow::Result<()> {
    write::write(path, run)
}
