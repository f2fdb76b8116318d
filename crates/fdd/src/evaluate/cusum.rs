//! The CUSUM detector (Page 1954; Basseville and Nikiforov 1993, §2.2), accumulating evidence so
//! that small and slowly growing faults are caught. Two inputs:
//!
//! - **per component, two-sided** ([`CusumInput::Components`], name `cusum`): with the
//!   standardised residual `z_i = (r_i - μ_i) / σ_i` (from the [`Reference`]),
//!   `g⁺_i(t) = max(0, g⁺_i(t-1) + z_i(t) - ν)`, `g⁻_i(t) = max(0, g⁻_i(t-1) - z_i(t) - ν)`,
//!   `s(t) = max_i max(g⁺_i, g⁻_i)`;
//! - **on the chi-square statistic, one-sided** ([`CusumInput::ChiSquare`], name `cusum_chi2`):
//!   with `χ²(t) = ||L^{-1} (r(t) - μ)||²` (mean `p` fault-free),
//!   `s(t) = g(t) = max(0, g(t-1) + χ²(t) - p - ν)`. A fault in any direction raises the mean of
//!   `χ²`, never lowers it, so only the upper side is kept.
//!
//! **Drift `ν`.** The CUSUM is the sequential probability ratio test for a change of the mean of
//! its increment from 0 to `δ`, with `ν = δ / 2` half the change it is tuned to. The default tunes
//! it to a shift of `δ = 1 σ` in one component: `ν = 0.5` for the per-component form; for the
//! chi-square form, a shift of Mahalanobis norm `δ` raises `E[χ²]` by `δ²`, so `ν = δ² / 2 = 0.5`.
//! Smaller `ν` reacts to smaller shifts, with longer delays for large ones.
//!
//! **Run lengths** (Siegmund 1985; Basseville and Nikiforov eq. 5.2.44): for a one-sided CUSUM
//! of unit-variance Gaussian increments of mean `μ_z` and threshold `h`, with `Δ = μ_z - ν` and
//! `b = h + 1.166`, the average run length is `(exp(-2Δb) + 2Δb - 1) / (2Δ²)` (`b²` at `Δ = 0`).
//! A two-sided CUSUM alarms at the first of its two sides: `1/ARL ≈ 1/ARL⁺ + 1/ARL⁻`.

use super::calibrate::statistical_accessors;
use super::{Detect, EvalError, Reference, ScalarThreshold};

/// What the CUSUM accumulates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CusumInput {
    /// Two-sided, per standardised component (the default).
    Components,
    /// One-sided, on the chi-square statistic of the whitened residual.
    ChiSquare,
}

/// Settings of the CUSUM detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CusumConfig {
    /// The input.
    pub input: CusumInput,
    /// Drift `ν ≥ 0`, in units of the increment (see the module docs).
    pub drift: f64,
}

/// The CUSUM detector: a reference, its settings and (once calibrated) a threshold.
#[derive(Debug, Clone, PartialEq)]
pub struct CusumDetector {
    reference: Reference,
    config: CusumConfig,
    threshold: Option<ScalarThreshold>,
}

/// State of the CUSUM recursion: `g⁺_i` and `g⁻_i` per component (or `g` alone).
#[derive(Debug, Clone, PartialEq)]
pub struct CusumState {
    upper: Vec<f64>,
    lower: Vec<f64>,
    scratch: Vec<f64>,
}

impl CusumConfig {
    /// The drift tuned to a shift of `shift_sigma` standard deviations: `ν = δ / 2` per
    /// component, `ν = δ² / 2` on the chi-square statistic.
    #[must_use]
    pub fn for_shift(input: CusumInput, shift_sigma: f64) -> Self {
        let drift = match input {
            CusumInput::Components => 0.5 * shift_sigma,
            CusumInput::ChiSquare => 0.5 * shift_sigma * shift_sigma,
        };
        Self { input, drift }
    }

    /// Per component, tuned to a shift of 1 σ: `ν = 0.5`.
    #[must_use]
    pub fn standard() -> Self {
        Self::for_shift(CusumInput::Components, 1.0)
    }

    /// `cusum` or `cusum_chi2`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self.input {
            CusumInput::Components => "cusum",
            CusumInput::ChiSquare => "cusum_chi2",
        }
    }
}

impl CusumDetector {
    /// An uncalibrated detector (statistics only; see [`CusumDetector::with_threshold`]). Errors
    /// unless the drift is finite and at least 0.
    pub fn new(reference: &Reference, config: &CusumConfig) -> Result<Self, EvalError> {
        if !(config.drift >= 0.0 && config.drift.is_finite()) {
            return Err(EvalError::Parameter {
                name: "drift",
                value: config.drift,
                valid: "finite, at least 0",
            });
        }
        Ok(Self {
            reference: reference.clone(),
            config: *config,
            threshold: None,
        })
    }

    statistical_accessors!(CusumConfig);
}

impl Detect for CusumDetector {
    type State = CusumState;

    fn name(&self) -> &'static str {
        self.config.name()
    }

    fn n_components(&self) -> usize {
        self.reference.n_components()
    }

    fn threshold(&self) -> Option<f64> {
        self.threshold.as_ref().map(ScalarThreshold::value)
    }

    fn start(&self) -> CusumState {
        let p = self.n_components();
        let n_sides = match self.config.input {
            CusumInput::Components => p,
            CusumInput::ChiSquare => 1,
        };
        CusumState {
            upper: vec![0.0; n_sides],
            lower: vec![0.0; n_sides],
            scratch: vec![0.0; p],
        }
    }

    #[inline]
    fn update(&self, state: &mut CusumState, sample: &[f64]) -> f64 {
        let nu = self.config.drift;
        match self.config.input {
            CusumInput::Components => {
                self.reference.standardise_into(sample, &mut state.scratch);
                let mut s = 0.0_f64;
                for ((up, lo), z) in state
                    .upper
                    .iter_mut()
                    .zip(&mut state.lower)
                    .zip(&state.scratch)
                {
                    *up = (*up + z - nu).max(0.0);
                    *lo = (*lo - z - nu).max(0.0);
                    s = s.max(up.max(*lo));
                }
                s
            }
            CusumInput::ChiSquare => {
                self.reference.whiten_into(sample, &mut state.scratch);
                let chi2: f64 = state.scratch.iter().map(|e| e * e).sum();
                let p = state.scratch.len() as f64;
                let mut s = 0.0;
                if let Some(g) = state.upper.first_mut() {
                    *g = (*g + (chi2 - p) - nu).max(0.0);
                    s = *g;
                }
                s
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
    fn the_recursion_follows_page_by_hand() {
        // One component, μ = 1, σ = 2: z = (r - 1) / 2; ν = 0.5.
        let reference = Reference::new(vec![1.0], &DMatrix::from_element(1, 1, 4.0)).unwrap();
        let cusum = CusumDetector::new(&reference, &CusumConfig::standard()).unwrap();
        let r = DMatrix::from_column_slice(6, 1, &[3.0, 5.0, 1.0, -3.0, -5.0, 1.0]);
        // z = 1, 2, 0, -2, -3, 0.
        // g+ = 0.5, 2.0, 1.5, 0, 0, 0;  g- = 0, 0, 0, 1.5, 4.0, 3.5.
        let s = cusum.statistics(&r, Window::whole(6)).unwrap();
        assert_eq!(s, vec![0.5, 2.0, 1.5, 1.5, 4.0, 3.5]);
        // Chi-square input, p = 1: χ² = z², increment χ² - 1 - ν.
        let chi = CusumDetector::new(
            &reference,
            &CusumConfig::for_shift(CusumInput::ChiSquare, 1.0),
        )
        .unwrap();
        assert_eq!(chi.name(), "cusum_chi2");
        // χ² - 1.5 = -0.5, 2.5, -1.5, 2.5, 7.5, -1.5 → g = 0, 2.5, 1.0, 3.5, 11.0, 9.5.
        let s = chi.statistics(&r, Window::whole(6)).unwrap();
        assert_eq!(s, vec![0.0, 2.5, 1.0, 3.5, 11.0, 9.5]);
        assert!(
            CusumDetector::new(
                &reference,
                &CusumConfig {
                    input: CusumInput::Components,
                    drift: -1.0
                }
            )
            .is_err()
        );
    }
}
