//! Streaming least squares by blocked Householder QR (method.md §1.2, §7: "solve the GN and
//! least-squares problems with QR of the stacked regressor; do not form ψ^T ψ").
//!
//! Rows `[x(t)^T, y(t)]` are written into a column-major block of a few hundred rows; each full
//! block is folded into the running upper-triangular factor `[R z; 0 ρ]` by Householder
//! reflections that exploit the triangular top. The tall matrix is never stored, the Gram matrix
//! is never formed, and the work is `2 N (p+1)^2` flops in cache-sized pieces. The factor gives the
//! least-squares solution `R θ = z`, the residual sum of squares `ρ^2`, the Levenberg-Marquardt
//! step `min ||R Δ - z||^2 + μ ||S Δ||^2` with `S = diag(column norms)`, and `(X^T X)^{-1} = R^{-1} R^{-T}`.

use nalgebra::DMatrix;

/// Relative tolerance on `|R_jj| / ||x_j||` below which column `j` counts as dependent.
const RANK_TOL: f64 = 1e-9;

/// Running QR factor of a stacked least-squares problem with `n_params` unknowns.
#[derive(Debug, Clone)]
pub(crate) struct QrAccumulator {
    n_params: usize,
    /// `width x width` upper-triangular factor, column-major, `width = n_params + 1` (last column: rhs).
    r: Vec<f64>,
    /// Running sum of squares of every column (regressors and rhs).
    col_sq: Vec<f64>,
    /// Column-major block of pending rows, `capacity x width`.
    block: Vec<f64>,
    capacity: usize,
    n_rows: usize,
}

impl QrAccumulator {
    /// An empty accumulator for `n_params` unknowns.
    pub(crate) fn new(n_params: usize) -> Self {
        let width = n_params + 1;
        let capacity = (4096 / width).clamp(32, 1024) & !7;
        Self {
            n_params,
            r: vec![0.0; width * width],
            col_sq: vec![0.0; width],
            block: vec![0.0; capacity * width],
            capacity,
            n_rows: 0,
        }
    }

    /// Forgets all rows.
    pub(crate) fn reset(&mut self) {
        self.r.iter_mut().for_each(|v| *v = 0.0);
        self.col_sq.iter_mut().for_each(|v| *v = 0.0);
        self.n_rows = 0;
    }

    /// Rows per block: callers write at most this many rows before [`QrAccumulator::fold`].
    pub(crate) fn capacity(&self) -> usize {
        self.capacity
    }

    /// Number of unknowns.
    pub(crate) fn n_params(&self) -> usize {
        self.n_params
    }

    /// Column `col_idx` of the pending block (`n_params` is the right-hand side), `capacity` long.
    pub(crate) fn column_mut(&mut self, col_idx: usize) -> &mut [f64] {
        let start = col_idx * self.capacity;
        &mut self.block[start..start + self.capacity]
    }

    /// Folds the first `n_rows` rows of the pending block into the factor.
    pub(crate) fn fold(&mut self, n_rows: usize) {
        let n_rows = n_rows.min(self.capacity);
        let width = self.n_params + 1;
        for (j, sq) in self.col_sq.iter_mut().enumerate() {
            let col = &self.block[j * self.capacity..j * self.capacity + n_rows];
            *sq += dot(col, col);
        }
        fold_rows(&mut self.r, width, &mut self.block, self.capacity, n_rows);
        self.n_rows += n_rows;
    }

    /// Rows folded so far.
    #[cfg(test)]
    pub(crate) fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// Residual sum of squares of the least-squares solution, `ρ^2`.
    pub(crate) fn rss(&self) -> f64 {
        let width = self.n_params + 1;
        self.r[width * width - 1].powi(2)
    }

    /// The first regressor column that is numerically dependent on the previous ones, if any.
    pub(crate) fn dependent_column(&self) -> Option<usize> {
        let width = self.n_params + 1;
        (0..self.n_params).find(|&j| {
            let norm = self.col_sq[j].sqrt();
            let diag = self.r[j * width + j].abs();
            diag.is_nan() || diag <= RANK_TOL * norm || norm == 0.0
        })
    }

    /// The least-squares solution `R θ = z`, or the index of a dependent column.
    pub(crate) fn solve(&self) -> Result<Vec<f64>, usize> {
        if let Some(j) = self.dependent_column() {
            return Err(j);
        }
        let width = self.n_params + 1;
        Ok(back_substitute(&self.r, width, self.n_params))
    }

    /// The Levenberg-Marquardt step: the minimiser of `||R Δ - z||^2 + μ Σ_j ||x_j||^2 Δ_j^2`, i.e.
    /// `(X^T X + μ diag(X^T X)) Δ = X^T y` solved by a QR of the augmented triangle.
    pub(crate) fn solve_damped(&self, mu: f64) -> Result<Vec<f64>, usize> {
        let p = self.n_params;
        let width = p + 1;
        if let Some(j) = (0..p).find(|&j| self.col_sq[j] == 0.0) {
            return Err(j);
        }
        let mut r = self.r.clone();
        let mut block = vec![0.0; p * width];
        for j in 0..p {
            block[j * p + j] = (mu * self.col_sq[j]).sqrt();
        }
        fold_rows(&mut r, width, &mut block, p, p);
        let res = back_substitute(&r, width, p);
        if res.iter().all(|v| v.is_finite()) {
            Ok(res)
        } else {
            Err(0)
        }
    }

    /// `(X^T X)^{-1} = R^{-1} R^{-T}` (the unscaled parameter covariance), or `None` if `R` is singular.
    pub(crate) fn inverse_gram(&self) -> Option<DMatrix<f64>> {
        let p = self.n_params;
        let width = p + 1;
        let r = DMatrix::from_fn(
            p,
            p,
            |i, j| if i <= j { self.r[j * width + i] } else { 0.0 },
        );
        let r_inv = r.solve_upper_triangular(&DMatrix::identity(p, p))?;
        let res = &r_inv * r_inv.transpose();
        res.iter().all(|v| v.is_finite()).then_some(res)
    }
}

/// Householder fold of `n_rows` rows of `block` (column-major, leading dimension `ld`) into the
/// upper-triangular `r` (`width x width`, column-major). On return the block is overwritten.
fn fold_rows(r: &mut [f64], width: usize, block: &mut [f64], ld: usize, n_rows: usize) {
    if n_rows == 0 {
        return;
    }
    for j in 0..width {
        let (left, right) = block.split_at_mut((j + 1) * ld);
        let v = &mut left[j * ld..j * ld + n_rows];
        let sigma = dot(v, v);
        if sigma == 0.0 {
            continue;
        }
        let alpha = r[j * width + j];
        let norm = (alpha * alpha + sigma).sqrt();
        let beta = if alpha >= 0.0 { -norm } else { norm };
        // Reflector H = I - tau u u^T with u = [1; v / (alpha - beta)] maps [alpha; v] to [beta; 0].
        let v0 = alpha - beta;
        let tau = -v0 / beta;
        let inv_v0 = 1.0 / v0;
        v.iter_mut().for_each(|x| *x *= inv_v0);
        r[j * width + j] = beta;
        // Apply H to the trailing columns in groups of 4, 2 and 1, so `v` is read once per group.
        let trailing = &mut right[..(width - j - 1) * ld];
        let mut groups4 = trailing.chunks_exact_mut(4 * ld);
        let mut k = j + 1;
        for group in &mut groups4 {
            reflect_group::<4>(group, ld, n_rows, v, tau, r, width, j, k);
            k += 4;
        }
        let mut groups2 = groups4.into_remainder().chunks_exact_mut(2 * ld);
        for group in &mut groups2 {
            reflect_group::<2>(group, ld, n_rows, v, tau, r, width, j, k);
            k += 2;
        }
        for group in groups2.into_remainder().chunks_exact_mut(ld) {
            reflect_group::<1>(group, ld, n_rows, v, tau, r, width, j, k);
            k += 1;
        }
    }
}

/// Applies the reflector `(tau, [1; v])` of column `j` to the `K` columns `k..k+K` stored in
/// `group` (leading dimension `ld`) and to their entries in row `j` of `r`.
#[allow(clippy::too_many_arguments)]
fn reflect_group<const K: usize>(
    group: &mut [f64],
    ld: usize,
    n_rows: usize,
    v: &[f64],
    tau: f64,
    r: &mut [f64],
    width: usize,
    j: usize,
    k: usize,
) {
    let mut chunks = group.chunks_exact_mut(ld);
    let mut cols: [&mut [f64]; K] =
        std::array::from_fn(|_| chunks.next().map(|c| &mut c[..n_rows]).unwrap_or_default());
    let n = v.len().min(n_rows);
    let n4 = n - n % 4;
    // s_q = tau (r_jq + v·c_q), four rows at a time with independent partial sums.
    let mut acc = [[0.0; 4]; K];
    for i in (0..n4).step_by(4) {
        let x = &v[i..i + 4];
        for (acc_q, col) in acc.iter_mut().zip(cols.iter()) {
            let c = &col[i..i + 4];
            for l in 0..4 {
                acc_q[l] += x[l] * c[l];
            }
        }
    }
    let mut s = [0.0; K];
    for (q, (s_q, acc_q)) in s.iter_mut().zip(&acc).enumerate() {
        let mut d = (acc_q[0] + acc_q[1]) + (acc_q[2] + acc_q[3]);
        for i in n4..n {
            d += v[i] * cols[q][i];
        }
        let r_jq = &mut r[(k + q) * width + j];
        *s_q = tau * (*r_jq + d);
        *r_jq -= *s_q;
    }
    // c_q -= s_q v.
    for i in (0..n4).step_by(4) {
        let x = &v[i..i + 4];
        for (col, s_q) in cols.iter_mut().zip(&s) {
            let c = &mut col[i..i + 4];
            for l in 0..4 {
                c[l] -= s_q * x[l];
            }
        }
    }
    for (col, s_q) in cols.iter_mut().zip(&s) {
        for i in n4..n {
            col[i] -= s_q * v[i];
        }
    }
}

/// Solves the leading `p x p` triangle of `r` against its column `p`.
fn back_substitute(r: &[f64], width: usize, p: usize) -> Vec<f64> {
    let mut x: Vec<f64> = (0..p).map(|i| r[p * width + i]).collect();
    for i in (0..p).rev() {
        let mut s = x[i];
        for k in (i + 1)..p {
            s -= r[k * width + i] * x[k];
        }
        x[i] = s / r[i * width + i];
    }
    x
}

/// Dot product with eight independent partial sums (a fixed order, so results are reproducible).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    let mut s = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        s += x * y;
    }
    s
}

#[cfg(test)]
mod tests {
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    fn accumulate(x: &DMatrix<f64>, y: &[f64]) -> QrAccumulator {
        let p = x.ncols();
        let mut acc = QrAccumulator::new(p);
        let cap = acc.capacity();
        let mut start = 0;
        while start < x.nrows() {
            let len = cap.min(x.nrows() - start);
            for j in 0..p {
                let col = acc.column_mut(j);
                for i in 0..len {
                    col[i] = x[(start + i, j)];
                }
            }
            acc.column_mut(p)[..len].copy_from_slice(&y[start..start + len]);
            acc.fold(len);
            start += len;
        }
        acc
    }

    #[test]
    fn streaming_qr_matches_dense_svd_solution() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (n, p) = (1000, 6);
        let x = DMatrix::from_fn(n, p, |_, _| rng.random::<f64>() - 0.5);
        let theta = [1.0, -2.0, 0.5, 0.25, 3.0, -0.7];
        let y: Vec<f64> = (0..n)
            .map(|t| {
                (0..p).map(|j| x[(t, j)] * theta[j]).sum::<f64>()
                    + 0.01 * (rng.random::<f64>() - 0.5)
            })
            .collect();
        let acc = accumulate(&x, &y);
        assert_eq!(acc.n_rows(), n);
        let est = acc.solve().unwrap();
        let yv = nalgebra::DVector::from_vec(y.clone());
        let reference = x.clone().svd(true, true).solve(&yv, 1e-14).unwrap();
        for j in 0..p {
            assert!(
                (est[j] - reference[j]).abs() < 1e-12,
                "{} vs {}",
                est[j],
                reference[j]
            );
        }
        let resid = &yv - &x * &reference;
        assert!((acc.rss() - resid.norm_squared()).abs() < 1e-12 * resid.norm_squared().max(1.0));
        // (X^T X)^{-1} against a direct inverse (test-only use of the Gram matrix).
        let gram_inv = (x.transpose() * &x).try_inverse().unwrap();
        let cov = acc.inverse_gram().unwrap();
        assert!((cov - &gram_inv).abs().max() < 1e-10 * gram_inv.abs().max());
        // The damped step solves (X^T X + mu diag(X^T X)) d = X^T y.
        let mu = 0.3;
        let gram = x.transpose() * &x;
        let mut lhs = gram.clone();
        for j in 0..p {
            lhs[(j, j)] += mu * gram[(j, j)];
        }
        let rhs = x.transpose() * &yv;
        let reference = lhs.lu().solve(&rhs).unwrap();
        let damped = acc.solve_damped(mu).unwrap();
        for j in 0..p {
            assert!((damped[j] - reference[j]).abs() < 1e-10);
        }
    }

    #[test]
    fn dependent_column_is_found() {
        let n = 300;
        let x = DMatrix::from_fn(n, 3, |t, j| {
            if j == 2 {
                2.0 * (t as f64).sin()
            } else {
                ((t * (j + 2)) as f64).cos()
            }
        });
        let mut x2 = x.clone();
        x2.set_column(1, &(x.column(2) * 0.5));
        let y = vec![1.0; n];
        assert!(accumulate(&x, &y).solve().is_ok());
        assert_eq!(accumulate(&x2, &y).solve(), Err(2));
    }
}
