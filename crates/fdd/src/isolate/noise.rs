//! The fault-free residual noise model that weights the directional least-squares fit: the mean
//! `μ` and the instantaneous covariance `Σ = E[(r - μ)(r - μ)^T]` of the residual vector,
//! estimated from fault-free calibration records, and the whitening `r̃ = L^{-1} (r - μ)` with
//! `Σ = L L^T` (Cholesky). A direction `g` is whitened without the mean, `g̃ = L^{-1} g`, so
//! that `g̃^T r̃ = g^T Σ^{-1} (r - μ)` and `||g̃||² = g^T Σ^{-1} g`.
//!
//! [`NoiseCalibration`] streams records: each contributes its sample count, mean and scatter
//! matrix over a window, combined by the pairwise update of Chan, Golub & LeVeque (1983), so
//! records are never held together and the record order fixes the summation order.

use nalgebra::{DMatrix, DVector};

use crate::evaluate::Window;
use crate::isolate::IsolateError;
use crate::isolate::error::{check_matrix, check_width};

/// Residual mean and covariance with the whitening factor.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseModel {
    mean: Vec<f64>,
    covariance: DMatrix<f64>,
    /// `L^{-1}`, lower triangular.
    whitener: DMatrix<f64>,
    n_samples: usize,
}

/// Streaming collector of fault-free residual records for a [`NoiseModel`].
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseCalibration {
    n_components: usize,
    n_records: usize,
    n_samples: usize,
    mean: DVector<f64>,
    scatter: DMatrix<f64>,
}

impl NoiseModel {
    /// A noise model given directly: `mean` (`p`) and a symmetric positive definite
    /// `covariance` (`p x p`).
    ///
    /// # Errors
    /// [`IsolateError::Length`], [`IsolateError::Shape`], [`IsolateError::NonFinite`], or
    /// [`IsolateError::Covariance`] if `Σ` is not symmetric (relative `1e-10`) or its Cholesky
    /// factorisation fails.
    pub fn new(mean: Vec<f64>, covariance: DMatrix<f64>) -> Result<Self, IsolateError> {
        Self::with_samples(mean, covariance, 0)
    }

    fn with_samples(
        mean: Vec<f64>,
        covariance: DMatrix<f64>,
        n_samples: usize,
    ) -> Result<Self, IsolateError> {
        let p = mean.len();
        if p == 0 {
            return Err(IsolateError::Length {
                name: "noise mean",
                len: 0,
                expected: 1,
            });
        }
        if let Some(col) = mean.iter().position(|v| !v.is_finite()) {
            return Err(IsolateError::NonFinite {
                name: "noise mean",
                row: 0,
                col,
            });
        }
        check_matrix("noise covariance", &covariance, p, p)?;
        let scale = covariance.amax().max(f64::MIN_POSITIVE);
        let asymmetry = (&covariance - covariance.transpose()).amax();
        let not_pd = |min_eigenvalue| IsolateError::Covariance {
            asymmetry,
            min_eigenvalue,
        };
        if asymmetry > 1e-10 * scale {
            return Err(not_pd(f64::NAN));
        }
        let symmetric = (&covariance + covariance.transpose()) * 0.5;
        let Some(chol) = symmetric.clone().cholesky() else {
            let min_eigenvalue = symmetric.symmetric_eigenvalues().min();
            return Err(not_pd(min_eigenvalue));
        };
        let whitener = chol
            .l()
            .solve_lower_triangular(&DMatrix::identity(p, p))
            .ok_or(IsolateError::Numerical {
                what: "inverse of the Cholesky factor",
            })?;
        Ok(Self {
            mean,
            covariance: symmetric,
            whitener,
            n_samples,
        })
    }

    /// Mean `μ` (`p`).
    #[must_use]
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Covariance `Σ` (`p x p`).
    #[must_use]
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.covariance
    }

    /// `L^{-1}` with `Σ = L L^T` (lower triangular).
    #[must_use]
    pub fn whitener(&self) -> &DMatrix<f64> {
        &self.whitener
    }

    /// Number of residual components `p`.
    #[must_use]
    pub fn n_components(&self) -> usize {
        self.mean.len()
    }

    /// Calibration samples behind the estimate (0 if given directly).
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// `out = L^{-1} (r - μ)`; the slices have length `p` (checked by the callers).
    pub(crate) fn whiten_sample(&self, r: &[f64], out: &mut [f64]) {
        self.lower_solve(r, Some(&self.mean), out);
    }

    /// `out = L^{-1} g` (a direction: no mean).
    pub(crate) fn whiten_direction(&self, g: &[f64], out: &mut [f64]) {
        self.lower_solve(g, None, out);
    }

    /// `out_i = Σ_{k<=i} (L^{-1})_ik (v_k - μ_k)`, in a fixed order.
    fn lower_solve(&self, v: &[f64], mean: Option<&[f64]>, out: &mut [f64]) {
        let p = self.mean.len();
        for (i, out_i) in out.iter_mut().enumerate().take(p) {
            let mut acc = 0.0;
            for (k, &v_k) in v.iter().enumerate().take(i + 1) {
                let centred = v_k - mean.and_then(|m| m.get(k)).copied().unwrap_or(0.0);
                acc += self.whitener[(i, k)] * centred;
            }
            *out_i = acc;
        }
    }
}

impl NoiseCalibration {
    /// An empty collector for residuals of `n_components` components.
    ///
    /// # Errors
    /// [`IsolateError::Length`] for `n_components = 0`.
    pub fn new(n_components: usize) -> Result<Self, IsolateError> {
        if n_components == 0 {
            return Err(IsolateError::Length {
                name: "residual components",
                len: 0,
                expected: 1,
            });
        }
        Ok(Self {
            n_components,
            n_records: 0,
            n_samples: 0,
            mean: DVector::zeros(n_components),
            scatter: DMatrix::zeros(n_components, n_components),
        })
    }

    /// Adds the samples `window` of one fault-free record (`N x p`).
    ///
    /// # Errors
    /// [`IsolateError::Shape`] for another width, [`IsolateError::Eval`] for a window out of
    /// range, [`IsolateError::NonFinite`] for a non-finite value in the window.
    pub fn add_record(
        &mut self,
        residuals: &DMatrix<f64>,
        window: Window,
    ) -> Result<(), IsolateError> {
        let p = self.n_components;
        check_width("calibration residuals", residuals, p)?;
        window.check(residuals.nrows())?;
        let block = residuals.rows(window.start_idx, window.len);
        if let Some(idx) = block.iter().position(|v| !v.is_finite()) {
            return Err(IsolateError::NonFinite {
                name: "calibration residuals",
                row: window.start_idx + idx % window.len,
                col: idx / window.len,
            });
        }
        let n_b = window.len as f64;
        let mean_b = DVector::from_fn(p, |i, _| block.column(i).sum() / n_b);
        let centred = DMatrix::from_fn(window.len, p, |t, i| block[(t, i)] - mean_b[i]);
        let scatter_b = centred.transpose() * &centred;
        let n_a = self.n_samples as f64;
        let delta = &mean_b - &self.mean;
        let n = n_a + n_b;
        self.scatter += scatter_b + &delta * delta.transpose() * (n_a * n_b / n);
        self.mean += delta * (n_b / n);
        self.n_samples += window.len;
        self.n_records += 1;
        Ok(())
    }

    /// Records added.
    #[must_use]
    pub fn n_records(&self) -> usize {
        self.n_records
    }

    /// Samples added.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// The pooled mean and the sample covariance `scatter / (n - 1)`.
    ///
    /// # Errors
    /// [`IsolateError::TooFewRecords`] with fewer than `p + 1` samples, and as
    /// [`NoiseModel::new`].
    pub fn noise_model(&self) -> Result<NoiseModel, IsolateError> {
        if self.n_samples <= self.n_components {
            return Err(IsolateError::TooFewRecords {
                found: self.n_samples,
                required: self.n_components + 1,
            });
        }
        let covariance = &self.scatter / (self.n_samples - 1) as f64;
        NoiseModel::with_samples(
            self.mean.iter().copied().collect(),
            covariance,
            self.n_samples,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streaming_covariance_equals_the_pooled_sample_covariance() {
        let a = DMatrix::from_row_slice(4, 2, &[1.0, 2.0, 2.0, 1.0, 4.0, 3.0, 3.0, 5.0]);
        let b = DMatrix::from_row_slice(3, 2, &[-1.0, 0.5, 0.0, 2.5, 6.0, -2.0]);
        let mut cal = NoiseCalibration::new(2).unwrap();
        cal.add_record(&a, Window::whole(4)).unwrap();
        cal.add_record(&b, Window::new(0, 3)).unwrap();
        let all = DMatrix::from_fn(7, 2, |t, i| if t < 4 { a[(t, i)] } else { b[(t - 4, i)] });
        let mean = DVector::from_fn(2, |i, _| all.column(i).mean());
        let centred = DMatrix::from_fn(7, 2, |t, i| all[(t, i)] - mean[i]);
        let cov = centred.transpose() * centred / 6.0;
        let model = cal.noise_model().unwrap();
        assert!((DVector::from_column_slice(model.mean()) - mean).amax() < 1e-14);
        assert!((model.covariance() - &cov).amax() < 1e-13);
        // L^{-1} Σ L^{-T} = I.
        let w = model.whitener();
        let eye = w * &cov * w.transpose();
        assert!((eye - DMatrix::identity(2, 2)).amax() < 1e-12);
        let mut out = [0.0; 2];
        model.whiten_sample(model.mean(), &mut out);
        assert!(out.iter().all(|v| v.abs() < 1e-15));
    }

    #[test]
    fn singular_or_bad_covariances_are_errors() {
        let singular = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        assert!(matches!(
            NoiseModel::new(vec![0.0, 0.0], singular),
            Err(IsolateError::Covariance { .. })
        ));
        let asymmetric = DMatrix::from_row_slice(2, 2, &[1.0, 0.5, 0.0, 1.0]);
        assert!(matches!(
            NoiseModel::new(vec![0.0, 0.0], asymmetric),
            Err(IsolateError::Covariance { .. })
        ));
        let mut cal = NoiseCalibration::new(2).unwrap();
        assert!(matches!(
            cal.noise_model(),
            Err(IsolateError::TooFewRecords { .. })
        ));
        let mut nan = DMatrix::zeros(5, 2);
        nan[(3, 1)] = f64::NAN;
        assert!(matches!(
            cal.add_record(&nan, Window::whole(5)),
            Err(IsolateError::NonFinite { row: 3, col: 1, .. })
        ));
    }
}
