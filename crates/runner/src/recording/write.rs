//! Writes a [`LoggedRun`] as an `.rrd` file with the Rerun SDK.
//!
//! Every chunk is built here and sent as it is ([`rerun::RecordingStream::send_chunk`] and
//! `send_columns`), never through the SDK's time-driven row batcher, so the same content always
//! gives the same chunks in the same order: two runs compare equal under `rerun rrd compare`
//! (chunk and row ids aside). The wall-clock `log_time` timeline is disabled; the recording has the
//! one timeline [`TIMELINE`] (a duration, s from T0).

use std::path::Path;

use anyhow::Context as _;
use rerun::log::{Chunk, RowId};
use rerun::time::{TimeInt, TimePoint, Timeline};
use rerun::{
    AnyValues, AsComponents, EntityPath, RecordingInfo, RecordingStream, RecordingStreamBuilder,
    Scalars, SeriesLines, SeriesPoints, StateChange, StateConfiguration, TextDocument, TextLog,
    TextLogLevel, TimeColumn,
};

use super::TIMELINE;
use super::content::{EVENTS_ENTITY, Level, LoggedRun, Marker, PropertyValue, Style};

/// Entity (under `__properties`) of the gtfdd properties of a recording.
pub(super) const PROPERTIES_ENTITY: &str = "run";

/// Writes `run` to the `.rrd` file at `path` with its default blueprint.
pub(super) fn write(path: &Path, run: &LoggedRun) -> anyhow::Result<()> {
    let rec = RecordingStreamBuilder::new(run.application_id)
        .recording_id(run.recording_id.clone())
        .save(path)
        .with_context(|| format!("opening the recording {}", path.display()))?;
    rec.set_log_time_enabled(false);
    identity(&rec, run)?;
    for series in &run.series {
        send_series(&rec, series).with_context(|| format!("logging {}", series.entity))?;
    }
    for lane in &run.lanes {
        let config = StateConfiguration::new()
            .with_values(lane.states.iter().map(|s| s.value.as_str()))
            .with_colors(lane.states.iter().map(|s| s.color));
        let rows = lane
            .changes
            .iter()
            .map(|(t, state)| (at(*t), StateChange::single(state.as_str())));
        send_rows(
            &rec,
            lane.entity.as_str(),
            std::iter::once((TimePoint::default(), config)),
        )
        .and_then(|()| send_rows(&rec, lane.entity.as_str(), rows))
        .with_context(|| format!("logging the lane {}", lane.entity))?;
    }
    let events = run.events.iter().map(|event| {
        let level = match event.level {
            Level::Info => TextLogLevel::INFO,
            Level::Warn => TextLogLevel::WARN,
            Level::Error => TextLogLevel::ERROR,
        };
        (
            at(event.t_secs),
            TextLog::new(event.text.as_str()).with_level(level),
        )
    });
    send_rows(&rec, EVENTS_ENTITY, events).context("logging the events")?;
    for doc in &run.documents {
        let text = TextDocument::from_markdown(doc.markdown.as_str());
        send_rows(
            &rec,
            doc.entity.as_str(),
            std::iter::once((TimePoint::default(), text)),
        )
        .with_context(|| format!("logging the document {}", doc.entity))?;
    }
    // The blueprint last: its time panel names the timeline of the data above.
    super::blueprint::send(&rec, run)?;
    rec.flush_blocking()
        .map_err(|err| anyhow::anyhow!("flushing the recording {}: {err}", path.display()))?;
    Ok(())
}

/// The recording's name and properties (shown in the viewer's sources and properties panels).
fn identity(rec: &RecordingStream, run: &LoggedRun) -> anyhow::Result<()> {
    let info = RecordingInfo::update_fields().with_name(run.name.as_str());
    send_rows(
        rec,
        EntityPath::properties(),
        std::iter::once((TimePoint::default(), info)),
    )
    .context("logging the recording name")?;
    let mut values = AnyValues::default();
    for p in &run.properties {
        let field = rerun::ComponentIdentifier::try_new(&p.key)
            .map_err(|err| anyhow::anyhow!("the property key `{}`: {err}", p.key))?;
        values = match &p.value {
            PropertyValue::Text(text) => {
                values.with_component::<rerun::components::Text>(field, [text.as_str()])
            }
            PropertyValue::Number(x) => {
                values.with_component::<rerun::components::Scalar>(field, [*x])
            }
        };
    }
    send_rows(
        rec,
        EntityPath::properties().join(&EntityPath::from(PROPERTIES_ENTITY)),
        std::iter::once((TimePoint::default(), values)),
    )
    .context("logging the recording properties")
}

/// A series: its static style, then its samples as one columnar chunk.
fn send_series(rec: &RecordingStream, series: &super::content::Series) -> anyhow::Result<()> {
    if series.time_secs.len() != series.values.len() {
        anyhow::bail!(
            "{} times for {} values",
            series.time_secs.len(),
            series.values.len()
        );
    }
    let name = [series.name.as_str()];
    match series.style {
        Style::Line { width } => {
            let style = SeriesLines::new()
                .with_names(name)
                .with_colors([series.color])
                .with_widths([width]);
            send_rows(
                rec,
                series.entity.as_str(),
                std::iter::once((TimePoint::default(), style)),
            )?;
        }
        Style::Points { marker, size } => {
            let shape = match marker {
                Marker::Cross => rerun::components::MarkerShape::Cross,
                Marker::Circle => rerun::components::MarkerShape::Circle,
                Marker::Diamond => rerun::components::MarkerShape::Diamond,
            };
            let style = SeriesPoints::new()
                .with_names(name)
                .with_colors([series.color])
                .with_markers([shape])
                .with_marker_sizes([size]);
            send_rows(
                rec,
                series.entity.as_str(),
                std::iter::once((TimePoint::default(), style)),
            )?;
        }
    }
    rec.send_columns(
        series.entity.as_str(),
        [TimeColumn::new_duration_secs(
            TIMELINE,
            series.time_secs.iter().copied(),
        )],
        Scalars::new(series.values.iter().copied()).columns_of_unit_batches()?,
    )?;
    Ok(())
}

/// The time point `t_secs` on [`TIMELINE`].
pub(super) fn at(t_secs: f64) -> TimePoint {
    TimePoint::default().with(Timeline::new_duration(TIMELINE), TimeInt::from_secs(t_secs))
}

/// Sends `rows` of one entity as one chunk (nothing for no rows). Every row must have the same
/// timelines (all static, or all on the same timelines).
pub(super) fn send_rows<A: AsComponents>(
    rec: &RecordingStream,
    entity: impl Into<EntityPath>,
    rows: impl IntoIterator<Item = (TimePoint, A)>,
) -> anyhow::Result<()> {
    let entity = entity.into();
    let mut builder = Chunk::builder(entity.clone());
    let mut n_rows = 0_usize;
    for (timepoint, row) in rows {
        builder = builder.with_archetype(RowId::new(), timepoint, &row);
        n_rows += 1;
    }
    if n_rows > 0 {
        let chunk = builder
            .build()
            .with_context(|| format!("building a chunk of {entity}"))?;
        rec.send_chunk(chunk);
    }
    Ok(())
}
