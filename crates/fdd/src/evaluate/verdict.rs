//! The verdict of a faulty run (method.md §5, decision 8).
//!
//! Given the first inspected sample `T0` (after the observer transient), the fault onset `t_f`
//! and the horizon `T_h` (samples), a run is **detected** iff an alarm occurs in
//! `[t_f, t_f + T_h]` (both ends included, cut at the end of the record) and none in `[T0, t_f)`;
//! the detection delay is the first alarm sample `≥ t_f` minus `t_f`. An alarm before the onset
//! makes the run a miss of its own kind ([`Outcome::PreOnsetAlarm`]); a run the caller could not
//! complete (e.g. the plant diverged) is recorded as [`Outcome::Failed`] so that a sweep can count
//! it instead of stopping.

use nalgebra::DMatrix;

use super::{AlarmSeries, Detector, EvalError, Window};

/// The inspected part of a run, in samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunWindow {
    /// First inspected sample `T0`.
    pub inspect_start_idx: usize,
    /// Fault onset sample `t_f` (`T0 ≤ t_f`).
    pub onset_idx: usize,
    /// Detection horizon `T_h`: alarms up to sample `t_f + T_h` count.
    pub horizon_samples: usize,
}

/// What happened in one run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// First alarm at `t_f + delay_samples`, none before the onset.
    Detected {
        /// Detection delay in samples.
        delay_samples: usize,
    },
    /// No alarm in the inspected span.
    Missed {
        /// Samples inspected from the onset on (`T_h + 1`, or fewer if the record ended first).
        inspected_samples: usize,
    },
    /// An alarm before the onset (a miss).
    PreOnsetAlarm {
        /// The first alarm sample (`< t_f`).
        alarm_idx: usize,
    },
    /// The run failed numerically and has no residual to judge.
    Failed {
        /// Sample at which it failed, if known.
        sample_idx: Option<usize>,
    },
}

impl Outcome {
    /// Whether the run counts as detected.
    #[must_use]
    pub fn is_detected(&self) -> bool {
        matches!(self, Self::Detected { .. })
    }
}

impl RunWindow {
    /// The inspected span `[T0, min(N, t_f + T_h + 1))` of a record of `n_samples` samples.
    /// Errors unless `T0 ≤ t_f < N`.
    pub(crate) fn span(&self, n_samples: usize) -> Result<Window, EvalError> {
        if self.inspect_start_idx > self.onset_idx || self.onset_idx >= n_samples {
            return Err(EvalError::OnsetOutOfRange {
                inspect_start_idx: self.inspect_start_idx,
                onset_idx: self.onset_idx,
                n_samples,
            });
        }
        let end = self
            .onset_idx
            .saturating_add(self.horizon_samples)
            .saturating_add(1)
            .min(n_samples);
        Ok(Window::new(
            self.inspect_start_idx,
            end - self.inspect_start_idx,
        ))
    }

    /// The outcome given the first alarm (if any) of the inspected span ending at `end_idx`.
    pub(crate) fn outcome(&self, first_alarm: Option<usize>, end_idx: usize) -> Outcome {
        match first_alarm {
            Some(alarm_idx) if alarm_idx < self.onset_idx => Outcome::PreOnsetAlarm { alarm_idx },
            Some(alarm_idx) => Outcome::Detected {
                delay_samples: alarm_idx - self.onset_idx,
            },
            None => Outcome::Missed {
                inspected_samples: end_idx - self.onset_idx,
            },
        }
    }
}

/// The verdict from an alarm series, which must cover the inspected span `[T0, ...]` of the run
/// (samples after the horizon are ignored; a series ending before it counts as a record that
/// ended early).
pub fn verdict_from_alarms(series: &AlarmSeries, run: &RunWindow) -> Result<Outcome, EvalError> {
    let series_end = series.start_idx() + series.len();
    if series.start_idx() > run.inspect_start_idx || series.is_empty() {
        return Err(EvalError::WindowOutOfRange {
            start_idx: run.inspect_start_idx,
            len: run.onset_idx.saturating_sub(run.inspect_start_idx) + 1,
            n_samples: series_end,
        });
    }
    let span = run.span(series_end)?;
    let first = series
        .first_alarm_from(span.start_idx)
        .filter(|t| *t < span.end_idx());
    Ok(run.outcome(first, span.end_idx()))
}

impl Detector {
    /// The verdict of a faulty run's residuals (`N x m`): scans `[T0, t_f + T_h]` and stops at the
    /// first alarm. Errors on shape, window or non-finite residual problems.
    pub fn verdict(&self, residuals: &DMatrix<f64>, run: &RunWindow) -> Result<Outcome, EvalError> {
        let span = run.span(residuals.nrows())?;
        self.check(residuals, span)?;
        let first = self.first_alarm_of(span, |t, i| residuals[(t, i)])?;
        Ok(run.outcome(first, span.end_idx()))
    }
}
