//! The general Chen-Patton direct (dead-beat) decoupling design of method.md §3.3, with its
//! existence test.
//!
//! Goal: `H A_c = 0` and `H E_d = 0` with `H = W C`, `E_d = E - K F`, `M := H K`. Then
//! `W C A = M C` and `W C E = M F`, i.e. `[W, -M] Ψ = 0` with `Ψ = [[C A, C E], [C, F]]`
//! (`F = 0`: the Chen-Patton form; `F = I`: the innovations form). Steps:
//! 1. the left null space `Z` of `Ψ` from the symmetric eigendecomposition of `Ψ Ψ^T` (nalgebra's
//!    SVD is thin), each candidate row accepted when `||z^T Ψ|| <= tol σ_max(Ψ)` (measured directly,
//!    because the eigenvalues of `Ψ Ψ^T` only resolve `σ` down to about `sqrt(ε) σ_max`);
//! 2. none: [`DesignError::Infeasible`] with the rank of `Ψ`; otherwise `W = Z[:, 0..m]`,
//!    `M = -Z[:, m..2m]`;
//! 3. dependent rows of `H = W C` dropped, `K_0 = H^+ M`, `K = K_0 + N_H K_2`;
//! 4. the other `n_x - p` eigenvalues, those of `Ã - K_2 C̃` with `Ã = N_H^T (A - K_0 C) N_H`,
//!    `C̃ = C N_H`, placed inside the unit circle;
//! 5. `||H A_c||`, `||H E_d||` and `ρ(A_c) < 1` checked, as errors.
//!
//! For `t >= 1` and any `e(0)`: `r(t) = W y(t) - M y(t-1) - W C B u(t-1)
//! = W F d(t) + W R2 f(t) + H (R1 - K R2) f(t-1)`, a first-order parity relation. It exists only if
//! `rank(Ψ) < 2m`, which needs `rank([C; C A]) < 2m`: never for the realisation of §2 (§3.4).

use nalgebra::DMatrix;

use crate::linalg;
use crate::observer::eigenstructure::place_observer_poles;
use crate::observer::{DesignError, ResidualGenerator, check_poles};
use crate::realise::StateSpace;

/// Which disturbance feedthrough the design assumes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum DirectForm {
    /// Chen-Patton form `y = C x` (`F = 0`): `Ψ_CP = [[C A, C E], [C, 0]]`.
    ChenPatton,
    /// Innovations form `y = C x + d` (`F = [I_m .. I_m]`, one block per `m` columns of `E_d`):
    /// `Ψ_in = [[C A, C E], [C, F]]`.
    Innovations,
}

/// Settings of the direct design.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectConfig {
    /// Relative singular-value tolerance of the left null space: `1e-10` for exact decoupling, a
    /// larger value for approximate decoupling.
    pub tol: f64,
    /// Disturbance feedthrough assumed.
    pub form: DirectForm,
    /// The `n_x - p` remaining eigenvalues are spread over `linspace(remaining_pole_min,
    /// remaining_pole_max, n_x - p)`.
    pub remaining_pole_min: f64,
    /// See `remaining_pole_min`.
    pub remaining_pole_max: f64,
}

/// A direct design and what it achieved.
#[derive(Debug, Clone, PartialEq)]
pub struct DirectDesign {
    /// The generator, `W` with `p` rows.
    pub generator: ResidualGenerator,
    /// Numerical rank of `Ψ` (`2m - p` before dependent rows of `H` are dropped).
    pub rank: usize,
    /// `M = H K` (`p x m`), the parity coefficient of `y(t-1)`.
    pub m_gain: DMatrix<f64>,
    /// `||H A_c||_F`.
    pub h_ac_norm: f64,
    /// `||H (E - K F)||_F`.
    pub h_ed_norm: f64,
}

impl DirectConfig {
    /// Exact decoupling (`tol = 1e-10`) in the given form, remaining poles in `[0.3, 0.6]`.
    #[must_use]
    pub fn exact(form: DirectForm) -> Self {
        Self {
            tol: 1e-10,
            form,
            remaining_pole_min: 0.3,
            remaining_pole_max: 0.6,
        }
    }
}

/// The left null space test of §3.3 alone: returns `rank(Ψ)` for distribution `e_d` (`n_x x q`)
/// and the rows `Z` (`p x 2m`, orthonormal) of its left null space at tolerance `tol`.
///
/// # Errors
/// Shape and value errors, [`DesignError::Numerical`] if the eigendecomposition fails.
pub fn psi_left_null_space(
    sys: &StateSpace,
    e_d: &DMatrix<f64>,
    form: DirectForm,
    tol: f64,
) -> Result<(usize, DMatrix<f64>), DesignError> {
    let psi = psi(sys, e_d, form)?;
    if !(tol.is_finite() && tol > 0.0) {
        return Err(DesignError::Parameter {
            name: "tol",
            value: tol,
        });
    }
    let rows = psi.nrows();
    let gram = &psi * psi.transpose();
    let (values, vectors) =
        linalg::symmetric_eigen_ascending(&gram).ok_or(DesignError::Numerical {
            what: "eigendecomposition of Psi Psi^T",
        })?;
    let sigma_max = values.last().copied().unwrap_or(0.0).max(0.0).sqrt();
    let mut null_rows = Vec::new();
    for col in vectors.column_iter() {
        let residual = (col.transpose() * &psi).norm();
        if residual <= tol * sigma_max {
            null_rows.push(col.transpose());
        }
    }
    let z = if null_rows.is_empty() {
        DMatrix::zeros(0, rows)
    } else {
        DMatrix::from_rows(&null_rows)
    };
    Ok((rows - z.nrows(), z))
}

/// The direct design for distribution `e_d` (`n_x x q`).
///
/// # Errors
/// [`DesignError::Infeasible`] with the rank of `Ψ` when no decoupled residual exists,
/// [`DesignError::Decoupling`] if the gain misses `H A_c = 0` or `H E_d = 0`,
/// [`DesignError::Placement`]/[`DesignError::Unstable`] if the remaining eigenvalues cannot be
/// placed inside the unit circle, plus shape, value and numerical errors.
pub fn direct(
    sys: &StateSpace,
    e_d: &DMatrix<f64>,
    config: &DirectConfig,
) -> Result<DirectDesign, DesignError> {
    let n_x = sys.n_states();
    let m = sys.n_outputs();
    check_poles(&[config.remaining_pole_min, config.remaining_pole_max])?;
    let (rank, z) = psi_left_null_space(sys, e_d, config.form, config.tol)?;
    if z.nrows() == 0 {
        return Err(DesignError::Infeasible {
            rank,
            required: 2 * m - 1,
        });
    }
    let w_all = z.columns(0, m).into_owned();
    let m_all = -z.columns(m, m);
    // Drop dependent rows of H = W C: keep the row space through the SVD of H.
    let h_all = &w_all * sys.c();
    let svd = linalg::svd(&h_all).ok_or(DesignError::Numerical { what: "svd of H" })?;
    let Some(u) = svd.u.as_ref() else {
        return Err(DesignError::Numerical { what: "svd of H" });
    };
    let sigma_max = svd.singular_values.iter().copied().fold(0.0, f64::max);
    let p = svd
        .singular_values
        .iter()
        .filter(|&&s| s > 1e-10 * sigma_max.max(f64::MIN_POSITIVE))
        .count();
    if p == 0 {
        return Err(DesignError::Infeasible {
            rank,
            required: 2 * m - 1,
        });
    }
    let t = u.columns(0, p).transpose();
    let w = &t * &w_all;
    let m_gain = &t * &m_all;
    let h = &w * sys.c();
    let h_pinv = linalg::pseudo_inverse(&h).ok_or(DesignError::Numerical {
        what: "pseudo-inverse of H",
    })?;
    let k0 = &h_pinv * &m_gain;
    // Orthonormal basis of null(H): eigenvectors of H^T H for its n_x - p smallest eigenvalues.
    let (_, vectors) =
        linalg::symmetric_eigen_ascending(&(h.transpose() * &h)).ok_or(DesignError::Numerical {
            what: "null space of H",
        })?;
    let n_free = n_x.saturating_sub(p);
    let n_h = vectors.columns(0, n_free).into_owned();
    let a0 = sys.a() - &k0 * sys.c();
    let a_tilde = n_h.transpose() * &a0 * &n_h;
    let c_tilde = sys.c() * &n_h;
    let poles = linalg::linspace(config.remaining_pole_min, config.remaining_pole_max, n_free);
    let k2 = place_observer_poles(&a_tilde, &c_tilde, &poles)?;
    let k = k0 + &n_h * k2;
    let generator = ResidualGenerator::new(sys, k, w)?;
    let f = feedthrough(sys, e_d.ncols(), config.form)?;
    let h_ac_norm = (&h * generator.a_c()).norm();
    let h_ed_norm = (&h * (e_d - generator.k() * &f)).norm();
    let scale = 1.0 + psi(sys, e_d, config.form)?.norm();
    let bound = 1e-9_f64.max(10.0 * config.tol) * scale;
    if !(h_ac_norm <= bound && h_ed_norm <= bound) {
        return Err(DesignError::Decoupling {
            h_ac: h_ac_norm,
            h_ed: h_ed_norm,
            bound,
        });
    }
    generator.require_stable()?;
    Ok(DirectDesign {
        generator,
        rank,
        m_gain,
        h_ac_norm,
        h_ed_norm,
    })
}

/// `Ψ = [[C A, C E_d], [C, F]]` (`2m x (n_x + q)`).
fn psi(
    sys: &StateSpace,
    e_d: &DMatrix<f64>,
    form: DirectForm,
) -> Result<DMatrix<f64>, DesignError> {
    let n_x = sys.n_states();
    let m = sys.n_outputs();
    linalg::check_matrix("E_d", e_d, n_x, e_d.ncols())?;
    if e_d.ncols() == 0 {
        return Err(DesignError::Shape {
            name: "E_d".to_owned(),
            rows: n_x,
            cols: 0,
            expected_rows: n_x,
            expected_cols: 1,
        });
    }
    let q = e_d.ncols();
    let f = feedthrough(sys, q, form)?;
    let c = sys.c();
    let mut psi = DMatrix::zeros(2 * m, n_x + q);
    psi.view_mut((0, 0), (m, n_x)).copy_from(&(c * sys.a()));
    psi.view_mut((0, n_x), (m, q)).copy_from(&(c * e_d));
    psi.view_mut((m, 0), (m, n_x)).copy_from(c);
    psi.view_mut((m, n_x), (m, q)).copy_from(&f);
    Ok(psi)
}

/// `F` of the chosen form for `q` disturbance columns.
fn feedthrough(sys: &StateSpace, q: usize, form: DirectForm) -> Result<DMatrix<f64>, DesignError> {
    let m = sys.n_outputs();
    match form {
        DirectForm::ChenPatton => Ok(DMatrix::zeros(m, q)),
        DirectForm::Innovations => {
            if !q.is_multiple_of(m) {
                return Err(DesignError::Shape {
                    name: "E_d (innovations form needs q a multiple of m)".to_owned(),
                    rows: sys.n_states(),
                    cols: q,
                    expected_rows: sys.n_states(),
                    expected_cols: m * q.div_ceil(m),
                });
            }
            let mut f = DMatrix::zeros(m, q);
            for block in 0..q / m {
                f.view_mut((0, block * m), (m, m)).fill_with_identity();
            }
            Ok(f)
        }
    }
}
