//! Left-eigenvector assignment (Chen-Patton, method.md §3.2) and the approximate assignment of
//! §3.5c, a diagnostic.
//!
//! For `λ ∉ eig(A)` the attainable left eigenvectors of `A - K C` are `h = P(λ) w` with
//! `P(λ) = (λ I - A^T)^{-1} C^T`, and the gain must satisfy `K^T h = -w`; with `n_x` independent
//! pairs `K = -V^{-T} W_v^T`. For `λ ∈ eig(A)` the pairs `[h; w]` span the null space of
//! `[λ I - A^T, -C^T]`. The approximate assignment (Andry et al. 1983) projects a desired
//! `h^d`: `w = P(λ)^+ h^d`, `h = P(λ) w`, the attainable vector closest to `h^d`.
//!
//! The diagnostic aims the rows of `H` at `h_i^d = C^T w_i^d` (`w_i^d` the left singular vectors of
//! `C E*` for its smallest singular values, so that `H E*` is small), completes the spectrum with
//! greedily chosen pairs, and reports how much state-coupled disturbance remains. On the
//! realisation of §2 the coupling stays large (§0 key finding 2, §3.4): rows of `H = W C` are never
//! left eigenvectors of `A_c`.

use nalgebra::{DMatrix, DVector};

use crate::norms::{TransferMatrix, h2_norm};
use crate::observer::placement::{EigenPairs, reciprocal_condition};
use crate::observer::{DesignError, ResidualGenerator, linalg};
use crate::realise::StateSpace;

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

/// Settings of the approximate assignment diagnostic.
#[derive(Debug, Clone, PartialEq)]
pub struct EigvecConfig {
    /// Eigenvalues `λ_1 .. λ_p` whose left eigenvectors are aimed at the decoupling directions
    /// (`p >= 1`, at most `m`; method.md suggests distinct values in `[0, 0.3]`).
    pub decoupling_poles: Vec<f64>,
    /// The other `n_x - p` eigenvalues, assigned with greedily chosen eigenvectors.
    pub completion_poles: Vec<f64>,
}

/// Result of the approximate left-eigenvector assignment of method.md §3.5c.
#[derive(Debug, Clone, PartialEq)]
pub struct EigvecDiagnostic {
    /// The generator with `K = -V^{-T} W_v^T` and `W = H_a C^+` (`H_a` the assigned rows); its
    /// `H = W C` is the part of `H_a` in the row space of `C`, not `H_a` itself (§3.4).
    pub generator: ResidualGenerator,
    /// Desired rows `h_i^d = C^T w_i^d` (`p x n_x`).
    pub h_desired: DMatrix<f64>,
    /// Achieved (attainable) rows `h_i` (`p x n_x`), the left eigenvectors actually assigned.
    pub h_assigned: DMatrix<f64>,
    /// Relative projection errors `||h_i - h_i^d|| / ||h_i^d||`.
    pub projection_errors: Vec<f64>,
    /// `||H (E* - K F)||_F`, the disturbance entering along the residual directions.
    pub h_ed_norm: f64,
    /// H2 norm of the state-coupled disturbance term `H (zI - A_c)^{-1} (E* - K F)` (unit
    /// disturbance covariance).
    pub coupling_h2: f64,
    /// `coupling_h2 / ||W F||_F`: the state-coupled term relative to the direct term.
    pub relative_coupling: f64,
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

impl EigvecConfig {
    /// Method.md §3.5c defaults for `n_decoupled` residual directions: decoupling poles
    /// `0.3 i / p` (`i = 1..p`, distinct in `(0, 0.3]`; `λ = 0` is avoided because on the
    /// realisation of §2 its attainable vectors `[0; h_2]` are orthogonal to every `C^T w`) and
    /// completion poles `linspace(0.5, 0.8, n_x - p)`.
    #[must_use]
    pub fn with_defaults(sys: &StateSpace, n_decoupled: usize) -> Self {
        let n_x = sys.n_states();
        let p = n_decoupled.min(n_x);
        Self {
            decoupling_poles: (1..=p).map(|i| 0.3 * i as f64 / p as f64).collect(),
            completion_poles: linalg::linspace(0.5, 0.8, n_x - p),
        }
    }
}

/// Approximate left-eigenvector assignment for the distribution `e_star` (`n_x x q`), method.md
/// §3.5c: a diagnostic of how far the Chen-Patton design gets on this plant.
///
/// # Errors
/// [`DesignError::Length`] if the pole counts do not add up to `n_x` or `p` is not in `1..=m`,
/// [`DesignError::UnstablePole`], [`DesignError::Placement`] if the eigenvectors are dependent,
/// plus shape and numerical errors.
pub fn approximate_assignment(
    sys: &StateSpace,
    e_star: &DMatrix<f64>,
    config: &EigvecConfig,
) -> Result<EigvecDiagnostic, DesignError> {
    let n_x = sys.n_states();
    let m = sys.n_outputs();
    let (a, c) = (sys.a(), sys.c());
    linalg::check_matrix("E*", e_star, n_x, sys.n_disturbances())?;
    let p = config.decoupling_poles.len();
    if p == 0 || p > m {
        return Err(DesignError::Length {
            name: "decoupling_poles".to_owned(),
            len: p,
            expected: m.min(n_x),
        });
    }
    if p + config.completion_poles.len() != n_x {
        return Err(DesignError::Length {
            name: "completion_poles".to_owned(),
            len: config.completion_poles.len(),
            expected: n_x - p,
        });
    }
    linalg::check_poles(&config.decoupling_poles)?;
    linalg::check_poles(&config.completion_poles)?;
    // Decoupling directions: left singular vectors of C E* for its p smallest singular values.
    let (u, _) = linalg::full_left_singular(&(c * e_star)).ok_or(DesignError::Numerical {
        what: "svd of C E*",
    })?;
    let w_desired = u.columns(m - p, p).into_owned();
    let h_desired = (c.transpose() * &w_desired).transpose();
    let mut pairs = EigenPairs::new();
    let mut projection_errors = Vec::with_capacity(p);
    for (row, &pole) in h_desired.row_iter().zip(&config.decoupling_poles) {
        let target = row.transpose();
        let assigned = project_left_eigenvector(a, c, pole, &target)?;
        projection_errors
            .push((&assigned.h - &target).norm() / target.norm().max(f64::MIN_POSITIVE));
        pairs.push(pole, assigned.h, assigned.w);
    }
    for &pole in &config.completion_poles {
        pairs.push_greedy(a, c, pole)?;
    }
    let k = pairs.gain(a, c)?;
    let h_assigned = pairs.h_rows(0..p);
    let c_pinv = linalg::pseudo_inverse(c).ok_or(DesignError::Numerical {
        what: "pseudo-inverse of C",
    })?;
    let w = &h_assigned * c_pinv;
    let generator = ResidualGenerator::new(sys, k, w)?;
    generator.require_stable()?;
    let h = generator.h();
    let e_d = e_star - generator.k() * sys.f();
    let h_ed_norm = (&h * &e_d).norm();
    let coupling = TransferMatrix::new(
        generator.a_c().clone(),
        e_d,
        h.clone(),
        DMatrix::zeros(h.nrows(), sys.n_disturbances()),
    )
    .and_then(|g| h2_norm(&g))
    .map_err(|_| DesignError::Numerical {
        what: "H2 norm of the coupling term",
    })?;
    let direct = (generator.w() * sys.f()).norm();
    Ok(EigvecDiagnostic {
        generator,
        h_desired,
        h_assigned,
        projection_errors,
        h_ed_norm,
        coupling_h2: coupling,
        relative_coupling: if direct > 0.0 {
            coupling / direct
        } else {
            f64::INFINITY
        },
    })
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
