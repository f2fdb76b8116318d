//! Protocol step 4: thresholds by Monte Carlo calibration (decision 7), by the paper's single-record
//! rule and by `k σ`, and the false-alarm fractions each rule gives on separate fault-free seeds.

use anyhow::Context as _;
use fdd::evaluate::{
    Detector, RecordSummary, ThresholdCalibration, ThresholdRule as FddRule, Thresholds, Window,
    minimum_records,
};
use rayon::prelude::*;

use super::Progress;
use super::bench::Bench;
use super::records::Realisation;
use crate::design::PerDesign;
use crate::results::{FalseAlarms, PerRule};
use crate::scenario::{Scenario, ThresholdChoice};
use crate::seeds::Stream;

/// Thresholds and false alarms of every design under every rule.
#[derive(Debug, Clone)]
pub struct Calibrated {
    /// Thresholds.
    pub thresholds: PerDesign<PerRule<Thresholds>>,
    /// Measured false alarms.
    pub false_alarms: PerDesign<PerRule<FalseAlarms>>,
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
    let thresholds = thresholds(bench, scn, progress)?;
    let false_alarms = false_alarms(bench, scn, &thresholds, progress)?;
    Ok(Calibrated {
        thresholds,
        false_alarms,
    })
}

/// The inspected window of every calibration and false-alarm record: T0 to the end.
fn window(bench: &Bench<'_>) -> Window {
    let layout = bench.layout();
    Window::new(layout.t0_idx, layout.n_samples - layout.t0_idx)
}

fn thresholds(
    bench: &Bench<'_>,
    scn: &Scenario,
    progress: &dyn Progress,
) -> anyhow::Result<PerDesign<PerRule<Thresholds>>> {
    let window = window(bench);
    let n_loads = scn.test.loads_pct.len();
    let n_realisations = scn.calibration.excitation_realisations;
    let jobs: Vec<(usize, usize)> = (0..n_loads)
        .flat_map(|l| (0..scn.calibration.seeds).map(move |c| (l, c)))
        .collect();
    let ticker = progress.stage("calibration (fault-free seeds)", jobs.len() as u64);
    let summaries: Vec<PerDesign<RecordSummary>> = jobs
        .par_iter()
        .map(|&(l, c)| {
            let residuals = bench.fault_free(
                l,
                Realisation::Calibration(c % n_realisations),
                Stream::CalNoise,
                &[l as u64, c as u64],
            )?;
            ticker.tick();
            PerDesign::try_from_fn(|d| {
                RecordSummary::new(&residuals[d], window).context("calibration summary")
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    drop(ticker);
    let thr = &scn.thresholds;
    let monte_carlo = FddRule::MonteCarlo {
        p_fa: thr.false_alarm_probability,
        kappa: thr.kappa,
        min_records: minimum_records(thr.false_alarm_probability, turbine::N_OUTPUTS)?,
    };
    PerDesign::try_from_fn(|d| {
        let mut all = ThresholdCalibration::new();
        let mut single = ThresholdCalibration::new();
        for (&(_, c), per_design) in jobs.iter().zip(&summaries) {
            all.add_summary(per_design[d].clone())?;
            if c == 0 {
                single.add_summary(per_design[d].clone())?;
            }
        }
        PerRule::try_from_fn(|rule| {
            let (fdd_rule, source) = match rule {
                ThresholdChoice::MonteCarlo => (monte_carlo, &all),
                ThresholdChoice::Paper => (FddRule::SingleRecordMax { kappa: thr.kappa }, &single),
                ThresholdChoice::Sigma => (FddRule::KSigma { k: thr.sigma_k }, &all),
            };
            source
                .thresholds(&fdd_rule)
                .with_context(|| format!("{} thresholds of the {} design", rule.name(), d.name()))
        })
    })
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
