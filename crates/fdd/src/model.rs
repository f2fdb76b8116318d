//! The polynomial MIMO ARMAX model shared by identification and realisation (method.md §0, §1.1):
//!
//! `Q(z) y(t) = P(z) u(t) + D_i(z) d(t)`, with `Q(z) = I + Q_1 z^-1 + .. + Q_n z^-n`,
//! `P(z) = P_1 z^-1 + .. + P_n z^-n` (strictly proper) and one monic `D_i(z)` per operating region,
//! `E[d d^T] = Λ_i` in region `i`. Coefficient matrices are stored as full matrices; the project's
//! identified models have diagonal `Q` and `D_i` (decision 1), but the type does not require it.

use nalgebra::DMatrix;
use thiserror::Error;

/// Invalid shape or value of a polynomial model.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ModelError {
    /// The order `n` is zero or the coefficient lists have different lengths.
    #[error(
        "model order must be at least 1 and equal for Q, P and every D_i (Q has {q}, P has {p}, D has {d})"
    )]
    Order {
        /// Number of Q coefficients.
        q: usize,
        /// Number of P coefficients.
        p: usize,
        /// Number of D coefficients of the offending region.
        d: usize,
    },
    /// A coefficient matrix has the wrong shape.
    #[error("{name} has shape {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    Shape {
        /// Which coefficient, e.g. `"P_2"` or `"D_3,1"`.
        name: String,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
    },
    /// No region was given.
    #[error("a model needs at least one region (one D_i)")]
    NoRegion,
    /// A coefficient is NaN or infinite.
    #[error("{name} has a non-finite entry")]
    NonFinite {
        /// Which coefficient.
        name: String,
    },
}

/// A MIMO ARMAX model with common `Q`, `P` and region-specific `D_i`, `Λ_i`.
#[derive(Debug, Clone, PartialEq)]
pub struct MimoArmax {
    q: Vec<DMatrix<f64>>,
    p: Vec<DMatrix<f64>>,
    d: Vec<Vec<DMatrix<f64>>>,
    lambda: Vec<DMatrix<f64>>,
}

impl MimoArmax {
    /// Builds a model from its coefficients.
    ///
    /// `q[j]` is `Q_{j+1}` (m x m), `p[j]` is `P_{j+1}` (m x r), `d[i][j]` is `D_{i,j+1}` (m x m) and
    /// `lambda[i]` is `Λ_i` (m x m). All lists of coefficients have the same length `n >= 1`.
    pub fn new(
        q: Vec<DMatrix<f64>>,
        p: Vec<DMatrix<f64>>,
        d: Vec<Vec<DMatrix<f64>>>,
        lambda: Vec<DMatrix<f64>>,
    ) -> Result<Self, ModelError> {
        let n = q.len();
        if d.is_empty() {
            return Err(ModelError::NoRegion);
        }
        for d_i in &d {
            if n == 0 || p.len() != n || d_i.len() != n {
                return Err(ModelError::Order {
                    q: n,
                    p: p.len(),
                    d: d_i.len(),
                });
            }
        }
        let m = q[0].nrows();
        let r = p[0].ncols();
        let check = |name: String, mat: &DMatrix<f64>, rows: usize, cols: usize| {
            if mat.nrows() != rows || mat.ncols() != cols {
                return Err(ModelError::Shape {
                    name,
                    rows: mat.nrows(),
                    cols: mat.ncols(),
                    expected_rows: rows,
                    expected_cols: cols,
                });
            }
            if mat.iter().any(|v| !v.is_finite()) {
                return Err(ModelError::NonFinite { name });
            }
            Ok(())
        };
        for (j, q_j) in q.iter().enumerate() {
            check(format!("Q_{}", j + 1), q_j, m, m)?;
        }
        for (j, p_j) in p.iter().enumerate() {
            check(format!("P_{}", j + 1), p_j, m, r)?;
        }
        for (i, d_i) in d.iter().enumerate() {
            for (j, d_ij) in d_i.iter().enumerate() {
                check(format!("D_{},{}", i + 1, j + 1), d_ij, m, m)?;
            }
        }
        if lambda.len() != d.len() {
            return Err(ModelError::Shape {
                name: "Lambda (number of regions)".to_owned(),
                rows: lambda.len(),
                cols: 1,
                expected_rows: d.len(),
                expected_cols: 1,
            });
        }
        for (i, l_i) in lambda.iter().enumerate() {
            check(format!("Lambda_{}", i + 1), l_i, m, m)?;
        }
        Ok(Self { q, p, d, lambda })
    }

    /// Polynomial order `n`.
    #[must_use]
    pub fn order(&self) -> usize {
        self.q.len()
    }

    /// Number of outputs `m`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.q[0].nrows()
    }

    /// Number of inputs `r`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.p[0].ncols()
    }

    /// Number of regions `M`.
    #[must_use]
    pub fn n_regions(&self) -> usize {
        self.d.len()
    }

    /// `Q_1 .. Q_n`.
    #[must_use]
    pub fn q(&self) -> &[DMatrix<f64>] {
        &self.q
    }

    /// `P_1 .. P_n`.
    #[must_use]
    pub fn p(&self) -> &[DMatrix<f64>] {
        &self.p
    }

    /// `D_{i,1} .. D_{i,n}` of region `region_idx` (0-based), or `None` out of range.
    #[must_use]
    pub fn d(&self, region_idx: usize) -> Option<&[DMatrix<f64>]> {
        self.d.get(region_idx).map(Vec::as_slice)
    }

    /// Innovation covariance `Λ_i` of region `region_idx` (0-based), or `None` out of range.
    #[must_use]
    pub fn lambda(&self, region_idx: usize) -> Option<&DMatrix<f64>> {
        self.lambda.get(region_idx)
    }
}
