//! The logged fault runs rendered: the content of their Rerun recordings (and of the Table-2
//! recordings) and the residual figures (the paper's Figures 2-3).
//!
//! A recording shows the inspected span only (from T0, the end of the observer warm-up, where
//! `sim_time` is 0) and opens on a layout with one column per design and one row per residual
//! component, each plot the residual between its two thresholds (a static two-point series each),
//! the fault onset and the first alarm drawn as vertical markers, and the out-of-band component
//! marked and drawn thicker. Below: the commanded, actuated and measured inputs, the true and
//! measured outputs, the state lanes (fault active, each design's alarm signal `a(t)`), the
//! events and a summary. Colours are fixed per design; the band, onset and alarm colours are
//! legible on the viewer's dark and light themes.

use anyhow::Context as _;
use fdd::evaluate::{Detector, Thresholds, Window};
use nalgebra::DMatrix;

use crate::design::Design;
use crate::figures::{ResidualFigure, ResidualPanel};
use crate::recording::{
    APPLICATION_ID, Arrangement, Block, Document, Event, Lane, Layout, Level, LoggedRun, Marker,
    Property, RERUN_VERSION, Series, StateStyle, Style, TABLE2_APPLICATION_ID, ViewKind,
};
use crate::report::format::{fmt_num, md_table};
use crate::results::{
    CellResult, LoggedIsolation, LoggedRunData, RecordSeries, Table2Recording, ThresholdSet,
    Verdict,
};
use crate::scenario::{SAMPLE_SECS, Scenario, ThresholdChoice};
use crate::signal::{self, Signal};

/// Residual colour of each design (classical, decoupled, dead-beat).
fn design_color(design: Design) -> [u8; 3] {
    match design {
        Design::Classical => [214, 39, 40],
        Design::Decoupled => [44, 160, 44],
        Design::DeadBeat => [148, 103, 189],
    }
}

/// The threshold band (amber: legible on dark and light backgrounds).
const BAND_COLOR: [u8; 3] = [230, 159, 0];
/// The fault onset marker and the fault-active lane (sky blue).
const ONSET_COLOR: [u8; 3] = [86, 180, 233];
/// The first alarm marker (magenta).
const ALARM_COLOR: [u8; 3] = [230, 0, 230];
/// Commanded inputs and true outputs.
const COMMANDED_COLOR: [u8; 3] = [31, 119, 180];
/// Actuated inputs (the actuator positions).
const ACTUATED_COLOR: [u8; 3] = [255, 127, 14];
/// Measured signals.
const MEASURED_COLOR: [u8; 3] = [150, 150, 150];
/// The quiet state of a lane (fault-free, no alarm).
const QUIET_COLOR: [u8; 3] = [110, 110, 110];

/// Entity of the summary document.
const SUMMARY_ENTITY: &str = "summary";
/// Root of the state lanes.
const MARKERS: &str = "markers";

fn thresholds<'a>(scn: &Scenario, cell: &'a CellResult, design: Design) -> &'a ThresholdSet {
    cell.model.designs[design]
        .thresholds
        .get(scn.thresholds.rule)
}

fn detection_secs(verdict: Verdict, onset_idx: usize) -> Option<f64> {
    match verdict {
        Verdict::Detected { delay_samples } => {
            Some((onset_idx + delay_samples) as f64 * SAMPLE_SECS)
        }
        _ => None,
    }
}

fn secs(idx: usize) -> f64 {
    idx as f64 * SAMPLE_SECS
}

/// The verdict in a few words (`detected after 1.3 s`, `not detected`, ...).
fn verdict_phrase(verdict: Verdict) -> String {
    match verdict {
        Verdict::Detected { delay_samples } => {
            format!("detected after {:.1} s", delay_samples as f64 * SAMPLE_SECS)
        }
        Verdict::PreOnsetAlarm { .. } => "false alarm before the onset".to_owned(),
        Verdict::Missed => "not detected".to_owned(),
        Verdict::Failed => "run failed".to_owned(),
    }
}

/// The inspected span of a record: samples `T0 ..` with times in seconds from T0, every
/// `step`-th sample for the sampled series.
#[derive(Debug, Clone, Copy)]
struct Span {
    t0_idx: usize,
    n_samples: usize,
    step: usize,
    horizon_samples: usize,
}

impl Span {
    fn new(scn: &Scenario, cell: &CellResult, record: &RecordSeries) -> Self {
        Self {
            t0_idx: cell.layout.t0_idx,
            n_samples: record.time_secs.len(),
            step: scn.outputs.decimation.max(1),
            horizon_samples: cell.layout.horizon_samples,
        }
    }

    /// Time of sample `idx`, s from T0.
    fn secs(&self, idx: usize) -> f64 {
        (idx as f64 - self.t0_idx as f64) * SAMPLE_SECS
    }

    /// Time of the last sample, s from T0.
    fn end_secs(&self) -> f64 {
        self.secs(self.n_samples.saturating_sub(1))
    }

    /// The last sample of the detection horizon of a fault with onset `onset_idx`.
    fn horizon_end_idx(&self, onset_idx: usize) -> usize {
        (onset_idx + self.horizon_samples).min(self.n_samples.saturating_sub(1))
    }

    /// `(times, values)` of `values` from T0 on, every `step`-th sample.
    fn sample(&self, values: &[f64]) -> (Vec<f64>, Vec<f64>) {
        values
            .iter()
            .enumerate()
            .skip(self.t0_idx)
            .step_by(self.step)
            .map(|(k, v)| (self.secs(k), *v))
            .unzip()
    }
}

/// What the detector of one design saw in its residuals.
#[derive(Debug, Clone, Default)]
struct Alarms {
    /// The first alarm sample behind the verdict, if any.
    first_idx: Option<usize>,
    /// The components out of band (for the persistence) at that sample.
    components: Vec<usize>,
    /// The maximal runs `[start, end)` of the alarm signal `a(t)` over the inspected span.
    runs: Vec<(usize, usize)>,
}

impl Alarms {
    /// The alarms of `residuals` (one vector per component) under `thr`: `a(t)` of every
    /// component from its own one-component detector (the combined `a(t)` is their OR, as in
    /// [`Detector`]), and the components in alarm at the verdict's first alarm.
    fn new(
        residuals: &[Vec<f64>],
        thr: &ThresholdSet,
        persistence: usize,
        span: Span,
        verdict: Verdict,
        onset_idx: usize,
    ) -> anyhow::Result<Self> {
        let mut per_component = Vec::with_capacity(residuals.len());
        for (k, column) in residuals.iter().enumerate() {
            let mu = thr.mean_pct.get(k).copied().unwrap_or(f64::NAN);
            let tau = thr.tau_pct.get(k).copied().unwrap_or(f64::NAN);
            let len = column.len().saturating_sub(span.t0_idx);
            if len == 0 {
                per_component.push(Vec::new());
                continue;
            }
            let detector = Detector::new(Thresholds::fixed(vec![mu], vec![tau])?, persistence)?;
            let matrix = DMatrix::from_column_slice(column.len(), 1, column);
            let series = detector
                .alarms(&matrix, Window::new(span.t0_idx, len))
                .with_context(|| format!("alarms of residual component {k}"))?;
            per_component.push(series.alarms().to_vec());
        }
        let len = per_component.iter().map(Vec::len).max().unwrap_or(0);
        let combined: Vec<bool> = (0..len)
            .map(|i| per_component.iter().any(|a| a.get(i) == Some(&true)))
            .collect();
        let mut runs = Vec::new();
        let mut start = None;
        for (i, alarm) in combined.iter().chain([&false]).enumerate() {
            match (start, *alarm) {
                (None, true) => start = Some(i),
                (Some(s), false) => {
                    runs.push((span.t0_idx + s, span.t0_idx + i));
                    start = None;
                }
                _ => {}
            }
        }
        let first_idx = match verdict {
            Verdict::Detected { delay_samples } => Some(onset_idx + delay_samples),
            Verdict::PreOnsetAlarm { alarm_idx } => Some(alarm_idx),
            Verdict::Missed | Verdict::Failed => None,
        };
        let components = first_idx
            .and_then(|t| t.checked_sub(span.t0_idx))
            .map(|i| {
                (0..per_component.len())
                    .filter(|&k| per_component.get(k).and_then(|a| a.get(i)) == Some(&true))
                    .collect()
            })
            .unwrap_or_default();
        Ok(Self {
            first_idx,
            components,
            runs,
        })
    }

    /// The names of the components in alarm (`r_p_oc, r_t_ot`).
    fn component_names(&self) -> String {
        let names: Vec<String> = self
            .components
            .iter()
            .filter_map(|&k| signal::OUTPUTS.get(k))
            .map(|s| format!("r_{}", s.name()))
            .collect();
        if names.is_empty() {
            "—".to_owned()
        } else {
            names.join(", ")
        }
    }
}

/// The threshold rule for legend names (`monte_carlo P_fa 0.01, 3 samples`).
fn rule_text(scn: &Scenario) -> String {
    let t = &scn.thresholds;
    let rule = match t.rule {
        ThresholdChoice::MonteCarlo => format!("monte_carlo P_fa {}", t.false_alarm_probability),
        ThresholdChoice::Paper => format!("paper (1+κ) max, κ {}", t.kappa),
        ThresholdChoice::Sigma => format!("{} σ", t.sigma_k),
    };
    format!("{rule}, {} samples", t.consecutive_samples)
}

/// A vertical marker at `t_secs` from `lo` to `hi` (two samples at the same time).
fn vertical(entity: String, name: String, color: [u8; 3], t_secs: f64, lo: f64, hi: f64) -> Series {
    Series {
        entity,
        name,
        color,
        style: Style::Line { width: 1.5 },
        time_secs: vec![t_secs, t_secs],
        values: vec![lo, hi],
    }
}

/// One design's residual panels of a logged run (`fdi/<design>/<signal>`, each with its band and
/// markers), and the alarms behind its verdict.
fn design_panels(
    scn: &Scenario,
    cell: &CellResult,
    run: &LoggedRunData,
    design: Design,
    span: Span,
    rule: &str,
    series: &mut Vec<Series>,
) -> anyhow::Result<Alarms> {
    let thr = thresholds(scn, cell, design);
    let residuals = &run.residuals[design];
    let alarms = Alarms::new(
        residuals,
        thr,
        scn.thresholds.consecutive_samples,
        span,
        run.verdicts[design],
        run.onset_idx,
    )
    .with_context(|| format!("{} design", design.name()))?;
    for (k, column) in residuals.iter().enumerate() {
        let sig = signal::OUTPUTS.get(k).map_or("?", |s| s.name());
        residual_panel(
            series,
            &format!("fdi/{}/{sig}", design.name()),
            design,
            k,
            column,
            thr,
            rule,
            span,
            run.onset_idx,
            &alarms,
        );
    }
    Ok(alarms)
}

/// The series of one residual panel under `base` (`fdi/<design>/<signal>`): the residual, its
/// upper and lower thresholds, the onset marker, and the first alarm (a vertical marker, and a
/// point on the residual when this component is out of band there).
#[allow(clippy::too_many_arguments)]
fn residual_panel(
    out: &mut Vec<Series>,
    base: &str,
    design: Design,
    k: usize,
    column: &[f64],
    thr: &ThresholdSet,
    rule: &str,
    span: Span,
    onset_idx: usize,
    alarms: &Alarms,
) {
    let name = signal::OUTPUTS.get(k).map_or("?", |s| s.name());
    let mu = thr.mean_pct.get(k).copied().unwrap_or(f64::NAN);
    let tau = thr.tau_pct.get(k).copied().unwrap_or(f64::NAN);
    let alarmed = alarms.components.contains(&k);
    let (time_secs, values) = span.sample(column);
    out.push(Series {
        entity: format!("{base}/residual"),
        name: format!(
            "r_{name} {} [% of mean]{}",
            design.name(),
            if alarmed { ", raised the alarm" } else { "" }
        ),
        color: design_color(design),
        style: Style::Line {
            width: if alarmed { 2.5 } else { 1.0 },
        },
        time_secs,
        values,
    });
    for (which, symbol, level) in [("upper", "μ+τ", mu + tau), ("lower", "μ−τ", mu - tau)] {
        out.push(Series {
            entity: format!("{base}/{which}"),
            name: format!("{which} {symbol} = {} % ({rule})", fmt_num(level)),
            color: BAND_COLOR,
            style: Style::Line { width: 1.5 },
            time_secs: vec![0.0, span.end_secs()],
            values: vec![level, level],
        });
    }
    let inspected = column.get(span.t0_idx..).unwrap_or_default();
    let lo = inspected.iter().copied().fold(mu - tau, f64::min);
    let hi = inspected.iter().copied().fold(mu + tau, f64::max);
    let onset_secs = span.secs(onset_idx);
    out.push(vertical(
        format!("{base}/onset"),
        format!("fault onset {onset_secs:.1} s"),
        ONSET_COLOR,
        onset_secs,
        lo,
        hi,
    ));
    if let Some(first) = alarms.first_idx {
        let what = if first < onset_idx {
            "false alarm"
        } else {
            "first alarm"
        };
        let t_secs = span.secs(first);
        out.push(vertical(
            format!("{base}/alarm"),
            format!("{what} {t_secs:.1} s ({})", design.name()),
            ALARM_COLOR,
            t_secs,
            lo,
            hi,
        ));
        if let (true, Some(&r)) = (alarmed, column.get(first)) {
            out.push(Series {
                entity: format!("{base}/alarm_sample"),
                name: format!("r_{name} out of band at {t_secs:.1} s"),
                color: ALARM_COLOR,
                style: Style::Points {
                    marker: Marker::Cross,
                    size: 8.0,
                },
                time_secs: vec![t_secs],
                values: vec![r],
            });
        }
    }
}

/// The input series (commanded, actuated, measured) and output series (true, measured) of
/// `record` under `prefix/inputs/<name>` and `prefix/outputs/<name>`, or, with `only`, that
/// signal's series under `prefix` itself.
fn plant_series(
    out: &mut Vec<Series>,
    prefix: &str,
    record: &RecordSeries,
    span: Span,
    only: Option<Signal>,
) {
    let column = |columns: &[Vec<f64>], i: usize| columns.get(i).cloned().unwrap_or_default();
    for sig in Signal::ALL {
        if only.is_some_and(|s| s != sig) {
            continue;
        }
        let name = sig.name();
        let unit = sig.unit();
        let base = match (only, signal::output_idx(sig)) {
            (Some(_), _) => prefix.to_owned(),
            (None, None) => format!("{prefix}/inputs/{name}"),
            (None, Some(_)) => format!("{prefix}/outputs/{name}"),
        };
        let channels: Vec<(&str, [u8; 3], Vec<f64>)> = match signal::output_idx(sig) {
            None => vec![
                (
                    "commanded",
                    COMMANDED_COLOR,
                    column(&record.commanded_inputs, sig.index()),
                ),
                (
                    "actuated",
                    ACTUATED_COLOR,
                    column(&record.actuator_positions, sig.index()),
                ),
                (
                    "measured",
                    MEASURED_COLOR,
                    column(&record.measured_inputs, sig.index()),
                ),
            ],
            Some(k) => vec![
                ("true", COMMANDED_COLOR, column(&record.true_outputs, k)),
                (
                    "measured",
                    MEASURED_COLOR,
                    column(&record.measured_outputs, k),
                ),
            ],
        };
        for (channel, color, values) in channels {
            let (time_secs, values) = span.sample(&values);
            out.push(Series {
                entity: format!("{base}/{channel}"),
                name: format!("{name} {channel} [{unit}]"),
                color,
                style: Style::Line { width: 1.0 },
                time_secs,
                values,
            });
        }
    }
}

/// A lane of `(state at T0, changes)` from a per-sample flag.
fn flag_lane(entity: String, states: [StateStyle; 2], flags: &[bool], span: Span) -> Lane {
    let mut changes = Vec::new();
    let mut last = None;
    for (k, flag) in flags.iter().enumerate().skip(span.t0_idx) {
        if last != Some(*flag) {
            let state = if *flag { &states[1] } else { &states[0] };
            changes.push((span.secs(k), state.value.clone()));
            last = Some(*flag);
        }
    }
    Lane {
        entity,
        states: states.to_vec(),
        changes,
    }
}

/// The fault-active lane of `record`.
fn fault_lane(record: &RecordSeries, span: Span) -> Lane {
    flag_lane(
        format!("{MARKERS}/fault"),
        [
            StateStyle {
                value: "fault-free".to_owned(),
                color: QUIET_COLOR,
            },
            StateStyle {
                value: "fault active".to_owned(),
                color: ONSET_COLOR,
            },
        ],
        &record.fault_active,
        span,
    )
}

/// The alarm lane `a(t)` of `design`.
fn alarm_lane(design: Design, alarms: &Alarms, span: Span) -> Lane {
    let mut flags = vec![false; span.n_samples];
    for &(start, end) in &alarms.runs {
        for flag in flags.iter_mut().take(end).skip(start) {
            *flag = true;
        }
    }
    flag_lane(
        format!("{MARKERS}/{}", design.name()),
        [
            StateStyle {
                value: "no alarm".to_owned(),
                color: QUIET_COLOR,
            },
            StateStyle {
                value: "alarm".to_owned(),
                color: design_color(design),
            },
        ],
        &flags,
        span,
    )
}

/// The verdict of `design` as an event: a detection at its first alarm (information), a false
/// alarm at its time and a miss at the end of the horizon (warnings: findings against the
/// detector), a failed run at the end of the record (an error).
fn verdict_event(
    design: Design,
    verdict: Verdict,
    alarms: &Alarms,
    span: Span,
    onset_idx: usize,
) -> Event {
    let d = design.name();
    let horizon_secs = span.horizon_samples as f64 * SAMPLE_SECS;
    let at = |idx: usize| span.secs(idx);
    match verdict {
        Verdict::Detected { delay_samples } => {
            let t = onset_idx + delay_samples;
            Event {
                t_secs: at(t),
                level: Level::Info,
                text: format!(
                    "{d}: detected {:.1} s after the onset (first alarm at {:.1} s, out of band: {})",
                    delay_samples as f64 * SAMPLE_SECS,
                    at(t),
                    alarms.component_names()
                ),
            }
        }
        Verdict::PreOnsetAlarm { alarm_idx } => Event {
            t_secs: at(alarm_idx),
            level: Level::Warn,
            text: format!(
                "{d}: false alarm at {:.1} s, {:.1} s before the onset (out of band: {}); the run counts as missed",
                at(alarm_idx),
                (onset_idx.saturating_sub(alarm_idx)) as f64 * SAMPLE_SECS,
                alarms.component_names()
            ),
        },
        Verdict::Missed => {
            let end = span.horizon_end_idx(onset_idx);
            Event {
                t_secs: at(end),
                level: Level::Warn,
                text: format!(
                    "{d}: finding at the end of the {horizon_secs:.1} s horizon: not detected (no alarm from the onset at {:.1} s to {:.1} s)",
                    at(onset_idx),
                    at(end)
                ),
            }
        }
        Verdict::Failed => Event {
            t_secs: span.end_secs(),
            level: Level::Error,
            text: format!("{d}: no verdict, the plant left its physical domain"),
        },
    }
}

/// The T0 event (the start of the timeline).
fn t0_event(span: Span) -> Event {
    Event {
        t_secs: 0.0,
        level: Level::Info,
        text: format!(
            "T0: inspection starts, {:.1} s after the record start (the observer warm-up before it is not logged); sim_time counts from T0",
            secs(span.t0_idx)
        ),
    }
}

/// A time for display, rounded to the microsecond (`35.8`, not `35.800000000000004`).
fn rounded(t_secs: f64) -> f64 {
    (t_secs * 1e6).round() / 1e6
}

/// The properties every recording of `scn` carries.
fn common_properties(scn: &Scenario, cell: &CellResult, span: Span) -> Vec<Property> {
    vec![
        Property::text("scenario", scn.name.as_str()),
        Property::text("master_seed", scn.seed.to_string()),
        Property::text("seed_index", "0"),
        Property::number("noise_scale", cell.noise_scale),
        Property::text("threshold_rule", scn.thresholds.rule.name()),
        Property::number(
            "false_alarm_probability",
            scn.thresholds.false_alarm_probability,
        ),
        Property::text(
            "consecutive_samples",
            scn.thresholds.consecutive_samples.to_string(),
        ),
        Property::number("t0_after_record_start_secs", rounded(secs(span.t0_idx))),
        Property::number("horizon_secs", rounded(secs(span.horizon_samples))),
        Property::text("gtfdd_version", env!("CARGO_PKG_VERSION")),
        Property::text("rerun_sdk_version", RERUN_VERSION),
    ]
}

/// The state lanes, the events and the summary, side by side.
fn events_row() -> Block {
    Block::container(
        Arrangement::Columns,
        "events",
        vec![
            Block::view(ViewKind::States, "fault and alarm signals a(t)", MARKERS),
            Block::view(ViewKind::TextLog, "events", crate::recording::EVENTS_ENTITY),
            Block::view(ViewKind::Document, "summary", SUMMARY_ENTITY),
        ],
    )
    .with_shares(&[2.0, 3.0, 2.0])
}

/// The residual views of `design` (one per output), then `extra`.
fn design_column(design: Design, extra: Vec<Block>) -> Block {
    let mut views: Vec<Block> = signal::OUTPUTS
        .iter()
        .map(|s| {
            Block::view(
                ViewKind::TimeSeries { legend: false },
                &format!("r_{} · {}", s.name(), design.name()),
                &format!("fdi/{}/{}", design.name(), s.name()),
            )
        })
        .collect();
    views.extend(extra);
    Block::container(Arrangement::Rows, design.name(), views)
}

/// Entity root of the true unknown inputs.
const UNKNOWN: &str = "plant/unknown";

/// The true stochastic unknown inputs of the record (turbine-model.md §4.1), when it has them.
fn unknown_series(out: &mut Vec<Series>, record: &RecordSeries, span: Span) {
    for (k, values) in record.unknown_inputs.iter().enumerate() {
        let (Some(name), Some(unit)) = (
            turbine::UNKNOWN_INPUT_NAMES.get(k),
            turbine::UNKNOWN_INPUT_UNITS.get(k),
        ) else {
            continue;
        };
        let (time_secs, values) = span.sample(values);
        out.push(Series {
            entity: format!("{UNKNOWN}/{name}"),
            name: format!("{name} true unknown input [{unit}]"),
            color: COMMANDED_COLOR,
            style: Style::Line { width: 1.0 },
            time_secs,
            values,
        });
    }
}

/// Entity root of the isolation decisions.
const ISOLATION: &str = "isolation";

/// The isolation decisions of a logged run (issue 14): a text event at each decision (info when it
/// names the injected fault, a warning otherwise) and the estimated size, with its interval, as
/// points at the decision time.
fn isolation_marks(
    series: &mut Vec<Series>,
    events: &mut Vec<Event>,
    logged: &LoggedIsolation,
    injected: &str,
    span: Span,
) {
    for design in Design::ALL {
        for decision in &logged.decisions[design] {
            let Some(idx) = decision.decided_idx else {
                continue;
            };
            let t_secs = span.secs(idx);
            let size = match (
                decision.size_pct,
                decision.size_lower_pct,
                decision.size_upper_pct,
            ) {
                (Some(s), Some(lo), Some(hi)) => {
                    format!(
                        ", estimated size {} % [{}, {}]",
                        fmt_num(s),
                        fmt_num(lo),
                        fmt_num(hi)
                    )
                }
                (Some(s), _, _) => format!(", estimated size {} %", fmt_num(s)),
                _ => String::new(),
            };
            events.push(Event {
                t_secs,
                level: if decision.decided == injected {
                    Level::Info
                } else {
                    Level::Warn
                },
                text: format!(
                    "{} {} isolation: `{}` (runner-up {}){size}",
                    design.name(),
                    decision.scheme,
                    decision.decided,
                    decision.runner_up.as_deref().unwrap_or("none"),
                ),
            });
            let entity = format!("{ISOLATION}/{}/{}", design.name(), decision.scheme);
            let points = [
                ("size", decision.size_pct, 7.0),
                ("lower", decision.size_lower_pct, 4.0),
                ("upper", decision.size_upper_pct, 4.0),
            ];
            for (what, value, size) in points {
                let Some(value) = value else { continue };
                series.push(Series {
                    entity: format!("{entity}/{what}"),
                    name: format!(
                        "{} {} estimated size ({what}) [% of mean]",
                        design.name(),
                        decision.scheme
                    ),
                    color: design_color(design),
                    style: Style::Points {
                        marker: Marker::Diamond,
                        size,
                    },
                    time_secs: vec![t_secs],
                    values: vec![value],
                });
            }
        }
    }
}

/// The designs with at least one estimated fault size among the isolation decisions.
fn sized_designs(logged: &LoggedIsolation) -> Vec<Design> {
    Design::ALL
        .into_iter()
        .filter(|&d| {
            logged.decisions[d]
                .iter()
                .any(|x| x.decided_idx.is_some() && x.size_pct.is_some())
        })
        .collect()
}

/// The layout of a logged run; with `unknown`, a row of the true unknown inputs; a view of the
/// estimated fault sizes under the residuals of each design in `isolation`.
fn run_layout(selection: (f64, f64), unknown: bool, isolation: &[Design]) -> Layout {
    let residuals = Block::container(
        Arrangement::Columns,
        "residuals and thresholds",
        Design::ALL
            .iter()
            .map(|&d| {
                let extra = if isolation.contains(&d) {
                    vec![Block::view(
                        ViewKind::TimeSeries { legend: true },
                        &format!("isolation · {}: estimated size [% of mean]", d.name()),
                        &format!("{ISOLATION}/{}", d.name()),
                    )]
                } else {
                    Vec::new()
                };
                design_column(d, extra)
            })
            .collect(),
    );
    let plant_row = |title: &str, signals: &[Signal], what: &str, dir: &str, legend: bool| {
        Block::container(
            Arrangement::Columns,
            title,
            signals
                .iter()
                .map(|s| {
                    Block::view(
                        ViewKind::TimeSeries { legend },
                        &format!("{} [{}]: {what}", s.name(), s.unit()),
                        &format!("plant/{dir}/{}", s.name()),
                    )
                })
                .collect(),
        )
    };
    let inputs: Vec<Signal> = Signal::ALL
        .into_iter()
        .filter(|s| signal::is_input(*s))
        .collect();
    let mut rows = vec![
        residuals,
        plant_row(
            "inputs",
            &inputs,
            "commanded, actuated, measured",
            "inputs",
            true,
        ),
        plant_row(
            "outputs",
            &signal::OUTPUTS,
            "true, measured",
            "outputs",
            false,
        ),
    ];
    let mut shares = vec![6.0, 1.2, 1.2];
    if unknown {
        rows.push(Block::container(
            Arrangement::Columns,
            "true unknown inputs (turbine-model.md §4.1)",
            turbine::UNKNOWN_INPUT_NAMES
                .iter()
                .zip(turbine::UNKNOWN_INPUT_UNITS)
                .map(|(name, unit)| {
                    Block::view(
                        ViewKind::TimeSeries { legend: false },
                        &format!("{name} [{unit}]: true"),
                        &format!("{UNKNOWN}/{name}"),
                    )
                })
                .collect(),
        ));
        shares.push(1.0);
    }
    rows.push(events_row());
    shares.push(2.0);
    Layout {
        root: Block::container(Arrangement::Rows, "gtfdd run", rows).with_shares(&shares),
        selection_secs: Some(selection),
    }
}

/// The content of the recording of a logged run.
pub fn recording(
    scn: &Scenario,
    cell: &CellResult,
    run: &LoggedRunData,
) -> anyhow::Result<LoggedRun> {
    let span = Span::new(scn, cell, &run.record);
    let rule = rule_text(scn);
    let mut series = Vec::new();
    plant_series(&mut series, "plant", &run.record, span, None);
    unknown_series(&mut series, &run.record, span);
    let mut lanes = vec![fault_lane(&run.record, span)];
    let onset_secs = span.secs(run.onset_idx);
    let mut events = vec![
        t0_event(span),
        Event {
            t_secs: onset_secs,
            level: Level::Info,
            text: format!(
                "fault onset: `{}`, {} on {} of {} % of the mean, at {} % load",
                run.fault,
                run.kind.replace('_', " "),
                run.signal,
                fmt_num(run.size_pct),
                run.load_pct
            ),
        },
    ];
    let mut rows = Vec::new();
    for design in Design::ALL {
        let verdict = run.verdicts[design];
        let alarms = design_panels(scn, cell, run, design, span, &rule, &mut series)?;
        lanes.push(alarm_lane(design, &alarms, span));
        events.push(verdict_event(design, verdict, &alarms, span, run.onset_idx));
        rows.push(vec![
            design.name().to_owned(),
            verdict_phrase(verdict),
            alarms
                .first_idx
                .map_or_else(|| "—".to_owned(), |t| format!("{:.1} s", span.secs(t))),
            alarms.component_names(),
        ]);
    }
    let isolation = cell
        .isolation
        .as_ref()
        .and_then(|iso| iso.logged.iter().find(|l| l.id == run.id));
    if let Some(logged) = isolation {
        isolation_marks(&mut series, &mut events, logged, &run.signal, span);
    }
    events.sort_by(|a, b| a.t_secs.total_cmp(&b.t_secs));
    let name = format!(
        "{} · {} · {} % · seed 0",
        scn.name,
        run.fault,
        fmt_num(run.size_pct)
    );
    let summary = format!(
        "## {name}\n\n{} on `{}`, {} % of the mean, at {} % load; onset at {onset_secs:.1} s, horizon {:.1} s.\n\n\
         Thresholds: {rule}. `sim_time` counts from T0, {:.1} s after the record start.\n\n{}",
        run.kind.replace('_', " "),
        run.signal,
        fmt_num(run.size_pct),
        run.load_pct,
        secs(span.horizon_samples),
        secs(span.t0_idx),
        md_table(
            &["design", "verdict", "first alarm", "out of band"].map(str::to_owned),
            &rows
        )
    );
    let properties = vec![
        Property::text("fault", run.fault.as_str()),
        Property::text("fault_kind", run.kind.as_str()),
        Property::text("signal", run.signal.as_str()),
        Property::number("size_pct", run.size_pct),
        Property::number("load_pct", run.load_pct),
        Property::number("onset_secs", rounded(onset_secs)),
    ];
    let mut all = common_properties(scn, cell, span);
    all.splice(1..1, properties);
    all.extend(Design::ALL.iter().map(|&d| {
        Property::text(
            &format!("verdict_{}", d.name()),
            verdict_phrase(run.verdicts[d]),
        )
    }));
    Ok(LoggedRun {
        application_id: APPLICATION_ID,
        recording_id: run.id.clone(),
        name,
        properties: all,
        series,
        lanes,
        events,
        documents: vec![Document {
            entity: SUMMARY_ENTITY.to_owned(),
            markdown: summary,
        }],
        layout: run_layout(
            (onset_secs, span.secs(span.horizon_end_idx(run.onset_idx))),
            !run.record.unknown_inputs.is_empty(),
            &isolation.map_or_else(Vec::new, sized_designs),
        ),
    })
}

/// Entity of the faulty signal's series of `design` in a Table-2 recording (the same for every
/// signal, so that one layout serves every Table-2 recording).
fn faulty_signal_entity(design: Design) -> String {
    format!("plant/{}/faulty_signal", design.name())
}

/// The layout of a Table-2 recording.
fn table2_layout(selection: (f64, f64)) -> Layout {
    let designs = Block::container(
        Arrangement::Columns,
        "residuals at the minimal detectable fault",
        Design::ALL
            .iter()
            .map(|&d| {
                let faulty = Block::view(
                    ViewKind::TimeSeries { legend: true },
                    &format!("faulty signal · {}", d.name()),
                    &faulty_signal_entity(d),
                );
                let column = design_column(d, vec![faulty]);
                column.with_shares(&[1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.4])
            })
            .collect(),
    );
    Layout {
        root: Block::container(
            Arrangement::Rows,
            "gtfdd Table 2",
            vec![designs, events_row()],
        )
        .with_shares(&[7.4, 2.0]),
        selection_secs: Some(selection),
    }
}

/// The content of the Table-2 recording of one signal: per design, the faulty record at that
/// design's minimal detectable fault (or, with nothing detected, at the search's cap), that
/// design's residuals on it, and its verdict.
pub fn table2_recording(
    scn: &Scenario,
    cell: &CellResult,
    rec: &Table2Recording,
) -> anyhow::Result<LoggedRun> {
    let rule = rule_text(scn);
    let only = Signal::from_name(&rec.signal);
    let mut series = Vec::new();
    let mut lanes = Vec::new();
    let mut events = Vec::new();
    let mut rows = Vec::new();
    let mut properties = Vec::new();
    let mut selection = None;
    let mut first_span = None;
    for design in Design::ALL {
        let Some(design_run) = &rec.per_design[design] else {
            rows.push(vec![
                design.name().to_owned(),
                "—".to_owned(),
                "—".to_owned(),
                "no record".to_owned(),
                "—".to_owned(),
                "—".to_owned(),
            ]);
            continue;
        };
        let run = &design_run.run;
        let span = Span::new(scn, cell, &run.record);
        if first_span.is_none() {
            lanes.push(fault_lane(&run.record, span));
            events.push(t0_event(span));
            first_span = Some(span);
            selection = Some((
                span.secs(run.onset_idx),
                span.secs(span.horizon_end_idx(run.onset_idx)),
            ));
        }
        let verdict = run.verdicts[design];
        let alarms = design_panels(scn, cell, run, design, span, &rule, &mut series)?;
        plant_series(
            &mut series,
            &faulty_signal_entity(design),
            &run.record,
            span,
            only,
        );
        lanes.push(alarm_lane(design, &alarms, span));
        let size = if design_run.at_mdf {
            format!("{} % (minimal detectable fault)", fmt_num(run.size_pct))
        } else {
            format!(
                "{} % (the search's cap: not detected up to it)",
                fmt_num(run.size_pct)
            )
        };
        events.push(Event {
            t_secs: span.secs(run.onset_idx),
            level: Level::Info,
            text: format!(
                "{}: fault onset, {} on {} of {size}, at {} % load",
                design.name(),
                rec.kind.replace('_', " "),
                rec.signal,
                run.load_pct
            ),
        });
        events.push(verdict_event(design, verdict, &alarms, span, run.onset_idx));
        rows.push(vec![
            design.name().to_owned(),
            fmt_num(run.size_pct),
            if design_run.at_mdf { "MDF" } else { "cap" }.to_owned(),
            format!("{} %", run.load_pct),
            verdict_phrase(verdict),
            alarms.component_names(),
        ]);
        let d = design.name();
        properties.push(Property::number(&format!("size_pct_{d}"), run.size_pct));
        properties.push(Property::text(
            &format!("size_is_{d}"),
            if design_run.at_mdf { "mdf" } else { "cap" },
        ));
        properties.push(Property::number(&format!("load_pct_{d}"), run.load_pct));
        properties.push(Property::text(
            &format!("verdict_{d}"),
            verdict_phrase(verdict),
        ));
    }
    let span = first_span.with_context(|| {
        format!(
            "the Table-2 recording of {} has no design with a record",
            rec.signal
        )
    })?;
    events.sort_by(|a, b| a.t_secs.total_cmp(&b.t_secs));
    let name = format!(
        "{} · Table 2 · {} {} at the minimal detectable fault · seed 0",
        scn.name,
        rec.signal,
        rec.kind.replace('_', " ")
    );
    let summary = format!(
        "## {name}\n\nPer design, the first test seed's record with a {} on `{}` of that design's \
         minimal detectable size (the worst test load of its Table-2 cell), and that design's residuals. \
         Thresholds: {rule}. `sim_time` counts from T0, {:.1} s after the record start.\n\n{}",
        rec.kind.replace('_', " "),
        rec.signal,
        secs(span.t0_idx),
        md_table(
            &[
                "design",
                "size (% of mean)",
                "size is",
                "load",
                "verdict",
                "out of band"
            ]
            .map(str::to_owned),
            &rows
        )
    );
    let mut all = common_properties(scn, cell, span);
    let head = [
        Property::text("table", "2"),
        Property::text("signal", rec.signal.as_str()),
        Property::text("fault_kind", rec.kind.as_str()),
    ];
    all.splice(1..1, head.into_iter().chain(properties));
    Ok(LoggedRun {
        application_id: TABLE2_APPLICATION_ID,
        recording_id: rec.id.clone(),
        name,
        properties: all,
        series,
        lanes,
        events,
        documents: vec![Document {
            entity: SUMMARY_ENTITY.to_owned(),
            markdown: summary,
        }],
        layout: table2_layout(selection.unwrap_or((0.0, span.end_secs()))),
    })
}

/// The residual figure of `design` for a logged run (Figure 2: classical, Figure 3: decoupled).
#[must_use]
pub fn figure(
    scn: &Scenario,
    cell: &CellResult,
    run: &LoggedRunData,
    design: Design,
) -> ResidualFigure {
    let thr = thresholds(scn, cell, design);
    let t0 = cell.layout.t0_idx;
    let panels = signal::OUTPUTS
        .iter()
        .enumerate()
        .map(|(k, s)| ResidualPanel {
            label: format!("r_{} ({})", s.name(), signal::label(*s)),
            values: run.residuals[design]
                .get(k)
                .map_or_else(Vec::new, |col| col.iter().skip(t0).copied().collect()),
            mean: thr.mean_pct.get(k).copied().unwrap_or(f64::NAN),
            threshold: thr.tau_pct.get(k).copied().unwrap_or(f64::NAN),
        })
        .collect();
    let verdict = run.verdicts[design];
    let verdict_text = verdict_phrase(verdict);
    let label = Signal::from_name(&run.signal)
        .map_or_else(|| run.signal.clone(), |s| signal::label(s).to_owned());
    ResidualFigure {
        title: format!(
            "{}: {} {} of {:.2} % at {:.1} s, {} % load, {verdict_text}",
            match design {
                Design::Classical => "Fig. 2, classical observer",
                Design::Decoupled => "Fig. 3, decoupled observer (K = E*)",
                Design::DeadBeat => "dead-beat observer",
            },
            label,
            run.kind.replace('_', " "),
            run.size_pct,
            secs(run.onset_idx),
            run.load_pct
        ),
        time_secs: run.record.time_secs.iter().skip(t0).copied().collect(),
        onset_secs: secs(run.onset_idx),
        detection_secs: detection_secs(verdict, run.onset_idx),
        panels,
    }
}
