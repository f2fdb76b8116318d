//! Explicit fault runs (`[[faults]]`): each fault at each of its sizes, over the test seeds, for every
//! design, by the explicit path (simulated, measured, residuals, verdict), and the data of the logged
//! runs (recordings, Figures 2-3).

use anyhow::Context as _;
use fdd::evaluate::{Detector, Outcome, RunWindow};
use nalgebra::DMatrix;
use rayon::prelude::*;

use super::Progress;
use super::bench::Bench;
use super::calibrate::Calibrated;
use super::records::{self, PlantRun};
use crate::design::PerDesign;
use crate::faults::{self, Size};
use crate::results::{FaultRunResult, LoggedRunData, RecordSeries, RunStats, Verdict};
use crate::scenario::{FaultRun, SAMPLE_SECS, Scenario};

/// The explicit fault runs and the data of the logged ones.
#[derive(Debug, Clone, Default)]
pub struct FaultRuns {
    /// One entry per fault and size.
    pub results: Vec<FaultRunResult>,
    /// The first seed of every logged run (and of the figure fault).
    pub logged: Vec<LoggedRunData>,
}

/// One seed of a fault run: the verdict of every design, and for the first seed the record and
/// residuals kept for the recording and the figures.
struct SeedOutcome {
    verdicts: PerDesign<Outcome>,
    kept: Option<(turbine::Record, PerDesign<DMatrix<f64>>)>,
}

/// Runs every `[[faults]]` entry.
pub fn fault_runs(
    bench: &Bench<'_>,
    scn: &Scenario,
    calibrated: &Calibrated,
    progress: &dyn Progress,
) -> anyhow::Result<FaultRuns> {
    let detectors = calibrated.detectors(scn)?;
    let mut out = FaultRuns::default();
    let n_jobs: usize = scn.faults.iter().map(|f| faults::sizes(f).len()).sum();
    let ticker = progress.stage("explicit fault runs", n_jobs as u64);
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
        let layout = bench.layout();
        let onset_idx = records::explicit_onset_idx(fault, &layout);
        let run = layout.run_window(onset_idx);
        let sizes = faults::sizes(fault);
        let n_sizes = sizes.len();
        for (size_idx, size) in sizes.into_iter().enumerate() {
            let outcomes = seeds(bench, scn, &detectors, fault, size, load_idx, &run)
                .with_context(|| format!("fault `{}`", fault.name))?;
            let mean = bench.mean(fault.signal);
            let resolved = resolve(bench, fault, size)?;
            out.results.push(FaultRunResult {
                name: fault.name.clone(),
                kind: fault.kind.name().to_owned(),
                signal: fault.signal.name().to_owned(),
                load_pct: fault.load_pct,
                onset_secs: fault.onset_secs,
                size_pct: size.pct_of(mean),
                size_si: resolved.size_abs,
                per_design: PerDesign::from_fn(|d| {
                    stats(outcomes.iter().map(|seed| seed.verdicts[d]))
                }),
            });
            let figures = scn.outputs.figures
                && scn.outputs.figure_fault.as_deref() == Some(fault.name.as_str())
                && size_idx == 0;
            if let Some(SeedOutcome {
                verdicts,
                kept: Some((record, residuals)),
            }) = outcomes.first()
                && (fault.log || figures)
            {
                let suffix = if n_sizes > 1 {
                    format!("-{}pct", size.pct_of(mean))
                } else {
                    String::new()
                };
                out.logged.push(LoggedRunData {
                    id: format!("{}-{}{}", scn.name, fault.name, suffix),
                    fault: fault.name.clone(),
                    kind: fault.kind.name().to_owned(),
                    signal: fault.signal.name().to_owned(),
                    size_pct: size.pct_of(mean),
                    load_pct: fault.load_pct,
                    onset_idx,
                    write_recording: fault.log && scn.outputs.rrd,
                    figures,
                    record: record_series(record),
                    residuals: residual_columns(residuals),
                    verdicts: verdicts.map(|_, v| verdict(*v)),
                });
            }
            ticker.tick();
        }
    }
    Ok(out)
}

/// The plant fault of `fault` at `size` in the bench's layout (see [`records::explicit_fault`]).
fn resolve(
    bench: &Bench<'_>,
    fault: &FaultRun,
    size: Size,
) -> anyhow::Result<turbine::ResolvedFault> {
    Ok(records::explicit_fault(fault, size, &bench.layout(), bench.means())?.1)
}

/// Every test seed of one fault at one size.
fn seeds(
    bench: &Bench<'_>,
    scn: &Scenario,
    detectors: &PerDesign<Detector>,
    fault: &FaultRun,
    size: Size,
    load_idx: usize,
    run: &RunWindow,
) -> anyhow::Result<Vec<SeedOutcome>> {
    let resolved = resolve(bench, fault, size)?;
    (0..scn.test.seeds)
        .into_par_iter()
        .map(|seed_idx| {
            let PlantRun::Simulated(record) =
                bench.fault_record(load_idx, &[resolved], seed_idx)?
            else {
                return Ok(SeedOutcome {
                    verdicts: PerDesign::from_fn(|_| Outcome::Failed { sample_idx: None }),
                    kept: None,
                });
            };
            let residuals =
                PerDesign::try_from_fn(|d| bench.ident().design(d).run_record(&record))?;
            let verdicts = PerDesign::try_from_fn(|d| {
                detectors[d]
                    .verdict(&residuals[d], run)
                    .map_err(anyhow::Error::from)
            })?;
            // Keep the first seed's record and residuals for the recording and figures.
            let kept = (seed_idx == 0).then_some((record, residuals));
            Ok(SeedOutcome { verdicts, kept })
        })
        .collect()
}

fn stats(outcomes: impl Iterator<Item = Outcome>) -> RunStats {
    let mut stats = RunStats::default();
    let mut delays = Vec::new();
    for outcome in outcomes {
        stats.runs += 1;
        match outcome {
            Outcome::Detected { delay_samples } => {
                stats.detected += 1;
                delays.push(delay_samples as f64 * SAMPLE_SECS);
            }
            Outcome::PreOnsetAlarm { .. } => stats.pre_onset_alarms += 1,
            Outcome::Missed { .. } => stats.missed += 1,
            Outcome::Failed { .. } => stats.failed += 1,
        }
    }
    delays.sort_by(f64::total_cmp);
    stats.median_delay_secs = crate::stats::median(&delays);
    stats
}

/// The results form of an `fdd` verdict.
#[must_use]
pub fn verdict(outcome: Outcome) -> Verdict {
    match outcome {
        Outcome::Detected { delay_samples } => Verdict::Detected { delay_samples },
        Outcome::PreOnsetAlarm { alarm_idx } => Verdict::PreOnsetAlarm { alarm_idx },
        Outcome::Missed { .. } => Verdict::Missed,
        Outcome::Failed { .. } => Verdict::Failed,
    }
}

/// The residuals of every design as one vector per component (for the recordings and figures).
pub(super) fn residual_columns(residuals: &PerDesign<DMatrix<f64>>) -> PerDesign<Vec<Vec<f64>>> {
    residuals.map(|_, r| {
        r.column_iter()
            .map(|col| col.iter().copied().collect())
            .collect()
    })
}

/// The signals of a measured record, for the recordings and figures.
pub(super) fn record_series(record: &turbine::Record) -> RecordSeries {
    RecordSeries {
        time_secs: record.time_secs.clone(),
        commanded_inputs: record.commanded_inputs.to_vec(),
        measured_inputs: record.measured_inputs.to_vec(),
        actuator_positions: record.actuator_positions.to_vec(),
        true_outputs: record.true_outputs.to_vec(),
        measured_outputs: record.measured_outputs.to_vec(),
        unknown_inputs: if record
            .unknown_inputs
            .iter()
            .any(|col| col.windows(2).any(|w| w[0] != w[1]))
        {
            record.unknown_inputs.to_vec()
        } else {
            Vec::new()
        },
        fault_active: (0..record.time_secs.len())
            .map(|k| {
                record
                    .fault_active
                    .iter()
                    .any(|col| col.get(k).copied().unwrap_or(false))
            })
            .collect(),
    }
}
