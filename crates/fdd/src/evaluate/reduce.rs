//! Cheap per-run reductions for detection statistics (decision 8; the issue-15 statistics): one
//! pass over the inspected span `[T0, t_f + T_h]` of a run gives the maximum of the statistic
//! before the onset and within the horizon, from which the outcome at *any* threshold follows
//! (a run is detected at `h` iff `max_pre ≤ h < max_horizon`), so a ROC curve needs one pass per
//! run, and the outcome at the calibrated threshold, with its first-alarm delay.
//!
//! [`Superposed`] is the fast path of the minimal detectable fault search for residuals
//! `r(f) = base + f · unit` (superposition, decision 8): the records are checked once, and when
//! the unit response is zero before the onset (a causal response to a fault that starts at
//! `t_f`) the pre-onset part is run once and its state reused for every size `f`. The values fed
//! to the detector are `base + f · unit` computed sample by sample, as `superpose` would form
//! them, so verdicts and statistics equal those of the explicit residual.

use nalgebra::DMatrix;

use super::online::{
    MatrixSource, Source, calibrated, check_record, column_part, feed, first_crossing,
};
use super::superposition::check_size;
use super::{Detect, EvalError, Outcome, RunWindow, Window, check_finite};

/// Maxima of the statistic over the two parts of a run's inspected span.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunMaxima {
    /// `max s(t)` over `[T0, t_f)` (`-∞` when `T0 = t_f`).
    pub pre_onset: f64,
    /// `max s(t)` over `[t_f, min(N, t_f + T_h + 1))`.
    pub horizon: f64,
}

/// What one pass over a run gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunReduction {
    /// Maxima before the onset and within the horizon.
    pub maxima: RunMaxima,
    /// The outcome at the detector's threshold (delay included).
    pub outcome: Outcome,
}

impl RunMaxima {
    /// Whether the run alarms before the onset at threshold `h`.
    #[must_use]
    pub fn pre_onset_alarm_at(&self, h: f64) -> bool {
        self.pre_onset > h
    }

    /// Whether the run is detected at threshold `h`: no alarm before the onset and one within
    /// the horizon.
    #[must_use]
    pub fn detected_at(&self, h: f64) -> bool {
        self.pre_onset <= h && self.horizon > h
    }
}

/// The superposition fast path for one detector, one fault-free residual and one unit response.
#[derive(Debug, Clone)]
pub struct Superposed<'a, D: Detect + ?Sized> {
    detector: &'a D,
    base: &'a DMatrix<f64>,
    unit: &'a DMatrix<f64>,
    run: RunWindow,
    span: Window,
    threshold: f64,
    onset: Option<OnsetCache<D::State>>,
}

/// The part of a run before the onset, when it does not depend on the size.
#[derive(Debug, Clone)]
struct OnsetCache<S> {
    /// State after sample `t_f - 1`.
    state: S,
    /// `max s` over `[T0, t_f)`.
    pre_onset_max: f64,
    /// First alarm before the onset.
    first_alarm: Option<usize>,
}

impl<'a, D: Detect + ?Sized> Superposed<'a, D> {
    /// Checks the records (same shape, the detector's width, finite over the span) and caches the
    /// pre-onset part when the unit response is exactly zero there.
    pub(crate) fn new(
        detector: &'a D,
        base: &'a DMatrix<f64>,
        unit: &'a DMatrix<f64>,
        run: &RunWindow,
    ) -> Result<Self, EvalError> {
        let mut res = Self::without_cache(detector, base, unit, run)?;
        check_finite(base, res.span)?;
        check_finite(unit, res.span)?;
        let pre = Window::new(res.span.start_idx, run.onset_idx - res.span.start_idx);
        let unit_zero_before_onset =
            (pre.start_idx..pre.end_idx()).all(|t| (0..unit.ncols()).all(|i| unit[(t, i)] == 0.0));
        if unit_zero_before_onset {
            let mut state = detector.start();
            let mut pre_onset_max = f64::NEG_INFINITY;
            let mut first_alarm = None;
            if pre.len > 0 {
                let h = res.threshold;
                feed(detector, &mut state, pre, &MatrixSource(base), |t, s| {
                    pre_onset_max = pre_onset_max.max(s);
                    if s > h && first_alarm.is_none() {
                        first_alarm = Some(t);
                    }
                    true
                })?;
            }
            res.onset = Some(OnsetCache {
                state,
                pre_onset_max,
                first_alarm,
            });
        }
        Ok(res)
    }

    /// Shape checks only (the per-call form of `verdict_superposed`).
    pub(crate) fn without_cache(
        detector: &'a D,
        base: &'a DMatrix<f64>,
        unit: &'a DMatrix<f64>,
        run: &RunWindow,
    ) -> Result<Self, EvalError> {
        let threshold = calibrated(detector)?;
        let span = run.span(base.nrows())?;
        check_record(detector, base, span)?;
        check_record(detector, unit, span)?;
        if unit.nrows() != base.nrows() {
            return Err(EvalError::LengthMismatch {
                expected: base.nrows(),
                found: unit.nrows(),
            });
        }
        Ok(Self {
            detector,
            base,
            unit,
            run: *run,
            span,
            threshold,
            onset: None,
        })
    }

    /// Whether the pre-onset part is cached (the unit response is zero before the onset).
    #[must_use]
    pub fn reuses_pre_onset(&self) -> bool {
        self.onset.is_some()
    }

    /// The verdict at fault size `size` (stops at the first alarm). Errors on a non-finite size or
    /// a non-finite superposed value.
    pub fn verdict(&self, size: f64) -> Result<Outcome, EvalError> {
        check_size(size)?;
        let source = SuperposedSource {
            base: self.base,
            unit: self.unit,
            size,
        };
        let first = match &self.onset {
            Some(cache) if cache.first_alarm.is_some() => cache.first_alarm,
            Some(cache) => {
                let mut state = cache.state.clone();
                first_crossing(
                    self.detector,
                    &mut state,
                    self.post_onset(),
                    self.threshold,
                    &source,
                )?
            }
            None => {
                let mut state = self.detector.start();
                first_crossing(
                    self.detector,
                    &mut state,
                    self.span,
                    self.threshold,
                    &source,
                )?
            }
        };
        Ok(self.run.outcome(first, self.span.end_idx()))
    }

    /// The run reduction at fault size `size`.
    pub fn reduce(&self, size: f64) -> Result<RunReduction, EvalError> {
        check_size(size)?;
        let source = SuperposedSource {
            base: self.base,
            unit: self.unit,
            size,
        };
        match &self.onset {
            Some(cache) => {
                let mut state = cache.state.clone();
                let (horizon, first_post) = scan_part(
                    self.detector,
                    &mut state,
                    self.post_onset(),
                    self.threshold,
                    &source,
                )?;
                let first = cache.first_alarm.or(first_post);
                Ok(RunReduction {
                    maxima: RunMaxima {
                        pre_onset: cache.pre_onset_max,
                        horizon,
                    },
                    outcome: self.run.outcome(first, self.span.end_idx()),
                })
            }
            None => {
                let mut state = self.detector.start();
                reduce_span(
                    self.detector,
                    &mut state,
                    &self.run,
                    self.span,
                    self.threshold,
                    &source,
                )
            }
        }
    }

    /// `[t_f, end)` of the span.
    fn post_onset(&self) -> Window {
        Window::new(self.run.onset_idx, self.span.end_idx() - self.run.onset_idx)
    }
}

/// `base + size · unit`, each value formed as [`super::superpose`] forms it.
struct SuperposedSource<'a> {
    base: &'a DMatrix<f64>,
    unit: &'a DMatrix<f64>,
    size: f64,
}

impl Source for SuperposedSource<'_> {
    #[inline]
    fn fill(&self, t0: usize, n: usize, block: &mut [f64]) {
        let p = self.base.ncols();
        for i in 0..p {
            let base = column_part(self.base, i, t0, n);
            let unit = column_part(self.unit, i, t0, n);
            for ((row, b), u) in block.chunks_exact_mut(p).zip(base).zip(unit) {
                if let Some(slot) = row.get_mut(i) {
                    *slot = b + self.size * u;
                }
            }
        }
    }
}

/// One pass over `span` of a run from `state`: maxima before and after the onset and the outcome
/// at `h`.
pub(crate) fn reduce_span<D: Detect + ?Sized>(
    detector: &D,
    state: &mut D::State,
    run: &RunWindow,
    span: Window,
    h: f64,
    source: &impl Source,
) -> Result<RunReduction, EvalError> {
    let pre = Window::new(span.start_idx, run.onset_idx - span.start_idx);
    let post = Window::new(run.onset_idx, span.end_idx() - run.onset_idx);
    let (pre_onset, first_pre) = if pre.len > 0 {
        scan_part(detector, state, pre, h, source)?
    } else {
        (f64::NEG_INFINITY, None)
    };
    let (horizon, first_post) = scan_part(detector, state, post, h, source)?;
    Ok(RunReduction {
        maxima: RunMaxima { pre_onset, horizon },
        outcome: run.outcome(first_pre.or(first_post), span.end_idx()),
    })
}

/// Maximum and first crossing of `h` over a window (not stopping).
fn scan_part<D: Detect + ?Sized>(
    detector: &D,
    state: &mut D::State,
    window: Window,
    h: f64,
    source: &impl Source,
) -> Result<(f64, Option<usize>), EvalError> {
    let mut max = f64::NEG_INFINITY;
    let mut first = None;
    feed(detector, state, window, source, |t, s| {
        max = max.max(s);
        if s > h && first.is_none() {
            first = Some(t);
        }
        true
    })?;
    Ok((max, first))
}
