//! Rerun recordings of logged runs: the one module of the workspace that talks to Rerun.
//!
//! One `.rrd` file per run, a `sim_time` timeline in seconds, entities for the commanded and
//! measured inputs, the true and measured outputs, and per design the residual components with
//! their threshold bands; text events at the fault onset and at each design's detection. Series
//! names and colours are logged statically; wall-clock `log_time` is disabled and the recording id is
//! derived from the scenario, run and seed, so the same run always produces the same content.

use std::path::Path;

/// A named time series with a colour.
#[derive(Debug, Clone)]
pub struct Trace {
    /// Entity path, e.g. `plant/outputs/p_oc/measured`.
    pub entity: String,
    /// Legend name.
    pub name: String,
    /// RGB colour.
    pub color: [u8; 3],
    /// Samples, one per entry of [`LoggedRun::time_secs`].
    pub values: Vec<f64>,
}

/// A text event at a time.
#[derive(Debug, Clone)]
pub struct Event {
    /// Time, s.
    pub t_secs: f64,
    /// Message.
    pub text: String,
    /// Warning (fault, alarm) rather than information.
    pub warn: bool,
}

/// Everything a recording holds.
#[derive(Debug, Clone)]
pub struct LoggedRun {
    /// Stable recording id (scenario, run and seed).
    pub recording_id: String,
    /// Sample times, s.
    pub time_secs: Vec<f64>,
    /// Every series.
    pub traces: Vec<Trace>,
    /// Onset and detection events.
    pub events: Vec<Event>,
    /// Log every n-th sample.
    pub decimation: usize,
}

/// Application id of every gtfdd recording.
pub const APPLICATION_ID: &str = "gtfdd";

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

/// Writes `run` to the `.rrd` file at `path`.
#[cfg(feature = "rrd")]
pub fn write(path: &Path, run: &LoggedRun) -> anyhow::Result<()> {
    use anyhow::Context;
    use rerun::{RecordingStreamBuilder, Scalars, SeriesLines, TextLog, TextLogLevel, TimeColumn};

    let rec = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(run.recording_id.clone())
        .save(path)
        .with_context(|| format!("opening the recording {}", path.display()))?;
    rec.set_log_time_enabled(false);
    let step = run.decimation.max(1);
    let times: Vec<f64> = run.time_secs.iter().step_by(step).copied().collect();
    for trace in &run.traces {
        rec.log_static(
            trace.entity.as_str(),
            &SeriesLines::new()
                .with_names([trace.name.as_str()])
                .with_colors([trace.color]),
        )
        .with_context(|| format!("logging the style of {}", trace.entity))?;
        let values: Vec<f64> = trace.values.iter().step_by(step).copied().collect();
        let columns = Scalars::new(values)
            .columns_of_unit_batches()
            .with_context(|| format!("serialising {}", trace.entity))?;
        rec.send_columns(
            trace.entity.as_str(),
            [TimeColumn::new_duration_secs(
                "sim_time",
                times.iter().copied(),
            )],
            columns,
        )
        .with_context(|| format!("logging {}", trace.entity))?;
    }
    for event in &run.events {
        rec.set_duration_secs("sim_time", event.t_secs);
        let level = if event.warn {
            TextLogLevel::WARN
        } else {
            TextLogLevel::INFO
        };
        rec.log(
            "events",
            &TextLog::new(event.text.as_str()).with_level(level),
        )
        .with_context(|| format!("logging the event `{}`", event.text))?;
    }
    rec.flush_blocking()
        .map_err(|err| anyhow::anyhow!("flushing the recording {}: {err}", path.display()))?;
    Ok(())
}
