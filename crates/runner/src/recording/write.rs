//! Writes a [`LoggedRun`] as an `.rrd` file with the Rerun SDK's encoder.
//!
//! Every chunk is built here, with row and chunk ids drawn from a counter ([`Store`]) instead of
//! the SDK's time-based random ids, and the messages (the store info, the chunks, then the
//! blueprint store and its activation) are encoded in that order by the SDK's `.rrd` encoder
//! without a recording stream. So the same run always gives the same messages, byte for byte: two
//! runs, a sharded run and its merge write files that differ only in their footer (the index of
//! chunks the encoder appends, which `rerun rrd verify` requires; the SDK builds it from hash
//! maps, so its bytes vary from run to run, see [`super::inspect::without_footer`]). The recording
//! has the one timeline [`TIMELINE`] (a duration, s from T0) and no wall-clock `log_time`.

use std::path::Path;

use anyhow::Context as _;
use rerun::external::re_log_encoding::Encoder;
use rerun::external::re_log_types::{
    BlueprintActivationCommand, SetStoreInfo, StoreId, StoreInfo, StoreKind, StoreSource,
};
use rerun::log::{Chunk, ChunkComponents, ChunkId, LogMsg, RowId, TimeColumn};
use rerun::time::{TimeInt, TimePoint, Timeline};
use rerun::{
    AnyValues, AsComponents, EntityPath, RecordingInfo, Scalars, SerializedComponentColumn,
    SeriesLines, SeriesPoints, StateChange, StateConfiguration, TextDocument, TextLog,
    TextLogLevel,
};

use super::TIMELINE;
use super::content::{EVENTS_ENTITY, Level, LoggedRun, Marker, PropertyValue, Style};

/// Entity (under `__properties`) of the gtfdd properties of a recording.
pub(super) const PROPERTIES_ENTITY: &str = "run";

/// The chunks of one store (the data recording or its blueprint), with ids from a counter: row
/// and chunk ids are TUIDs whose time part is the count, so they are unique within the file,
/// increase in logging order (the viewer's tie-break for rows at one time) and repeat from run
/// to run.
pub(super) struct Store {
    id: StoreId,
    /// The id of the store info; the rows and chunks count on from it.
    base: u128,
    next: u128,
    chunks: Vec<Chunk>,
}

impl Store {
    /// An empty store of `kind`; `base` separates the ids of the stores of one file.
    pub(super) fn new(
        kind: StoreKind,
        application_id: &'static str,
        recording_id: &str,
        base: u64,
    ) -> Self {
        Self {
            id: StoreId::new(kind, application_id, recording_id.to_owned()),
            base: u128::from(base) << 64,
            next: u128::from(base) << 64,
            chunks: Vec::new(),
        }
    }

    /// The store's id.
    pub(super) fn id(&self) -> &StoreId {
        &self.id
    }

    fn next_tuid(&mut self) -> u128 {
        self.next += 1 << 64;
        self.next
    }

    /// Adds `rows` of one entity as one chunk (nothing for no rows). Every row must have the
    /// same timelines (all static, or all on the same timelines).
    pub(super) fn rows<A: AsComponents>(
        &mut self,
        entity: impl Into<EntityPath>,
        rows: impl IntoIterator<Item = (TimePoint, A)>,
    ) -> anyhow::Result<()> {
        let entity = entity.into();
        let mut builder =
            Chunk::builder_with_id(ChunkId::from_u128(self.next_tuid()), entity.clone());
        let mut n_rows = 0_usize;
        for (timepoint, row) in rows {
            builder = builder.with_archetype(RowId::from_u128(self.next_tuid()), timepoint, &row);
            n_rows += 1;
        }
        if n_rows > 0 {
            let chunk = builder
                .build()
                .with_context(|| format!("building a chunk of {entity}"))?;
            self.chunks.push(chunk);
        }
        Ok(())
    }

    /// Adds the columns of one entity on one timeline as one chunk (one row per entry, as
    /// `RecordingStream::send_columns` does), its row ids following its chunk id.
    pub(super) fn columns(
        &mut self,
        entity: &str,
        index: TimeColumn,
        columns: impl IntoIterator<Item = SerializedComponentColumn>,
    ) -> anyhow::Result<()> {
        let components: ChunkComponents = columns
            .into_iter()
            .map(|column| (column.descriptor, column.list_array))
            .collect();
        let indexes = std::iter::once((*index.timeline().name(), index)).collect();
        let id = ChunkId::from_u128(self.next_tuid());
        let chunk = Chunk::from_auto_row_ids(id, EntityPath::from(entity), indexes, components)
            .with_context(|| format!("building the columns of {entity}"))?;
        self.chunks.push(chunk);
        Ok(())
    }

    /// The store's messages: its info, then its chunks in the order they were added.
    fn messages(self) -> anyhow::Result<Vec<LogMsg>> {
        let info = StoreInfo::new(
            self.id.clone(),
            StoreSource::Other(format!("gtfdd {}", env!("CARGO_PKG_VERSION"))),
        );
        let mut out = Vec::with_capacity(self.chunks.len() + 1);
        out.push(LogMsg::SetStoreInfo(SetStoreInfo {
            row_id: *RowId::from_u128(self.base),
            info,
        }));
        for chunk in &self.chunks {
            let msg = chunk
                .to_arrow_msg()
                .with_context(|| format!("encoding a chunk of {}", chunk.entity_path()))?;
            out.push(LogMsg::ArrowMsg(self.id.clone(), msg));
        }
        Ok(out)
    }
}

/// Writes `run` to the `.rrd` file at `path` with its default blueprint.
pub(super) fn write(path: &Path, run: &LoggedRun) -> anyhow::Result<()> {
    let mut rec = Store::new(
        StoreKind::Recording,
        run.application_id,
        &run.recording_id,
        0,
    );
    identity(&mut rec, run)?;
    for series in &run.series {
        send_series(&mut rec, series).with_context(|| format!("logging {}", series.entity))?;
    }
    for lane in &run.lanes {
        let config = StateConfiguration::new()
            .with_values(lane.states.iter().map(|s| s.value.as_str()))
            .with_colors(lane.states.iter().map(|s| s.color));
        let rows = lane
            .changes
            .iter()
            .map(|(t, state)| (at(*t), StateChange::single(state.as_str())));
        rec.rows(
            lane.entity.as_str(),
            std::iter::once((TimePoint::default(), config)),
        )
        .and_then(|()| rec.rows(lane.entity.as_str(), rows))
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
    rec.rows(EVENTS_ENTITY, events)
        .context("logging the events")?;
    for doc in &run.documents {
        let text = TextDocument::from_markdown(doc.markdown.as_str());
        rec.rows(
            doc.entity.as_str(),
            std::iter::once((TimePoint::default(), text)),
        )
        .with_context(|| format!("logging the document {}", doc.entity))?;
    }
    // The blueprint after the data, then the command that makes it the active and default
    // layout of the application when the file is opened.
    let bp = super::blueprint::build(run)?;
    let activation = LogMsg::BlueprintActivationCommand(BlueprintActivationCommand {
        blueprint_id: bp.id().clone(),
        make_active: true,
        make_default: true,
    });
    let mut encoder = Encoder::local().context("opening the encoder")?;
    for msg in rec
        .messages()?
        .iter()
        .chain(&bp.messages()?)
        .chain(std::iter::once(&activation))
    {
        encoder.append(msg).context("encoding the recording")?;
    }
    encoder.finish().context("encoding the recording")?;
    let bytes = encoder.into_inner().context("encoding the recording")?;
    crate::output::write_atomic(path, &bytes)
        .with_context(|| format!("writing the recording {}", path.display()))
}

/// The recording's name and properties (shown in the viewer's sources and properties panels).
fn identity(rec: &mut Store, run: &LoggedRun) -> anyhow::Result<()> {
    let info = RecordingInfo::update_fields().with_name(run.name.as_str());
    rec.rows(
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
    rec.rows(
        EntityPath::properties().join(&EntityPath::from(PROPERTIES_ENTITY)),
        std::iter::once((TimePoint::default(), values)),
    )
    .context("logging the recording properties")
}

/// A series: its static style, then its samples as one columnar chunk.
fn send_series(rec: &mut Store, series: &super::content::Series) -> anyhow::Result<()> {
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
            rec.rows(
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
            rec.rows(
                series.entity.as_str(),
                std::iter::once((TimePoint::default(), style)),
            )?;
        }
    }
    rec.columns(
        series.entity.as_str(),
        TimeColumn::new_duration_secs(TIMELINE, series.time_secs.iter().copied()),
        Scalars::new(series.values.iter().copied()).columns_of_unit_batches()?,
    )
}

/// The time point `t_secs` on [`TIMELINE`].
pub(super) fn at(t_secs: f64) -> TimePoint {
    TimePoint::default().with(Timeline::new_duration(TIMELINE), TimeInt::from_secs(t_secs))
}
