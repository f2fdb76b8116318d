//! The detectors of the study, each calibrated to the same per-window false-alarm target by the
//! Monte Carlo calibration of decision 7 on the same fault-free calibration records as the
//! thresholds of step 4.
//!
//! The bands (`paper`, `threshold`) take the thresholds of step 4 (the paper's single-record rule
//! and the scenario's rule). The statistical detectors (`chi2`, `cusum`, `cusum_chi2`, `glr`)
//! whiten with the reference pooled from the calibration summaries of step 4, then one pass over
//! the calibration records gives the per-record maximum of each statistic over the inspected
//! window, and `h = (1 + κ) ×` their quantile at level `1 - P_fa` (`fdd::evaluate::MonteCarloRule`).
//! The same pass records the maxima of the bands' statistics: the calibration distribution that
//! the ROC curves sweep.

use anyhow::Context as _;
use fdd::evaluate::{
    AnyDetector, Chi2Config, CusumConfig, CusumInput, Detect, Detector, DetectorConfig, GlrConfig,
    MonteCarloRule,
};
use rayon::prelude::*;

use super::super::Progress;
use super::super::bench::Bench;
use super::super::calibrate::{self, Calibrated};
use crate::design::{Design, PerDesign};
use crate::scenario::{DetectionStudy, DetectorChoice, Scenario, ThresholdChoice};

/// The calibrated detectors of every design, in the study's order, with their calibration maxima.
pub struct Detectors {
    /// The detectors' choices, in report order.
    pub choices: Vec<DetectorChoice>,
    /// Per design: one calibrated detector per choice.
    pub per_design: PerDesign<Vec<AnyDetector>>,
    /// Per design and choice: `max s(t)` over the inspected window of every calibration record,
    /// sorted increasing.
    pub maxima: PerDesign<Vec<Vec<f64>>>,
}

impl Detectors {
    /// The index of `choice`, if studied.
    #[must_use]
    pub fn index(&self, choice: DetectorChoice) -> Option<usize> {
        self.choices.iter().position(|c| *c == choice)
    }
}

/// The fdd settings of a statistical detector (`None` for the bands).
#[must_use]
pub fn config(study: &DetectionStudy, choice: DetectorChoice) -> Option<DetectorConfig> {
    match choice {
        DetectorChoice::Paper | DetectorChoice::Threshold => None,
        DetectorChoice::Chi2 => Some(DetectorConfig::Chi2(Chi2Config {
            window_len: study.chi2_window_samples,
        })),
        DetectorChoice::Cusum => Some(DetectorConfig::Cusum(CusumConfig::for_shift(
            CusumInput::Components,
            study.cusum_shift_sigma,
        ))),
        DetectorChoice::CusumChi2 => Some(DetectorConfig::Cusum(CusumConfig::for_shift(
            CusumInput::ChiSquare,
            study.cusum_shift_sigma,
        ))),
        DetectorChoice::Glr => Some(DetectorConfig::Glr(GlrConfig {
            window_len: study.glr_window_samples,
            lag_ratio: study.glr_lag_ratio,
        })),
    }
}

/// The Monte Carlo rule of the scalar statistics: the scenario's `P_fa` and `κ`.
#[must_use]
pub fn rule(scn: &Scenario) -> MonteCarloRule {
    MonteCarloRule {
        p_fa: scn.thresholds.false_alarm_probability,
        kappa: scn.thresholds.kappa,
        min_records: 1,
    }
}

/// Builds and calibrates every detector of `study` for every design.
pub fn calibrate(
    bench: &Bench<'_>,
    scn: &Scenario,
    study: &DetectionStudy,
    calibrated: &Calibrated,
    progress: &dyn Progress,
) -> anyhow::Result<Detectors> {
    let choices = study.detectors.clone();
    let uncalibrated: PerDesign<Vec<AnyDetector>> = PerDesign::try_from_fn(|d| {
        choices
            .iter()
            .map(|&choice| build(scn, study, calibrated, d, choice))
            .collect::<anyhow::Result<Vec<_>>>()
    })?;
    let window = calibrate::window(bench);
    let jobs = calibrate::calibration_jobs(scn);
    let ticker = progress.stage("detection: calibration maxima", jobs.len() as u64);
    let per_record: Vec<PerDesign<Vec<f64>>> = jobs
        .par_iter()
        .map(|&job| {
            let residuals = calibrate::calibration_record(bench, scn, job)?;
            ticker.tick();
            PerDesign::try_from_fn(|d| {
                uncalibrated[d]
                    .iter()
                    .map(|det| {
                        det.max_statistic(&residuals[d], window)
                            .context("calibration maximum")
                    })
                    .collect::<anyhow::Result<Vec<_>>>()
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    drop(ticker);
    let maxima: PerDesign<Vec<Vec<f64>>> = PerDesign::from_fn(|d| {
        (0..choices.len())
            .map(|k| {
                let mut m: Vec<f64> = per_record
                    .iter()
                    .map(|rec| rec[d].get(k).copied().unwrap_or(f64::NAN))
                    .collect();
                m.sort_by(f64::total_cmp);
                m
            })
            .collect()
    });
    let mc = rule(scn);
    let per_design = PerDesign::try_from_fn(|d| {
        uncalibrated[d]
            .iter()
            .zip(&maxima[d])
            .zip(&choices)
            .map(|((det, m), choice)| {
                if det.is_calibrated() {
                    Ok(det.clone())
                } else {
                    det.clone().calibrate(m, &mc).with_context(|| {
                        format!("calibrating {} for the {} design", choice.name(), d.name())
                    })
                }
            })
            .collect::<anyhow::Result<Vec<_>>>()
    })?;
    Ok(Detectors {
        choices,
        per_design,
        maxima,
    })
}

/// One detector of `design`, calibrated if a band, otherwise with its reference only.
fn build(
    scn: &Scenario,
    study: &DetectionStudy,
    calibrated: &Calibrated,
    design: Design,
    choice: DetectorChoice,
) -> anyhow::Result<AnyDetector> {
    let band = |rule: ThresholdChoice| -> anyhow::Result<AnyDetector> {
        Ok(AnyDetector::Threshold(Detector::new(
            calibrated.thresholds[design].get(rule).clone(),
            scn.thresholds.consecutive_samples,
        )?))
    };
    match config(study, choice) {
        None if choice == DetectorChoice::Paper => band(ThresholdChoice::Paper),
        None => band(scn.thresholds.rule),
        Some(config) => AnyDetector::from_summaries(&config, &calibrated.summaries[design])
            .with_context(|| {
                format!(
                    "the {} detector of the {} design",
                    choice.name(),
                    design.name()
                )
            }),
    }
}
