//! State-space realisation of the polynomial MIMO ARMAX model (method.md §2, decision 3).
//!
//! The block observer canonical innovations form of `Q(z) y = P(z) u + D_i(z) d` is
//! `x(t+1) = A x(t) + B u(t) + E_i d(t)`, `y(t) = C x(t) + d(t)` with `n_x = n m` states:
//! `A` has `-Q_1 .. -Q_n` in its first block column and `I_m` on the block superdiagonal,
//! `B = [P_1; ..; P_n]`, `E_i = [D_{i,1} - Q_1; ..; D_{i,n} - Q_n]` and `C = [I_m 0 .. 0]`.
//! It realises the left matrix fraction `y = Q^{-1} P u + Q^{-1} D_i d` for full coefficient
//! matrices of any order. [`StateSpace`] also holds general systems
//! `y = C x + F d` (for example the Chen-Patton form `F = 0` of method.md §3.2), on which the
//! designs that do not need the block companion structure run.

mod error;

use nalgebra::{DMatrix, DVector};

pub use error::RealiseError;

use crate::linalg;
use crate::model::MimoArmax;

/// Tolerance of the symmetry and sign checks of `Λ_i`, relative to its largest entry.
const PSD_TOLERANCE: f64 = 1e-10;

/// Structure of a realisation, detected exactly from the entries of `A` and `C`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Structure {
    /// The block observer canonical form of method.md §2: `C = [I_m 0 .. 0]` and `A` has the
    /// identity on its block superdiagonal and zeros elsewhere outside its first block column.
    BlockCompanion {
        /// Polynomial order `n` (`n_x = n m`).
        order: usize,
    },
    /// Any other structure.
    General,
}

/// A linear discrete-time plant with one disturbance distribution per operating region:
/// `x(t+1) = A x + B u + E_i d`, `y = C x + F d`, `E[d d^T] = Λ_i` (method.md §2, §3.1).
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    f: DMatrix<f64>,
    e: Vec<DMatrix<f64>>,
    lambda: Vec<DMatrix<f64>>,
    lambda_sqrt: Vec<DMatrix<f64>>,
    structure: Structure,
}

/// Realises a polynomial model in the block observer canonical innovations form (method.md §2).
///
/// The result has `n_x = n m` states, `F = I_m` and one `E_i` per region of the model.
///
/// # Errors
/// [`RealiseError::NotPositiveSemidefinite`] if some `Λ_i` is not symmetric positive
/// semidefinite, [`RealiseError::Numerical`] if its eigendecomposition does not converge.
pub fn realise(model: &MimoArmax) -> Result<StateSpace, RealiseError> {
    let n = model.order();
    let m = model.n_outputs();
    let r = model.n_inputs();
    let n_x = n * m;
    let q = model.q();
    let p = model.p();
    let mut a = DMatrix::zeros(n_x, n_x);
    let mut b = DMatrix::zeros(n_x, r);
    for (j, (q_j, p_j)) in q.iter().zip(p).enumerate() {
        a.view_mut((j * m, 0), (m, m)).copy_from(&(-q_j));
        if j + 1 < n {
            a.view_mut((j * m, (j + 1) * m), (m, m))
                .fill_with_identity();
        }
        b.view_mut((j * m, 0), (m, r)).copy_from(p_j);
    }
    let mut c = DMatrix::zeros(m, n_x);
    c.view_mut((0, 0), (m, m)).fill_with_identity();
    let mut e = Vec::with_capacity(model.n_regions());
    let mut lambda = Vec::with_capacity(model.n_regions());
    for region_idx in 0..model.n_regions() {
        let (Some(d_i), Some(lambda_i)) = (model.d(region_idx), model.lambda(region_idx)) else {
            return Err(RealiseError::Region {
                index: region_idx,
                n_regions: model.n_regions(),
            });
        };
        let mut e_i = DMatrix::zeros(n_x, m);
        for (j, (d_ij, q_j)) in d_i.iter().zip(q).enumerate() {
            e_i.view_mut((j * m, 0), (m, m)).copy_from(&(d_ij - q_j));
        }
        e.push(e_i);
        lambda.push(lambda_i.clone());
    }
    StateSpace::new(a, b, c, DMatrix::identity(m, m), e, lambda)
}

impl StateSpace {
    /// Builds and validates a plant `x(t+1) = A x + B u + E_i d`, `y = C x + F d`.
    ///
    /// Shapes: `a` is `n_x x n_x`, `b` is `n_x x r`, `c` is `m x n_x`, `f` is `m x q`, every
    /// `e[i]` is `n_x x q` and every `lambda[i]` is `q x q`, symmetric positive semidefinite; at
    /// least one region, `n_x, m, q >= 1` (`r = 0` is allowed). The structure (block companion or
    /// general) is detected from the entries.
    ///
    /// # Errors
    /// [`RealiseError::Empty`], [`RealiseError::Shape`], [`RealiseError::NonFinite`],
    /// [`RealiseError::NoRegion`], [`RealiseError::NotPositiveSemidefinite`] or
    /// [`RealiseError::Numerical`].
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        f: DMatrix<f64>,
        e: Vec<DMatrix<f64>>,
        lambda: Vec<DMatrix<f64>>,
    ) -> Result<Self, RealiseError> {
        let n_x = a.nrows();
        let m = c.nrows();
        let q = f.ncols();
        if n_x == 0 || m == 0 || q == 0 {
            return Err(RealiseError::Empty {
                n_states: n_x,
                n_outputs: m,
                n_disturbances: q,
            });
        }
        linalg::check_matrix("A", &a, n_x, n_x)?;
        linalg::check_matrix("B", &b, n_x, b.ncols())?;
        linalg::check_matrix("C", &c, m, n_x)?;
        linalg::check_matrix("F", &f, m, q)?;
        if e.is_empty() {
            return Err(RealiseError::NoRegion);
        }
        if lambda.len() != e.len() {
            return Err(RealiseError::Shape {
                name: "Lambda (number of regions)".to_owned(),
                rows: lambda.len(),
                cols: 1,
                expected_rows: e.len(),
                expected_cols: 1,
            });
        }
        for (i, e_i) in e.iter().enumerate() {
            linalg::check_matrix(&format!("E_{}", i + 1), e_i, n_x, q)?;
        }
        let mut lambda_sqrt = Vec::with_capacity(lambda.len());
        for (i, l_i) in lambda.iter().enumerate() {
            let name = format!("Lambda_{}", i + 1);
            linalg::check_matrix(&name, l_i, q, q)?;
            lambda_sqrt.push(psd_sqrt(&name, l_i)?);
        }
        let structure = detect_structure(&a, &c);
        Ok(Self {
            a,
            b,
            c,
            f,
            e,
            lambda,
            lambda_sqrt,
            structure,
        })
    }

    /// State matrix `A` (`n_x x n_x`).
    #[must_use]
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// Input matrix `B` (`n_x x r`).
    #[must_use]
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// Output matrix `C` (`m x n_x`).
    #[must_use]
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// Disturbance feedthrough `F` (`m x q`): `I_m` in the innovations form, `0` in the
    /// Chen-Patton form.
    #[must_use]
    pub fn f(&self) -> &DMatrix<f64> {
        &self.f
    }

    /// Disturbance distribution `E_i` of region `region_idx` (0-based), or `None` out of range.
    #[must_use]
    pub fn e(&self, region_idx: usize) -> Option<&DMatrix<f64>> {
        self.e.get(region_idx)
    }

    /// All disturbance distributions `E_1 .. E_M`.
    #[must_use]
    pub fn e_all(&self) -> &[DMatrix<f64>] {
        &self.e
    }

    /// The mean `Ē = (1/M) Σ_i E_i`, the least-squares best single gain (method.md §3.5a).
    #[must_use]
    pub fn e_mean(&self) -> DMatrix<f64> {
        let mut sum = DMatrix::zeros(self.a.nrows(), self.f.ncols());
        for e_i in &self.e {
            sum += e_i;
        }
        sum / self.e.len() as f64
    }

    /// Disturbance covariance `Λ_i` of region `region_idx`, or `None` out of range.
    #[must_use]
    pub fn lambda(&self, region_idx: usize) -> Option<&DMatrix<f64>> {
        self.lambda.get(region_idx)
    }

    /// Symmetric square root `Λ_i^{1/2}` of region `region_idx`, or `None` out of range.
    #[must_use]
    pub fn lambda_sqrt(&self, region_idx: usize) -> Option<&DMatrix<f64>> {
        self.lambda_sqrt.get(region_idx)
    }

    /// Number of states `n_x`.
    #[must_use]
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// Number of outputs `m`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }

    /// Number of inputs `r`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of disturbances `q`.
    #[must_use]
    pub fn n_disturbances(&self) -> usize {
        self.f.ncols()
    }

    /// Number of regions `M`.
    #[must_use]
    pub fn n_regions(&self) -> usize {
        self.e.len()
    }

    /// The detected structure.
    #[must_use]
    pub fn structure(&self) -> Structure {
        self.structure
    }

    /// Polynomial order `n` if the realisation has the block companion structure of §2.
    #[must_use]
    pub fn companion_order(&self) -> Option<usize> {
        match self.structure {
            Structure::BlockCompanion { order } => Some(order),
            Structure::General => None,
        }
    }

    /// `Q_j` (`j = 1..n`) read back from `A` of a block companion realisation, or `None` if the
    /// structure is general or `j` is out of range.
    #[must_use]
    pub fn q_coefficient(&self, j: usize) -> Option<DMatrix<f64>> {
        let order = self.companion_order()?;
        if j == 0 || j > order {
            return None;
        }
        let m = self.n_outputs();
        Some(-self.a.view(((j - 1) * m, 0), (m, m)))
    }
}

/// Symmetric positive semidefinite square root `Λ^{1/2} = V diag(sqrt(max(λ_i, 0))) V^T`; checks
/// symmetry and the sign of the spectrum (tolerance [`PSD_TOLERANCE`] relative to the largest
/// entry).
fn psd_sqrt(name: &str, mat: &DMatrix<f64>) -> Result<DMatrix<f64>, RealiseError> {
    let scale = mat.amax().max(f64::MIN_POSITIVE);
    let asymmetry = (mat - mat.transpose()).amax();
    let (values, vectors) =
        linalg::symmetric_eigen_ascending(mat).ok_or(RealiseError::Numerical {
            what: "eigendecomposition of a covariance",
        })?;
    let min_eigenvalue = values.first().copied().unwrap_or(0.0);
    if asymmetry > PSD_TOLERANCE * scale || min_eigenvalue < -PSD_TOLERANCE * scale {
        return Err(RealiseError::NotPositiveSemidefinite {
            name: name.to_owned(),
            asymmetry,
            min_eigenvalue,
        });
    }
    let roots = DMatrix::from_diagonal(&DVector::from_iterator(
        values.len(),
        values.iter().map(|v| v.max(0.0).sqrt()),
    ));
    Ok(&vectors * roots * vectors.transpose())
}

/// Detects the block companion structure exactly (entries equal to 0 or 1, no tolerance).
fn detect_structure(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Structure {
    let n_x = a.nrows();
    let m = c.nrows();
    if m == 0 || !n_x.is_multiple_of(m) {
        return Structure::General;
    }
    let c_ok = all_entries(c, |row, col, v| v == if row == col { 1.0 } else { 0.0 });
    let a_ok = all_entries(a, |row, col, v| {
        if col < m {
            return true;
        }
        // Block superdiagonal: entry (row, col) is 1 iff col = row + m.
        v == if col == row + m { 1.0 } else { 0.0 }
    });
    if c_ok && a_ok {
        Structure::BlockCompanion { order: n_x / m }
    } else {
        Structure::General
    }
}

/// Whether `pred(row, col, value)` holds for every entry of `mat`.
fn all_entries(mat: &DMatrix<f64>, pred: impl Fn(usize, usize, f64) -> bool) -> bool {
    let n_rows = mat.nrows();
    mat.iter()
        .enumerate()
        .all(|(idx, &v)| pred(idx % n_rows, idx / n_rows, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psd_sqrt_squares_back() {
        let mat = DMatrix::from_row_slice(2, 2, &[2.0, 0.5, 0.5, 1.0]);
        let root = psd_sqrt("L", &mat).unwrap();
        assert!((&root * &root - &mat).amax() < 1e-14);
    }

    #[test]
    fn general_structure_is_detected() {
        let mut a = DMatrix::zeros(4, 4);
        a[(2, 3)] = 0.5;
        let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        assert_eq!(detect_structure(&a, &c), Structure::General);
        let c_bad = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.0]);
        let mut a_ok = DMatrix::zeros(4, 4);
        a_ok[(0, 2)] = 1.0;
        a_ok[(1, 3)] = 1.0;
        assert_eq!(
            detect_structure(&a_ok, &c),
            Structure::BlockCompanion { order: 2 }
        );
        assert_eq!(detect_structure(&a_ok, &c_bad), Structure::General);
    }

    #[test]
    fn bad_shapes_and_values_are_errors() {
        let eye = DMatrix::<f64>::identity(2, 2);
        let res = StateSpace::new(
            eye.clone(),
            DMatrix::zeros(3, 1),
            eye.clone(),
            eye.clone(),
            vec![eye.clone()],
            vec![eye.clone()],
        );
        assert!(matches!(res, Err(RealiseError::Shape { .. })));
        let mut nan = eye.clone();
        nan[(0, 1)] = f64::NAN;
        let res = StateSpace::new(
            nan,
            DMatrix::zeros(2, 1),
            eye.clone(),
            eye.clone(),
            vec![eye.clone()],
            vec![eye.clone()],
        );
        assert!(matches!(res, Err(RealiseError::NonFinite { .. })));
        let neg = -eye.clone();
        let res = StateSpace::new(
            eye.clone(),
            DMatrix::zeros(2, 1),
            eye.clone(),
            eye.clone(),
            vec![eye.clone()],
            vec![neg],
        );
        assert!(matches!(
            res,
            Err(RealiseError::NotPositiveSemidefinite { .. })
        ));
        let res = StateSpace::new(
            eye.clone(),
            DMatrix::zeros(2, 1),
            eye.clone(),
            eye,
            vec![],
            vec![],
        );
        assert!(matches!(res, Err(RealiseError::NoRegion)));
    }
}
