//! The residual generator runtime of method.md §3.1, shared by every design:
//! `x̂(t+1) = A x̂ + B u + K (y - C x̂)`, `r(t) = W (y - C x̂)`, `x̂(0) = 0` by default.
//!
//! The kernel reads one row `[y(t); u(t); x̂(t)]` and writes `r(t)` and `x̂(t+1)`: the update
//! `x̂(t+1) = K y + B u + A_c x̂` (`A_c = A - K C`) is one dense product of `[K | B | A_c]` with the
//! row (panel kernel of `kernel.rs`), the state columns last, which keeps the step-to-step
//! dependency chain short; the residual is `r = [W | 0 | -H]` times the row. For the block
//! companion realisation of §2 (`C = [I 0 .. 0]`) only the first block column of `A_c` is used
//! (the rest is the block shift, added from the old state), the innovation is `y - x̂^(1)` and
//! `W = I` costs nothing. Online, the row is the state buffer with the sample written into its
//! head; over a record, blocks of 128 samples are transposed into rows and the kernel writes
//! `x̂(t+1)` straight into the tail of the next row. Both run the same kernel, so a record
//! processed sample by sample gives the same bits. Nothing is allocated per sample.

use nalgebra::DMatrix;

use crate::linalg;
use crate::observer::DesignError;
use crate::observer::kernel::PanelMatrix;
use crate::realise::StateSpace;

/// The shortest observer transient of method.md §5, samples.
pub const MIN_TRANSIENT_SAMPLES: usize = 50;

/// Time constants of the slowest error mode in the transient of method.md §5.
const TRANSIENT_TIME_CONSTANTS: f64 = 5.0;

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
    /// `[y(t); u(t); x̂(t)]`.
    z: Vec<f64>,
    /// The second buffer, receiving `x̂(t+1)`.
    z_next: Vec<f64>,
    /// `y - x̂^(1)` (block companion structure with `W != I` only).
    innovation: Vec<f64>,
    /// `m + r`, where `x̂` starts in `z`.
    offset: usize,
}

/// Precomputed data of the per-sample kernel.
#[derive(Debug, Clone, PartialEq)]
struct Kernel {
    n_x: usize,
    m: usize,
    r: usize,
    p: usize,
    companion: bool,
    /// Length of the operand of `update`: `m + r + m` (companion) or `m + r + n_x` (general).
    n_operand: usize,
    /// `[K | B | A_c[:, 0..m]]` (companion) or `[K | B | A_c]` (general).
    update: PanelMatrix,
    /// Companion: `W` applied to the innovation, `None` for `W = I`. General: `[W | 0 | -H]`.
    residual: Option<PanelMatrix>,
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
        let n_state_cols = if companion { m } else { n_x };
        let mut update = DMatrix::zeros(n_x, m + r + n_state_cols);
        update.columns_mut(0, m).copy_from(&k);
        update.columns_mut(m, r).copy_from(sys.b());
        update
            .columns_mut(m + r, n_state_cols)
            .copy_from(&a_c.columns(0, n_state_cols));
        let residual = if companion {
            (w != DMatrix::identity(m, m)).then(|| PanelMatrix::new(&w))
        } else {
            let mut w_h = DMatrix::zeros(w.nrows(), m + r + n_x);
            w_h.columns_mut(0, m).copy_from(&w);
            w_h.columns_mut(m + r, n_x).copy_from(&(-(&w * sys.c())));
            Some(PanelMatrix::new(&w_h))
        };
        let kernel = Kernel {
            n_x,
            m,
            r,
            p: w.nrows(),
            companion,
            n_operand: m + r + n_state_cols,
            update: PanelMatrix::new(&update),
            residual,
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
        let len = self.kernel.m + self.kernel.r + self.kernel.n_x;
        GeneratorState {
            z: vec![0.0; len],
            z_next: vec![0.0; len],
            innovation: vec![0.0; self.kernel.m],
            offset: self.kernel.m + self.kernel.r,
        }
    }

    /// A state with the given `x̂(0)`.
    ///
    /// # Errors
    /// [`DesignError::Length`] or [`DesignError::NonFinite`].
    pub fn state_from(&self, x0: &[f64]) -> Result<GeneratorState, DesignError> {
        check_sample("x0", x0, self.kernel.n_x, 0)?;
        let mut state = self.initial_state();
        let offset = self.kernel.m + self.kernel.r;
        state.z[offset..].copy_from_slice(x0);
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
        self.kernel.load(state, u_t, y_t);
        self.kernel.step(state, r_out);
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
    /// As [`Self::run_from`], and [`DesignError::Shape`] if `out` is not `N x p`. On an error
    /// `state` is unchanged and the content of `out` is unspecified.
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
        check_shape("u", u, n_samples, self.kernel.r)?;
        check_shape("y", y, n_samples, self.kernel.m)?;
        check_shape("out", out, n_samples, self.kernel.p)?;
        if n_samples == 0 {
            return Ok(());
        }
        let (m, r, p) = (self.kernel.m, self.kernel.r, self.kernel.p);
        let offset = m + r;
        let row_len = offset + self.kernel.n_x;
        // Blocks of samples are transposed into rows `[y(t); u(t); x̂(t)]`; the kernel reads row t
        // and writes x̂(t+1) into the tail of row t+1, so nothing is copied per sample.
        let mut rows = vec![0.0; (BLOCK + 1) * row_len];
        let mut residuals = vec![0.0; BLOCK * p];
        let mut innovation = vec![0.0; m];
        rows[offset..row_len].copy_from_slice(&state.z[offset..]);
        let channels: Vec<(&str, &[f64])> = y
            .as_slice()
            .chunks_exact(n_samples)
            .map(|col| ("y", col))
            .chain(u.as_slice().chunks_exact(n_samples).map(|col| ("u", col)))
            .collect();
        let mut out_cols: Vec<&mut [f64]> =
            out.as_mut_slice().chunks_exact_mut(n_samples).collect();
        for start in (0..n_samples).step_by(BLOCK) {
            let len = BLOCK.min(n_samples - start);
            for (channel_idx, &(name, col)) in channels.iter().enumerate() {
                let segment = &col[start..start + len];
                if !linalg::all_finite(segment) {
                    let (t, _) = segment
                        .iter()
                        .enumerate()
                        .find(|(_, v)| !v.is_finite())
                        .unwrap_or((0, &0.0));
                    let col_idx = if name == "y" {
                        channel_idx
                    } else {
                        channel_idx - m
                    };
                    return Err(DesignError::NonFinite {
                        name: name.to_owned(),
                        row: start + t,
                        col: col_idx,
                    });
                }
                for (row, &value) in rows.chunks_exact_mut(row_len).zip(segment) {
                    if let Some(slot) = row.get_mut(channel_idx) {
                        *slot = value;
                    }
                }
            }
            for (t, r_t) in residuals.chunks_exact_mut(p).take(len).enumerate() {
                let (current, following) = rows.split_at_mut((t + 1) * row_len);
                let row = &current[t * row_len..];
                self.kernel
                    .step_row(row, &mut following[offset..row_len], &mut innovation, r_t);
            }
            for (col_idx, col) in out_cols.iter_mut().enumerate() {
                for (slot, r_t) in col[start..start + len]
                    .iter_mut()
                    .zip(residuals.chunks_exact(p))
                {
                    *slot = r_t.get(col_idx).copied().unwrap_or(0.0);
                }
            }
            // Carry x̂ of the first sample of the next block to row 0.
            rows.copy_within(len * row_len + offset..(len + 1) * row_len, offset);
        }
        state.z[offset..].copy_from_slice(&rows[offset..row_len]);
        Ok(())
    }

    /// The observer transient of method.md §5, the first sample whose residual is inspected:
    /// `T0 = max(50, ⌈5 / (-ln ρ(A_c))⌉)`, and `T0 = 50` for `ρ(A_c) = 0` (dead-beat). After `T0`
    /// samples the slowest mode of the estimation error has decayed by at least `e^-5` (below
    /// 0.7 %). The count saturates at `usize::MAX` for `ρ` within rounding of 1.
    ///
    /// # Errors
    /// [`DesignError::Unstable`] unless `ρ(A_c) < 1` (a NaN spectral radius included).
    pub fn transient_samples(&self) -> Result<usize, DesignError> {
        self.require_stable()?;
        let rho = self.spectral_radius;
        if rho <= 0.0 {
            return Ok(MIN_TRANSIENT_SAMPLES);
        }
        // `as` saturates: a huge count stays huge (callers bound the record length).
        let samples = (TRANSIENT_TIME_CONSTANTS / -rho.ln()).ceil() as usize;
        Ok(samples.max(MIN_TRANSIENT_SAMPLES))
    }

    /// Errors with [`DesignError::Unstable`] unless `ρ(A_c) < 1` (false for a NaN).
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
        let len = self.kernel.m + self.kernel.r + self.kernel.n_x;
        if state.z.len() != len
            || state.z_next.len() != len
            || state.offset != self.kernel.m + self.kernel.r
        {
            return Err(DesignError::Length {
                name: "state".to_owned(),
                len: state.z.len(),
                expected: len,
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
        self.z.get(self.offset..).unwrap_or(&[])
    }
}

impl Kernel {
    /// Writes a sample into the head `[y; u]` of the state buffer.
    #[inline]
    fn load(&self, state: &mut GeneratorState, u: &[f64], y: &[f64]) {
        let (z_y, z_rest) = state.z.split_at_mut(self.m);
        z_y.copy_from_slice(y);
        if let Some(z_u) = z_rest.get_mut(..self.r) {
            z_u.copy_from_slice(u);
        }
    }

    /// One step of the online state: the sample is in the head of `z`.
    #[inline]
    fn step(&self, state: &mut GeneratorState, r_out: &mut [f64]) {
        let offset = self.m + self.r;
        let GeneratorState {
            z,
            z_next,
            innovation,
            ..
        } = state;
        self.step_row(z, &mut z_next[offset..], innovation, r_out);
        std::mem::swap(z, z_next);
    }

    /// The kernel: reads `row = [y(t); u(t); x̂(t)]`, writes `r(t)` and `x̂(t+1)`. Fixed
    /// accumulation order; `innovation` is scratch of length `m`.
    #[inline]
    fn step_row(&self, row: &[f64], x_next: &mut [f64], innovation: &mut [f64], r_out: &mut [f64]) {
        let m = self.m;
        let (head, x) = row.split_at(m + self.r);
        if self.companion {
            let y = &head[..m];
            match &self.residual {
                None => {
                    for ((r_k, &y_k), &x_k) in r_out.iter_mut().zip(y).zip(x) {
                        *r_k = y_k - x_k;
                    }
                }
                Some(w) => {
                    for ((e_k, &y_k), &x_k) in innovation.iter_mut().zip(y).zip(x) {
                        *e_k = y_k - x_k;
                    }
                    w.mul_into(innovation, r_out);
                }
            }
            self.update.mul_into(&row[..self.n_operand], x_next);
            for (n_i, &x_shift) in x_next.iter_mut().zip(&x[m..]) {
                *n_i += x_shift;
            }
        } else {
            if let Some(w_h) = &self.residual {
                w_h.mul_into(row, r_out);
            }
            self.update.mul_into(row, x_next);
        }
    }
}

/// Rows of a block in batch mode.
const BLOCK: usize = 128;

/// Checks the shape of a record or an output matrix.
fn check_shape(
    name: &str,
    mat: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), DesignError> {
    if mat.nrows() == rows && mat.ncols() == cols {
        Ok(())
    } else {
        Err(DesignError::Shape {
            name: name.to_owned(),
            rows: mat.nrows(),
            cols: mat.ncols(),
            expected_rows: rows,
            expected_cols: cols,
        })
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-state generator with `A_c = a - k` (`C = 1`, `W = 1`).
    fn scalar_generator(a: f64, k: f64) -> ResidualGenerator {
        let one = DMatrix::from_element(1, 1, 1.0);
        let sys = StateSpace::new(
            DMatrix::from_element(1, 1, a),
            DMatrix::zeros(1, 0),
            one.clone(),
            one.clone(),
            vec![one.clone()],
            vec![one.clone()],
        )
        .unwrap();
        ResidualGenerator::new(&sys, DMatrix::from_element(1, 1, k), one).unwrap()
    }

    #[test]
    fn transient_rule_against_hand_worked_values() {
        // ρ = 0.95: 5 / -ln 0.95 = 5 / 0.051293 = 97.48 -> 98; ρ = 0.99: 5 / 0.0100503 = 497.50
        // -> 498; ρ = 0.999: 5 / 0.00100050 = 4997.50 -> 4998; a negative pole counts by |λ|.
        for (a_c, expected) in [(0.95, 98), (0.99, 498), (-0.99, 498), (0.999, 4998)] {
            let generator = scalar_generator(a_c, 0.0);
            assert_eq!(generator.transient_samples(), Ok(expected), "rho = {a_c}");
        }
        // Below ρ = e^-0.1 = 0.905 the floor of 50 samples holds; ρ = 0 (dead-beat) gives 50.
        for a_c in [0.0, 0.5, 0.9] {
            let generator = scalar_generator(a_c, 0.0);
            assert_eq!(generator.transient_samples(), Ok(MIN_TRANSIENT_SAMPLES));
        }
        for a_c in [1.0, -1.5] {
            let generator = scalar_generator(a_c, 0.0);
            assert!(matches!(
                generator.transient_samples(),
                Err(DesignError::Unstable { .. })
            ));
        }
    }
}
