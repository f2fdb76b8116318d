//! The common form of every detector (method.md §5; Basseville and Nikiforov 1993, ch. 2): a
//! recursion that turns one residual sample `r(t)` (`p` values) and its state into a scalar
//! statistic `s(t) ≥ 0`, and an alarm `a(t) = [s(t) > h]` against a threshold `h`.
//!
//! [`Detect`] is that recursion; [`Online`] feeds it sample by sample (sample in, alarm out) and
//! the batch forms (the provided methods of [`Detect`]: statistics, alarm series, first alarm,
//! maxima, verdicts, run reductions, the superposition fast path) feed it the rows of an `N x p`
//! residual matrix through the same `update`, so that online and batch agree bit for bit. Every
//! function is pure and runs samples in record order. The recursion starts at the first sample of
//! the inspected window: samples before it never contribute.

use std::fmt::Debug;

use nalgebra::DMatrix;

use super::reduce::{self, RunReduction, Superposed};
use super::{AlarmSeries, EvalError, Outcome, RunWindow, Window, check_shape};

/// A residual detector: a statistic computed recursively, sample by sample, and its threshold.
pub trait Detect {
    /// What the recursion carries from one sample to the next.
    type State: Clone + Debug;

    /// Detector name (`threshold`, `chi2`, `cusum`, `cusum_chi2`, `glr`), fit for file names.
    fn name(&self) -> &'static str;

    /// Residual components `p` of a sample.
    fn n_components(&self) -> usize;

    /// The threshold `h`: `a(t) = [s(t) > h]`. `None` while the detector is not calibrated (its
    /// statistics can be computed, its alarms cannot).
    fn threshold(&self) -> Option<f64>;

    /// The state before the first sample.
    fn start(&self) -> Self::State;

    /// Feeds one sample (`p` finite values: the callers in this crate check width and finiteness)
    /// and returns `s(t)`.
    fn update(&self, state: &mut Self::State, sample: &[f64]) -> f64;

    /// The statistic `s(t)` over `window` of `residuals` (`N x p`).
    fn statistics(&self, residuals: &DMatrix<f64>, window: Window) -> Result<Vec<f64>, EvalError> {
        check_record(self, residuals, window)?;
        let mut out = Vec::with_capacity(window.len);
        let mut state = self.start();
        feed(
            self,
            &mut state,
            window,
            &MatrixSource(residuals),
            |_, s| {
                out.push(s);
                true
            },
        )?;
        Ok(out)
    }

    /// `max_t s(t)` over `window`: the per-record maximum of the Monte Carlo calibration
    /// (decision 7) and of the ROC sweeps.
    fn max_statistic(&self, residuals: &DMatrix<f64>, window: Window) -> Result<f64, EvalError> {
        check_record(self, residuals, window)?;
        let mut max = f64::NEG_INFINITY;
        let mut state = self.start();
        feed(
            self,
            &mut state,
            window,
            &MatrixSource(residuals),
            |_, s| {
                max = max.max(s);
                true
            },
        )?;
        Ok(max)
    }

    /// The alarm series `a(t)` over `window` (no restart after an alarm: an alarm event is a
    /// maximal run of `s > h`). Errors if the detector is not calibrated.
    fn alarms(&self, residuals: &DMatrix<f64>, window: Window) -> Result<AlarmSeries, EvalError> {
        let h = calibrated(self)?;
        check_record(self, residuals, window)?;
        let mut alarms = Vec::with_capacity(window.len);
        let mut state = self.start();
        feed(
            self,
            &mut state,
            window,
            &MatrixSource(residuals),
            |_, s| {
                alarms.push(s > h);
                true
            },
        )?;
        Ok(AlarmSeries::new(window.start_idx, alarms))
    }

    /// The alarm samples over `window` when the detector restarts from [`Detect::start`] after
    /// each alarm (the renewal convention of average run lengths: each index is one alarm, so
    /// their count over fault-free operation is a Poisson-like false-alarm count).
    fn renewal_alarms(
        &self,
        residuals: &DMatrix<f64>,
        window: Window,
    ) -> Result<Vec<usize>, EvalError> {
        let h = calibrated(self)?;
        check_record(self, residuals, window)?;
        let mut times = Vec::new();
        let mut state = self.start();
        let source = MatrixSource(residuals);
        let mut from = window.start_idx;
        while from < window.end_idx() {
            let mut alarm = None;
            feed(
                self,
                &mut state,
                Window::new(from, window.end_idx() - from),
                &source,
                |t, s| {
                    if s > h {
                        alarm = Some(t);
                    }
                    s <= h
                },
            )?;
            match alarm {
                Some(t) => {
                    times.push(t);
                    state = self.start();
                    from = t + 1;
                }
                None => break,
            }
        }
        Ok(times)
    }

    /// The first alarm sample in `window`, if any (stops there).
    fn first_alarm(
        &self,
        residuals: &DMatrix<f64>,
        window: Window,
    ) -> Result<Option<usize>, EvalError> {
        let h = calibrated(self)?;
        check_record(self, residuals, window)?;
        let mut state = self.start();
        first_crossing(self, &mut state, window, h, &MatrixSource(residuals))
    }

    /// The verdict of a faulty run (decision 8): scans `[T0, t_f + T_h]` and stops at the first
    /// alarm.
    fn verdict(&self, residuals: &DMatrix<f64>, run: &RunWindow) -> Result<Outcome, EvalError> {
        let h = calibrated(self)?;
        let span = run.span(residuals.nrows())?;
        check_record(self, residuals, span)?;
        let mut state = self.start();
        let first = first_crossing(self, &mut state, span, h, &MatrixSource(residuals))?;
        Ok(run.outcome(first, span.end_idx()))
    }

    /// One pass over the inspected span of a run: the maxima of `s` before the onset and within
    /// the horizon (the outcome at any threshold, for ROC curves) and the outcome at the
    /// calibrated threshold (with the first-alarm delay).
    fn reduce_run(
        &self,
        residuals: &DMatrix<f64>,
        run: &RunWindow,
    ) -> Result<RunReduction, EvalError> {
        let h = calibrated(self)?;
        let span = run.span(residuals.nrows())?;
        check_record(self, residuals, span)?;
        let mut state = self.start();
        reduce::reduce_span(self, &mut state, run, span, h, &MatrixSource(residuals))
    }

    /// The verdict of `fault_free + size · unit_response` (both `N x p`) without forming it:
    /// bit-identical to [`Detect::verdict`] of the explicit sum (see `superposition.rs`).
    fn verdict_superposed(
        &self,
        fault_free: &DMatrix<f64>,
        unit_response: &DMatrix<f64>,
        size: f64,
        run: &RunWindow,
    ) -> Result<Outcome, EvalError> {
        Superposed::without_cache(self, fault_free, unit_response, run)?.verdict(size)
    }

    /// The run reduction of `fault_free + size · unit_response` without forming it.
    fn reduce_run_superposed(
        &self,
        fault_free: &DMatrix<f64>,
        unit_response: &DMatrix<f64>,
        size: f64,
        run: &RunWindow,
    ) -> Result<RunReduction, EvalError> {
        Superposed::without_cache(self, fault_free, unit_response, run)?.reduce(size)
    }

    /// The fast path of the minimal detectable fault search for one (seed, fault) pair: checks
    /// the records once and, when the unit response is zero before the onset (a causal response
    /// to a fault starting at `t_f`), runs the pre-onset part once and reuses its state for every
    /// size. Its verdicts equal those of [`Detect::verdict_superposed`].
    fn superposed<'a>(
        &'a self,
        fault_free: &'a DMatrix<f64>,
        unit_response: &'a DMatrix<f64>,
        run: &RunWindow,
    ) -> Result<Superposed<'a, Self>, EvalError>
    where
        Self: Sized,
    {
        Superposed::new(self, fault_free, unit_response, run)
    }
}

/// One step of an online detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The statistic `s(t)`.
    pub statistic: f64,
    /// `s(t) > h` (always `false` while the detector is not calibrated).
    pub alarm: bool,
}

/// A detector fed one sample at a time (the online form).
#[derive(Debug, Clone)]
pub struct Online<'a, D: Detect + ?Sized> {
    detector: &'a D,
    state: D::State,
    n_samples: usize,
}

impl<'a, D: Detect + ?Sized> Online<'a, D> {
    /// A fresh online detector.
    pub fn new(detector: &'a D) -> Self {
        Self {
            detector,
            state: detector.start(),
            n_samples: 0,
        }
    }

    /// Feeds one sample (`p` values). Errors on a wrong width or a non-finite value (naming the
    /// component and the index of the sample in the stream); the state is then unchanged.
    pub fn push(&mut self, sample: &[f64]) -> Result<Step, EvalError> {
        if sample.len() != self.detector.n_components() {
            return Err(EvalError::WidthMismatch {
                expected: self.detector.n_components(),
                found: sample.len(),
            });
        }
        if let Some(component_idx) = sample.iter().position(|v| !v.is_finite()) {
            return Err(EvalError::NonFinite {
                component_idx,
                sample_idx: self.n_samples,
            });
        }
        let statistic = self.detector.update(&mut self.state, sample);
        self.n_samples += 1;
        Ok(Step {
            statistic,
            alarm: self.detector.threshold().is_some_and(|h| statistic > h),
        })
    }

    /// Restarts from [`Detect::start`] (after an acknowledged alarm, say).
    pub fn reset(&mut self) {
        self.state = self.detector.start();
        self.n_samples = 0;
    }

    /// Samples fed since the start or the last reset.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// The detector.
    #[must_use]
    pub fn detector(&self) -> &'a D {
        self.detector
    }

    /// The current state.
    #[must_use]
    pub fn state(&self) -> &D::State {
        &self.state
    }
}

/// The threshold, or an error naming the detector.
pub(crate) fn calibrated<D: Detect + ?Sized>(detector: &D) -> Result<f64, EvalError> {
    detector.threshold().ok_or(EvalError::NotCalibrated {
        detector: detector.name(),
    })
}

/// Shape checks of a record against the detector's width and a window.
pub(crate) fn check_record<D: Detect + ?Sized>(
    detector: &D,
    residuals: &DMatrix<f64>,
    window: Window,
) -> Result<(), EvalError> {
    check_shape(residuals, Some(detector.n_components()))?;
    window.check(residuals.nrows())
}

/// Where [`feed`] reads its samples: a block of rows at a time.
pub(crate) trait Source {
    /// Writes samples `t0 .. t0 + n` of every component into `block` (row-major, `p` values per
    /// sample; the callers checked that they exist).
    fn fill(&self, t0: usize, n: usize, block: &mut [f64]);
}

/// The rows of a residual matrix.
pub(crate) struct MatrixSource<'a>(pub(crate) &'a DMatrix<f64>);

impl Source for MatrixSource<'_> {
    #[inline]
    fn fill(&self, t0: usize, n: usize, block: &mut [f64]) {
        let p = self.0.ncols();
        for i in 0..p {
            let column = column_part(self.0, i, t0, n);
            for (row, v) in block.chunks_exact_mut(p).zip(column) {
                if let Some(slot) = row.get_mut(i) {
                    *slot = *v;
                }
            }
        }
    }
}

/// Samples `t0 .. t0 + n` of column `i` (shorter if out of range).
#[inline]
pub(crate) fn column_part(m: &DMatrix<f64>, i: usize, t0: usize, n: usize) -> &[f64] {
    let start = i * m.nrows() + t0;
    let end = (start + n).min((i + 1) * m.nrows());
    m.as_slice().get(start..end).unwrap_or(&[])
}

/// Samples gathered per block by [`feed`] (a `BLOCK x p` row-major buffer in L1).
const BLOCK: usize = 256;

/// Feeds the samples `t ∈ window` of `value(t, i)` into `state`, calling `visit(t, s(t))` until
/// it returns `false`. Errors on a non-finite value (naming component and sample; the first in
/// sample order). Values are gathered a block of samples at a time, component by component, so
/// that a column-major matrix is read contiguously; each sample is then fed as `p` contiguous
/// values, exactly as [`Online::push`] feeds it.
pub(crate) fn feed<D: Detect + ?Sized>(
    detector: &D,
    state: &mut D::State,
    window: Window,
    source: &impl Source,
    mut visit: impl FnMut(usize, f64) -> bool,
) -> Result<(), EvalError> {
    let p = detector.n_components();
    let mut block = vec![0.0; BLOCK * p];
    let mut t0 = window.start_idx;
    while t0 < window.end_idx() {
        let n = BLOCK.min(window.end_idx() - t0);
        // NaN stands for anything the source could not provide (reported as non-finite).
        block.fill(f64::NAN);
        source.fill(t0, n, &mut block);
        for (k, sample) in block.chunks_exact(p).take(n).enumerate() {
            if let Some(i) = sample.iter().position(|v| !v.is_finite()) {
                return Err(EvalError::NonFinite {
                    component_idx: i,
                    sample_idx: t0 + k,
                });
            }
            let s = detector.update(state, sample);
            if !visit(t0 + k, s) {
                return Ok(());
            }
        }
        t0 += n;
    }
    Ok(())
}

/// The first `t ∈ window` with `s(t) > h`, continuing from `state` (stops there).
pub(crate) fn first_crossing<D: Detect + ?Sized>(
    detector: &D,
    state: &mut D::State,
    window: Window,
    h: f64,
    source: &impl Source,
) -> Result<Option<usize>, EvalError> {
    let mut first = None;
    feed(detector, state, window, source, |t, s| {
        if s > h {
            first = Some(t);
        }
        s <= h
    })?;
    Ok(first)
}
