//! The `glr` isolator of one design calibrated on fault-free residuals: one piece of code for the
//! simulated runs ([`super::setup`], calibration seeds with a pseudo-alarm at the onset sample)
//! and the measured-data mode (`measured::isolation`, disjoint windows of held-out data).
//!
//! The flow of `fdd::isolate` (its module docs): the model's fault signatures
//! ([`FaultResponse::from_generator`] over the `L + D` lags of the window and the onset lags, in
//! the caller's residual and fault units); the residual noise model (mean and covariance,
//! [`NoiseCalibration`]); the size estimator ([`SizeEstimator`]); then, on fault-free windows
//! opened by a pseudo-alarm, the margin `h` (the quantile `1 - α` of the largest gap between the
//! best and the second-best hypothesis, times `1 + κ`) and the variance inflation of the size
//! intervals ([`GlrCalibration`]).

use anyhow::Context as _;
use fdd::evaluate::Window;
use fdd::isolate::{
    EstimatorConfig, FaultResponse, Glr, GlrCalibration, MarginRule, NoiseCalibration, NoiseModel,
    SizeEstimator,
};
use fdd::observer::{FaultDirections, FaultSignal};
use fdd::{ResidualGenerator, StateSpace};
use nalgebra::DMatrix;
use rayon::prelude::*;

/// The model's fault signatures of `generator` over `n_taps` lags for the hypotheses `signals`
/// of `sys`, with residuals scaled by `residual_scale` (residual units per normalised unit, one
/// per component) and faults by `fault_scale` (normalised units per fault unit, one per
/// hypothesis).
///
/// # Errors
/// When a signal is not a direction of `sys`, or on a shape mismatch.
pub fn model_response(
    generator: &ResidualGenerator,
    sys: &StateSpace,
    signals: &[FaultSignal],
    n_taps: usize,
    residual_scale: &[f64],
    fault_scale: &[f64],
) -> anyhow::Result<FaultResponse> {
    let faults = FaultDirections::new(sys, signals).context("fault directions")?;
    Ok(FaultResponse::from_generator(generator, &faults, n_taps)
        .context("model fault signatures")?
        .scale_residuals(residual_scale)?
        .scale_faults(fault_scale)?)
}

/// The settings of a `glr` calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlrSettings {
    /// Window `L`, onset lags `D` and confidence of the size intervals.
    pub estimator: EstimatorConfig,
    /// Samples from the alarm before a fault can be named, `n_min`.
    pub min_samples: usize,
    /// The margin rule (`α`, `κ`).
    pub margin: MarginRule,
}

/// A calibrated `glr` isolator and its noise model.
#[derive(Debug, Clone)]
pub struct CalibratedGlr {
    /// Mean and covariance of the fault-free residuals.
    pub noise: NoiseModel,
    /// The isolator (estimator with the measured inflation, margin, `n_min`).
    pub glr: Glr,
    /// Fault-free windows the margin was calibrated on.
    pub n_windows: usize,
}

/// Calibrates `glr` for `response`: the noise model over `noise_windows` (record, span), then
/// the margin and the variance inflation over the pseudo-alarms `alarms` (record, alarm sample;
/// each needs `D` samples before and `L` from the alarm), both in the order given (the window
/// statistics are computed in parallel and added in that order, so the result does not depend
/// on the number of threads).
///
/// # Errors
/// On too few windows for the margin (`⌈0.5 / α⌉`), a degenerate noise covariance, a window
/// out of a record, or a shape mismatch.
pub fn calibrate_glr(
    response: &FaultResponse,
    noise_windows: &[(&DMatrix<f64>, Window)],
    alarms: &[(&DMatrix<f64>, usize)],
    settings: &GlrSettings,
) -> anyhow::Result<CalibratedGlr> {
    let mut noise_cal = NoiseCalibration::new(response.n_components())?;
    for &(record, window) in noise_windows {
        noise_cal.add_record(record, window)?;
    }
    let noise = noise_cal.noise_model().context("residual noise model")?;
    let estimator = SizeEstimator::new(response, noise.clone(), &settings.estimator)?;
    let min_samples = settings.min_samples;
    let stats = alarms
        .par_iter()
        .map(|&(record, alarm_idx)| {
            GlrCalibration::window_stats(&estimator, record, alarm_idx, min_samples)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut glr_cal = GlrCalibration::new(&estimator, min_samples)?;
    for window_stats in &stats {
        glr_cal.add_stats(window_stats)?;
    }
    let glr = glr_cal
        .glr(estimator, &settings.margin)
        .context("glr margin")?;
    Ok(CalibratedGlr {
        noise,
        glr,
        n_windows: stats.len(),
    })
}
