//! `gtfdd diagnose` as a library function: a model and a measured record in, residuals, alarms,
//! figures, a Rerun recording and a one-line verdict out.
//!
//! Every design's residuals (% of the signal means, the generator starting from the steady state
//! of the record's first samples, as in a run) are inspected from the model's transient
//! `detection.transient_samples` to the end of the record with the model's detectors
//! (`detection.rule`, `detection.consecutive_samples`). An alarm event is a maximal run of alarm
//! samples; `alarms.csv` lists, per event, every component outside its band at the event's first
//! sample. The thresholds hold the false-alarm probability `P_fa` over one window of
//! `detection.window_samples`; a longer fault-free record alarms somewhere with probability up to
//! about `P_fa` per window (`summary.json` gives the expected number).

use std::fmt::Write as _;

use anyhow::Context as _;
use fdd::evaluate::{AlarmEvent, Window};
use fdd::isolate::{Decision, Glr};
use nalgebra::DMatrix;
use serde::Serialize;

use super::columns::ColumnMap;
use super::csv::CsvRecord;
use super::model::Model;
use crate::design::{Design, PerDesign};
use crate::figures::{ResidualFigure, ResidualPanel};
use crate::pipeline::residuals::Residualiser;
use crate::recording::{
    Arrangement, Block, EVENTS_ENTITY, Event, Layout, Level, LoggedRun, Property, Series, Style,
    ViewKind,
};
use crate::report::{Artifact, Content};
use crate::scenario::grouped;

/// Most points of a recorded trace (longer records are decimated).
const MAX_RECORDED_POINTS: usize = 200_000;

/// Buckets of a figure panel (each drawn as its minimum and maximum).
const FIGURE_BUCKETS: usize = 2_000;

/// The outcome of one design on a record.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignVerdict {
    /// First alarm sample, if any.
    pub first_alarm_idx: Option<usize>,
    /// The alarm events.
    pub events: Vec<AlarmEvent>,
    /// Alarm samples.
    pub n_alarm_samples: usize,
    /// The isolator's decision on each event, in event order (empty when the model has no
    /// isolation).
    pub isolations: Vec<Decision>,
}

/// One component out of its band at the start of an alarm event.
#[derive(Debug, Clone, PartialEq)]
pub struct AlarmRow {
    /// The design.
    pub design: Design,
    /// First sample of the event.
    pub start_idx: usize,
    /// One past its last sample.
    pub end_idx: usize,
    /// The component (output) index.
    pub component_idx: usize,
    /// Residual at the event's first sample, % of mean.
    pub residual_pct: f64,
    /// The isolator's decision on the event (`None` when the model has no isolation).
    pub isolation: Option<Decision>,
}

/// Residuals and alarms of every design on one record.
#[derive(Debug, Clone)]
pub struct Diagnosis {
    /// The record.
    pub record: CsvRecord,
    /// First inspected sample.
    pub t0: usize,
    /// Residuals per design (`N x m`, % of mean).
    pub residuals: PerDesign<DMatrix<f64>>,
    /// Outcome per design.
    pub verdicts: PerDesign<DesignVerdict>,
    /// Every component out of band at the start of an event, by design then time.
    pub alarms: Vec<AlarmRow>,
}

impl Diagnosis {
    /// Whether some design alarmed.
    #[must_use]
    pub fn fault_detected(&self) -> bool {
        self.verdicts
            .iter()
            .any(|(_, v)| v.first_alarm_idx.is_some())
    }

    /// Inspected samples.
    #[must_use]
    pub fn n_inspected(&self) -> usize {
        self.record.n_samples() - self.t0
    }
}

/// Checks that a COLUMNS.toml mapping describes the model's channels: the same counts, names and
/// units in the same order, and the same sample time.
///
/// # Errors
/// Naming the channel and what differs.
pub fn check_mapping(model: &Model, map: &ColumnMap, columns_path: &str) -> anyhow::Result<()> {
    let file = &model.file;
    if map.n_inputs() != file.inputs.len() || map.n_outputs() != file.outputs.len() {
        anyhow::bail!(
            "{columns_path}: maps {} inputs and {} outputs, the model has {} and {}",
            map.n_inputs(),
            map.n_outputs(),
            file.inputs.len(),
            file.outputs.len()
        );
    }
    let pairs = [
        ("input", &map.inputs, &file.inputs, &file.input_units),
        ("output", &map.outputs, &file.outputs, &file.output_units),
    ];
    for (kind, channels, names, units) in pairs {
        for (idx, ((channel, name), unit)) in channels.iter().zip(names).zip(units).enumerate() {
            if channel.name != *name {
                anyhow::bail!(
                    "{columns_path}: {kind} {idx} is `{}`, the model's {kind} {idx} is `{name}`",
                    channel.name
                );
            }
            if channel.unit != *unit {
                anyhow::bail!(
                    "{columns_path}: mismatched units: {kind} `{name}` is in `{}`, the model's in `{unit}`",
                    channel.unit
                );
            }
        }
    }
    if (map.sample_secs - file.sample_secs).abs() > 1e-9 * file.sample_secs {
        anyhow::bail!(
            "{columns_path}: sample_secs = {} s, the model's sample time is {} s",
            map.sample_secs,
            file.sample_secs
        );
    }
    Ok(())
}

/// Residuals and alarms of every design of `model` on `record`.
///
/// # Errors
/// When the record is not longer than the model's transient, or on a numerical failure.
pub fn diagnose(model: &Model, record: CsvRecord) -> anyhow::Result<Diagnosis> {
    let n = record.n_samples();
    let t0 = model.file.detection.transient_samples;
    if n <= t0 {
        anyhow::bail!(
            "{}: the record has {n} samples, not more than the model's observer transient of {t0} samples \
             (detection.transient_samples): there is nothing to inspect",
            record.path
        );
    }
    let residuals = Residualiser::run_raw_all(&model.designs, &record.inputs, &record.outputs)?;
    let window = Window::new(t0, n - t0);
    let mut alarms = Vec::new();
    let verdicts = PerDesign::try_from_fn(|design| -> anyhow::Result<DesignVerdict> {
        let detector = &model.detectors[design];
        let res = &residuals[design];
        let series = detector.alarms(res, window)?;
        let events = series.events();
        let thresholds = detector.thresholds();
        let isolations = match &model.isolators {
            Some(isolators) => isolate_events(&isolators[design], res, &events)
                .with_context(|| format!("isolation in the {} design", design.name()))?,
            None => Vec::new(),
        };
        for (event_idx, event) in events.iter().enumerate() {
            for k in 0..thresholds.n_components() {
                let value = res[(event.start_idx, k)];
                if thresholds.exceeds(k, value) {
                    alarms.push(AlarmRow {
                        design,
                        start_idx: event.start_idx,
                        end_idx: event.end_idx,
                        component_idx: k,
                        residual_pct: value,
                        isolation: isolations.get(event_idx).copied(),
                    });
                }
            }
        }
        Ok(DesignVerdict {
            first_alarm_idx: events.first().map(|e| e.start_idx),
            n_alarm_samples: series.n_alarm_samples(),
            events,
            isolations,
        })
    })?;
    Ok(Diagnosis {
        record,
        t0,
        residuals,
        verdicts,
        alarms,
    })
}

/// The isolator's decision on every event: run at the event's first sample (over the `L`
/// samples from it and the `D` onset lags before it), except for an event that starts inside the
/// isolation window of the last event isolated (fewer than `L` samples after its alarm), which
/// is the same episode and shares its decision. So a record costs at most one isolation per `L`
/// samples, however often a faulty residual crosses its threshold back and forth.
fn isolate_events(
    glr: &Glr,
    res: &DMatrix<f64>,
    events: &[AlarmEvent],
) -> Result<Vec<Decision>, fdd::isolate::IsolateError> {
    let window = glr.estimator().window_samples();
    let mut out: Vec<Decision> = Vec::with_capacity(events.len());
    let mut last: Option<Decision> = None;
    for event in events {
        let decision = match last {
            Some(previous) if event.start_idx < previous.alarm_idx + window => previous,
            _ => glr.isolate(res, event.start_idx)?,
        };
        last = Some(decision);
        out.push(decision);
    }
    Ok(out)
}

/// Which optional outputs `gtfdd diagnose` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DiagnoseOutputs {
    /// `residuals.csv`.
    pub residuals: bool,
    /// PNG figures of the residuals with their bands.
    pub figures: bool,
    /// A Rerun recording (needs the `rrd` feature).
    pub recording: bool,
}

/// The optional files of a diagnosis (written or not by [`DiagnoseOutputs`]), relative to the
/// output directory.
#[must_use]
pub fn optional_files() -> Vec<String> {
    let mut files = vec!["residuals.csv".to_owned(), "diagnose.rrd".to_owned()];
    files.extend(Design::ALL.map(figure_path));
    files
}

fn figure_path(design: Design) -> String {
    format!("figures/residuals_{}.png", design.name())
}

/// `summary.json` of a diagnosis.
#[derive(Debug, Serialize)]
struct SummaryJson<'a> {
    gtfdd_version: &'static str,
    model: &'a str,
    data: &'a str,
    samples: usize,
    interpolated_samples: usize,
    first_inspected_sample: usize,
    inspected_samples: usize,
    rule: &'a str,
    calibration_method: &'a str,
    false_alarm_probability_per_window: f64,
    window_samples: usize,
    expected_false_alarm_windows: f64,
    fault_detected: bool,
    designs: PerDesign<DesignJson>,
    isolation: IsolationJson,
    residuals: &'static str,
    recording: String,
    units: &'static str,
}

#[derive(Debug, Serialize)]
struct DesignJson {
    first_alarm_secs: Option<f64>,
    first_alarm_row: Option<u64>,
    first_alarm_components: Vec<String>,
    events: usize,
    alarm_samples: usize,
    /// The isolator's decision on the first alarm event (`null` without an alarm or isolation).
    first_alarm_isolation: Option<DecisionJson>,
}

/// `summary.json`'s `isolation`.
#[derive(Debug, Serialize)]
struct IsolationJson {
    /// `glr`, or `null` when the model has no isolation.
    scheme: Option<String>,
    /// The hypotheses in order, or empty.
    hypotheses: Vec<String>,
    /// In words.
    note: String,
}

/// One isolation decision in `summary.json`.
#[derive(Debug, Serialize)]
struct DecisionJson {
    isolated_fault: String,
    best: String,
    size: f64,
    size_lower: f64,
    size_upper: f64,
    confidence: f64,
    unit: String,
    decided_secs: f64,
}

/// The hypothesis named by `decision` (`unknown` when none is distinguished).
fn isolated_name(model: &Model, decision: &Decision) -> String {
    decision
        .hypothesis()
        .and_then(|j| hypothesis(model, j))
        .map_or_else(|| "unknown".to_owned(), |h| h.name.clone())
}

fn hypothesis(model: &Model, j: usize) -> Option<&crate::results::HypothesisEntry> {
    model.file.isolation.as_ref()?.hypotheses.get(j)
}

fn decision_json(model: &Model, record: &CsvRecord, decision: &Decision) -> DecisionJson {
    let best = hypothesis(model, decision.best.hypothesis_idx);
    DecisionJson {
        isolated_fault: isolated_name(model, decision),
        best: best.map_or_else(String::new, |h| h.name.clone()),
        size: decision.size.value,
        size_lower: decision.size.lower,
        size_upper: decision.size.upper,
        confidence: decision.size.confidence,
        unit: best.map_or_else(String::new, |h| h.unit.clone()),
        decided_secs: record
            .time_secs
            .get(decision.decided_idx)
            .copied()
            .unwrap_or(f64::NAN),
    }
}

/// The files of a diagnosis but `residuals.csv` (which [`write_residuals_csv`] streams):
/// `alarms.csv`, `summary.json`, the figures and the recording.
///
/// # Errors
/// On a formatting failure.
pub fn artifacts(
    model: &Model,
    model_path: &str,
    diagnosis: &Diagnosis,
    outputs: DiagnoseOutputs,
) -> anyhow::Result<Vec<Artifact>> {
    let mut out = vec![bytes("alarms.csv", alarms_csv(model, diagnosis)?)];
    if outputs.figures {
        for design in Design::ALL {
            out.push(Artifact {
                path: figure_path(design),
                content: Content::ResidualFigure(figure(model, diagnosis, design)),
            });
        }
    }
    let recording = if !outputs.recording {
        "not requested".to_owned()
    } else if crate::recording::ENABLED {
        out.push(Artifact {
            path: "diagnose.rrd".to_owned(),
            content: Content::Recording(Box::new(recording(model, diagnosis))),
        });
        "diagnose.rrd".to_owned()
    } else {
        "not written: this gtfdd was built without the `rrd` feature".to_owned()
    };
    let record = &diagnosis.record;
    let detection = &model.file.detection;
    let p_fa = model.file.calibration.false_alarm_probability;
    let summary = SummaryJson {
        gtfdd_version: env!("CARGO_PKG_VERSION"),
        model: model_path,
        data: &record.path,
        samples: record.n_samples(),
        interpolated_samples: record.interpolated_samples,
        first_inspected_sample: diagnosis.t0,
        inspected_samples: diagnosis.n_inspected(),
        rule: &detection.rule,
        calibration_method: &model.file.calibration.method,
        false_alarm_probability_per_window: p_fa,
        window_samples: detection.window_samples,
        expected_false_alarm_windows: p_fa * diagnosis.n_inspected() as f64
            / detection.window_samples as f64,
        fault_detected: diagnosis.fault_detected(),
        designs: diagnosis.verdicts.map(|design, v| DesignJson {
            first_alarm_secs: v.first_alarm_idx.map(|t| record.time_secs[t]),
            first_alarm_row: v.first_alarm_idx.map(|t| record.rows[t]),
            first_alarm_components: first_components(model, diagnosis, design),
            events: v.events.len(),
            alarm_samples: v.n_alarm_samples,
            first_alarm_isolation: v
                .isolations
                .first()
                .map(|d| decision_json(model, record, d)),
        }),
        isolation: match &model.file.isolation {
            Some(iso) => IsolationJson {
                scheme: Some(iso.scheme.clone()),
                hypotheses: iso.hypotheses.iter().map(|h| h.name.clone()).collect(),
                note: format!(
                    "at every alarm event: a bias on each input (actuator) or output (sensor), sizes in the \
                     channel's unit with {} % intervals; `unknown` when no hypothesis stands out by the \
                     calibrated margin",
                    100.0 * iso.confidence
                ),
            },
            None => IsolationJson {
                scheme: None,
                hypotheses: Vec::new(),
                note: "not available: the model has no `isolation` (identified with [isolation] enabled = false \
                       or too little held-out data, or written by `gtfdd run` without the `glr` scheme in \
                       [isolation]); alarms name the components out of band, not the faulty signal"
                    .to_owned(),
            },
        },
        residuals: if outputs.residuals {
            "residuals.csv"
        } else {
            "not requested"
        },
        recording,
        units: "residuals in % of the signal means; times in s; rows are lines of the data file (header = 1)",
    };
    out.push(bytes(
        "summary.json",
        crate::report::format::json_bytes(&summary)?,
    ));
    Ok(out)
}

fn bytes(path: &str, bytes: Vec<u8>) -> Artifact {
    Artifact {
        path: path.to_owned(),
        content: Content::Bytes(bytes),
    }
}

/// The components out of band at a design's first alarm.
fn first_components(model: &Model, diagnosis: &Diagnosis, design: Design) -> Vec<String> {
    let first = diagnosis.verdicts[design].first_alarm_idx;
    diagnosis
        .alarms
        .iter()
        .filter(|a| a.design == design && Some(a.start_idx) == first)
        .filter_map(|a| model.file.outputs.get(a.component_idx).cloned())
        .collect()
}

/// Writes `residuals.csv`: `time_secs`, then `<design>_<output>` for every design and output
/// (% of mean), each number in its shortest round-trip form (`zmij`, the formatter of
/// `serde_json`; the digits `ryu` and the `csv` crate write, an exponent written `e+21` rather
/// than `e21`: reading it back gives the same `f64`). The rows are formatted into a buffer of about
/// 1 MB (`RESIDUALS_CHUNK_BYTES`) handed to `out` when full (a 6-output record of 10^6 rows is 19 x
/// 10^6 numbers, about 390 MB: formatting them is the largest part of `gtfdd diagnose`'s time).
///
/// # Errors
/// When `out` fails.
pub fn write_residuals_csv(
    model: &Model,
    diagnosis: &Diagnosis,
    out: &mut dyn std::io::Write,
) -> anyhow::Result<()> {
    let m = model.n_outputs();
    let n = diagnosis.record.n_samples();
    let mut header = vec!["time_secs".to_owned()];
    for design in Design::ALL {
        for name in &model.file.outputs {
            header.push(format!("{}_{name}", design.name()));
        }
    }
    // The header through the csv writer (it quotes names that need it); numbers never need
    // quoting, so the rows are written directly.
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(&header)?;
    let mut chunk = writer
        .into_inner()
        .map_err(|err| anyhow::anyhow!("formatting residuals.csv: {err}"))?;
    chunk.reserve(RESIDUALS_CHUNK_BYTES + (1 + 3 * m) * (MAX_NUMBER_BYTES + 1));
    // Column-major: column k of a design's `N x m` matrix is one contiguous slice.
    let columns: Vec<&[f64]> = Design::ALL
        .iter()
        .flat_map(|&design| {
            diagnosis.residuals[design]
                .as_slice()
                .chunks_exact(n.max(1))
        })
        .collect();
    let mut number = zmij::Buffer::new();
    for (t, &time) in diagnosis.record.time_secs.iter().enumerate() {
        chunk.extend_from_slice(number.format(time).as_bytes());
        for column in &columns {
            chunk.push(b',');
            let value = column.get(t).copied().unwrap_or(f64::NAN);
            chunk.extend_from_slice(number.format(value).as_bytes());
        }
        chunk.push(b'\n');
        if chunk.len() >= RESIDUALS_CHUNK_BYTES {
            out.write_all(&chunk)?;
            chunk.clear();
        }
    }
    out.write_all(&chunk)?;
    Ok(())
}

/// The formatting buffer of [`write_residuals_csv`], bytes.
const RESIDUALS_CHUNK_BYTES: usize = 1 << 20;

/// Longest shortest-round-trip form of an `f64` (`-1.2345678901234567e-308`), bytes.
const MAX_NUMBER_BYTES: usize = 24;

/// One row per component out of band at the start of an alarm event.
fn alarms_csv(model: &Model, diagnosis: &Diagnosis) -> anyhow::Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record([
        "time_secs",
        "row",
        "design",
        "detector",
        "component",
        "residual_pct",
        "mean_pct",
        "tau_pct",
        "end_time_secs",
        "alarm_samples",
        "isolated_fault",
        "fault_size",
        "fault_size_lower",
        "fault_size_upper",
        "fault_size_unit",
        "isolated_time_secs",
    ])?;
    let record = &diagnosis.record;
    for alarm in &diagnosis.alarms {
        let thresholds = model.detectors[alarm.design].thresholds();
        let k = alarm.component_idx;
        let last = alarm.end_idx.saturating_sub(1).min(record.n_samples() - 1);
        let mut fields = vec![
            record.time_secs[alarm.start_idx].to_string(),
            record.rows[alarm.start_idx].to_string(),
            alarm.design.name().to_owned(),
            model.rule.name().to_owned(),
            model.file.outputs.get(k).cloned().unwrap_or_default(),
            alarm.residual_pct.to_string(),
            thresholds.mean()[k].to_string(),
            thresholds.tau()[k].to_string(),
            record.time_secs[last].to_string(),
            (alarm.end_idx - alarm.start_idx).to_string(),
        ];
        match alarm.isolation.map(|d| decision_json(model, record, &d)) {
            Some(d) => fields.extend([
                d.isolated_fault,
                d.size.to_string(),
                d.size_lower.to_string(),
                d.size_upper.to_string(),
                d.unit,
                d.decided_secs.to_string(),
            ]),
            None => fields.extend(std::iter::repeat_n(String::new(), 6)),
        }
        writer.write_record(&fields)?;
    }
    writer
        .into_inner()
        .map_err(|err| anyhow::anyhow!("formatting alarms.csv: {err}"))
}

/// Min/max envelope of `values` in at most [`FIGURE_BUCKETS`] buckets, with the bucket times.
fn envelope(time: &[f64], values: impl Fn(usize) -> f64, n: usize) -> (Vec<f64>, Vec<f64>) {
    let per_bucket = n.div_ceil(FIGURE_BUCKETS).max(1);
    if per_bucket == 1 {
        return (time.to_vec(), (0..n).map(values).collect());
    }
    let mut times = Vec::with_capacity(2 * FIGURE_BUCKETS);
    let mut out = Vec::with_capacity(2 * FIGURE_BUCKETS);
    for start in (0..n).step_by(per_bucket) {
        let end = (start + per_bucket).min(n);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for t in start..end {
            let v = values(t);
            lo = lo.min(v);
            hi = hi.max(v);
        }
        times.extend([time[start], time[end - 1]]);
        out.extend([lo, hi]);
    }
    (times, out)
}

/// The residuals of `design` with their bands, from the first inspected sample.
fn figure(model: &Model, diagnosis: &Diagnosis, design: Design) -> ResidualFigure {
    let record = &diagnosis.record;
    let t0 = diagnosis.t0;
    let res = &diagnosis.residuals[design];
    let thresholds = model.detectors[design].thresholds();
    let time = &record.time_secs[t0..];
    let n = time.len();
    let mut time_secs = Vec::new();
    let panels = model
        .file
        .outputs
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let (t, values) = envelope(time, |i| res[(t0 + i, k)], n);
            time_secs = t;
            ResidualPanel {
                label: format!("r_{name}"),
                values,
                mean: thresholds.mean()[k],
                threshold: thresholds.tau()[k],
            }
        })
        .collect();
    let verdict = &diagnosis.verdicts[design];
    ResidualFigure {
        title: format!(
            "{}: {} design, {} rule ({})",
            record.path,
            design.name(),
            model.rule.name(),
            match verdict.first_alarm_idx {
                Some(t) => format!("first alarm at {} s", record.time_secs[t]),
                None => "no alarm".to_owned(),
            }
        ),
        onset_secs: time.first().copied().unwrap_or(0.0),
        detection_secs: verdict.first_alarm_idx.map(|t| record.time_secs[t]),
        time_secs,
        panels,
    }
}

/// The recording: the measured channels, every residual with its threshold band, an event per
/// alarm, on a layout with one column per design and one row per residual (time from T0, the
/// first inspected sample).
fn recording(model: &Model, diagnosis: &Diagnosis) -> LoggedRun {
    const COLORS: [[u8; 3]; 3] = [[214, 39, 40], [44, 160, 44], [148, 103, 189]];
    const BAND: [u8; 3] = [230, 159, 0];
    const DATA: [u8; 3] = [150, 150, 150];
    let record = &diagnosis.record;
    let file = &model.file;
    let t0_secs = record.time_secs.get(diagnosis.t0).copied().unwrap_or(0.0);
    let step = record.n_samples().div_ceil(MAX_RECORDED_POINTS).max(1);
    let kept: Vec<usize> = (0..record.n_samples()).step_by(step).collect();
    let time_secs: Vec<f64> = kept
        .iter()
        .map(|&i| record.time_secs[i] - t0_secs)
        .collect();
    let (first, last) = (
        time_secs.first().copied().unwrap_or(0.0),
        time_secs.last().copied().unwrap_or(0.0),
    );
    let line = Style::Line { width: 1.5 };
    let column = |m: &DMatrix<f64>, k: usize| kept.iter().map(|&i| m[(i, k)]).collect::<Vec<f64>>();
    let mut series = Vec::new();
    for (group, names, values) in [
        ("inputs", &file.inputs, &record.inputs),
        ("outputs", &file.outputs, &record.outputs),
    ] {
        for (k, name) in names.iter().enumerate() {
            series.push(Series {
                entity: format!("data/{group}/{name}"),
                name: format!("{name} (measured)"),
                color: DATA,
                style: line,
                time_secs: time_secs.clone(),
                values: column(values, k),
            });
        }
    }
    for (d, design) in Design::ALL.into_iter().enumerate() {
        let thresholds = model.detectors[design].thresholds();
        for (k, name) in file.outputs.iter().enumerate() {
            let base = format!("residuals/{}/{name}", design.name());
            series.push(Series {
                entity: format!("{base}/residual"),
                name: format!("{} r_{name}", design.name()),
                color: COLORS[d],
                style: line,
                time_secs: time_secs.clone(),
                values: column(&diagnosis.residuals[design], k),
            });
            let (mu, tau) = (thresholds.mean()[k], thresholds.tau()[k]);
            for (suffix, level) in [("upper", mu + tau), ("lower", mu - tau)] {
                series.push(Series {
                    entity: format!("{base}/{suffix}"),
                    name: format!("{} {suffix} threshold {level:.4}", design.name()),
                    color: BAND,
                    style: Style::Line { width: 1.0 },
                    time_secs: vec![first, last],
                    values: vec![level; 2],
                });
            }
        }
    }
    let mut events = vec![Event {
        t_secs: 0.0,
        level: Level::Info,
        text: format!(
            "T0: inspection starts after the observer transient of {} samples",
            diagnosis.t0
        ),
    }];
    for alarm in &diagnosis.alarms {
        events.push(Event {
            t_secs: record.time_secs[alarm.start_idx] - t0_secs,
            level: Level::Warn,
            text: format!(
                "{} alarm on {} ({} % of mean){}",
                alarm.design.name(),
                file.outputs
                    .get(alarm.component_idx)
                    .map_or("?", String::as_str),
                alarm.residual_pct,
                alarm.isolation.map_or_else(String::new, |d| format!(
                    "; isolated: {}",
                    isolated_name(model, &d)
                ))
            ),
        });
    }
    let residual_columns = Design::ALL
        .iter()
        .map(|design| {
            Block::container(
                Arrangement::Rows,
                design.name(),
                file.outputs
                    .iter()
                    .map(|name| {
                        Block::view(
                            ViewKind::TimeSeries { legend: false },
                            &format!("r_{name} · {}", design.name()),
                            &format!("residuals/{}/{name}", design.name()),
                        )
                    })
                    .collect(),
            )
        })
        .collect();
    let data_row = |group: &str, names: &[String]| {
        Block::container(
            Arrangement::Columns,
            group,
            names
                .iter()
                .map(|name| {
                    Block::view(
                        ViewKind::TimeSeries { legend: false },
                        name,
                        &format!("data/{group}/{name}"),
                    )
                })
                .collect(),
        )
    };
    let layout = Layout {
        root: Block::container(
            Arrangement::Rows,
            "gtfdd diagnose",
            vec![
                Block::container(
                    Arrangement::Columns,
                    "residuals and thresholds",
                    residual_columns,
                ),
                data_row("inputs", &file.inputs),
                data_row("outputs", &file.outputs),
                Block::view(ViewKind::TextLog, "events", EVENTS_ENTITY),
            ],
        )
        .with_shares(&[6.0, 1.2, 1.2, 1.5]),
        selection_secs: Some((0.0, last)),
    };
    LoggedRun {
        application_id: "gtfdd",
        recording_id: format!("gtfdd-diagnose-{}", record.path),
        name: format!("diagnose · {}", record.path),
        properties: vec![
            Property::text("record", &record.path),
            Property::text("threshold_rule", model.rule.name()),
            Property::number("t0_samples", diagnosis.t0 as f64),
        ],
        series,
        lanes: Vec::new(),
        events,
        documents: Vec::new(),
        layout,
    }
}

/// The one-line verdict on stdout.
#[must_use]
pub fn verdict_line(model: &Model, diagnosis: &Diagnosis) -> String {
    let record = &diagnosis.record;
    let alarmed: Vec<(Design, usize)> = diagnosis
        .verdicts
        .iter()
        .filter_map(|(design, v)| v.first_alarm_idx.map(|t| (design, t)))
        .collect();
    let Some(&(first_design, first_idx)) = alarmed.iter().min_by_key(|(_, t)| *t) else {
        return format!(
            "{}: no fault detected: no alarm in {} inspected samples (from {} s) in any of the 3 designs",
            record.path,
            grouped(diagnosis.n_inspected() as u128),
            record.time_secs[diagnosis.t0]
        );
    };
    let mut text = format!(
        "{}: fault detected: first alarm at {} s (row {}) by {} on {}; alarms in {} of 3 designs (",
        record.path,
        record.time_secs[first_idx],
        record.rows[first_idx],
        first_design.name(),
        first_components(model, diagnosis, first_design).join(", "),
        alarmed.len()
    );
    let parts: Vec<String> = alarmed
        .iter()
        .map(|(design, t)| format!("{} {} s", design.name(), record.time_secs[*t]))
        .collect();
    let _ = write!(text, "{})", parts.join(", "));
    match &model.file.isolation {
        None => text.push_str("; isolation not available (the model has none)"),
        Some(iso) => {
            let decisions: Vec<String> = diagnosis
                .verdicts
                .iter()
                .filter_map(|(design, v)| {
                    v.isolations.first().map(|d| {
                        let name = isolated_name(model, d);
                        let kind = d
                            .hypothesis()
                            .and_then(|j| hypothesis(model, j))
                            .map_or("", |h| h.kind.as_str());
                        match hypothesis(model, d.best.hypothesis_idx).filter(|_| !kind.is_empty())
                        {
                            Some(h) => format!(
                                "{} {name} ({kind} bias {:.4} {}, {} % interval [{:.4}, {:.4}])",
                                design.name(),
                                d.size.value,
                                h.unit,
                                100.0 * iso.confidence,
                                d.size.lower,
                                d.size.upper
                            ),
                            None => format!("{} {name}", design.name()),
                        }
                    })
                })
                .collect();
            let _ = write!(
                text,
                "; isolated at the first alarm ({}): {}",
                iso.scheme,
                decisions.join(", ")
            );
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use fdd::isolate::{EstimatorConfig, FaultResponse, NoiseModel, SizeEstimator};
    use fdd::observer::FaultSignal;

    use super::*;

    #[test]
    fn events_inside_an_isolation_window_share_its_decision() {
        // One sensor hypothesis on one residual with a unit step signature, L = 20, D = 2.
        let step = DMatrix::from_element(22, 1, 1.0);
        let dc = DMatrix::from_element(1, 1, 1.0);
        let response = FaultResponse::new(vec![FaultSignal::Sensor(0)], vec![step], dc).unwrap();
        let noise = NoiseModel::new(vec![0.0], DMatrix::identity(1, 1)).unwrap();
        let config = EstimatorConfig {
            window_samples: 20,
            max_onset_lag: 2,
            confidence: 0.95,
        };
        let glr = Glr::new(
            SizeEstimator::new(&response, noise, &config).unwrap(),
            0.0,
            1,
        )
        .unwrap();
        // A bias of 2 from sample 10 on.
        let res = DMatrix::from_fn(100, 1, |t, _| if t >= 10 { 2.0 } else { 0.0 });
        let event = |start_idx| AlarmEvent {
            start_idx,
            end_idx: start_idx + 1,
        };
        let decisions = isolate_events(&glr, &res, &[event(10), event(29), event(30)]).unwrap();
        // 29 < 10 + 20: the first event's decision; 30 opens a new window.
        assert_eq!(decisions[0].alarm_idx, 10);
        assert_eq!(decisions[1], decisions[0]);
        assert_eq!(decisions[2].alarm_idx, 30);
        assert!((decisions[0].size.value - 2.0).abs() < 1e-12);
    }
}
