//! Residual evaluation (method.md §5, decisions 7-8): thresholds, alarms, the verdict of a run,
//! the minimal detectable fault search and the superposition fast path for additive sensor faults.
//!
//! Residuals are `N x p` matrices, one column per residual component, in whatever units the caller
//! uses (decision 6 reports them in % of the signal mean). The flow:
//! 1. [`Calibration`] collects fault-free calibration records one at a time (or their
//!    [`RecordSummary`], which the caller may compute in parallel) and turns them into
//!    [`Thresholds`] by a [`ThresholdRule`] (Monte Carlo by default, the paper's single-record
//!    rule and `k σ` as options);
//! 2. a [`Detector`] (thresholds plus the persistence `n_p`) gives alarm series, alarm events and
//!    false-alarm tallies, and the [`Outcome`] of a faulty run for a [`RunWindow`];
//! 3. [`minimal_detectable_fault`] searches the smallest fault size detected in at least 95 % of
//!    the seeds, driven by a caller-supplied function that runs one (size, seed) experiment.

mod alarms;
mod error;
mod mdf;
mod superposition;
mod thresholds;
mod verdict;

use nalgebra::DMatrix;

pub use alarms::{AlarmEvent, AlarmSeries, Detector, FalseAlarmTally};
pub use error::EvalError;
pub use mdf::{MdfAnswer, MdfConfig, MdfReport, SizeStats, minimal_detectable_fault, scan_sizes};
pub use superposition::{superpose, unit_response};
pub use thresholds::{Calibration, RecordSummary, ThresholdRule, Thresholds, minimum_records};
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
