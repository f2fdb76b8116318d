//! The window-limited GLR detector for a step of unknown size and onset in the whitened residual
//! (Willsky and Jones 1976; Basseville and Nikiforov 1993, §2.4.3 and §7.2.1; Lai 1995).
//!
//! With `e(t) = L^{-1} (r(t) - μ)` (`N(0, I)` fault-free) and the hypothesis of a step `ν` from
//! onset `k` on, the log-likelihood ratio maximised over `ν` is `||S(k, t)||² / (2 L)` with
//! `S(k, t) = Σ_{j=k}^{t} e(j)` and `L = t - k + 1` samples since the onset, attained at
//! `ν̂ = S / L`. The statistic (twice the log-likelihood ratio, each term `χ²_p` fault-free) is
//! maximised over the onsets of the last `M` samples:
//!
//! `s(t) = max_{L ∈ 𝓛, L ≤ min(M, n)} ||C(n) - C(n - L)||² / L`,
//!
//! `C` the cumulative sum of `e` (`window_sums.rs`), `n` the samples seen. It is computed
//! recursively, `O(p² + p |𝓛|)` per sample, never by a rescan. The candidate lags `𝓛` are
//! `L_1 = 1`, `L_{j+1} = min(M, max(L_j + 1, ⌊r L_j⌋))` for a ratio `r ≥ 1` (Lai and Shan 1999):
//! `r = 1` gives every lag `1..=M` (the exact window-limited GLR, `O(M p)` per sample); `r > 1`
//! keeps every short lag and a geometric grid of long ones, `O(p log M)` per sample. Since the
//! lag of the true onset grows by one per sample, it meets a candidate at least once every
//! `(r - 1) L` samples: the delay is at most about `r` times that of the exact GLR.
//!
//! [`GlrDetector::estimate`] gives the maximum likelihood onset and size at the current sample by
//! searching every lag `1..=min(M, n)` (`O(M p)`, once per query, not per sample).

use nalgebra::DMatrix;

use super::calibrate::statistical_accessors;
use super::online::{MatrixSource, check_record, feed};
use super::window_sums::{WindowSums, check_window_len};
use super::{Detect, EvalError, Reference, ScalarThreshold, Window};

/// Settings of the GLR detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlrConfig {
    /// Longest onset lag `M ≥ 1`, samples (default 200).
    pub window_len: usize,
    /// Spacing `r ≥ 1` of the candidate lags (default 1.2; 1 = every lag).
    pub lag_ratio: f64,
}

/// The GLR detector: a reference, its candidate lags and (once calibrated) a threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct GlrDetector {
    reference: Reference,
    config: GlrConfig,
    lags: Vec<usize>,
    inv_lags: Vec<f64>,
    threshold: Option<ScalarThreshold>,
}

/// State of the GLR recursion.
#[derive(Debug, Clone, PartialEq)]
pub struct GlrState {
    white: Vec<f64>,
    sums: WindowSums,
}

/// The maximum likelihood step at the current sample.
#[derive(Debug, Clone, PartialEq)]
pub struct StepEstimate {
    /// Samples from the estimated onset to the current sample, both included (`L̂ ≥ 1`): the onset
    /// is the sample `L̂ - 1` before the current one.
    pub n_samples: usize,
    /// The step `Δ̂ = L ν̂` in residual units (`p` values).
    pub size: Vec<f64>,
    /// `||S||² / L̂` at the estimate.
    pub statistic: f64,
}

impl GlrConfig {
    /// `M = 200` samples, every lag up to 10, then spaced by 20 % (28 candidates).
    #[must_use]
    pub fn standard() -> Self {
        Self {
            window_len: 200,
            lag_ratio: 1.2,
        }
    }

    /// The candidate lags `𝓛` (see the module docs). Errors on `M` outside `1..=2^20` or a
    /// ratio below 1 or not finite.
    pub fn lags(&self) -> Result<Vec<usize>, EvalError> {
        check_window_len(self.window_len)?;
        if !(self.lag_ratio >= 1.0 && self.lag_ratio.is_finite()) {
            return Err(EvalError::Parameter {
                name: "lag_ratio",
                value: self.lag_ratio,
                valid: "finite, at least 1",
            });
        }
        let mut lags = vec![1];
        let mut lag = 1_usize;
        while lag < self.window_len {
            let grown = (lag as f64 * self.lag_ratio).floor() as usize;
            lag = grown.max(lag + 1).min(self.window_len);
            lags.push(lag);
        }
        Ok(lags)
    }
}

impl GlrDetector {
    /// An uncalibrated detector (statistics only; see [`GlrDetector::with_threshold`]). Errors
    /// as [`GlrConfig::lags`].
    pub fn new(reference: &Reference, config: &GlrConfig) -> Result<Self, EvalError> {
        let lags = config.lags()?;
        let inv_lags = lags.iter().map(|l| 1.0 / *l as f64).collect();
        Ok(Self {
            reference: reference.clone(),
            config: *config,
            lags,
            inv_lags,
            threshold: None,
        })
    }

    statistical_accessors!(GlrConfig);

    /// The candidate lags `𝓛`, increasing.
    #[must_use]
    pub fn lags(&self) -> &[usize] {
        &self.lags
    }

    /// The maximum likelihood step at the current sample of `state`, over every lag
    /// `1..=min(M, n)` (on a tie the shortest lag, the latest onset, wins). `None` before the
    /// first sample.
    #[must_use]
    pub fn estimate(&self, state: &GlrState) -> Option<StepEstimate> {
        let available = state.sums.available();
        let mut best: Option<(usize, f64)> = None;
        for lag in 1..=available {
            let value = state.sums.norm2(lag) * (1.0 / lag as f64);
            if best.is_none_or(|(_, b)| value > b) {
                best = Some((lag, value));
            }
        }
        let (n_samples, statistic) = best?;
        let mut white = vec![0.0; self.n_components()];
        state.sums.sum_into(n_samples, &mut white);
        white.iter_mut().for_each(|w| *w /= n_samples as f64);
        let mean_step = self.reference.colour(&white).ok()?;
        Some(StepEstimate {
            n_samples,
            size: mean_step,
            statistic,
        })
    }

    /// The estimate at record sample `at_idx`, running the recursion over `window` up to it; the
    /// onset is `at_idx + 1 - n_samples`. Errors on shapes, a sample outside the window, or a
    /// non-finite value.
    pub fn estimate_at(
        &self,
        residuals: &DMatrix<f64>,
        window: Window,
        at_idx: usize,
    ) -> Result<StepEstimate, EvalError> {
        check_record(self, residuals, window)?;
        if !(window.start_idx <= at_idx && at_idx < window.end_idx()) {
            return Err(EvalError::WindowOutOfRange {
                start_idx: window.start_idx,
                len: window.len,
                n_samples: at_idx,
            });
        }
        let mut state = self.start();
        let upto = Window::new(window.start_idx, at_idx + 1 - window.start_idx);
        feed(self, &mut state, upto, &MatrixSource(residuals), |_, _| {
            true
        })?;
        self.estimate(&state).ok_or(EvalError::EmptyResiduals {
            n_samples: 0,
            n_components: self.n_components(),
        })
    }
}

impl Detect for GlrDetector {
    type State = GlrState;

    fn name(&self) -> &'static str {
        "glr"
    }

    fn n_components(&self) -> usize {
        self.reference.n_components()
    }

    fn threshold(&self) -> Option<f64> {
        self.threshold.as_ref().map(ScalarThreshold::value)
    }

    fn start(&self) -> GlrState {
        let p = self.n_components();
        GlrState {
            white: vec![0.0; p],
            sums: WindowSums::new(p, self.config.window_len),
        }
    }

    #[inline]
    fn update(&self, state: &mut GlrState, sample: &[f64]) -> f64 {
        self.reference.whiten_into(sample, &mut state.white);
        state.sums.push(&state.white);
        state.sums.max_weighted_norm2(&self.lags, &self.inv_lags)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidate_lags_are_dense_then_geometric() {
        let every = GlrConfig {
            window_len: 5,
            lag_ratio: 1.0,
        };
        assert_eq!(every.lags().unwrap(), vec![1, 2, 3, 4, 5]);
        let sparse = GlrConfig {
            window_len: 40,
            lag_ratio: 1.5,
        };
        assert_eq!(
            sparse.lags().unwrap(),
            vec![1, 2, 3, 4, 6, 9, 13, 19, 28, 40]
        );
        assert_eq!(GlrConfig::standard().lags().unwrap().len(), 28);
        assert!(
            GlrConfig {
                window_len: 5,
                lag_ratio: 0.5
            }
            .lags()
            .is_err()
        );
    }

    #[test]
    fn the_recursion_equals_a_full_rescan_of_every_onset() {
        use rand::SeedableRng;
        use rand_chacha::ChaCha8Rng;
        use rand_distr::{Distribution, StandardNormal};
        let sigma = DMatrix::from_row_slice(2, 2, &[1.0, 0.3, 0.3, 0.5]);
        let reference = Reference::new(vec![0.2, -0.1], &sigma).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 120;
        let r = DMatrix::from_fn(n, 2, |t, i| {
            let x: f64 = StandardNormal.sample(&mut rng);
            x + if t >= 60 { 0.8 * (i as f64 + 1.0) } else { 0.0 }
        });
        for lag_ratio in [1.0, 1.3] {
            let config = GlrConfig {
                window_len: 50,
                lag_ratio,
            };
            let glr = GlrDetector::new(&reference, &config).unwrap();
            let s = glr.statistics(&r, Window::new(10, n - 10)).unwrap();
            let white: Vec<Vec<f64>> = (10..n)
                .map(|t| reference.whiten(&[r[(t, 0)], r[(t, 1)]]).unwrap())
                .collect();
            for (k, s_k) in s.iter().enumerate() {
                // Direct: every candidate onset, summed afresh.
                let direct = glr
                    .lags()
                    .iter()
                    .filter(|l| **l <= k + 1)
                    .map(|l| {
                        let sum = (k + 1 - l..=k).fold([0.0, 0.0], |acc, j| {
                            [acc[0] + white[j][0], acc[1] + white[j][1]]
                        });
                        (sum[0] * sum[0] + sum[1] * sum[1]) / *l as f64
                    })
                    .fold(0.0, f64::max);
                assert!(
                    (s_k - direct).abs() <= 1e-10 * direct.max(1.0),
                    "ratio {lag_ratio}, sample {k}: {s_k} vs {direct}"
                );
            }
        }
        // The estimate over every lag: the exact-GLR statistic at the same sample.
        let exact = GlrDetector::new(
            &reference,
            &GlrConfig {
                window_len: 50,
                lag_ratio: 1.0,
            },
        )
        .unwrap();
        let at = 100;
        let est = exact.estimate_at(&r, Window::new(10, n - 10), at).unwrap();
        let s = exact.statistics(&r, Window::new(10, n - 10)).unwrap();
        assert_eq!(est.statistic, s[at - 10]);
        assert_eq!(est.size.len(), 2);
    }
}
