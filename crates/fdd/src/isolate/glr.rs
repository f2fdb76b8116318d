//! The `glr` isolation scheme: directional isolation by the generalised likelihood ratio over the
//! fault hypotheses (Willsky & Jones 1976; Basseville & Nikiforov 1993, §7.2; the directional
//! residual idea of Gertler 1998, ch. 7).
//!
//! After an alarm at `t_a`, every new residual sample updates, for every hypothesis `j`, the
//! covariance-weighted least-squares fit of a step of unknown size against its dynamic
//! signature, maximised over the onset lags ([`SizeEstimator`]): the log-likelihood ratio
//! `ℓ_j(n)` after `n` samples. With `j*` the best and `j₂` the second-best hypothesis, the
//! **gap** is `ℓ_{j*}(n) - ℓ_{j₂}(n)` (`ℓ_{j*}(n)` with a single hypothesis).
//!
//! **Decision rule (sequential).** At the first `n >= n_min` with gap `>= h` the verdict is
//! `j*`, decided at sample `t_a + n - 1`; if the window of `L` samples ends (or the record does,
//! [`GlrMonitor::finish`]) first, the verdict is `unknown`, with `j*`, `j₂` and the size of `j*`
//! still reported. Two hypotheses with parallel whitened signatures have equal `ℓ` for every
//! record, so the gap between them is zero and the verdict is `unknown` (or, with `h = 0`, one of
//! the two: ties go to the lower index), never a third.
//!
//! **Margin calibration** ([`GlrCalibration`]). The margin `h` is set from fault-free
//! calibration records so that, with no fault present, the scheme names a fault in at most a
//! fraction `α` of isolation windows: each record is inspected as if an alarm had been raised at a
//! given sample, the largest gap over the window (`n_min <= n <= L`) is taken, and
//! `h = (1 + κ) q`, `q` the empirical quantile of these maxima at level `1 - α` (Hyndman-Fan type
//! 1, `q = M_(k)` with `k = C - ⌊α C⌋`, resolved only when `α C >= 1/2`; defaults `α = 0.05`,
//! `κ = 0`). Under a fault of hypothesis `j`, a wrong hypothesis must beat `j` by `h`: its gap
//! drifts downwards with the fault size, so the misclassification rate of a fault is at most
//! about that of the fault-free windows. The same windows give the variance inflation `κ_j(n)` of
//! the size intervals (the mean of `ℓ_j(0)` after `n` samples).
//!
//! Online ([`GlrMonitor`], one `push` per sample, before and after the alarm) and batch
//! ([`Glr::isolate`], the same loop over a record) give the same bits.

use nalgebra::DMatrix;

use crate::isolate::estimate::{Tracker, check_window, copy_row};
use crate::isolate::scheme::run_batch;
use crate::isolate::{Candidate, Decision, IsolateError, Score, SizeEstimator, Verdict};

/// The `glr` scheme: an estimator, a margin `h` and the minimum number of samples `n_min`.
#[derive(Debug, Clone, PartialEq)]
pub struct Glr {
    estimator: SizeEstimator,
    margin: f64,
    min_samples: usize,
}

/// The online form of [`Glr`] on one record.
#[derive(Debug, Clone)]
pub struct GlrMonitor<'a> {
    glr: &'a Glr,
    tracker: Tracker,
    llr: Vec<f64>,
    sample_idx: usize,
    done: bool,
}

/// How the margin is set from the fault-free gaps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarginRule {
    /// Target fraction `α` of fault-free windows with a named fault, `0 < α < 1` (default 0.05).
    pub alpha: f64,
    /// Safety factor `κ >= 0`: `h = (1 + κ) q` (default 0).
    pub kappa: f64,
}

impl MarginRule {
    /// `α = 0.05`, `κ = 0`.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            alpha: 0.05,
            kappa: 0.0,
        }
    }
}

/// What one fault-free calibration window contributes: the largest gap and `ℓ_j(0)` after each
/// `n` (computed independently per record, so callers may run them in parallel).
#[derive(Debug, Clone, PartialEq)]
pub struct WindowStats {
    max_gap: f64,
    /// `ℓ_j(0)` at `[j (L + 1) + n]`.
    llr_at_alarm: Vec<f64>,
}

/// Streaming collector of fault-free calibration windows for the margin and the variance
/// inflation.
#[derive(Debug, Clone, PartialEq)]
pub struct GlrCalibration {
    n_hypotheses: usize,
    window_samples: usize,
    min_samples: usize,
    max_gaps: Vec<f64>,
    llr_sum: Vec<f64>,
}

impl Glr {
    /// The scheme with margin `h >= 0` (`+∞` never names a fault) and `n_min >= 1`.
    ///
    /// # Errors
    /// [`IsolateError::Parameter`] for a negative or NaN margin, or `n_min` outside `1 ..= L`.
    pub fn new(
        estimator: SizeEstimator,
        margin: f64,
        min_samples: usize,
    ) -> Result<Self, IsolateError> {
        if margin.is_nan() || margin < 0.0 {
            return Err(IsolateError::Parameter {
                name: "margin",
                value: margin,
                valid: "non-negative",
            });
        }
        check_min_samples(min_samples, estimator.window_samples())?;
        Ok(Self {
            estimator,
            margin,
            min_samples,
        })
    }

    /// The size estimator.
    #[must_use]
    pub fn estimator(&self) -> &SizeEstimator {
        &self.estimator
    }

    /// The margin `h`.
    #[must_use]
    pub fn margin(&self) -> f64 {
        self.margin
    }

    /// The minimum number of samples `n_min` before a fault can be named.
    #[must_use]
    pub fn min_samples(&self) -> usize {
        self.min_samples
    }

    /// An online monitor for one record (fed from the record's first sample, or at least from
    /// `D` samples before the alarm).
    #[must_use]
    pub fn monitor(&self) -> GlrMonitor<'_> {
        GlrMonitor {
            glr: self,
            tracker: self.estimator.tracker(),
            llr: vec![0.0; self.estimator.n_hypotheses()],
            sample_idx: 0,
            done: false,
        }
    }

    /// The decision for a record `residuals` (`N x p`) with an alarm at `alarm_idx`: the online
    /// rule run over samples `alarm_idx - D .. min(N, alarm_idx + L)`.
    ///
    /// # Errors
    /// [`IsolateError::AlarmOutOfRange`] for `alarm_idx >= N`, [`IsolateError::Shape`] for another
    /// width, [`IsolateError::NonFinite`] for a non-finite sample.
    pub fn isolate(
        &self,
        residuals: &DMatrix<f64>,
        alarm_idx: usize,
    ) -> Result<Decision, IsolateError> {
        let p = self.estimator.n_components();
        check_window(residuals, p, alarm_idx, 1)?;
        let start = alarm_idx.saturating_sub(self.estimator.max_onset_lag());
        let end = residuals
            .nrows()
            .min(alarm_idx.saturating_add(self.estimator.window_samples()));
        let mut monitor = self.monitor();
        monitor.sample_idx = start;
        run_batch(&mut monitor, residuals, start, end, alarm_idx)
    }
}

impl GlrMonitor<'_> {
    /// Takes the next residual sample (`p` values); `alarm` marks the alarm sample that opens the
    /// isolation window (ignored while a window is open or after the decision). Returns the
    /// decision once, at the sample where it is taken.
    ///
    /// # Errors
    /// [`IsolateError::Length`] or [`IsolateError::NonFinite`] for a bad sample (the monitor is
    /// unchanged then).
    pub fn push(&mut self, r_t: &[f64], alarm: bool) -> Result<Option<Decision>, IsolateError> {
        let estimator = &self.glr.estimator;
        let t = self.sample_idx;
        if self.done {
            self.sample_idx += 1;
            return Ok(None);
        }
        let in_window = self.tracker.push(estimator, r_t, t, alarm)?;
        self.sample_idx += 1;
        if !in_window {
            return Ok(None);
        }
        let Some(state) = self.tracker.session() else {
            return Ok(None);
        };
        let n = state.n_samples();
        let ranking = rank(estimator, state, &mut self.llr);
        let decided = n >= self.glr.min_samples && ranking.gap >= self.glr.margin;
        if decided || n >= estimator.window_samples() {
            self.done = true;
            let verdict = if decided {
                Verdict::Fault(ranking.best)
            } else {
                Verdict::Unknown
            };
            return Ok(Some(decision(estimator, state, &ranking, verdict, t)));
        }
        Ok(None)
    }

    /// Ends the record: the `unknown` decision of a window still open (at the last sample
    /// pushed), `None` if no window was opened or the decision was already given.
    pub fn finish(&mut self) -> Option<Decision> {
        if self.done {
            return None;
        }
        let estimator = &self.glr.estimator;
        let state = self.tracker.session()?;
        self.done = true;
        let ranking = rank(estimator, state, &mut self.llr);
        let last = self.sample_idx.saturating_sub(1);
        Some(decision(estimator, state, &ranking, Verdict::Unknown, last))
    }

    /// Index of the next sample to push.
    #[must_use]
    pub fn sample_idx(&self) -> usize {
        self.sample_idx
    }

    /// Sets the index of the next sample (for a monitor started part-way into a record; the
    /// decision's sample indices count from it).
    pub fn set_sample_idx(&mut self, sample_idx: usize) {
        self.sample_idx = sample_idx;
    }
}

impl GlrCalibration {
    /// An empty calibration for `estimator` with `n_min` samples before a verdict.
    ///
    /// # Errors
    /// [`IsolateError::Parameter`] for `n_min` outside `1 ..= L`.
    pub fn new(estimator: &SizeEstimator, min_samples: usize) -> Result<Self, IsolateError> {
        let window = estimator.window_samples();
        check_min_samples(min_samples, window)?;
        Ok(Self {
            n_hypotheses: estimator.n_hypotheses(),
            window_samples: window,
            min_samples,
            max_gaps: Vec::new(),
            llr_sum: vec![0.0; estimator.n_hypotheses() * (window + 1)],
        })
    }

    /// The statistics of one fault-free record inspected from a pseudo-alarm at `alarm_idx`
    /// over the whole window (`alarm_idx + L <= N`).
    ///
    /// # Errors
    /// [`IsolateError::AlarmOutOfRange`] if the window does not fit, and the sample errors.
    pub fn window_stats(
        estimator: &SizeEstimator,
        residuals: &DMatrix<f64>,
        alarm_idx: usize,
        min_samples: usize,
    ) -> Result<WindowStats, IsolateError> {
        let (p, s, window) = (
            estimator.n_components(),
            estimator.n_hypotheses(),
            estimator.window_samples(),
        );
        check_window(residuals, p, alarm_idx, window)?;
        let mut tracker = estimator.tracker();
        let mut row = vec![0.0; p];
        let mut llr = vec![0.0; s];
        let mut stats = WindowStats {
            max_gap: 0.0,
            llr_at_alarm: vec![0.0; s * (window + 1)],
        };
        let start = alarm_idx.saturating_sub(estimator.max_onset_lag());
        for t in start..alarm_idx + window {
            copy_row(residuals, t, &mut row);
            if !tracker.push(estimator, &row, t, t == alarm_idx)? {
                continue;
            }
            let Some(state) = tracker.session() else {
                continue;
            };
            let n = state.n_samples();
            if n >= min_samples {
                stats.max_gap = stats.max_gap.max(rank(estimator, state, &mut llr).gap);
            }
            for j in 0..s {
                if let Some(slot) = stats.llr_at_alarm.get_mut(j * (window + 1) + n) {
                    *slot = estimator.llr_at_alarm(state, j);
                }
            }
        }
        Ok(stats)
    }

    /// Adds one fault-free record inspected from a pseudo-alarm at `alarm_idx`.
    ///
    /// # Errors
    /// As [`Self::window_stats`].
    pub fn add_record(
        &mut self,
        estimator: &SizeEstimator,
        residuals: &DMatrix<f64>,
        alarm_idx: usize,
    ) -> Result<(), IsolateError> {
        let stats = Self::window_stats(estimator, residuals, alarm_idx, self.min_samples)?;
        self.add_stats(&stats)
    }

    /// Adds the statistics of one window (in a fixed order for reproducible sums).
    ///
    /// # Errors
    /// [`IsolateError::Length`] for statistics of another estimator size.
    pub fn add_stats(&mut self, stats: &WindowStats) -> Result<(), IsolateError> {
        if stats.llr_at_alarm.len() != self.llr_sum.len() {
            return Err(IsolateError::Length {
                name: "window statistics",
                len: stats.llr_at_alarm.len(),
                expected: self.llr_sum.len(),
            });
        }
        self.max_gaps.push(stats.max_gap);
        for (acc, v) in self.llr_sum.iter_mut().zip(&stats.llr_at_alarm) {
            *acc += v;
        }
        Ok(())
    }

    /// Windows collected `C`.
    #[must_use]
    pub fn n_windows(&self) -> usize {
        self.max_gaps.len()
    }

    /// The margin `h = (1 + κ) q` by `rule`.
    ///
    /// # Errors
    /// [`IsolateError::Parameter`] for `α` outside `(0, 1)` or `κ < 0`,
    /// [`IsolateError::TooFewRecords`] if `α C < 1/2` (naming `⌈1 / (2α)⌉`).
    pub fn margin(&self, rule: &MarginRule) -> Result<f64, IsolateError> {
        let alpha = rule.alpha;
        if !(alpha > 0.0 && alpha < 1.0) {
            return Err(IsolateError::Parameter {
                name: "alpha",
                value: alpha,
                valid: "0 < alpha < 1",
            });
        }
        if !(rule.kappa >= 0.0 && rule.kappa.is_finite()) {
            return Err(IsolateError::Parameter {
                name: "kappa",
                value: rule.kappa,
                valid: "non-negative",
            });
        }
        let n = self.max_gaps.len();
        let required = (0.5 / alpha).ceil() as usize;
        if (n as f64) * alpha < 0.5 {
            return Err(IsolateError::TooFewRecords { found: n, required });
        }
        let mut sorted = self.max_gaps.clone();
        sorted.sort_by(f64::total_cmp);
        let rank = n - ((alpha * n as f64).floor() as usize);
        let q = sorted
            .get(rank.saturating_sub(1))
            .copied()
            .ok_or(IsolateError::TooFewRecords { found: n, required })?;
        Ok((1.0 + rule.kappa) * q)
    }

    /// The variance inflation `κ_j(n)` (mean of `ℓ_j(0)` over the windows), `[j (L + 1) + n]`,
    /// 1 at `n = 0`.
    ///
    /// # Errors
    /// [`IsolateError::TooFewRecords`] without windows.
    pub fn inflation(&self) -> Result<Vec<f64>, IsolateError> {
        let n = self.max_gaps.len();
        if n == 0 {
            return Err(IsolateError::TooFewRecords {
                found: 0,
                required: 1,
            });
        }
        let window = self.window_samples;
        Ok(self
            .llr_sum
            .iter()
            .enumerate()
            .map(|(idx, sum)| {
                if idx % (window + 1) == 0 {
                    1.0
                } else {
                    sum / n as f64
                }
            })
            .collect())
    }

    /// The calibrated scheme: `estimator` (the one the windows were computed with) with the
    /// measured variance inflation, and the margin of `rule`.
    ///
    /// # Errors
    /// As [`Self::margin`], and [`IsolateError::Length`] for an estimator of another size.
    pub fn glr(
        &self,
        mut estimator: SizeEstimator,
        rule: &MarginRule,
    ) -> Result<Glr, IsolateError> {
        if estimator.n_hypotheses() != self.n_hypotheses
            || estimator.window_samples() != self.window_samples
        {
            return Err(IsolateError::Length {
                name: "estimator hypotheses",
                len: estimator.n_hypotheses(),
                expected: self.n_hypotheses,
            });
        }
        let margin = self.margin(rule)?;
        estimator.set_inflation(self.inflation()?);
        Glr::new(estimator, margin, self.min_samples)
    }
}

impl WindowStats {
    /// The largest gap between the best and the second-best hypothesis over the window.
    #[must_use]
    pub fn max_gap(&self) -> f64 {
        self.max_gap
    }
}

/// The two best hypotheses and the gap between them.
pub(crate) struct Ranking {
    pub(crate) best: usize,
    pub(crate) best_llr: f64,
    pub(crate) second: Option<(usize, f64)>,
    pub(crate) gap: f64,
}

/// Ranks the hypotheses by `ℓ_j` (ties to the lower index); `llr` is scratch of length `s`.
fn rank(
    estimator: &SizeEstimator,
    state: &crate::isolate::estimate::LsState,
    llr: &mut [f64],
) -> Ranking {
    let mut best = 0;
    for (j, slot) in llr.iter_mut().enumerate() {
        *slot = estimator.llr_value(state, j);
    }
    for (j, &v) in llr.iter().enumerate() {
        if v > llr.get(best).copied().unwrap_or(f64::NEG_INFINITY) {
            best = j;
        }
    }
    let best_llr = llr.get(best).copied().unwrap_or(0.0);
    let mut second: Option<(usize, f64)> = None;
    for (j, &v) in llr.iter().enumerate() {
        if j != best && second.is_none_or(|(_, s)| v > s) {
            second = Some((j, v));
        }
    }
    let gap = best_llr - second.map_or(0.0, |(_, v)| v);
    Ranking {
        best,
        best_llr,
        second,
        gap,
    }
}

/// The decision record of a ranking.
fn decision(
    estimator: &SizeEstimator,
    state: &crate::isolate::estimate::LsState,
    ranking: &Ranking,
    verdict: Verdict,
    decided_idx: usize,
) -> Decision {
    Decision {
        verdict,
        best: Candidate {
            hypothesis_idx: ranking.best,
            score: Score::Llr(ranking.best_llr),
        },
        runner_up: ranking.second.map(|(j, v)| Candidate {
            hypothesis_idx: j,
            score: Score::Llr(v),
        }),
        size: estimator.estimate_of(state, ranking.best),
        alarm_idx: state.alarm_idx(),
        decided_idx,
    }
}

fn check_min_samples(min_samples: usize, window: usize) -> Result<(), IsolateError> {
    if min_samples == 0 || min_samples > window {
        return Err(IsolateError::Parameter {
            name: "min_samples",
            value: min_samples as f64,
            valid: "1 ..= window_samples",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn calibration(max_gaps: Vec<f64>) -> GlrCalibration {
        GlrCalibration {
            n_hypotheses: 1,
            window_samples: 2,
            min_samples: 1,
            llr_sum: vec![
                0.0,
                2.0 * max_gaps.len() as f64,
                3.0 * max_gaps.len() as f64,
            ],
            max_gaps,
        }
    }

    #[test]
    fn the_margin_is_the_type_1_quantile_of_the_maximal_gaps() {
        // Gaps 20, 19, .., 1; alpha = 0.1: k = C - floor(alpha C) = 18, so q = M_(18) = 18.
        let cal = calibration((1..=20).rev().map(f64::from).collect());
        let rule = MarginRule {
            alpha: 0.1,
            kappa: 0.0,
        };
        assert_eq!(cal.margin(&rule).unwrap(), 18.0);
        let safe = MarginRule {
            alpha: 0.1,
            kappa: 0.5,
        };
        assert_eq!(cal.margin(&safe).unwrap(), 27.0);
        // alpha = 0.01 needs ceil(1 / 0.02) = 50 windows.
        let strict = MarginRule {
            alpha: 0.01,
            kappa: 0.0,
        };
        assert_eq!(
            cal.margin(&strict),
            Err(IsolateError::TooFewRecords {
                found: 20,
                required: 50
            })
        );
        assert_eq!(cal.inflation().unwrap(), vec![1.0, 2.0, 3.0]);
    }
}
