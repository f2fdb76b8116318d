//! Residual evaluation (method.md §5, decisions 7-8; issue 15): detectors, their Monte Carlo
//! calibration, alarms, the verdict of a run, per-run reductions for detection statistics, the
//! minimal detectable fault search and the superposition fast path for additive faults.
//!
//! Residuals are `N x p` matrices, one column per residual component, in whatever units the caller
//! uses (decision 6 reports them in % of the signal mean). Four detectors, one file each, all
//! [`Detect`] recursions (sample in, statistic and alarm out; `online.rs`) with batch forms that
//! agree with the online form bit for bit:
//! - `threshold.rs`: the per-component band [`Detector`] of the paper (the baseline), set by a
//!   [`ThresholdRule`] over a [`ThresholdCalibration`] (Monte Carlo by default, the paper's
//!   single-record rule and `k σ` as options);
//! - `chi2.rs`: [`Chi2Detector`], the squared Mahalanobis norm, optionally over a moving window;
//! - `cusum.rs`: [`CusumDetector`], two-sided per component or one-sided on the chi-square;
//! - `glr.rs`: [`GlrDetector`], the window-limited GLR for a step of unknown size and onset.
//!
//! The flow:
//! 1. fault-free calibration records enter through their [`RecordSummary`] (which the caller may
//!    compute in parallel); the statistical detectors whiten with the [`Reference`] (`μ`, `Σ`)
//!    pooled from them;
//! 2. every detector is calibrated to the same false-alarm probability per inspected window by
//!    the quantile of per-record maxima (`calibrate.rs`, [`MonteCarloRule`]); [`AnyDetector`]
//!    and [`DetectorConfig`] (`detector.rs`) run the protocol uniformly over [`DetectorKind::ALL`];
//! 3. alarm series, alarm events and false-alarm tallies (`alarms.rs`), the [`Outcome`] of a
//!    faulty run for a [`RunWindow`] (`verdict.rs`), and one-pass [`RunReduction`]s with the
//!    superposition fast path [`Superposed`] (`reduce.rs`);
//! 4. [`minimal_detectable_fault`] searches the smallest fault size detected in at least 95 % of
//!    the seeds, driven by a caller-supplied function that runs one (size, seed) experiment.

mod alarms;
mod calibrate;
mod chi2;
mod cusum;
mod detector;
mod error;
mod glr;
mod mdf;
mod online;
mod reduce;
mod reference;
mod summary;
mod superposition;
mod threshold;
mod thresholds;
mod verdict;
mod window_sums;

use nalgebra::DMatrix;

pub use alarms::{AlarmEvent, AlarmSeries, FalseAlarmTally};
pub use calibrate::{MonteCarloRule, ScalarThreshold, minimum_records};
pub use chi2::{Chi2Config, Chi2Detector, Chi2State};
pub use cusum::{CusumConfig, CusumDetector, CusumInput, CusumState};
pub use detector::{AnyDetector, AnyState, DetectorConfig, DetectorKind, ThresholdConfig};
pub use error::EvalError;
pub use glr::{GlrConfig, GlrDetector, GlrState, StepEstimate};
pub use mdf::{MdfAnswer, MdfConfig, MdfReport, SizeStats, minimal_detectable_fault, scan_sizes};
pub use online::{Detect, Online, Step};
pub use reduce::{RunMaxima, RunReduction, Superposed};
pub use reference::Reference;
pub use summary::RecordSummary;
pub use superposition::{superpose, unit_response};
pub use threshold::{Detector, ThresholdState};
pub use thresholds::{ThresholdCalibration, ThresholdRule, Thresholds};
pub use verdict::{Outcome, RunWindow, verdict_from_alarms};

/// A span of samples `[start_idx, start_idx + len)` of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    /// First sample.
    pub start_idx: usize,
    /// Number of samples (at least 1).
    pub len: usize,
}

impl Window {
    /// The window `[start_idx, start_idx + len)`.
    #[must_use]
    pub fn new(start_idx: usize, len: usize) -> Self {
        Self { start_idx, len }
    }

    /// The whole record of `n_samples` samples.
    #[must_use]
    pub fn whole(n_samples: usize) -> Self {
        Self {
            start_idx: 0,
            len: n_samples,
        }
    }

    /// One past the last sample.
    #[must_use]
    pub fn end_idx(&self) -> usize {
        self.start_idx.saturating_add(self.len)
    }

    /// Errors unless the window is non-empty and fits in a record of `n_samples` samples.
    pub(crate) fn check(&self, n_samples: usize) -> Result<(), EvalError> {
        if self.len == 0
            || self
                .start_idx
                .checked_add(self.len)
                .is_none_or(|end| end > n_samples)
        {
            return Err(EvalError::WindowOutOfRange {
                start_idx: self.start_idx,
                len: self.len,
                n_samples,
            });
        }
        Ok(())
    }
}

/// Errors on an empty record or one whose width differs from `expected_components`.
pub(crate) fn check_shape(
    residuals: &DMatrix<f64>,
    expected_components: Option<usize>,
) -> Result<(), EvalError> {
    let (n_samples, n_components) = residuals.shape();
    if n_samples == 0 || n_components == 0 {
        return Err(EvalError::EmptyResiduals {
            n_samples,
            n_components,
        });
    }
    if let Some(expected) = expected_components
        && n_components != expected
    {
        return Err(EvalError::WidthMismatch {
            expected,
            found: n_components,
        });
    }
    Ok(())
}

/// The first non-finite value of a window, scanning sample by sample.
pub(crate) fn check_finite(residuals: &DMatrix<f64>, window: Window) -> Result<(), EvalError> {
    for sample_idx in window.start_idx..window.end_idx() {
        for component_idx in 0..residuals.ncols() {
            if !residuals[(sample_idx, component_idx)].is_finite() {
                return Err(EvalError::NonFinite {
                    component_idx,
                    sample_idx,
                });
            }
        }
    }
    Ok(())
}
