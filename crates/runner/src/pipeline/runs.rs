//! Explicit fault runs (`[[faults]]`): each fault at each of its sizes, over the test seeds, for every
//! design, by the explicit path (simulated, measured, residuals, verdict); the recordings of the
//! logged runs and the data of Figures 2-3.

use anyhow::Context;
use fdd::evaluate::{Detector, Outcome};
use rayon::prelude::*;
use turbine::{INPUT_NAMES, OUTPUT_NAMES, SignalMeans};

use super::Progress;
use super::detection::{Bench, Detection, Layout};
use super::model::Identified;
use super::residuals::Design;
use crate::faults::{self, Size};
use crate::figures::{ResidualFigure, ResidualPanel};
use crate::recording::{Event, LoggedRun, Trace};
use crate::scenario::{SAMPLE_SECS, Scenario, SignalFaultKind};
use crate::signal::{self, Signal};

/// Outcomes of one design over the seeds of one fault run.
#[derive(Debug, Clone, Default)]
pub struct RunStats {
    /// Seeds run.
    pub n_runs: usize,
    /// Detected within the horizon, no earlier alarm.
    pub n_detected: usize,
    /// Alarm before the onset.
    pub n_pre_onset: usize,
    /// No alarm within the horizon.
    pub n_missed: usize,
    /// The plant left its physical domain.
    pub n_failed: usize,
    /// Median detection delay of the detected seeds, s.
    pub median_delay_secs: Option<f64>,
}

/// One explicit fault at one size.
#[derive(Debug, Clone)]
pub struct FaultRunResult {
    /// `[[faults]]` name.
    pub name: String,
    /// Kind.
    pub kind: SignalFaultKind,
    /// Signal.
    pub signal: Signal,
    /// Test load, %.
    pub load_pct: f64,
    /// Onset, s.
    pub onset_secs: f64,
    /// Size, % of the signal mean (or %/s, % gain; stuck-at offset).
    pub size_pct: f64,
    /// Size in SI units (per second for a drift).
    pub size_si: f64,
    /// Per design, in [`Design::ALL`] order.
    pub per_design: Vec<RunStats>,
}

/// A logged run: its recording and, for the figure fault, the residual figures.
#[derive(Debug, Clone)]
pub struct Logged {
    /// Path under the output directory, e.g. `runs/paper-alpha_actuator.rrd`.
    pub rrd_path: Option<String>,
    /// The recording content.
    pub run: LoggedRun,
    /// `(design, figure)` for Figures 2-3.
    pub figures: Vec<(Design, ResidualFigure)>,
}

const INPUT_COLORS: [[u8; 3]; 2] = [[31, 119, 180], [255, 127, 14]];
const DESIGN_COLORS: [[u8; 3]; 3] = [[214, 39, 40], [44, 160, 44], [148, 103, 189]];

/// One seed of a fault run: the verdict of every design, and for the first seed the record and
/// residuals kept for the recording and the figures.
type SeedOutcome = (
    Vec<Outcome>,
    Option<turbine::Record>,
    Vec<nalgebra::DMatrix<f64>>,
);

/// Runs every `[[faults]]` entry; returns the statistics and the logged runs.
pub fn fault_runs(
    scn: &Scenario,
    bench: &Bench<'_>,
    ident: &Identified,
    detection: &Detection,
    means: &SignalMeans,
    progress: &Progress,
) -> anyhow::Result<(Vec<FaultRunResult>, Vec<Logged>)> {
    let rule = scn.thresholds.rule;
    let detectors: Vec<Detector> = Design::ALL
        .iter()
        .map(|&d| {
            Detector::new(
                detection.thresholds(d, rule).clone(),
                scn.thresholds.consecutive_samples,
            )
        })
        .collect::<Result<_, _>>()?;
    let mut results = Vec::new();
    let mut logged = Vec::new();
    let n_jobs: usize = scn.faults.iter().map(|f| faults::sizes(f).len()).sum();
    let bar = progress.bar("explicit fault runs", n_jobs as u64);
    for fault in &scn.faults {
        let load_idx = scn
            .test
            .loads_pct
            .iter()
            .position(|&l| (l - fault.load_pct).abs() < 1e-9)
            .with_context(|| {
                format!(
                    "fault `{}`: load {} % is not a test load",
                    fault.name, fault.load_pct
                )
            })?;
        let layout = detection.layout;
        let onset_idx = layout.t0_idx + (fault.onset_secs / SAMPLE_SECS).round() as usize;
        let end_secs = fault.end_secs.map(|end| Layout::secs(layout.t0_idx) + end);
        let run = layout.run_window(onset_idx);
        let sizes = faults::sizes(fault);
        let n_sizes = sizes.len();
        for (size_idx, size) in sizes.into_iter().enumerate() {
            let resolved = faults::resolve(fault, size, Layout::secs(onset_idx), end_secs, means)?;
            let outcomes: Vec<SeedOutcome> = (0..scn.test.seeds)
                .into_par_iter()
                .map(|seed_idx| {
                    let record = bench.fault_record(load_idx, &[resolved], seed_idx)?;
                    let Some(record) = record else {
                        return Ok((
                            vec![Outcome::Failed { sample_idx: None }; Design::ALL.len()],
                            None,
                            Vec::new(),
                        ));
                    };
                    let residuals = Design::ALL
                        .iter()
                        .map(|&d| ident.design(d).run_record(&record))
                        .collect::<anyhow::Result<Vec<_>>>()?;
                    let verdicts = residuals
                        .iter()
                        .zip(&detectors)
                        .map(|(r, det)| det.verdict(r, &run).map_err(anyhow::Error::from))
                        .collect::<anyhow::Result<Vec<_>>>()?;
                    // Keep the first seed's record and residuals for the recording and figures.
                    if seed_idx == 0 {
                        Ok((verdicts, Some(record), residuals))
                    } else {
                        Ok((verdicts, None, Vec::new()))
                    }
                })
                .collect::<anyhow::Result<Vec<_>>>()
                .with_context(|| format!("fault `{}`", fault.name))?;
            let per_design = (0..Design::ALL.len())
                .map(|d| stats(outcomes.iter().map(|(verdicts, _, _)| verdicts[d])))
                .collect();
            let mean = means.get(fault.signal);
            results.push(FaultRunResult {
                name: fault.name.clone(),
                kind: fault.kind,
                signal: fault.signal,
                load_pct: fault.load_pct,
                onset_secs: fault.onset_secs,
                size_pct: size.pct_of(mean),
                size_si: resolved.size_abs,
                per_design,
            });
            let wants_figure = scn.outputs.figures
                && scn.outputs.figure_fault.as_deref() == Some(fault.name.as_str());
            if let Some((verdicts, Some(record), residuals)) = outcomes.first()
                && (fault.log || (wants_figure && size_idx == 0))
            {
                let suffix = if n_sizes > 1 {
                    format!("-{}pct", size.pct_of(mean))
                } else {
                    String::new()
                };
                let id = format!("{}-{}{}", scn.name, fault.name, suffix);
                let run_data = recording(
                    scn, &id, record, residuals, detection, verdicts, onset_idx, fault, size, mean,
                );
                let figures = if wants_figure && size_idx == 0 {
                    [Design::Classical, Design::Decoupled]
                        .into_iter()
                        .map(|d| {
                            (
                                d,
                                figure(
                                    scn,
                                    fault,
                                    size.pct_of(mean),
                                    record,
                                    &residuals[d as usize],
                                    detection,
                                    d,
                                    verdicts[d as usize],
                                    onset_idx,
                                ),
                            )
                        })
                        .collect()
                } else {
                    Vec::new()
                };
                logged.push(Logged {
                    rrd_path: (fault.log && scn.outputs.rrd).then(|| format!("runs/{id}.rrd")),
                    run: run_data,
                    figures,
                });
            }
            bar.inc(1);
        }
    }
    bar.finish_and_clear();
    Ok((results, logged))
}

fn stats(outcomes: impl Iterator<Item = Outcome>) -> RunStats {
    let mut stats = RunStats::default();
    let mut delays = Vec::new();
    for outcome in outcomes {
        stats.n_runs += 1;
        match outcome {
            Outcome::Detected { delay_samples } => {
                stats.n_detected += 1;
                delays.push(delay_samples as f64 * SAMPLE_SECS);
            }
            Outcome::PreOnsetAlarm { .. } => stats.n_pre_onset += 1,
            Outcome::Missed { .. } => stats.n_missed += 1,
            Outcome::Failed { .. } => stats.n_failed += 1,
        }
    }
    delays.sort_by(f64::total_cmp);
    stats.median_delay_secs = median(&delays);
    stats
}

/// Median of sorted values.
#[must_use]
pub fn median(sorted: &[f64]) -> Option<f64> {
    let n = sorted.len();
    match n {
        0 => None,
        n if n % 2 == 1 => Some(sorted[n / 2]),
        n => Some(0.5 * (sorted[n / 2 - 1] + sorted[n / 2])),
    }
}

fn detection_secs(outcome: Outcome, onset_idx: usize) -> Option<f64> {
    match outcome {
        Outcome::Detected { delay_samples } => {
            Some((onset_idx + delay_samples) as f64 * SAMPLE_SECS)
        }
        _ => None,
    }
}

#[allow(clippy::too_many_arguments)]
fn recording(
    scn: &Scenario,
    id: &str,
    record: &turbine::Record,
    residuals: &[nalgebra::DMatrix<f64>],
    detection: &Detection,
    verdicts: &[Outcome],
    onset_idx: usize,
    fault: &crate::scenario::FaultRun,
    size: Size,
    mean: f64,
) -> LoggedRun {
    let mut traces = Vec::new();
    for (l, name) in INPUT_NAMES.iter().enumerate() {
        let unit = Signal::ALL[l].unit();
        traces.push(Trace {
            entity: format!("plant/inputs/{name}/commanded"),
            name: format!("{name} commanded [{unit}]"),
            color: INPUT_COLORS[l],
            values: record.commanded_inputs[l].clone(),
        });
        traces.push(Trace {
            entity: format!("plant/inputs/{name}/measured"),
            name: format!("{name} measured [{unit}]"),
            color: [120, 120, 120],
            values: record.measured_inputs[l].clone(),
        });
        traces.push(Trace {
            entity: format!("plant/inputs/{name}/actuator"),
            name: format!("{name} actuator position [{unit}]"),
            color: [23, 190, 207],
            values: record.actuator_positions[l].clone(),
        });
    }
    for (k, name) in OUTPUT_NAMES.iter().enumerate() {
        let unit = signal::OUTPUTS[k].unit();
        traces.push(Trace {
            entity: format!("plant/outputs/{name}/true"),
            name: format!("{name} true [{unit}]"),
            color: [31, 119, 180],
            values: record.true_outputs[k].clone(),
        });
        traces.push(Trace {
            entity: format!("plant/outputs/{name}/measured"),
            name: format!("{name} measured [{unit}]"),
            color: [120, 120, 120],
            values: record.measured_outputs[k].clone(),
        });
    }
    let n = record.time_secs.len();
    let mut events = vec![Event {
        t_secs: Layout::secs(onset_idx),
        text: format!(
            "fault onset: {} on {} ({:.4} % of mean), {} % load",
            fault.kind.name(),
            fault.signal.name(),
            size.pct_of(mean),
            fault.load_pct
        ),
        warn: true,
    }];
    for (d, design) in Design::ALL.iter().enumerate() {
        let thresholds = detection.thresholds(*design, scn.thresholds.rule);
        for (k, name) in OUTPUT_NAMES.iter().enumerate() {
            let base = format!("fdi/{}/{name}", design.name());
            traces.push(Trace {
                entity: format!("{base}/residual"),
                name: format!("r_{name} {} [% of mean]", design.name()),
                color: DESIGN_COLORS[d],
                values: residuals[d].column(k).iter().copied().collect(),
            });
            let (mu, tau) = (thresholds.mean()[k], thresholds.tau()[k]);
            for (which, level) in [("upper", mu + tau), ("lower", mu - tau)] {
                traces.push(Trace {
                    entity: format!("{base}/{which}"),
                    name: format!("{which} threshold"),
                    color: [0, 0, 0],
                    values: vec![level; n],
                });
            }
        }
        let text = match verdicts[d] {
            Outcome::Detected { delay_samples } => {
                format!(
                    "{} design: fault detected after {:.1} s",
                    design.name(),
                    delay_samples as f64 * SAMPLE_SECS
                )
            }
            Outcome::PreOnsetAlarm { alarm_idx } => {
                format!(
                    "{} design: false alarm before the onset at {:.1} s",
                    design.name(),
                    alarm_idx as f64 * SAMPLE_SECS
                )
            }
            Outcome::Missed { .. } => format!(
                "{} design: fault not detected within the horizon",
                design.name()
            ),
            Outcome::Failed { .. } => format!("{} design: run failed", design.name()),
        };
        let t_secs = detection_secs(verdicts[d], onset_idx)
            .or(match verdicts[d] {
                Outcome::PreOnsetAlarm { alarm_idx } => Some(alarm_idx as f64 * SAMPLE_SECS),
                _ => None,
            })
            .unwrap_or(record.time_secs.last().copied().unwrap_or(0.0));
        events.push(Event {
            t_secs,
            text,
            warn: verdicts[d].is_detected(),
        });
    }
    LoggedRun {
        recording_id: id.to_owned(),
        time_secs: record.time_secs.clone(),
        traces,
        events,
        decimation: scn.outputs.decimation,
    }
}

#[allow(clippy::too_many_arguments)]
fn figure(
    scn: &Scenario,
    fault: &crate::scenario::FaultRun,
    size_pct: f64,
    record: &turbine::Record,
    residuals: &nalgebra::DMatrix<f64>,
    detection: &Detection,
    design: Design,
    verdict: Outcome,
    onset_idx: usize,
) -> ResidualFigure {
    let thresholds = detection.thresholds(design, scn.thresholds.rule);
    let t0 = detection.layout.t0_idx;
    let panels = OUTPUT_NAMES
        .iter()
        .enumerate()
        .map(|(k, name)| ResidualPanel {
            label: format!("r_{name} ({})", signal::label(signal::OUTPUTS[k])),
            values: residuals.column(k).iter().skip(t0).copied().collect(),
            mean: thresholds.mean()[k],
            threshold: thresholds.tau()[k],
        })
        .collect();
    let verdict_text = match verdict {
        Outcome::Detected { delay_samples } => {
            format!("detected after {:.1} s", delay_samples as f64 * SAMPLE_SECS)
        }
        Outcome::PreOnsetAlarm { .. } => "false alarm before the onset".to_owned(),
        Outcome::Missed { .. } => "not detected".to_owned(),
        Outcome::Failed { .. } => "run failed".to_owned(),
    };
    ResidualFigure {
        title: format!(
            "{}: {} {} of {:.2} % at {:.1} s, {} % load, {verdict_text}",
            match design {
                Design::Classical => "Fig. 2, classical observer",
                Design::Decoupled => "Fig. 3, decoupled observer (K = E*)",
                Design::DeadBeat => "dead-beat observer",
            },
            signal::label(fault.signal),
            fault.kind.name().replace('_', " "),
            size_pct,
            Layout::secs(onset_idx),
            fault.load_pct
        ),
        time_secs: record.time_secs.iter().skip(t0).copied().collect(),
        onset_secs: onset_idx as f64 * SAMPLE_SECS,
        detection_secs: detection_secs(verdict, onset_idx),
        panels,
    }
}
