//! The `signature` isolation scheme: structured residuals and pattern matching (Gertler 1998,
//! ch. 6; Chen & Patton 1999, §2.4).
//!
//! The design's residuals `r` pass through the [`StructuredBank`], giving `s = [r; ρ]`; the
//! signatures of `s` follow from those of `r` by the same (linear) bank. Each entry `(i, j)` of
//! the signature matrix is classified from the peak gain `G_ij = max_τ |g_ij(τ)|` of `s`:
//! - **zero** if `G_ij <= ε_0 max_k G_kj` (structurally insensitive; `ε_0 = 1e-6` by default,
//!   which separates the exact zeros of the bank from rounding);
//! - **strong** if the [`IncidenceRule`] marks it (default: `G_ij >= 0.1 max_k G_kj`), so it is
//!   expected to fire;
//! - **weak** otherwise ("don't care": it may or may not fire).
//!
//! After the alarm at `t_a`, component `i` **fires** once `|s_i - μ_i| > τ_i` has held for
//! `n_p` consecutive samples from `t_a` on (thresholds from fault-free calibration of `s`, e.g.
//! [`crate::evaluate::ThresholdCalibration`] on [`StructuredBank::run`] of fault-free records); fired
//! components stay fired (latching). For the fired set `F(t)`, hypothesis `j` has
//! `violations_j = #{i ∈ F: zero}` (a residual insensitive to `j` fired: evidence against `j`)
//! and `missing_j = #{i ∉ F: strong}`; the ranking is by `(violations, missing)`
//! lexicographically (ties to the lower index). The decision, at the first sample where one
//! holds:
//! 1. **unique consistency**: some component has fired and exactly one hypothesis has no
//!    violation (every other is rejected by a residual that cannot respond to it): decide it;
//! 2. **settled exact match**: exactly one hypothesis has neither violations nor missing
//!    entries, and still has `settle_samples` samples later (so that slower strong residuals have
//!    time to fire and reveal another hypothesis): decide it;
//! 3. **end of the window** (`L` samples from the alarm, or the end of the record): the best
//!    ranked hypothesis if its `(violations, missing)` is strictly better than the runner-up's
//!    and some component fired, `unknown` otherwise.
//!
//! The size of the best hypothesis is estimated by the directional least squares of
//! [`SizeEstimator`] on `r`, from the alarm to the decision.

use nalgebra::DMatrix;

use crate::evaluate::Thresholds;
use crate::isolate::bank::BankState;
use crate::isolate::error::check_parameter;
use crate::isolate::estimate::{Tracker, check_window};
use crate::isolate::incidence::pattern;
use crate::isolate::scheme::run_batch;
use crate::isolate::{
    Candidate, Decision, FaultResponse, IncidenceRule, IsolateError, Score, SizeEstimator,
    StructuredBank, Verdict,
};

/// Settings of the `signature` scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct SignatureConfig {
    /// Samples from the alarm before the end-of-window decision, `L >= 1` (default 600).
    pub window_samples: usize,
    /// Samples an exact match must hold before it is decided (default 20).
    pub settle_samples: usize,
    /// `ε_0`: an entry at most this fraction of its column's largest is a structural zero,
    /// `0 <= ε_0 < 1` (default 1e-6).
    pub zero_fraction: f64,
    /// The rule for the strong entries (default `ColumnFraction { fraction: 0.1 }`).
    pub strong: IncidenceRule,
    /// Consecutive samples beyond the threshold for a component to fire, `n_p >= 1` (default 1).
    pub persistence: usize,
}

impl SignatureConfig {
    /// `L = 600`, 20 settle samples, `ε_0 = 1e-6`, strong at a tenth of the column maximum,
    /// `n_p = 1`.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            window_samples: 600,
            settle_samples: 20,
            zero_fraction: 1e-6,
            strong: IncidenceRule::standard(),
            persistence: 1,
        }
    }
}

/// The class of a signature entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entry {
    /// Structurally insensitive: firing is a violation.
    Zero,
    /// Sensitive, but not necessarily firing: ignored.
    Weak,
    /// Expected to fire: not firing counts as missing.
    Strong,
}

/// The `signature` scheme: bank, firing thresholds, three-valued signature matrix, estimator.
#[derive(Debug, Clone, PartialEq)]
pub struct SignatureIsolator {
    bank: StructuredBank,
    estimator: SizeEstimator,
    firing: Thresholds,
    structured: FaultResponse,
    /// `[j p_s + i]`.
    entries: Vec<Entry>,
    config: SignatureConfig,
}

/// The online form of [`SignatureIsolator`] on one record (fed from the record's first sample:
/// the bank is recursive).
#[derive(Debug, Clone)]
pub struct SignatureMonitor<'a> {
    isolator: &'a SignatureIsolator,
    bank_state: BankState,
    s_t: Vec<f64>,
    tracker: Tracker,
    fired: Vec<bool>,
    runs: Vec<usize>,
    scores: Vec<(usize, usize)>,
    /// `(hypothesis, samples)` of the current exact match.
    exact: Option<(usize, usize)>,
    alarm_idx: Option<usize>,
    n_since_alarm: usize,
    sample_idx: usize,
    done: bool,
}

impl SignatureIsolator {
    /// The scheme on the design residuals whose signatures are `response`, with firing
    /// thresholds `firing` for the `m + r` bank outputs and `estimator` (on the `m` design
    /// residuals, same hypotheses) for the sizes.
    ///
    /// # Errors
    /// [`IsolateError::Length`] for mismatched component or hypothesis counts,
    /// [`IsolateError::Parameter`] for bad settings, and the errors of
    /// [`StructuredBank::response`].
    pub fn new(
        bank: StructuredBank,
        response: &FaultResponse,
        firing: Thresholds,
        estimator: SizeEstimator,
        config: SignatureConfig,
    ) -> Result<Self, IsolateError> {
        if config.window_samples == 0 {
            return Err(IsolateError::Parameter {
                name: "window_samples",
                value: 0.0,
                valid: "at least 1",
            });
        }
        if config.persistence == 0 {
            return Err(IsolateError::Parameter {
                name: "persistence",
                value: 0.0,
                valid: "at least 1",
            });
        }
        check_parameter("zero_fraction", config.zero_fraction, "0 <= e < 1", |v| {
            (0.0..1.0).contains(&v)
        })?;
        if firing.n_components() != bank.n_outputs() {
            return Err(IsolateError::Length {
                name: "firing thresholds",
                len: firing.n_components(),
                expected: bank.n_outputs(),
            });
        }
        if estimator.n_components() != bank.n_inputs() {
            return Err(IsolateError::Length {
                name: "estimator components",
                len: estimator.n_components(),
                expected: bank.n_inputs(),
            });
        }
        if estimator.n_hypotheses() != response.n_hypotheses() {
            return Err(IsolateError::Length {
                name: "estimator hypotheses",
                len: estimator.n_hypotheses(),
                expected: response.n_hypotheses(),
            });
        }
        let structured = bank.response(response)?;
        let gains = structured.peak_gain();
        let strong = pattern(&gains, &config.strong)?;
        let mut entries = Vec::with_capacity(strong.len());
        for (col, strong_col) in gains
            .column_iter()
            .zip(strong.chunks_exact(gains.nrows().max(1)))
        {
            let max = col.max();
            for (&g, &is_strong) in col.iter().zip(strong_col) {
                entries.push(if g <= config.zero_fraction * max {
                    Entry::Zero
                } else if is_strong {
                    Entry::Strong
                } else {
                    Entry::Weak
                });
            }
        }
        Ok(Self {
            bank,
            estimator,
            firing,
            structured,
            entries,
            config,
        })
    }

    /// The class of entry `(component_idx, hypothesis_idx)`, `None` out of range.
    #[must_use]
    pub fn entry(&self, component_idx: usize, hypothesis_idx: usize) -> Option<Entry> {
        let p = self.bank.n_outputs();
        if component_idx >= p {
            return None;
        }
        self.entries
            .get(hypothesis_idx * p + component_idx)
            .copied()
    }

    /// The signatures of the bank outputs `s`.
    #[must_use]
    pub fn structured_response(&self) -> &FaultResponse {
        &self.structured
    }

    /// The bank.
    #[must_use]
    pub fn bank(&self) -> &StructuredBank {
        &self.bank
    }

    /// The size estimator.
    #[must_use]
    pub fn estimator(&self) -> &SizeEstimator {
        &self.estimator
    }

    /// The firing thresholds of the bank outputs.
    #[must_use]
    pub fn firing(&self) -> &Thresholds {
        &self.firing
    }

    /// The settings.
    #[must_use]
    pub fn config(&self) -> &SignatureConfig {
        &self.config
    }

    /// An online monitor for one record.
    #[must_use]
    pub fn monitor(&self) -> SignatureMonitor<'_> {
        let (p, s) = (self.bank.n_outputs(), self.estimator.n_hypotheses());
        SignatureMonitor {
            isolator: self,
            bank_state: self.bank.initial_state(),
            s_t: vec![0.0; p],
            tracker: self.estimator.tracker(),
            fired: vec![false; p],
            runs: vec![0; p],
            scores: vec![(0, 0); s],
            exact: None,
            alarm_idx: None,
            n_since_alarm: 0,
            sample_idx: 0,
            done: false,
        }
    }

    /// The decision for a record of design residuals (`N x m`) with an alarm at `alarm_idx`:
    /// the online rule run from the first sample to `min(N, alarm_idx + L)`.
    ///
    /// # Errors
    /// [`IsolateError::AlarmOutOfRange`] for `alarm_idx >= N`, [`IsolateError::Shape`] for another
    /// width, [`IsolateError::NonFinite`] for a non-finite sample.
    pub fn isolate(
        &self,
        residuals: &DMatrix<f64>,
        alarm_idx: usize,
    ) -> Result<Decision, IsolateError> {
        let m = self.bank.n_inputs();
        check_window(residuals, m, alarm_idx, 1)?;
        let end = residuals
            .nrows()
            .min(alarm_idx.saturating_add(self.config.window_samples));
        run_batch(&mut self.monitor(), residuals, 0, end, alarm_idx)
    }
}

impl SignatureMonitor<'_> {
    /// Takes the next design residual sample (`m` values); `alarm` marks the alarm sample.
    /// Returns the decision once, at the sample where it is taken.
    ///
    /// # Errors
    /// [`IsolateError::Length`] or [`IsolateError::NonFinite`] for a bad sample (the monitor is
    /// unchanged then).
    pub fn push(&mut self, r_t: &[f64], alarm: bool) -> Result<Option<Decision>, IsolateError> {
        let iso = self.isolator;
        let t = self.sample_idx;
        if self.done {
            self.sample_idx += 1;
            return Ok(None);
        }
        iso.bank.step(&mut self.bank_state, r_t, &mut self.s_t)?;
        self.tracker.push(&iso.estimator, r_t, t, alarm)?;
        self.sample_idx += 1;
        if self.alarm_idx.is_none() && alarm {
            self.alarm_idx = Some(t);
        }
        if self.alarm_idx.is_none() {
            return Ok(None);
        }
        self.n_since_alarm += 1;
        for (i, &s_i) in self.s_t.iter().enumerate() {
            let (Some(run), Some(fired)) = (self.runs.get_mut(i), self.fired.get_mut(i)) else {
                continue;
            };
            *run = if iso.firing.exceeds(i, s_i) {
                *run + 1
            } else {
                0
            };
            if *run >= iso.config.persistence {
                *fired = true;
            }
        }
        self.score();
        let any_fired = self.fired.iter().any(|&f| f);
        let mut consistent = self
            .scores
            .iter()
            .enumerate()
            .filter(|(_, (violations, _))| *violations == 0);
        if any_fired && let (Some((j, _)), None) = (consistent.next(), consistent.next()) {
            return Ok(Some(self.decide(Some(j), t)));
        }
        let mut exact = self
            .scores
            .iter()
            .enumerate()
            .filter(|(_, score)| **score == (0, 0));
        let unique_exact = match (exact.next(), exact.next()) {
            (Some((j, _)), None) if any_fired => Some(j),
            _ => None,
        };
        self.exact = match (unique_exact, self.exact) {
            (Some(j), Some((prev, held))) if prev == j => Some((j, held + 1)),
            (Some(j), _) => Some((j, 1)),
            (None, _) => None,
        };
        if let Some((j, held)) = self.exact
            && held > iso.config.settle_samples
        {
            return Ok(Some(self.decide(Some(j), t)));
        }
        if self.n_since_alarm >= iso.config.window_samples {
            return Ok(Some(self.final_decision(t)));
        }
        Ok(None)
    }

    /// Ends the record: the end-of-window decision of a window still open (at the last sample
    /// pushed), `None` if there was no alarm or the decision was already given.
    pub fn finish(&mut self) -> Option<Decision> {
        if self.done || self.alarm_idx.is_none() {
            return None;
        }
        let last = self.sample_idx.saturating_sub(1);
        Some(self.final_decision(last))
    }

    /// Index of the next sample to push.
    #[must_use]
    pub fn sample_idx(&self) -> usize {
        self.sample_idx
    }

    /// The components fired since the alarm.
    #[must_use]
    pub fn fired(&self) -> &[bool] {
        &self.fired
    }

    /// `(violations, missing)` of every hypothesis for the fired set.
    fn score(&mut self) {
        let p = self.fired.len();
        for (j, score) in self.scores.iter_mut().enumerate() {
            let entries = self.isolator.entries.get(j * p..(j + 1) * p).unwrap_or(&[]);
            let (mut violations, mut missing) = (0, 0);
            for (&entry, &fired) in entries.iter().zip(&self.fired) {
                match (entry, fired) {
                    (Entry::Zero, true) => violations += 1,
                    (Entry::Strong, false) => missing += 1,
                    _ => {}
                }
            }
            *score = (violations, missing);
        }
    }

    /// The end-of-window rule: the best ranked hypothesis if strictly better than the
    /// runner-up.
    fn final_decision(&mut self, decided_idx: usize) -> Decision {
        self.score();
        let (best, second) = self.ranked();
        let any_fired = self.fired.iter().any(|&f| f);
        let strictly_better = match (
            self.scores.get(best),
            second.and_then(|j| self.scores.get(j)),
        ) {
            (Some(b), Some(s)) => b < s,
            (Some(_), None) => true,
            _ => false,
        };
        let verdict = (any_fired && strictly_better).then_some(best);
        self.decide(verdict, decided_idx)
    }

    /// Best and second by `(violations, missing)`, ties to the lower index.
    fn ranked(&self) -> (usize, Option<usize>) {
        let mut order: Vec<usize> = (0..self.scores.len()).collect();
        order.sort_by_key(|&j| (self.scores.get(j).copied().unwrap_or((usize::MAX, 0)), j));
        (order.first().copied().unwrap_or(0), order.get(1).copied())
    }

    fn decide(&mut self, verdict: Option<usize>, decided_idx: usize) -> Decision {
        self.done = true;
        let (ranked_best, second) = self.ranked();
        let best = verdict.unwrap_or(ranked_best);
        let runner_up = if best == ranked_best {
            second
        } else {
            Some(ranked_best)
        };
        let candidate = |j: usize| {
            let (violations, missing) = self.scores.get(j).copied().unwrap_or((0, 0));
            Candidate {
                hypothesis_idx: j,
                score: Score::Pattern {
                    violations,
                    missing,
                },
            }
        };
        let estimator = &self.isolator.estimator;
        let alarm_idx = self.alarm_idx.unwrap_or(decided_idx);
        let size = match self.tracker.session() {
            Some(state) => estimator.estimate_of(state, best),
            None => crate::isolate::SizeEstimate {
                value: 0.0,
                std_error: f64::INFINITY,
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                confidence: estimator.confidence(),
                onset_idx: alarm_idx,
                n_samples: 0,
            },
        };
        Decision {
            verdict: verdict.map_or(Verdict::Unknown, Verdict::Fault),
            best: candidate(best),
            runner_up: runner_up.map(candidate),
            size,
            alarm_idx,
            decided_idx,
        }
    }
}
