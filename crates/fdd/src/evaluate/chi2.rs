//! The chi-square detector (Basseville and Nikiforov 1993, §7.2.1): the squared Mahalanobis norm
//! of the residual vector, with the mean `μ` and covariance `Σ` estimated on the calibration
//! records ([`Reference`]), so that correlated components are weighed together instead of being
//! split by Bonferroni. With `e(t) = L^{-1} (r(t) - μ)` and a moving window of `w` samples,
//!
//! `s(t) = ||Σ_{k < n_w} e(t - k)||² / n_w`,  `n_w = min(w, n)`, `n` the samples seen,
//!
//! that is, `n_w` times the squared norm of the window mean. For `w = 1` (the default) it is
//! `(r - μ)^T Σ^{-1} (r - μ)`. On a fault-free white Gaussian residual with the true `μ` and `Σ`,
//! `s(t) ~ χ²_p` at every `t` (the window sum of `n_w` independent `N(0, I)` is `N(0, n_w I)`); a
//! step `Δ` in the residual raises its noncentrality to `n_w ||L^{-1} Δ||²`. The window sum is kept
//! recursively (`window_sums.rs`): `O(p²)` per sample for any `w`.

use super::calibrate::statistical_accessors;
use super::window_sums::{WindowSums, check_window_len};
use super::{Detect, EvalError, Reference, ScalarThreshold};

/// Settings of the chi-square detector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chi2Config {
    /// Moving window `w ≥ 1`, samples (default 1: the instantaneous statistic).
    pub window_len: usize,
}

/// The chi-square detector: a reference, a window and (once calibrated) a threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct Chi2Detector {
    reference: Reference,
    config: Chi2Config,
    threshold: Option<ScalarThreshold>,
}

/// State of the chi-square recursion.
#[derive(Debug, Clone, PartialEq)]
pub struct Chi2State {
    white: Vec<f64>,
    sums: Option<WindowSums>,
}

impl Chi2Config {
    /// The instantaneous statistic, `w = 1`.
    #[must_use]
    pub fn standard() -> Self {
        Self { window_len: 1 }
    }
}

impl Chi2Detector {
    /// An uncalibrated detector (statistics only; see [`Chi2Detector::with_threshold`]). Errors on
    /// a window outside `1..=2^20`.
    pub fn new(reference: &Reference, config: &Chi2Config) -> Result<Self, EvalError> {
        check_window_len(config.window_len)?;
        Ok(Self {
            reference: reference.clone(),
            config: *config,
            threshold: None,
        })
    }

    statistical_accessors!(Chi2Config);
}

impl Detect for Chi2Detector {
    type State = Chi2State;

    fn name(&self) -> &'static str {
        "chi2"
    }

    fn n_components(&self) -> usize {
        self.reference.n_components()
    }

    fn threshold(&self) -> Option<f64> {
        self.threshold.as_ref().map(ScalarThreshold::value)
    }

    fn start(&self) -> Chi2State {
        let p = self.n_components();
        Chi2State {
            white: vec![0.0; p],
            sums: (self.config.window_len > 1).then(|| WindowSums::new(p, self.config.window_len)),
        }
    }

    #[inline]
    fn update(&self, state: &mut Chi2State, sample: &[f64]) -> f64 {
        self.reference.whiten_into(sample, &mut state.white);
        match &mut state.sums {
            None => state.white.iter().map(|e| e * e).sum(),
            Some(sums) => {
                sums.push(&state.white);
                let n_w = sums.available();
                sums.norm2(n_w) / n_w as f64
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrix;

    use super::*;
    use crate::evaluate::Window;

    #[test]
    fn the_statistic_is_the_mahalanobis_norm_of_the_window_mean() {
        let sigma = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 2.0]);
        let reference = Reference::new(vec![1.0, -1.0], &sigma).unwrap();
        let inv = sigma.clone().try_inverse().unwrap();
        let r = DMatrix::from_row_slice(4, 2, &[3.0, 0.0, 1.0, -1.0, -2.0, 2.0, 0.5, 0.5]);
        let maha = |d: [f64; 2]| {
            let v = nalgebra::Vector2::new(d[0], d[1]);
            (v.transpose() * inv.fixed_view::<2, 2>(0, 0) * v)[(0, 0)]
        };
        let dev = |t: usize| [r[(t, 0)] - 1.0, r[(t, 1)] + 1.0];
        let one = Chi2Detector::new(&reference, &Chi2Config::standard()).unwrap();
        let s1 = one.statistics(&r, Window::whole(4)).unwrap();
        for (t, s) in s1.iter().enumerate() {
            assert!((s - maha(dev(t))).abs() < 1e-12, "t = {t}");
        }
        // w = 2: n_w ||mean||² = ||sum||² / n_w.
        let two = Chi2Detector::new(&reference, &Chi2Config { window_len: 2 }).unwrap();
        let s2 = two.statistics(&r, Window::whole(4)).unwrap();
        assert!((s2[0] - s1[0]).abs() < 1e-12);
        for (t, s) in s2.iter().enumerate().skip(1) {
            let (a, b) = (dev(t - 1), dev(t));
            let expected = maha([a[0] + b[0], a[1] + b[1]]) / 2.0;
            assert!((s - expected).abs() < 1e-12, "t = {t}");
        }
        assert!(Chi2Detector::new(&reference, &Chi2Config { window_len: 0 }).is_err());
        assert!(
            one.verdict(
                &r,
                &crate::evaluate::RunWindow {
                    inspect_start_idx: 0,
                    onset_idx: 2,
                    horizon_samples: 1,
                }
            )
            .is_err()
        );
    }
}
