//! The approximate left-eigenvector assignment of method.md §3.5c, a diagnostic.
//!
//! The diagnostic aims the rows of `H` at `h_i^d = C^T w_i^d` (`w_i^d` the left singular vectors of
//! `C E*` for its smallest singular values, so that `H E*` is small), projects them on the
//! attainable subspaces of their eigenvalues (`subspace.rs`), completes the spectrum with greedily
//! chosen pairs (`placement.rs`), and reports how much state-coupled disturbance remains. On the
//! realisation of §2 the coupling stays large (§0 key finding 2, §3.4): rows of `H = W C` are never
//! left eigenvectors of `A_c`.

use nalgebra::DMatrix;

use crate::linalg;
use crate::observer::eigenstructure::placement::EigenPairs;
use crate::observer::eigenstructure::subspace::project_left_eigenvector;
use crate::observer::{DesignError, ResidualGenerator, check_poles};
use crate::realise::StateSpace;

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
    let m = sys.n_outputs();
    let (a, c) = (sys.a(), sys.c());
    linalg::check_matrix("E*", e_star, sys.n_states(), sys.n_disturbances())?;
    config.check(sys.n_states(), m)?;
    let p = config.decoupling_poles.len();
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
    let coupling = coupling_h2(generator.a_c(), &e_d, &h)?;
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

impl EigvecConfig {
    /// Checks the pole counts (`1 <= p <= m`, `p + n_completion = n_x`) and values.
    fn check(&self, n_x: usize, m: usize) -> Result<(), DesignError> {
        let p = self.decoupling_poles.len();
        if p == 0 || p > m {
            return Err(DesignError::Length {
                name: "decoupling_poles".to_owned(),
                len: p,
                expected: m.min(n_x),
            });
        }
        if p + self.completion_poles.len() != n_x {
            return Err(DesignError::Length {
                name: "completion_poles".to_owned(),
                len: self.completion_poles.len(),
                expected: n_x.saturating_sub(p),
            });
        }
        check_poles(&self.decoupling_poles)?;
        check_poles(&self.completion_poles)
    }
}

/// H2 norm of the state-coupled term `H (zI - A_c)^{-1} E_d`: `sqrt(trace(E_d^T W_o E_d))` with
/// the observability Gramian `W_o = A_c^T W_o A_c + H^T H` (`ρ(A_c) < 1` checked by the caller).
fn coupling_h2(
    a_c: &DMatrix<f64>,
    e_d: &DMatrix<f64>,
    h: &DMatrix<f64>,
) -> Result<f64, DesignError> {
    let gramian = linalg::observability_gramian(a_c, h).ok_or(DesignError::Numerical {
        what: "Stein equation of the coupling term",
    })?;
    Ok((e_d.transpose() * gramian * e_d).trace().max(0.0).sqrt())
}
