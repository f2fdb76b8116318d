//! The step-response (DC) gain `G(1) = D + C (I - A)^{-1} B`, the steady-state residual shift per
//! unit abrupt fault (decision 5: the fault norm that matches step faults).

use nalgebra::DMatrix;

use crate::linalg;
use crate::norms::{NormError, TransferMatrix};

/// `G(1)` (`p x s`).
///
/// # Errors
/// [`NormError::Unstable`] unless `ρ(A) < 1`, [`NormError::Singular`] if `I - A` is singular.
pub fn dc_gain(g: &TransferMatrix) -> Result<DMatrix<f64>, NormError> {
    g.require_stable()?;
    let n = g.n_states();
    if n == 0 {
        return Ok(g.d().clone());
    }
    let x = (DMatrix::identity(n, n) - g.a())
        .lu()
        .solve(g.b())
        .ok_or(NormError::Singular { omega_rad: 0.0 })?;
    Ok(g.d() + g.c() * x)
}

/// Largest singular value of `G(1)`.
///
/// # Errors
/// As [`dc_gain`].
pub fn dc_norm(g: &TransferMatrix) -> Result<f64, NormError> {
    spectral_norm(&dc_gain(g)?)
}

/// Euclidean norm of each column of `G(1)` (the steady-state residual shift of each fault).
///
/// # Errors
/// As [`dc_gain`].
pub fn dc_norm_columns(g: &TransferMatrix) -> Result<Vec<f64>, NormError> {
    Ok(dc_gain(g)?.column_iter().map(|col| col.norm()).collect())
}

/// `σ_max` of a real matrix (0 for an empty one).
pub(crate) fn spectral_norm(mat: &DMatrix<f64>) -> Result<f64, NormError> {
    let values = linalg::singular_values(mat).ok_or(NormError::Numerical {
        what: "svd of the DC gain",
    })?;
    Ok(values.first().copied().unwrap_or(0.0))
}
