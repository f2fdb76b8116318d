//! The residual generator runtime of method.md §3.1, shared by every design:
//! `x̂(t+1) = A x̂ + B u + K (y - C x̂)`, `r(t) = W (y - C x̂)`, `x̂(0) = 0` by default.
//!
//! The update is evaluated as `x̂(t+1) = A_c x̂ + B u + K y` with `A_c = A - K C`, from one dense
//! column-major matrix `[A_c | B | K]` applied as a sequence of axpy operations (each over the
//! `n_x` contiguous entries of a column, which the compiler vectorises). For the block companion
//! realisation of §2 (`C = [I 0 .. 0]`) only the first block column of `A_c` is stored: the rest is
//! the block shift, applied as a copy, and the innovation is `y - x̂^(1)`. Records and online use
//! run the same kernel, so a record processed sample by sample gives the same bits.

use nalgebra::DMatrix;

use crate::observer::DesignError;
use crate::observer::linalg;
use crate::realise::StateSpace;

/// A residual generator `(A, B, C, K, W)` ready to run on data.
#[derive(Debug, Clone, PartialEq)]
pub struct ResidualGenerator {
    a_c: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    k: DMatrix<f64>,
    w: DMatrix<f64>,
    spectral_radius: f64,
    kernel: Kernel,
}

/// The state of a running generator: the estimate `x̂(t)` and scratch space, so that a step
/// allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratorState {
    x: Vec<f64>,
    next: Vec<f64>,
    innovation: Vec<f64>,
}

/// Precomputed column-major data of the per-sample kernel.
#[derive(Debug, Clone, PartialEq)]
struct Kernel {
    n_x: usize,
    m: usize,
    p: usize,
    companion: bool,
    /// `[A_c[:, 0..m] | B | K]` (companion) or `[A_c | B | K]` (general), column-major.
    update: Vec<f64>,
    /// `C` column-major (general structure only).
    c: Vec<f64>,
    /// `W` column-major, or `None` when `W = I`.
    w: Option<Vec<f64>>,
}

impl ResidualGenerator {
    /// Builds the generator of plant `sys` with observer gain `k` (`n_x x m`) and residual
    /// weighting `w` (`p x m`, `p >= 1`). Stability is not required here (the designs check it);
    /// see [`Self::spectral_radius`].
    ///
    /// # Errors
    /// [`DesignError::Shape`], [`DesignError::NonFinite`], or [`DesignError::Numerical`] if the
    /// eigenvalues of `A - K C` cannot be computed.
    pub fn new(sys: &StateSpace, k: DMatrix<f64>, w: DMatrix<f64>) -> Result<Self, DesignError> {
        let n_x = sys.n_states();
        let m = sys.n_outputs();
        let r = sys.n_inputs();
        linalg::check_matrix("K", &k, n_x, m)?;
        if w.nrows() == 0 {
            return Err(DesignError::Shape {
                name: "W".to_owned(),
                rows: 0,
                cols: w.ncols(),
                expected_rows: 1,
                expected_cols: m,
            });
        }
        linalg::check_matrix("W", &w, w.nrows(), m)?;
        let a_c = sys.a() - &k * sys.c();
        let spectral_radius = linalg::spectral_radius(&a_c).ok_or(DesignError::Numerical {
            what: "eigenvalues of A - KC",
        })?;
        let companion = sys.companion_order().is_some();
        let first_cols = if companion { m } else { n_x };
        let mut update = Vec::with_capacity(n_x * (first_cols + r + m));
        update.extend_from_slice(a_c.columns(0, first_cols).into_owned().as_slice());
        update.extend_from_slice(sys.b().as_slice());
        update.extend_from_slice(k.as_slice());
        let w_kernel = if w == DMatrix::identity(m, m) {
            None
        } else {
            Some(w.as_slice().to_vec())
        };
        let kernel = Kernel {
            n_x,
            m,
            p: w.nrows(),
            companion,
            update,
            c: if companion {
                Vec::new()
            } else {
                sys.c().as_slice().to_vec()
            },
            w: w_kernel,
        };
        Ok(Self {
            a_c,
            b: sys.b().clone(),
            c: sys.c().clone(),
            k,
            w,
            spectral_radius,
            kernel,
        })
    }

    /// Observer gain `K` (`n_x x m`).
    #[must_use]
    pub fn k(&self) -> &DMatrix<f64> {
        &self.k
    }

    /// Residual weighting `W` (`p x m`).
    #[must_use]
    pub fn w(&self) -> &DMatrix<f64> {
        &self.w
    }

    /// Error dynamics `A_c = A - K C`.
    #[must_use]
    pub fn a_c(&self) -> &DMatrix<f64> {
        &self.a_c
    }

    /// Input matrix `B` of the plant.
    #[must_use]
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// Output matrix `C` of the plant.
    #[must_use]
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }

    /// `H = W C` (`p x n_x`).
    #[must_use]
    pub fn h(&self) -> DMatrix<f64> {
        &self.w * &self.c
    }

    /// Spectral radius of `A_c`.
    #[must_use]
    pub fn spectral_radius(&self) -> f64 {
        self.spectral_radius
    }

    /// Number of states `n_x`.
    #[must_use]
    pub fn n_states(&self) -> usize {
        self.kernel.n_x
    }

    /// Number of outputs `m`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.kernel.m
    }

    /// Number of inputs `r`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of residuals `p`.
    #[must_use]
    pub fn n_residuals(&self) -> usize {
        self.kernel.p
    }

    /// A state with `x̂(0) = 0`.
    #[must_use]
    pub fn initial_state(&self) -> GeneratorState {
        GeneratorState {
            x: vec![0.0; self.kernel.n_x],
            next: vec![0.0; self.kernel.n_x],
            innovation: vec![0.0; self.kernel.m],
        }
    }

    /// A state with the given `x̂(0)`.
    ///
    /// # Errors
    /// [`DesignError::Length`] or [`DesignError::NonFinite`].
    pub fn state_from(&self, x0: &[f64]) -> Result<GeneratorState, DesignError> {
        check_sample("x0", x0, self.kernel.n_x, 0)?;
        let mut state = self.initial_state();
        state.x.copy_from_slice(x0);
        Ok(state)
    }

    /// One online step: writes `r(t) = W (y_t - C x̂(t))` into `r_out` and advances the state to
    /// `x̂(t+1)`. Allocates nothing.
    ///
    /// # Errors
    /// [`DesignError::Length`] if a slice has the wrong length (the state included),
    /// [`DesignError::NonFinite`] if `u_t` or `y_t` has a NaN or infinite entry; the state is left
    /// unchanged then.
    pub fn step(
        &self,
        state: &mut GeneratorState,
        u_t: &[f64],
        y_t: &[f64],
        r_out: &mut [f64],
    ) -> Result<(), DesignError> {
        self.check_state(state)?;
        check_sample("u_t", u_t, self.n_inputs(), 0)?;
        check_sample("y_t", y_t, self.kernel.m, 0)?;
        if r_out.len() != self.kernel.p {
            return Err(DesignError::Length {
                name: "r_out".to_owned(),
                len: r_out.len(),
                expected: self.kernel.p,
            });
        }
        self.kernel.step(state, u_t, y_t, r_out);
        Ok(())
    }

    /// Runs over a whole record from `x̂(0) = 0`: `u` is `N x r`, `y` is `N x m` (one column per
    /// channel); returns the `N x p` residuals.
    ///
    /// # Errors
    /// [`DesignError::Shape`], [`DesignError::Samples`] or [`DesignError::NonFinite`] (naming the
    /// sample and the channel).
    pub fn run(&self, u: &DMatrix<f64>, y: &DMatrix<f64>) -> Result<DMatrix<f64>, DesignError> {
        let mut state = self.initial_state();
        self.run_from(&mut state, u, y)
    }

    /// Runs over a record continuing from `state`, which is left at the end of the record.
    ///
    /// # Errors
    /// As [`Self::run`], and [`DesignError::Length`] for a state of another generator size.
    pub fn run_from(
        &self,
        state: &mut GeneratorState,
        u: &DMatrix<f64>,
        y: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>, DesignError> {
        let mut out = DMatrix::zeros(y.nrows(), self.kernel.p);
        self.run_into(state, u, y, &mut out)?;
        Ok(out)
    }

    /// Runs over a record continuing from `state`, writing the `N x p` residuals into `out`
    /// (preallocated, reusable across records).
    ///
    /// # Errors
    /// As [`Self::run_from`], and [`DesignError::Shape`] if `out` is not `N x p`.
    pub fn run_into(
        &self,
        state: &mut GeneratorState,
        u: &DMatrix<f64>,
        y: &DMatrix<f64>,
        out: &mut DMatrix<f64>,
    ) -> Result<(), DesignError> {
        self.check_state(state)?;
        let n_samples = y.nrows();
        if u.nrows() != n_samples {
            return Err(DesignError::Samples {
                n_input_samples: u.nrows(),
                n_output_samples: n_samples,
            });
        }
        linalg::check_matrix("u", u, n_samples, self.n_inputs())?;
        linalg::check_matrix("y", y, n_samples, self.kernel.m)?;
        if out.nrows() != n_samples || out.ncols() != self.kernel.p {
            return Err(DesignError::Shape {
                name: "out".to_owned(),
                rows: out.nrows(),
                cols: out.ncols(),
                expected_rows: n_samples,
                expected_cols: self.kernel.p,
            });
        }
        if n_samples == 0 {
            return Ok(());
        }
        let u_cols: Vec<&[f64]> = u.as_slice().chunks_exact(n_samples).collect();
        let y_cols: Vec<&[f64]> = y.as_slice().chunks_exact(n_samples).collect();
        let mut out_cols: Vec<&mut [f64]> =
            out.as_mut_slice().chunks_exact_mut(n_samples).collect();
        let mut u_t = vec![0.0; self.n_inputs()];
        let mut y_t = vec![0.0; self.kernel.m];
        let mut r_t = vec![0.0; self.kernel.p];
        for t in 0..n_samples {
            gather(&u_cols, t, &mut u_t);
            gather(&y_cols, t, &mut y_t);
            self.kernel.step(state, &u_t, &y_t, &mut r_t);
            for (col, &r_j) in out_cols.iter_mut().zip(&r_t) {
                if let Some(slot) = col.get_mut(t) {
                    *slot = r_j;
                }
            }
        }
        Ok(())
    }

    /// Errors with [`DesignError::Unstable`] unless `ρ(A_c) < 1`.
    pub(crate) fn require_stable(&self) -> Result<(), DesignError> {
        if self.spectral_radius < 1.0 {
            Ok(())
        } else {
            Err(DesignError::Unstable {
                spectral_radius: self.spectral_radius,
            })
        }
    }

    fn check_state(&self, state: &GeneratorState) -> Result<(), DesignError> {
        if state.x.len() != self.kernel.n_x || state.next.len() != self.kernel.n_x {
            return Err(DesignError::Length {
                name: "state".to_owned(),
                len: state.x.len(),
                expected: self.kernel.n_x,
            });
        }
        if state.innovation.len() != self.kernel.m {
            return Err(DesignError::Length {
                name: "state innovation".to_owned(),
                len: state.innovation.len(),
                expected: self.kernel.m,
            });
        }
        Ok(())
    }
}

impl GeneratorState {
    /// The current estimate `x̂(t)`.
    #[must_use]
    pub fn x(&self) -> &[f64] {
        &self.x
    }
}

impl Kernel {
    /// One step on validated lengths. Fixed accumulation order.
    #[inline]
    fn step(&self, state: &mut GeneratorState, u: &[f64], y: &[f64], r_out: &mut [f64]) {
        let n_x = self.n_x;
        let m = self.m;
        let GeneratorState {
            x,
            next,
            innovation,
        } = state;
        // Innovation e = y - C x̂.
        if self.companion {
            for ((e_k, &y_k), &x_k) in innovation.iter_mut().zip(y).zip(x.iter()) {
                *e_k = y_k - x_k;
            }
        } else {
            innovation.copy_from_slice(y);
            for (col, &x_j) in self.c.chunks_exact(m).zip(x.iter()) {
                for (e_k, &c_kj) in innovation.iter_mut().zip(col) {
                    *e_k -= c_kj * x_j;
                }
            }
        }
        // Residual r = W e.
        match &self.w {
            None => r_out.copy_from_slice(innovation),
            Some(w) => {
                r_out.fill(0.0);
                for (col, &e_k) in w.chunks_exact(self.p).zip(innovation.iter()) {
                    axpy(r_out, col, e_k);
                }
            }
        }
        // Update x̂(t+1) = A_c x̂ + B u + K y.
        let mut cols = self.update.chunks_exact(n_x);
        if self.companion {
            let (head, tail) = next.split_at_mut(n_x - m);
            head.copy_from_slice(&x[m..]);
            tail.fill(0.0);
            for (col, &x_j) in cols.by_ref().zip(&x[..m]) {
                axpy(next, col, x_j);
            }
        } else {
            next.fill(0.0);
            for (col, &x_j) in cols.by_ref().zip(x.iter()) {
                axpy(next, col, x_j);
            }
        }
        for (col, &u_l) in cols.by_ref().zip(u) {
            axpy(next, col, u_l);
        }
        for (col, &y_k) in cols.zip(y) {
            axpy(next, col, y_k);
        }
        std::mem::swap(x, next);
    }
}

/// `acc += col * scale`, elementwise over the common length.
#[inline(always)]
fn axpy(acc: &mut [f64], col: &[f64], scale: f64) {
    for (a, &c) in acc.iter_mut().zip(col) {
        *a += c * scale;
    }
}

/// Copies sample `t` of every column into `out`.
#[inline(always)]
fn gather(cols: &[&[f64]], t: usize, out: &mut [f64]) {
    for (slot, col) in out.iter_mut().zip(cols) {
        *slot = col.get(t).copied().unwrap_or(0.0);
    }
}

/// Checks the length and the finiteness of one sample.
fn check_sample(
    name: &str,
    values: &[f64],
    expected: usize,
    row: usize,
) -> Result<(), DesignError> {
    if values.len() != expected {
        return Err(DesignError::Length {
            name: name.to_owned(),
            len: values.len(),
            expected,
        });
    }
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(col) => Err(DesignError::NonFinite {
            name: name.to_owned(),
            row,
            col,
        }),
    }
}
