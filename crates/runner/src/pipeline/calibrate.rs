//! Protocol step 4: thresholds by Monte Carlo calibration (decision 7), by the paper's single-record
//! rule and by `k σ`, and the false-alarm fractions each rule gives on separate fault-free seeds.

use anyhow::Context as _;
use fdd::evaluate::{
    Detector, RecordSummary, ThresholdCalibration, ThresholdRule as FddRule, Thresholds, Window,
    minimum_records,
};
use nalgebra::DMatrix;
use rayon::prelude::*;

use super::Progress;
use super::bench::Bench;
use super::records::Realisation;
use crate::design::PerDesign;
use crate::results::{FalseAlarms, PerRule};
use crate::scenario::{Scenario, ThresholdChoice};
use crate::seeds::Stream;

/// The calibration records' summaries, per design, in record order.
type Summaries = PerDesign<Vec<RecordSummary>>;

/// Thresholds and false alarms of every design under every rule.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// Thresholds.
    pub thresholds: PerDesign<PerRule<Thresholds>>,
    /// Measured false alarms.
    pub false_alarms: PerDesign<PerRule<FalseAlarms>>,
    /// The summary of every calibration record over the inspected window, in record order
    /// (load-major, then seed), per design: what the statistical detectors pool their reference
    /// from.
    pub summaries: PerDesign<Vec<RecordSummary>>,
}

impl Calibrated {
    /// The detectors of the scenario's rule, one per design.
    pub fn detectors(&self, scn: &Scenario) -> anyhow::Result<PerDesign<Detector>> {
        PerDesign::try_from_fn(|d| {
            Detector::new(
                self.thresholds[d].get(scn.thresholds.rule).clone(),
                scn.thresholds.consecutive_samples,
            )
            .map_err(anyhow::Error::from)
        })
    }
}

/// Step 4 on `bench`: thresholds under every rule, then the measured false alarms.
pub fn calibrate(
    bench: &Bench<'_>,
    scn: &Scenario,
    progress: &dyn Progress,
) -> anyhow::Result<Calibrated> {
    calibrate_keeping(bench, scn, progress, 0).map(|(calibrated, _)| calibrated)
}

/// The residuals of calibration records per design, in record order (load-major, then seed).
pub type KeptRecords = PerDesign<Vec<DMatrix<f64>>>;

/// [`calibrate`], also returning the residuals (% of mean, every design) of the first
/// `keep_seeds` calibration seeds of every load, in record order (load-major, then seed): the
/// records the thresholds were calibrated on, kept rather than simulated again (for the isolator
/// of `models.json`).
pub fn calibrate_keeping(
    bench: &Bench<'_>,
    scn: &Scenario,
    progress: &dyn Progress,
    keep_seeds: usize,
) -> anyhow::Result<(Calibrated, KeptRecords)> {
    let (thresholds, summaries, kept) = thresholds(bench, scn, progress, keep_seeds)?;
    let false_alarms = false_alarms(bench, scn, &thresholds, progress)?;
    Ok((
        Calibrated {
            thresholds,
            false_alarms,
            summaries,
        },
        kept,
    ))
}

/// The calibration jobs `(load index, seed index)`, in record order.
#[must_use]
pub fn calibration_jobs(scn: &Scenario) -> Vec<(usize, usize)> {
    (0..scn.test.loads_pct.len())
        .flat_map(|l| (0..scn.calibration.seeds).map(move |c| (l, c)))
        .collect()
}

/// The residuals of calibration record `(l, c)` for every design.
pub fn calibration_record(
    bench: &Bench<'_>,
    scn: &Scenario,
    (l, c): (usize, usize),
) -> anyhow::Result<PerDesign<DMatrix<f64>>> {
    bench.fault_free(
        l,
        Realisation::Calibration(c % scn.calibration.excitation_realisations),
        Stream::CalNoise,
        &[l as u64, c as u64],
    )
}

/// The inspected window of every calibration and false-alarm record: T0 to the end.
#[must_use]
pub fn window(bench: &Bench<'_>) -> Window {
    let layout = bench.layout();
    Window::new(layout.t0_idx, layout.n_samples - layout.t0_idx)
}

/// Thresholds under every rule, the calibration summaries and the residuals of the first
/// `keep_seeds` seeds of every load.
fn thresholds(
    bench: &Bench<'_>,
    scn: &Scenario,
    progress: &dyn Progress,
    keep_seeds: usize,
) -> anyhow::Result<(PerDesign<PerRule<Thresholds>>, Summaries, KeptRecords)> {
    let window = window(bench);
    let jobs = calibration_jobs(scn);
    let ticker = progress.stage("calibration (fault-free seeds)", jobs.len() as u64);
    let records: Vec<(_, Option<PerDesign<DMatrix<f64>>>)> = jobs
        .par_iter()
        .map(|&job| {
            let residuals = calibration_record(bench, scn, job)?;
            ticker.tick();
            let summary: PerDesign<RecordSummary> = PerDesign::try_from_fn(|d| {
                RecordSummary::new(&residuals[d], window).context("calibration summary")
            })?;
            Ok((summary, (job.1 < keep_seeds).then_some(residuals)))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    drop(ticker);
    let mut kept = KeptRecords::default();
    let mut summaries = Vec::with_capacity(records.len());
    for (summary, residuals) in records {
        summaries.push(summary);
        if let Some(residuals) = residuals {
            let PerDesign {
                classical,
                decoupled,
                dead_beat,
            } = residuals;
            kept.classical.push(classical);
            kept.decoupled.push(decoupled);
            kept.dead_beat.push(dead_beat);
        }
    }
    let thresholds = PerDesign::try_from_fn(|d| {
        let mut all = ThresholdCalibration::new();
        let mut single = ThresholdCalibration::new();
        for (&(_, c), per_design) in jobs.iter().zip(&summaries) {
            all.add_summary(per_design[d].clone())?;
            if c == 0 {
                single.add_summary(per_design[d].clone())?;
            }
        }
        PerRule::try_from_fn(|rule| {
            rule_thresholds(scn, rule, &all, &single, turbine::N_OUTPUTS)
                .with_context(|| format!("{} thresholds of the {} design", rule.name(), d.name()))
        })
    })?;
    let per_design = PerDesign::from_fn(|d| summaries.iter().map(|s| s[d].clone()).collect());
    Ok((thresholds, per_design, kept))
}

/// The thresholds of `rule` over `n_components` residuals: the Monte Carlo quantile and `k σ` from
/// `all` the calibration records, the paper's single-record maximum from `single` (the first
/// calibration seed of every load).
///
/// # Errors
/// Too few records for the rule, or non-finite summaries.
pub fn rule_thresholds(
    scn: &Scenario,
    rule: ThresholdChoice,
    all: &ThresholdCalibration,
    single: &ThresholdCalibration,
    n_components: usize,
) -> anyhow::Result<Thresholds> {
    let thr = &scn.thresholds;
    let (fdd_rule, source) = match rule {
        ThresholdChoice::MonteCarlo => (
            FddRule::MonteCarlo {
                p_fa: thr.false_alarm_probability,
                kappa: thr.kappa,
                min_records: minimum_records(thr.false_alarm_probability, n_components)?,
            },
            all,
        ),
        ThresholdChoice::Paper => (FddRule::SingleRecordMax { kappa: thr.kappa }, single),
        ThresholdChoice::Sigma => (FddRule::KSigma { k: thr.sigma_k }, all),
    };
    Ok(source.thresholds(&fdd_rule)?)
}

/// The measured false alarms on separate fault-free seeds of the test trajectories.
fn false_alarms(
    bench: &Bench<'_>,
    scn: &Scenario,
    thresholds: &PerDesign<PerRule<Thresholds>>,
    progress: &dyn Progress,
) -> anyhow::Result<PerDesign<PerRule<FalseAlarms>>> {
    let window = window(bench);
    let n_loads = scn.test.loads_pct.len();
    let jobs: Vec<(usize, usize)> = (0..n_loads)
        .flat_map(|l| (0..scn.test.false_alarm_seeds).map(move |f| (l, f)))
        .collect();
    let detectors: PerDesign<PerRule<Detector>> = PerDesign::try_from_fn(|d| {
        PerRule::try_from_fn(|rule| {
            Detector::new(
                thresholds[d].get(rule).clone(),
                scn.thresholds.consecutive_samples,
            )
            .map_err(anyhow::Error::from)
        })
    })?;
    let ticker = progress.stage("false alarms (fault-free seeds)", jobs.len() as u64);
    // Per run, design and rule: the number of alarm samples in the window.
    let counts: Vec<PerDesign<PerRule<usize>>> = jobs
        .par_iter()
        .map(|&(l, f)| {
            let residuals = bench.fault_free(
                l,
                Realisation::Test,
                Stream::FalseAlarmNoise,
                &[l as u64, f as u64],
            )?;
            ticker.tick();
            PerDesign::try_from_fn(|d| {
                PerRule::try_from_fn(|rule| -> anyhow::Result<usize> {
                    Ok(detectors[d]
                        .get(rule)
                        .alarms(&residuals[d], window)?
                        .n_alarm_samples())
                })
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    drop(ticker);
    Ok(PerDesign::from_fn(|d| {
        PerRule::from_fn(|rule| {
            let alarmed_runs = counts.iter().filter(|run| *run[d].get(rule) > 0).count();
            let alarm_samples: usize = counts.iter().map(|run| *run[d].get(rule)).sum();
            FalseAlarms {
                fraction: alarmed_runs as f64 / counts.len().max(1) as f64,
                alarmed_runs,
                runs: counts.len(),
                alarm_sample_rate: alarm_samples as f64 / (counts.len() * window.len).max(1) as f64,
            }
        })
    }))
}
