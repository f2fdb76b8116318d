//! The `classical` Luenberger observer of method.md §4 (no decoupling, `W = I`).
//!
//! For the block companion realisation of §2 with poles `π_{k,1} .. π_{k,n}` for output `k`:
//! `K_j = diag(c_{k,j}) - Q_j`, where `1 + c_{k,1} z^-1 + .. + c_{k,n} z^-n = Π_i (1 - π_{k,i} z^-1)`,
//! so that `D_K = diag(Π_i (1 - π_{k,i} z^-1))` and `eig(A - K C)` are the requested poles exactly
//! (repeated poles allowed; full `Q` too). For a general realisation the dual eigenvector pole
//! placement of `placement.rs` is used (at most `m` copies of one pole).

use nalgebra::DMatrix;

use crate::linalg;
use crate::observer::eigenstructure::place_observer_poles;
use crate::observer::{DesignError, ResidualGenerator, check_poles};
use crate::realise::StateSpace;

/// The default poles of decision 4: `linspace(0.5, 0.8, n_states)`, distinct and real, assigned
/// `n` per output in order (pairs for `n = 2`).
#[must_use]
pub fn default_poles(n_states: usize) -> Vec<f64> {
    linalg::linspace(0.5, 0.8, n_states)
}

/// The Luenberger generator with `eig(A - K C)` = `poles` (`n_x` real values, `|π| < 1`).
/// On a block companion realisation `poles[k n .. (k+1) n]` go to output `k`.
///
/// # Errors
/// [`DesignError::Length`] for a wrong number of poles, [`DesignError::UnstablePole`] for a
/// non-finite pole or `|π| >= 1`, [`DesignError::Placement`] if a general realisation does not
/// allow the placement.
pub fn classical(sys: &StateSpace, poles: &[f64]) -> Result<ResidualGenerator, DesignError> {
    let n_x = sys.n_states();
    let m = sys.n_outputs();
    if poles.len() != n_x {
        return Err(DesignError::Length {
            name: "poles".to_owned(),
            len: poles.len(),
            expected: n_x,
        });
    }
    check_poles(poles)?;
    let k = match sys.companion_order() {
        Some(order) => {
            // A[:, 0..m] = -[Q_1; ..; Q_n], so K_j = diag(c_j) - Q_j is that block plus diag(c_j).
            let mut k = sys.a().columns(0, m).into_owned();
            for (output_idx, output_poles) in poles.chunks_exact(order).enumerate() {
                let coeffs = monic_coefficients(output_poles);
                for (j, &c_j) in coeffs.iter().skip(1).enumerate() {
                    k[(j * m + output_idx, output_idx)] += c_j;
                }
            }
            k
        }
        None => place_observer_poles(sys.a(), sys.c(), poles)?,
    };
    let generator = ResidualGenerator::new(sys, k, DMatrix::identity(m, m))?;
    generator.require_stable()?;
    Ok(generator)
}

/// Coefficients `[1, c_1, .., c_n]` of `Π_i (1 - π_i z^-1)`.
fn monic_coefficients(poles: &[f64]) -> Vec<f64> {
    let mut coeffs = vec![1.0];
    for &pole in poles {
        let mut next = coeffs.clone();
        next.push(0.0);
        for (slot, &prev) in next.iter_mut().skip(1).zip(&coeffs) {
            *slot -= pole * prev;
        }
        coeffs = next;
    }
    coeffs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monic_coefficients_of_two_poles() {
        let c = monic_coefficients(&[0.5, 0.8]);
        assert!((c[1] + 1.3).abs() < 1e-15 && (c[2] - 0.4).abs() < 1e-15);
    }
}
