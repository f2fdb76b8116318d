//! H2 norm from Markov parameters (method.md §3.6): `||G||_2^2 = Σ_{t>=0} ||g(t)||_F^2` with
//! `g(0) = D` and `g(t) = C A^{t-1} B`, truncated at `T = ceil(ln(1e-12) / ln ρ(A))` (at least
//! `n` terms, at most `1e4`); for a nilpotent `A` the sum is exact after `n` terms.

use nalgebra::DMatrix;

use crate::norms::{NormError, TransferMatrix};

/// Cap on the number of Markov parameters summed.
const MAX_MARKOV_TERMS: usize = 10_000;

/// Number of Markov parameters `g(1) .. g(T)` summed for spectral radius `rho` and `n_states`
/// states: `max(n_states, ceil(ln(1e-12) / ln rho))`, capped at `1e4` (`n_states` for `rho = 0`).
#[must_use]
pub fn markov_truncation(rho: f64, n_states: usize) -> usize {
    let by_decay = if rho <= 0.0 {
        0
    } else if rho >= 1.0 {
        MAX_MARKOV_TERMS
    } else {
        let t = (1e-12_f64.ln() / rho.ln()).ceil();
        if t.is_finite() && t < MAX_MARKOV_TERMS as f64 {
            t as usize
        } else {
            MAX_MARKOV_TERMS
        }
    };
    by_decay.max(n_states).min(MAX_MARKOV_TERMS.max(n_states))
}

/// H2 norm of the whole matrix (root of the sum of the column norms squared).
///
/// # Errors
/// [`NormError::Unstable`] unless `ρ(A) < 1`.
pub fn h2_norm(g: &TransferMatrix) -> Result<f64, NormError> {
    Ok(h2_squared_columns(g)?.iter().sum::<f64>().sqrt())
}

/// H2 norm of each input column `G e_s`.
///
/// # Errors
/// [`NormError::Unstable`] unless `ρ(A) < 1`.
pub fn h2_norm_columns(g: &TransferMatrix) -> Result<Vec<f64>, NormError> {
    Ok(h2_squared_columns(g)?.into_iter().map(f64::sqrt).collect())
}

/// `Σ_t ||g(t) e_s||^2` for every column `s`, accumulated in time order.
pub(crate) fn h2_squared_columns(g: &TransferMatrix) -> Result<Vec<f64>, NormError> {
    g.require_stable()?;
    let mut sums: Vec<f64> = g.d().column_iter().map(|col| col.norm_squared()).collect();
    let n_terms = markov_truncation(g.spectral_radius(), g.n_states());
    let mut x: DMatrix<f64> = g.b().clone();
    for _ in 0..n_terms {
        if x.iter().all(|&v| v == 0.0) {
            break;
        }
        let markov = g.c() * &x;
        for (sum, col) in sums.iter_mut().zip(markov.column_iter()) {
            *sum += col.norm_squared();
        }
        x = g.a() * x;
    }
    Ok(sums)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn truncation_rule() {
        assert_eq!(markov_truncation(0.0, 4), 4);
        assert_eq!(markov_truncation(0.5, 1), 40);
        assert_eq!(markov_truncation(0.999_999, 12), 10_000);
    }
}
