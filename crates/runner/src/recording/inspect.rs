//! Reads an `.rrd` file back with the Rerun SDK's decoder: what the tests (and anyone without the
//! `rerun` CLI) use to check a recording's content, its blueprint, and that two recordings are
//! equal in content.
//!
//! [`read`] gives every store of the file (the data recording and its blueprint) as entity →
//! component → rows of plain values; [`compare`] is the equivalent of `rerun rrd compare`: the
//! chunks of both files, store by store and in order, must be similar (same entity, timelines,
//! components and values; chunk and row ids ignored), and the blueprint activations equal.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use anyhow::Context as _;
use rerun::external::arrow::array::{
    Array, ArrayRef, BooleanArray, Float32Array, Float64Array, Int64Array, StringArray, UInt8Array,
    UInt32Array,
};
use rerun::external::re_log_encoding::{Decodable as _, DecoderApp, MessageHeader, StreamFooter};
use rerun::external::re_log_types::{LogMsg, StoreId, StoreKind};
use rerun::log::Chunk;

/// Everything of one `.rrd` file.
#[derive(Debug, Clone, PartialEq)]
pub struct Inspection {
    /// The data recording.
    pub recording: Store,
    /// The blueprint, if the file has one.
    pub blueprint: Option<Store>,
    /// `(make_active, make_default)` of the blueprint activation command, if any.
    pub activation: Option<(bool, bool)>,
}

/// One store (recording or blueprint).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Store {
    /// Application id.
    pub application_id: String,
    /// Recording id of the store.
    pub store_id: String,
    /// Chunks in the file.
    pub chunks: usize,
    /// Entity path (with its leading `/`) → component identifier (`Scalars:scalars`) → rows.
    pub entities: BTreeMap<String, BTreeMap<String, Vec<Row>>>,
}

/// One row of one component.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Time on each timeline, ns (empty: static).
    pub times: BTreeMap<String, i64>,
    /// The component's value.
    pub value: Value,
}

/// A component value as plain data.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Strings (names, text, entity paths).
    Text(Vec<String>),
    /// Numbers (scalars, shares, sizes, enum discriminants, colours as packed RGBA).
    Numbers(Vec<f64>),
    /// Any other Arrow data, in the Arrow debug format.
    Other(String),
}

impl Value {
    /// The strings of a text value.
    #[must_use]
    pub fn texts(&self) -> &[String] {
        match self {
            Value::Text(texts) => texts,
            _ => &[],
        }
    }

    /// The numbers of a numeric value.
    #[must_use]
    pub fn numbers(&self) -> &[f64] {
        match self {
            Value::Numbers(numbers) => numbers,
            _ => &[],
        }
    }
}

impl Store {
    /// The rows of `component` on `entity` (the leading `/` of the path is optional).
    #[must_use]
    pub fn rows(&self, entity: &str, component: &str) -> &[Row] {
        self.entities
            .get(&format!("/{}", entity.trim_start_matches('/')))
            .and_then(|components| components.get(component))
            .map_or(&[], Vec::as_slice)
    }

    /// The first string of the first row of `component` on `entity`.
    #[must_use]
    pub fn text(&self, entity: &str, component: &str) -> Option<&str> {
        self.rows(entity, component)
            .first()
            .and_then(|row| row.value.texts().first())
            .map(String::as_str)
    }

    /// The entity paths under `prefix` (with its leading `/`).
    pub fn entities_under<'a>(&'a self, prefix: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        let prefix = format!("/{}", prefix.trim_start_matches('/'));
        self.entities
            .keys()
            .filter(move |path| path.starts_with(&prefix))
            .map(String::as_str)
    }
}

/// Decodes every message of an `.rrd` file, grouped by store: `(store id, chunks, activation)`.
fn decode(path: &Path) -> anyhow::Result<Vec<(StoreId, Vec<Chunk>)>> {
    let file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut stores: Vec<(StoreId, Vec<Chunk>)> = Vec::new();
    for msg in DecoderApp::decode_lazy(BufReader::new(file)) {
        let msg = msg.with_context(|| format!("decoding {}", path.display()))?;
        let store_id = msg.store_id().clone();
        let idx = match stores.iter().position(|(id, _)| *id == store_id) {
            Some(idx) => idx,
            None => {
                stores.push((store_id, Vec::new()));
                stores.len() - 1
            }
        };
        if let LogMsg::ArrowMsg(_, arrow) = &msg {
            let chunk = Chunk::from_arrow_msg(arrow)
                .with_context(|| format!("decoding a chunk of {}", path.display()))?;
            if let Some((_, chunks)) = stores.get_mut(idx) {
                chunks.push(chunk);
            }
        }
    }
    Ok(stores)
}

/// The blueprint activation command of the file, if any.
fn activation(path: &Path) -> anyhow::Result<Option<(StoreId, bool, bool)>> {
    let file = File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut found = None;
    for msg in DecoderApp::decode_lazy(BufReader::new(file)) {
        if let LogMsg::BlueprintActivationCommand(cmd) =
            msg.with_context(|| format!("decoding {}", path.display()))?
        {
            found = Some((cmd.blueprint_id, cmd.make_active, cmd.make_default));
        }
    }
    Ok(found)
}

/// Reads the `.rrd` file at `path`. Errors unless it holds exactly one data recording.
pub fn read(path: &Path) -> anyhow::Result<Inspection> {
    let mut recording = None;
    let mut blueprint = None;
    for (id, chunks) in decode(path)? {
        let store = Store {
            application_id: id.application_id().to_string(),
            store_id: id.recording_id().to_string(),
            chunks: chunks.len(),
            entities: entities(&chunks)?,
        };
        let slot = match id.kind() {
            StoreKind::Recording => &mut recording,
            StoreKind::Blueprint => &mut blueprint,
        };
        if slot.replace(store).is_some() {
            anyhow::bail!(
                "{} holds more than one {:?} store",
                path.display(),
                id.kind()
            );
        }
    }
    Ok(Inspection {
        recording: recording
            .with_context(|| format!("{} holds no data recording", path.display()))?,
        blueprint,
        activation: activation(path)?.map(|(_, active, default)| (active, default)),
    })
}

/// The bytes of an `.rrd` file (one stream) before its footer: the stream header and every
/// message. The footer (the chunk index the SDK's encoder appends, a protobuf `RrdFooter`, then
/// the fixed-size stream footer that points at it) is built from hash maps and varies from run to
/// run; everything before it is the same for the same run ([`super::write`]).
pub fn without_footer(bytes: &[u8]) -> anyhow::Result<&[u8]> {
    let tail_start = bytes
        .len()
        .checked_sub(StreamFooter::ENCODED_SIZE_BYTES)
        .context("too short for a stream footer")?;
    let footer = StreamFooter::from_rrd_bytes(bytes.get(tail_start..).unwrap_or_default())?;
    let [entry] = footer.entries.as_slice() else {
        anyhow::bail!("{} footer entries, expected one", footer.entries.len());
    };
    // The footer payload follows its message header (kind and length, 16 bytes).
    let start = usize::try_from(entry.rrd_footer_byte_span_from_start_excluding_header.start)?;
    bytes
        .get(..start.saturating_sub(MessageHeader::ENCODED_SIZE_BYTES))
        .context("the footer span is out of the file")
}

/// Compares two `.rrd` files in content, as `rerun rrd compare` does for the data recording and
/// also for the blueprint: the same stores (by kind and application id), the same chunks in the
/// same order, each similar (ids aside), and the same blueprint activation.
pub fn compare(a: &Path, b: &Path) -> anyhow::Result<()> {
    let lhs = decode(a)?;
    let rhs = decode(b)?;
    let kinds = |stores: &[(StoreId, Vec<Chunk>)]| {
        stores
            .iter()
            .map(|(id, chunks)| (id.kind(), id.application_id().to_string(), chunks.len()))
            .collect::<Vec<_>>()
    };
    anyhow::ensure!(
        kinds(&lhs) == kinds(&rhs),
        "the stores differ: {:?} vs {:?}",
        kinds(&lhs),
        kinds(&rhs)
    );
    for ((id, left), (_, right)) in lhs.iter().zip(&rhs) {
        for (i, (l, r)) in left.iter().zip(right).enumerate() {
            Chunk::ensure_similar(l, r).with_context(|| {
                format!(
                    "{:?} store, chunk {i} ({}) differs",
                    id.kind(),
                    l.entity_path()
                )
            })?;
        }
    }
    let strip = |act: Option<(StoreId, bool, bool)>| act.map(|(_, active, def)| (active, def));
    anyhow::ensure!(
        strip(activation(a)?) == strip(activation(b)?),
        "the blueprint activations differ"
    );
    Ok(())
}

/// Entity → component → rows of `chunks`.
fn entities(chunks: &[Chunk]) -> anyhow::Result<BTreeMap<String, BTreeMap<String, Vec<Row>>>> {
    let mut out: BTreeMap<String, BTreeMap<String, Vec<Row>>> = BTreeMap::new();
    for chunk in chunks {
        let entity = chunk.entity_path().to_string();
        let times: Vec<BTreeMap<String, i64>> = (0..chunk.num_rows())
            .map(|row| {
                chunk
                    .timelines()
                    .iter()
                    .filter_map(|(name, column)| {
                        column.times_raw().get(row).map(|t| (name.to_string(), *t))
                    })
                    .collect()
            })
            .collect();
        for (component, column) in chunk.components().iter() {
            let rows = out
                .entry(entity.clone())
                .or_default()
                .entry(component.to_string())
                .or_default();
            let list = &column.list_array;
            for (row, times) in times.iter().enumerate().take(list.len()) {
                if list.is_valid(row) {
                    rows.push(Row {
                        times: times.clone(),
                        value: value(&list.value(row)),
                    });
                }
            }
        }
    }
    Ok(out)
}

/// The plain value of one row's Arrow array.
fn value(array: &ArrayRef) -> Value {
    let any = array.as_any();
    if let Some(a) = any.downcast_ref::<StringArray>() {
        return Value::Text(a.iter().map(|s| s.unwrap_or_default().to_owned()).collect());
    }
    macro_rules! numbers {
        ($($ty:ty),*) => {
            $(if let Some(a) = any.downcast_ref::<$ty>() {
                return Value::Numbers(a.iter().map(|x| x.map_or(f64::NAN, |x| x as f64)).collect());
            })*
        };
    }
    numbers!(
        Float64Array,
        Float32Array,
        Int64Array,
        UInt32Array,
        UInt8Array
    );
    if let Some(a) = any.downcast_ref::<BooleanArray>() {
        return Value::Numbers(
            a.iter()
                .map(|x| x.map_or(f64::NAN, |x| f64::from(u8::from(x))))
                .collect(),
        );
    }
    Value::Other(format!("{array:?}"))
}
