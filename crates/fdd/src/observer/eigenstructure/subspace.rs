//! Left-eigenvector primitives of the Chen-Patton theory (method.md §3.2).
//!
//! For `λ ∉ eig(A)` the attainable left eigenvectors of `A - K C` are `h = P(λ) w` with
//! `P(λ) = (λ I - A^T)^{-1} C^T`, and the gain must satisfy `K^T h = -w`; with `n_x` independent
//! pairs `K = -V^{-T} W_v^T`. For `λ ∈ eig(A)` the pairs `[h; w]` span the null space of
//! `[λ I - A^T, -C^T]`. The projection of a desired `h^d` (Andry et al. 1983) is
//! `w = P(λ)^+ h^d`, `h = P(λ) w`, the attainable vector closest to `h^d`.

use nalgebra::{DMatrix, DVector};

use crate::linalg;
use crate::observer::DesignError;

/// Reciprocal condition below which `λ I - A^T` counts as singular (`λ` is an eigenvalue of `A`).
const SINGULAR_PENCIL: f64 = 1e-10;

/// Reciprocal condition below which the eigenvector matrix `V` counts as singular.
const SINGULAR_EIGENVECTORS: f64 = 1e-12;

/// A left eigenvector `h` of `A - K C` for a given `λ` and the vector `w = -K^T h` it requires.
#[derive(Debug, Clone, PartialEq)]
pub struct LeftEigenvector {
    /// The attainable left eigenvector `h` (`n_x`).
    pub h: DVector<f64>,
    /// The parameter vector `w` (`m`), with `h = P(λ) w`.
    pub w: DVector<f64>,
}

/// Basis of the attainable left eigenvectors of `A - K C` for eigenvalue `λ`: returns
/// `(N_h, N_w)` (`n_x x k`, `m x k`) such that every pair is `h = N_h α`, `w = N_w α`.
/// For `λ ∉ eig(A)` this is `(P(λ), I_m)`.
///
/// # Errors
/// [`DesignError::Shape`]/[`DesignError::NonFinite`] on bad input, [`DesignError::Parameter`]
/// for a non-finite `λ`, [`DesignError::Numerical`] on a kernel failure.
pub fn attainable_subspace(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    lambda: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>), DesignError> {
    let n_x = a.nrows();
    let m = c.nrows();
    linalg::check_matrix("A", a, n_x, n_x)?;
    linalg::check_matrix("C", c, m, n_x)?;
    if !lambda.is_finite() {
        return Err(DesignError::Parameter {
            name: "eigenvalue",
            value: lambda,
        });
    }
    let pencil = DMatrix::identity(n_x, n_x) * lambda - a.transpose();
    if reciprocal_condition(&pencil) > SINGULAR_PENCIL {
        let p = pencil
            .lu()
            .solve(&c.transpose())
            .ok_or(DesignError::Numerical {
                what: "solve of (lambda I - A^T) P = C^T",
            })?;
        return Ok((p, DMatrix::identity(m, m)));
    }
    // λ is (numerically) an eigenvalue of A: null space of G = [λI - A^T, -C^T], from the full left
    // singular basis of G^T.
    let mut g_t = DMatrix::zeros(n_x + m, n_x);
    g_t.rows_mut(0, n_x).copy_from(&pencil.transpose());
    g_t.rows_mut(n_x, m).copy_from(&(-c));
    let (u, values) = linalg::full_left_singular(&g_t).ok_or(DesignError::Numerical {
        what: "svd of [lambda I - A^T, -C^T]",
    })?;
    let sigma_max = values.iter().copied().fold(0.0, f64::max);
    let rank = values.iter().filter(|&&s| s > 1e-10 * sigma_max).count();
    let null_dim = n_x + m - rank;
    let null = u.columns(rank, null_dim);
    Ok((
        null.rows(0, n_x).into_owned(),
        null.rows(n_x, m).into_owned(),
    ))
}

/// The attainable left eigenvector closest to `h_desired` for eigenvalue `λ` (method.md §3.2):
/// `w = P(λ)^+ h^d`, `h = P(λ) w` (through the null-space basis when `λ ∈ eig(A)`). Returns
/// `h_desired` itself when it is attainable.
///
/// # Errors
/// As [`attainable_subspace`], and [`DesignError::Length`] if `h_desired` is not `n_x` long.
pub fn project_left_eigenvector(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    lambda: f64,
    h_desired: &DVector<f64>,
) -> Result<LeftEigenvector, DesignError> {
    if h_desired.len() != a.nrows() {
        return Err(DesignError::Length {
            name: "h_desired".to_owned(),
            len: h_desired.len(),
            expected: a.nrows(),
        });
    }
    let (h_basis, w_basis) = attainable_subspace(a, c, lambda)?;
    let pinv = linalg::pseudo_inverse(&h_basis).ok_or(DesignError::Numerical {
        what: "pseudo-inverse of P(lambda)",
    })?;
    let alpha = pinv * h_desired;
    Ok(LeftEigenvector {
        h: &h_basis * &alpha,
        w: &w_basis * alpha,
    })
}

/// The gain `K = -V^{-T} W_v^T` (`n_x x m`) that makes every column `h_i` of `v` (`n_x x n_x`)
/// a left eigenvector of `A - K C`, given the columns `w_i` of `w_v` (`m x n_x`) with
/// `h_i = P(λ_i) w_i`.
///
/// # Errors
/// [`DesignError::Shape`]/[`DesignError::NonFinite`], [`DesignError::Placement`] if `V` is
/// singular.
pub fn gain_from_left_eigenvectors(
    v: &DMatrix<f64>,
    w_v: &DMatrix<f64>,
) -> Result<DMatrix<f64>, DesignError> {
    let n_x = v.nrows();
    linalg::check_matrix("V", v, n_x, n_x)?;
    linalg::check_matrix("W_v", w_v, w_v.nrows(), n_x)?;
    let reciprocal = reciprocal_condition(v);
    if reciprocal.is_nan() || reciprocal <= SINGULAR_EIGENVECTORS {
        return Err(DesignError::Placement {
            reciprocal_condition: reciprocal,
            max_error: f64::NAN,
        });
    }
    let rhs = -w_v.transpose();
    v.transpose()
        .lu()
        .solve(&rhs)
        .ok_or(DesignError::Placement {
            reciprocal_condition: reciprocal,
            max_error: f64::NAN,
        })
}

/// `σ_min / σ_max` of a square matrix (0 if it cannot be computed).
pub(crate) fn reciprocal_condition(mat: &DMatrix<f64>) -> f64 {
    match linalg::singular_values(mat) {
        Some(values) if !values.is_empty() => {
            let max = values.iter().copied().fold(0.0, f64::max);
            let min = values.iter().copied().fold(f64::INFINITY, f64::min);
            if max > 0.0 { min / max } else { 0.0 }
        }
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair() -> (DMatrix<f64>, DMatrix<f64>) {
        let a = DMatrix::from_row_slice(3, 3, &[0.9, 0.3, -0.2, 0.1, 1.1, 0.4, -0.3, 0.2, 0.5]);
        let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.5, 0.0, 1.0, -0.2]);
        (a, c)
    }

    #[test]
    fn p_lambda_basis_solves_the_pencil() {
        let (a, c) = pair();
        let (p, w) = attainable_subspace(&a, &c, 0.3).unwrap();
        let pencil = DMatrix::identity(3, 3) * 0.3 - a.transpose();
        assert!((pencil * p - c.transpose()).amax() < 1e-12);
        assert_eq!(w, DMatrix::identity(2, 2));
    }

    #[test]
    fn eigenvalue_of_a_uses_the_null_space() {
        let (a, c) = pair();
        let eig = linalg::eigenvalues(&a).unwrap();
        let real = eig.iter().find(|z| z.im.abs() < 1e-12).unwrap().re;
        let (n_h, n_w) = attainable_subspace(&a, &c, real).unwrap();
        let pencil = DMatrix::identity(3, 3) * real - a.transpose();
        assert!(n_h.ncols() >= 2);
        assert!((pencil * &n_h - c.transpose() * &n_w).amax() < 1e-10);
    }
}
