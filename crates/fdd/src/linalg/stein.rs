//! The discrete Lyapunov (Stein) equation `X = A^T X A + Q` by the real Schur method
//! (Barraud 1977, Kitagawa 1977; the discrete analogue of Bartels-Stewart, Golub-Van Loan §7.6.3).
//!
//! With `A = U T U^T` (`T` upper quasi-triangular) the equation becomes `Y = T^T Y T + Q̃` with
//! `Y = U^T X U`, `Q̃ = U^T Q U`. Partitioned into the 1x1 and 2x2 diagonal blocks of `T`, block
//! column `l` satisfies `Y_{:,l} - T^T Y_{:,l} T_ll = Q̃_{:,l} + T^T Σ_{j<l} Y_{:,j} T_jl`, and
//! within it block row `k` satisfies
//! `Y_kl - T_kk^T Y_kl T_ll = R_kl + Σ_{i<k} T_ik^T Y_il T_ll`, a system of at most 4 unknowns,
//! `(I - T_ll^T ⊗ T_kk^T) vec(Y_kl) = vec(rhs)`, solved by LU. The sweep costs `O(n^3)` flops on
//! top of the `O(n^3)` Schur decomposition (about `25 n^3` in all), `O(n^2)` memory; the
//! vectorised (Kronecker) form would cost `O(n^6)`. The small systems are singular exactly when
//! `λ_i λ_j = 1` for two eigenvalues of `A`, which a Schur-stable `A` excludes; their
//! conditioning is `1 / min |1 - λ_i λ_j|`, about `1 / (2 (1 - ρ(A)))` for a mode near the unit
//! circle, which is the conditioning of the problem itself. The solution is accepted only if its
//! residual is below `1e-9 (||A||_F^2 ||X||_F + ||Q||_F)` (the method is backward stable, with a
//! residual of order `n ε` of that scale).

use nalgebra::DMatrix;

use crate::linalg::real_schur;

/// Relative residual above which a solution is rejected.
const RESIDUAL_TOLERANCE: f64 = 1e-9;

/// The solution `X` of `X = A^T X A + Q` for a square `a` and a symmetric `q` of the same size,
/// symmetrised; `None` if the Schur iteration fails, a block system is singular (`λ_i λ_j = 1`)
/// or the residual check fails. Callers check `ρ(A) < 1` first, which makes the solution unique.
pub(crate) fn solve_stein(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    if a.ncols() != n || q.shape() != (n, n) {
        return None;
    }
    if n == 0 {
        return Some(DMatrix::zeros(0, 0));
    }
    let (u, t) = real_schur(a)?;
    let blocks = diagonal_blocks(&t)?;
    let q_t = u.transpose() * q * &u;
    let mut y = DMatrix::zeros(n, n);
    for &(off_l, w_l) in &blocks {
        let t_ll = t.view((off_l, off_l), (w_l, w_l)).into_owned();
        // R_l = Q̃_{:,l} + T^T Σ_{j<l} Y_{:,j} T_jl.
        let mut r = q_t.columns(off_l, w_l).into_owned();
        if off_l > 0 {
            let y_t = y.columns(0, off_l) * t.view((0, off_l), (off_l, w_l));
            r += t.transpose() * y_t;
        }
        // Z = Y_{:,l} T_ll, filled block row by block row.
        let mut z = DMatrix::zeros(n, w_l);
        for &(off_k, w_k) in &blocks {
            let t_kk = t.view((off_k, off_k), (w_k, w_k)).into_owned();
            let mut rhs = r.rows(off_k, w_k).into_owned();
            if off_k > 0 {
                rhs += t.view((0, off_k), (off_k, w_k)).transpose() * z.rows(0, off_k);
            }
            let y_kl = small_stein(&t_kk, &t_ll, &rhs)?;
            z.rows_mut(off_k, w_k).copy_from(&(&y_kl * &t_ll));
            y.view_mut((off_k, off_l), (w_k, w_l)).copy_from(&y_kl);
        }
    }
    let x = &u * y * u.transpose();
    let x = (&x + x.transpose()) * 0.5;
    let residual = (&x - a.transpose() * &x * a - q).norm();
    let scale = a.norm_squared() * x.norm() + q.norm();
    (residual.is_finite() && residual <= RESIDUAL_TOLERANCE * scale.max(f64::MIN_POSITIVE))
        .then_some(x)
}

/// The observability Gramian `W_o = Σ_{k>=0} (A^T)^k C^T C A^k`, the solution of
/// `W_o = A^T W_o A + C^T C` (`ρ(A) < 1` checked by the caller).
pub(crate) fn observability_gramian(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    solve_stein(a, &(c.transpose() * c))
}

/// The diagonal blocks `(offset, width)` of a quasi-triangular `T`: a nonzero subdiagonal entry
/// `T[k+1, k]` starts a 2x2 block. `None` if two consecutive subdiagonal entries are nonzero (not
/// a converged real Schur form).
fn diagonal_blocks(t: &DMatrix<f64>) -> Option<Vec<(usize, usize)>> {
    let n = t.nrows();
    let sub = |k: usize| t.get((k + 1, k)).copied().unwrap_or(0.0);
    let mut blocks = Vec::with_capacity(n);
    let mut k = 0;
    while k < n {
        if sub(k) != 0.0 {
            if sub(k + 1) != 0.0 {
                return None;
            }
            blocks.push((k, 2));
            k += 2;
        } else {
            blocks.push((k, 1));
            k += 1;
        }
    }
    Some(blocks)
}

/// `Y - T_kk^T Y T_ll = rhs` for a block of at most 2x2, by the vectorised form
/// `(I - T_ll^T ⊗ T_kk^T) vec(Y) = vec(rhs)`.
fn small_stein(
    t_kk: &DMatrix<f64>,
    t_ll: &DMatrix<f64>,
    rhs: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let (w_k, w_l) = (t_kk.nrows(), t_ll.nrows());
    let size = w_k * w_l;
    let system = DMatrix::identity(size, size) - t_ll.transpose().kronecker(&t_kk.transpose());
    let vec_rhs = DMatrix::from_column_slice(size, 1, rhs.as_slice());
    let solution = system.lu().solve(&vec_rhs)?;
    solution
        .iter()
        .all(|v| v.is_finite())
        .then(|| DMatrix::from_column_slice(w_k, w_l, solution.as_slice()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vectorised solution `vec(X) = (I - A^T ⊗ A^T)^{-1} vec(Q)`, the O(n^6) reference.
    fn kronecker_reference(a: &DMatrix<f64>, q: &DMatrix<f64>) -> DMatrix<f64> {
        let n = a.nrows();
        let system = DMatrix::identity(n * n, n * n) - a.transpose().kronecker(&a.transpose());
        let vec_x = system
            .lu()
            .solve(&DMatrix::from_column_slice(n * n, 1, q.as_slice()))
            .unwrap();
        DMatrix::from_column_slice(n, n, vec_x.as_slice())
    }

    #[test]
    fn first_order_closed_form_near_the_unit_circle() {
        // X = a^2 X + c^2: X = c^2 / (1 - a^2), exact to rounding even at a = 0.9999.
        for a in [0.0, 0.5, -0.9, 0.9999, -0.9999] {
            let x = observability_gramian(
                &DMatrix::from_element(1, 1, a),
                &DMatrix::from_element(1, 1, 2.0),
            )
            .unwrap();
            let expected = 4.0 / (1.0 - a * a);
            assert!((x[(0, 0)] - expected).abs() < 1e-12 * expected, "a = {a}");
        }
    }

    #[test]
    fn complex_pairs_and_real_blocks_match_the_kronecker_solution() {
        // A rotation-like 2x2 block (complex pair 0.9 e^{±0.7j}), a real pole, and coupling.
        let (r, th) = (0.9_f64, 0.7_f64);
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                r * th.cos(),
                -r * th.sin(),
                0.3,
                0.1,
                r * th.sin(),
                r * th.cos(),
                -0.2,
                0.0,
                0.0,
                0.0,
                -0.6,
                0.4,
                0.0,
                0.0,
                0.0,
                0.2,
            ],
        );
        let c = DMatrix::from_row_slice(2, 4, &[1.0, 0.5, -1.0, 0.0, 0.0, 1.0, 0.3, 2.0]);
        let q = c.transpose() * &c;
        let x = solve_stein(&a, &q).unwrap();
        let reference = kronecker_reference(&a, &q);
        assert!((&x - &reference).amax() < 1e-12 * reference.amax());
        // A similarity mixes the blocks: same answer after transforming back.
        let s = DMatrix::from_fn(4, 4, |i, j| {
            if i == j {
                1.0
            } else {
                0.1 * (i + 2 * j) as f64
            }
        });
        let s_inv = s.clone().try_inverse().unwrap();
        let a_s = &s_inv * &a * &s;
        let q_s = s.transpose() * &q * &s;
        let x_s = solve_stein(&a_s, &q_s).unwrap();
        assert!((x_s - s.transpose() * &x * &s).amax() < 1e-11 * x.amax());
    }

    #[test]
    fn nilpotent_and_empty_matrices() {
        // A^2 = 0: X = Q + A^T Q A exactly.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let q = DMatrix::identity(2, 2);
        let x = solve_stein(&a, &q).unwrap();
        let expected = &q + a.transpose() * &q * &a;
        assert!((x - expected).amax() < 1e-15);
        assert_eq!(
            solve_stein(&DMatrix::zeros(0, 0), &DMatrix::zeros(0, 0)).unwrap(),
            DMatrix::zeros(0, 0)
        );
        // λ_i λ_j = 1 has no (unique) solution.
        assert!(solve_stein(&DMatrix::identity(2, 2), &q).is_none());
        assert!(
            solve_stein(
                &DMatrix::from_element(1, 1, f64::NAN),
                &DMatrix::zeros(1, 1)
            )
            .is_none()
        );
    }
}
