//! A discrete-time transfer matrix in state-space form, `G(z) = D + C (zI - A)^{-1} B`, and the
//! residual transfer matrices of method.md §3.1 and §3.6:
//! `G_d(i,j) = [W F + H (zI - A_c)^{-1} (E_j - K F)] Λ_j^{1/2}` (design `i`, region `j`) and
//! `G_f(i) = W R2 + H (zI - A_c)^{-1} (R1 - K R2)`.

use nalgebra::{Complex, DMatrix};

use crate::linalg;
use crate::norms::NormError;
use crate::observer::{DesignError, FaultDirections, ResidualGenerator};
use crate::realise::StateSpace;

/// `G(z) = D + C (zI - A)^{-1} B` with `A` `n x n`, `B` `n x s`, `C` `p x n`, `D` `p x s`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferMatrix {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    d: DMatrix<f64>,
    spectral_radius: f64,
}

impl TransferMatrix {
    /// Builds and validates a transfer matrix (`n = 0` states allowed: a static gain).
    ///
    /// # Errors
    /// [`NormError::Design`] wrapping a shape or non-finite error, [`NormError::Numerical`] if
    /// the eigenvalues of `A` cannot be computed.
    pub fn new(
        a: DMatrix<f64>,
        b: DMatrix<f64>,
        c: DMatrix<f64>,
        d: DMatrix<f64>,
    ) -> Result<Self, NormError> {
        let n = a.nrows();
        linalg::check_matrix("A", &a, n, n)?;
        linalg::check_matrix("B", &b, n, b.ncols())?;
        linalg::check_matrix("C", &c, c.nrows(), n)?;
        linalg::check_matrix("D", &d, c.nrows(), b.ncols())?;
        let spectral_radius = linalg::spectral_radius(&a).ok_or(NormError::Numerical {
            what: "eigenvalues of A",
        })?;
        Ok(Self {
            a,
            b,
            c,
            d,
            spectral_radius,
        })
    }

    /// `G_d(i,j) = [W F + H (zI - A_c)^{-1} (E_j - K F)] Λ_j^{1/2}`: disturbance to residual of
    /// `generator` in region `region_idx` of `sys`, for a unit-covariance input.
    ///
    /// # Errors
    /// [`NormError::Design`] with [`DesignError::Region`] out of range or a shape mismatch
    /// between `sys` and `generator`.
    pub fn disturbance(
        sys: &StateSpace,
        generator: &ResidualGenerator,
        region_idx: usize,
    ) -> Result<Self, NormError> {
        let region_error = DesignError::Region {
            index: region_idx,
            n_regions: sys.n_regions(),
        };
        let (Some(e_j), Some(root)) = (sys.e(region_idx), sys.lambda_sqrt(region_idx)) else {
            return Err(region_error.into());
        };
        check_compatible(sys, generator)?;
        let b = (e_j - generator.k() * sys.f()) * root;
        let d = generator.w() * sys.f() * root;
        Self::new(generator.a_c().clone(), b, generator.h(), d)
    }

    /// `G_f(i) = W R2 + H (zI - A_c)^{-1} (R1 - K R2)`: fault to residual, one column per fault.
    ///
    /// # Errors
    /// [`NormError::Design`] with a shape mismatch between `faults` and `generator`.
    pub fn fault(
        generator: &ResidualGenerator,
        faults: &FaultDirections,
    ) -> Result<Self, NormError> {
        linalg::check_matrix("R1", faults.r1(), generator.n_states(), faults.n_faults())?;
        linalg::check_matrix("R2", faults.r2(), generator.n_outputs(), faults.n_faults())?;
        let b = faults.r1() - generator.k() * faults.r2();
        let d = generator.w() * faults.r2();
        Self::new(generator.a_c().clone(), b, generator.h(), d)
    }

    /// `G(e^{jω})` (`p x s`, complex), by a complex LU solve of `(e^{jω} I - A) X = B`.
    ///
    /// # Errors
    /// [`NormError::Singular`] if `e^{jω}` is an eigenvalue of `A`.
    pub fn frequency_response(&self, omega_rad: f64) -> Result<DMatrix<Complex<f64>>, NormError> {
        ComplexForm::new(self).response(omega_rad)
    }

    /// State matrix `A`.
    #[must_use]
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// Input matrix `B`.
    #[must_use]
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// Output matrix `C`.
    #[must_use]
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// Direct term `D = g(0)`.
    #[must_use]
    pub fn d(&self) -> &DMatrix<f64> {
        &self.d
    }

    /// Number of states `n`.
    #[must_use]
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// Number of outputs `p`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.c.nrows()
    }

    /// Number of inputs `s`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Spectral radius of `A`.
    #[must_use]
    pub fn spectral_radius(&self) -> f64 {
        self.spectral_radius
    }

    /// Errors unless `A` is strictly stable.
    pub(crate) fn require_stable(&self) -> Result<(), NormError> {
        if self.spectral_radius < 1.0 {
            Ok(())
        } else {
            Err(NormError::Unstable {
                spectral_radius: self.spectral_radius,
            })
        }
    }

    /// The input columns `start .. start + width` (`G E` with `E` a column selection), sharing
    /// `A`, `C` and the spectral radius; `None` out of range.
    pub(crate) fn columns(&self, start: usize, width: usize) -> Option<Self> {
        if start.checked_add(width)? > self.n_inputs() {
            return None;
        }
        Some(Self {
            a: self.a.clone(),
            b: self.b.columns(start, width).into_owned(),
            c: self.c.clone(),
            d: self.d.columns(start, width).into_owned(),
            spectral_radius: self.spectral_radius,
        })
    }

    /// The blocks side by side, `[G_1 | G_2 | ..]`, with `A` and `C` of the first (callers pass
    /// blocks that share them); `None` for no block.
    pub(crate) fn hstack(blocks: &[&Self]) -> Option<Self> {
        let first = blocks.first()?;
        let n_cols = blocks.iter().map(|g| g.n_inputs()).sum::<usize>();
        let mut b = DMatrix::zeros(first.n_states(), n_cols);
        let mut d = DMatrix::zeros(first.n_outputs(), n_cols);
        let mut col = 0;
        for g in blocks {
            b.columns_mut(col, g.n_inputs()).copy_from(&g.b);
            d.columns_mut(col, g.n_inputs()).copy_from(&g.d);
            col += g.n_inputs();
        }
        Some(Self {
            a: first.a.clone(),
            b,
            c: first.c.clone(),
            d,
            spectral_radius: first.spectral_radius,
        })
    }
}

/// Shapes of the generator must be those of the system.
fn check_compatible(sys: &StateSpace, generator: &ResidualGenerator) -> Result<(), NormError> {
    linalg::check_matrix("K", generator.k(), sys.n_states(), sys.n_outputs())?;
    Ok(())
}

/// The matrices converted to complex once, for frequency sweeps.
pub(crate) struct ComplexForm {
    a: DMatrix<Complex<f64>>,
    b: DMatrix<Complex<f64>>,
    c: DMatrix<Complex<f64>>,
    d: DMatrix<Complex<f64>>,
}

impl ComplexForm {
    pub(crate) fn new(g: &TransferMatrix) -> Self {
        let to_c = |m: &DMatrix<f64>| m.map(|v| Complex::new(v, 0.0));
        Self {
            a: to_c(&g.a),
            b: to_c(&g.b),
            c: to_c(&g.c),
            d: to_c(&g.d),
        }
    }

    /// `G(e^{jω}) = D + C (e^{jω} I - A)^{-1} B`.
    pub(crate) fn response(&self, omega_rad: f64) -> Result<DMatrix<Complex<f64>>, NormError> {
        let n = self.a.nrows();
        if n == 0 {
            return Ok(self.d.clone());
        }
        let z = Complex::new(omega_rad.cos(), omega_rad.sin());
        let resolvent = DMatrix::from_diagonal_element(n, n, z) - &self.a;
        let x = resolvent
            .lu()
            .solve(&self.b)
            .ok_or(NormError::Singular { omega_rad })?;
        Ok(&self.d + &self.c * x)
    }
}
