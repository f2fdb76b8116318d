//! H2 norm by the discrete Lyapunov (Stein) equation, the exact form of the Markov sum of
//! method.md §3.6: `||G||_2^2 = Σ_{t>=0} ||g(t)||_F^2` with `g(0) = D`, `g(t) = C A^{t-1} B`, is
//! `trace(D^T D + B^T W_o B)` with the observability Gramian `W_o = A^T W_o A + C^T C`, and per
//! input column `||G e_s||_2^2 = ||d_s||^2 + b_s^T W_o b_s`. One Schur-based Stein solve
//! (`linalg/stein.rs`, `O(n^3)`) serves every column. Unlike a truncated sum it does not lose the
//! tail of a mode near the unit circle: for `G = b / (1 - a z^-1)` at `a = 0.9999` a sum stopped at
//! `10^4` terms gives `(1 - a^{2·10^4}) = 86.5 %` of the exact `b^2 / (1 - a^2)`.

use crate::linalg;
use crate::norms::{NormError, TransferMatrix};

/// H2 norm of the whole matrix (root of the sum of the column norms squared).
///
/// # Errors
/// [`NormError::Unstable`] unless `ρ(A) < 1`, [`NormError::Numerical`] if the Stein equation
/// cannot be solved to its residual tolerance.
pub fn h2_norm(g: &TransferMatrix) -> Result<f64, NormError> {
    Ok(h2_squared_columns(g)?.iter().sum::<f64>().sqrt())
}

/// H2 norm of each input column `G e_s`.
///
/// # Errors
/// As [`h2_norm`].
pub fn h2_norm_columns(g: &TransferMatrix) -> Result<Vec<f64>, NormError> {
    Ok(h2_squared_columns(g)?.into_iter().map(f64::sqrt).collect())
}

/// `||G e_s||_2^2 = ||d_s||^2 + b_s^T W_o b_s` for every column `s`.
pub(crate) fn h2_squared_columns(g: &TransferMatrix) -> Result<Vec<f64>, NormError> {
    g.require_stable()?;
    let mut sums: Vec<f64> = g.d().column_iter().map(|col| col.norm_squared()).collect();
    if g.n_states() == 0 {
        return Ok(sums);
    }
    let gramian = linalg::observability_gramian(g.a(), g.c()).ok_or(NormError::Numerical {
        what: "Stein equation of the observability Gramian",
    })?;
    let weighted = &gramian * g.b();
    for (sum, (b_s, wb_s)) in sums
        .iter_mut()
        .zip(g.b().column_iter().zip(weighted.column_iter()))
    {
        // W_o is positive semidefinite; clamp the rounding of a (near) zero quadratic form.
        *sum += b_s.dot(&wb_s).max(0.0);
    }
    Ok(sums)
}
