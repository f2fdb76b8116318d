//! Dual (observer) pole placement by left-eigenvector assignment (method.md §3.2, §4 for general
//! realisations): for each requested real pole `λ_i` a left eigenvector `h_i` is picked in the
//! attainable subspace of `λ_i`, greedily the unit vector farthest from the span of those already
//! chosen (a simple stand-in for Kautsky-Nichols-Van Dooren that keeps `V` well conditioned and
//! allows a pole to repeat up to `m` times), and `K = -V^{-T} W_v^T`. The placed spectrum is
//! checked against the request.

use nalgebra::{Complex, DMatrix, DVector};

use crate::linalg;
use crate::observer::DesignError;
use crate::observer::eigenstructure::subspace::{
    attainable_subspace, gain_from_left_eigenvectors, reciprocal_condition,
};

/// Largest accepted distance between a placed and a requested eigenvalue.
const EIGENVALUE_TOLERANCE: f64 = 1e-6;

/// A growing set of left eigenpairs `(λ_i, h_i, w_i)` with `h_i^T (A - K C) = λ_i h_i^T` once
/// `K` is formed.
#[derive(Debug, Clone)]
pub(crate) struct EigenPairs {
    poles: Vec<f64>,
    h: Vec<DVector<f64>>,
    w: Vec<DVector<f64>>,
    /// Orthonormal basis of `span(h_1 ..)`.
    basis: Vec<DVector<f64>>,
}

impl EigenPairs {
    /// An empty set.
    pub(crate) fn new() -> Self {
        Self {
            poles: Vec::new(),
            h: Vec::new(),
            w: Vec::new(),
            basis: Vec::new(),
        }
    }

    /// Adds a pair chosen by the caller.
    pub(crate) fn push(&mut self, pole: f64, h: DVector<f64>, w: DVector<f64>) {
        let mut residual = h.clone();
        for q in &self.basis {
            residual -= q * q.dot(&residual);
        }
        let norm = residual.norm();
        if norm > 0.0 {
            self.basis.push(residual / norm);
        }
        self.poles.push(pole);
        self.h.push(h);
        self.w.push(w);
    }

    /// Adds pole `λ` with the attainable left eigenvector farthest from the current span.
    pub(crate) fn push_greedy(
        &mut self,
        a: &DMatrix<f64>,
        c: &DMatrix<f64>,
        pole: f64,
    ) -> Result<(), DesignError> {
        let (h_basis, w_basis) = attainable_subspace(a, c, pole)?;
        // Orthonormal basis U of the attainable subspace and the map back to coefficients:
        // h_basis = U S V^T, so h = U v is reached by alpha = V S^{-1} v.
        let svd = linalg::svd(&h_basis).ok_or(DesignError::Numerical {
            what: "svd of the attainable subspace",
        })?;
        let (Some(u), Some(v_t)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
            return Err(DesignError::Numerical {
                what: "svd of the attainable subspace",
            });
        };
        let sigma_max = svd.singular_values.iter().copied().fold(0.0, f64::max);
        let rank = svd
            .singular_values
            .iter()
            .filter(|&&s| s > 1e-12 * sigma_max)
            .count();
        if rank == 0 {
            return Err(DesignError::Placement {
                reciprocal_condition: 0.0,
                max_error: f64::NAN,
            });
        }
        let u_r = u.columns(0, rank).into_owned();
        let mut projected = u_r.clone();
        for q in &self.basis {
            let coeffs = q.transpose() * &projected;
            projected -= q * coeffs;
        }
        let proj_svd = linalg::svd(&projected).ok_or(DesignError::Numerical {
            what: "svd of the projected eigenvector space",
        })?;
        let Some(proj_v_t) = proj_svd.v_t.as_ref() else {
            return Err(DesignError::Numerical {
                what: "svd of the projected eigenvector space",
            });
        };
        if proj_svd.singular_values.iter().copied().fold(0.0, f64::max) < 1e-10 {
            // Every attainable vector lies in the span already chosen: V would be singular.
            return Err(DesignError::Placement {
                reciprocal_condition: 0.0,
                max_error: f64::NAN,
            });
        }
        let direction = proj_v_t.row(0).transpose();
        let h = &u_r * &direction;
        let mut s_inv_dir = direction.clone();
        for (idx, value) in s_inv_dir.iter_mut().enumerate() {
            *value /= svd.singular_values[idx];
        }
        let alpha = v_t.rows(0, rank).transpose() * s_inv_dir;
        let w = &w_basis * alpha;
        self.push(pole, h, w);
        Ok(())
    }

    /// The chosen left eigenvectors as the rows of a `k x n_x` matrix.
    pub(crate) fn h_rows(&self, range: std::ops::Range<usize>) -> DMatrix<f64> {
        let n_x = self.h.first().map_or(0, DVector::len);
        let rows: Vec<_> = self
            .h
            .get(range)
            .unwrap_or(&[])
            .iter()
            .map(DVector::transpose)
            .collect();
        if rows.is_empty() {
            DMatrix::zeros(0, n_x)
        } else {
            DMatrix::from_rows(&rows)
        }
    }

    /// `K = -V^{-T} W_v^T` for the `n_x` pairs, with the placed spectrum checked.
    pub(crate) fn gain(
        &self,
        a: &DMatrix<f64>,
        c: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>, DesignError> {
        let n_x = a.nrows();
        if self.h.len() != n_x {
            return Err(DesignError::Length {
                name: "eigenpairs".to_owned(),
                len: self.h.len(),
                expected: n_x,
            });
        }
        let v = DMatrix::from_columns(&self.h);
        let w_v = DMatrix::from_columns(&self.w);
        let k = gain_from_left_eigenvectors(&v, &w_v)?;
        let placed = linalg::eigenvalues(&(a - &k * c)).ok_or(DesignError::Numerical {
            what: "eigenvalues of A - KC",
        })?;
        let requested: Vec<Complex<f64>> =
            self.poles.iter().map(|&p| Complex::new(p, 0.0)).collect();
        let max_error = linalg::spectrum_distance(&placed, &requested);
        if max_error.is_nan() || max_error > EIGENVALUE_TOLERANCE * (1.0 + a.amax()) {
            let reciprocal_condition = reciprocal_condition(&v);
            return Err(DesignError::Placement {
                reciprocal_condition,
                max_error,
            });
        }
        Ok(k)
    }
}

/// Observer gain `K` (`n_x x m`) with `eig(A - K C)` equal to the given real poles.
///
/// # Errors
/// [`DesignError::Placement`] if the pair `(A, C)` does not allow it (unobservable mode, a pole
/// repeated more than `m` times), [`DesignError::Numerical`] on a kernel failure.
pub(crate) fn place_observer_poles(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    poles: &[f64],
) -> Result<DMatrix<f64>, DesignError> {
    if a.nrows() == 0 {
        return Ok(DMatrix::zeros(0, c.nrows()));
    }
    let mut pairs = EigenPairs::new();
    for &pole in poles {
        pairs.push_greedy(a, c, pole)?;
    }
    pairs.gain(a, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn places_distinct_and_repeated_poles_on_a_general_pair() {
        let a = DMatrix::from_row_slice(3, 3, &[0.9, 0.3, -0.2, 0.1, 1.1, 0.4, -0.3, 0.2, 0.5]);
        let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.5, 0.0, 1.0, -0.2]);
        for poles in [[0.1, 0.4, 0.7], [0.5, 0.5, 0.2]] {
            let k = place_observer_poles(&a, &c, &poles).unwrap();
            let placed = linalg::eigenvalues(&(&a - &k * &c)).unwrap();
            let requested: Vec<Complex<f64>> =
                poles.iter().map(|&p| Complex::new(p, 0.0)).collect();
            assert!(linalg::spectrum_distance(&placed, &requested) < 1e-8);
        }
    }

    #[test]
    fn unobservable_pair_is_an_error() {
        // The third state is not seen by C and not coupled to the others.
        let a = DMatrix::from_row_slice(3, 3, &[0.5, 0.1, 0.0, 0.2, 0.3, 0.0, 0.0, 0.0, 0.9]);
        let c = DMatrix::from_row_slice(1, 3, &[1.0, 0.0, 0.0]);
        let res = place_observer_poles(&a, &c, &[0.1, 0.2, 0.3]);
        assert!(matches!(res, Err(DesignError::Placement { .. })), "{res:?}");
    }
}
