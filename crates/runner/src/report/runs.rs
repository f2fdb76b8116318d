//! The logged fault runs rendered: the content of their Rerun recordings and the residual figures
//! (the paper's Figures 2-3).

use turbine::{INPUT_NAMES, OUTPUT_NAMES};

use crate::design::Design;
use crate::figures::{ResidualFigure, ResidualPanel};
use crate::recording::{Event, LoggedRun, Trace};
use crate::results::{CellResult, LoggedRunData, ThresholdSet, Verdict};
use crate::scenario::{SAMPLE_SECS, Scenario};
use crate::signal::{self, Signal};

const INPUT_COLORS: [[u8; 3]; 2] = [[31, 119, 180], [255, 127, 14]];
const DESIGN_COLORS: [[u8; 3]; 3] = [[214, 39, 40], [44, 160, 44], [148, 103, 189]];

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

/// The content of the recording of a logged run.
#[must_use]
pub fn recording(scn: &Scenario, cell: &CellResult, run: &LoggedRunData) -> LoggedRun {
    let record = &run.record;
    let mut traces = Vec::new();
    for (l, name) in INPUT_NAMES.iter().enumerate() {
        let unit = Signal::ALL[l].unit();
        let column = |columns: &[Vec<f64>]| columns.get(l).cloned().unwrap_or_default();
        traces.push(Trace {
            entity: format!("plant/inputs/{name}/commanded"),
            name: format!("{name} commanded [{unit}]"),
            color: INPUT_COLORS[l],
            values: column(&record.commanded_inputs),
        });
        traces.push(Trace {
            entity: format!("plant/inputs/{name}/measured"),
            name: format!("{name} measured [{unit}]"),
            color: [120, 120, 120],
            values: column(&record.measured_inputs),
        });
        traces.push(Trace {
            entity: format!("plant/inputs/{name}/actuator"),
            name: format!("{name} actuator position [{unit}]"),
            color: [23, 190, 207],
            values: column(&record.actuator_positions),
        });
    }
    for (k, name) in OUTPUT_NAMES.iter().enumerate() {
        let unit = signal::OUTPUTS[k].unit();
        let column = |columns: &[Vec<f64>]| columns.get(k).cloned().unwrap_or_default();
        traces.push(Trace {
            entity: format!("plant/outputs/{name}/true"),
            name: format!("{name} true [{unit}]"),
            color: [31, 119, 180],
            values: column(&record.true_outputs),
        });
        traces.push(Trace {
            entity: format!("plant/outputs/{name}/measured"),
            name: format!("{name} measured [{unit}]"),
            color: [120, 120, 120],
            values: column(&record.measured_outputs),
        });
    }
    let n = record.time_secs.len();
    let mut events = vec![Event {
        t_secs: secs(run.onset_idx),
        text: format!(
            "fault onset: {} on {} ({:.4} % of mean), {} % load",
            run.kind, run.signal, run.size_pct, run.load_pct
        ),
        warn: true,
    }];
    for (d, design) in Design::ALL.iter().enumerate() {
        let thr = thresholds(scn, cell, *design);
        for (k, name) in OUTPUT_NAMES.iter().enumerate() {
            let base = format!("fdi/{}/{name}", design.name());
            traces.push(Trace {
                entity: format!("{base}/residual"),
                name: format!("r_{name} {} [% of mean]", design.name()),
                color: DESIGN_COLORS[d],
                values: run.residuals[*design].get(k).cloned().unwrap_or_default(),
            });
            let mu = thr.mean_pct.get(k).copied().unwrap_or(f64::NAN);
            let tau = thr.tau_pct.get(k).copied().unwrap_or(f64::NAN);
            for (which, level) in [("upper", mu + tau), ("lower", mu - tau)] {
                traces.push(Trace {
                    entity: format!("{base}/{which}"),
                    name: format!("{which} threshold"),
                    color: [0, 0, 0],
                    values: vec![level; n],
                });
            }
        }
        let verdict = run.verdicts[*design];
        let text = match verdict {
            Verdict::Detected { delay_samples } => format!(
                "{} design: fault detected after {:.1} s",
                design.name(),
                delay_samples as f64 * SAMPLE_SECS
            ),
            Verdict::PreOnsetAlarm { alarm_idx } => format!(
                "{} design: false alarm before the onset at {:.1} s",
                design.name(),
                secs(alarm_idx)
            ),
            Verdict::Missed => format!(
                "{} design: fault not detected within the horizon",
                design.name()
            ),
            Verdict::Failed => format!("{} design: run failed", design.name()),
        };
        let t_secs = detection_secs(verdict, run.onset_idx)
            .or(match verdict {
                Verdict::PreOnsetAlarm { alarm_idx } => Some(secs(alarm_idx)),
                _ => None,
            })
            .unwrap_or(record.time_secs.last().copied().unwrap_or(0.0));
        events.push(Event {
            t_secs,
            text,
            warn: verdict.is_detected(),
        });
    }
    LoggedRun {
        recording_id: run.id.clone(),
        time_secs: record.time_secs.clone(),
        traces,
        events,
        decimation: scn.outputs.decimation,
    }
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
    let panels = OUTPUT_NAMES
        .iter()
        .enumerate()
        .map(|(k, name)| ResidualPanel {
            label: format!("r_{name} ({})", signal::label(signal::OUTPUTS[k])),
            values: run.residuals[design]
                .get(k)
                .map_or_else(Vec::new, |col| col.iter().skip(t0).copied().collect()),
            mean: thr.mean_pct.get(k).copied().unwrap_or(f64::NAN),
            threshold: thr.tau_pct.get(k).copied().unwrap_or(f64::NAN),
        })
        .collect();
    let verdict = run.verdicts[design];
    let verdict_text = match verdict {
        Verdict::Detected { delay_samples } => {
            format!("detected after {:.1} s", delay_samples as f64 * SAMPLE_SECS)
        }
        Verdict::PreOnsetAlarm { .. } => "false alarm before the onset".to_owned(),
        Verdict::Missed => "not detected".to_owned(),
        Verdict::Failed => "run failed".to_owned(),
    };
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
