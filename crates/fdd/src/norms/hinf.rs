//! H-infinity norm on the frequency grid of method.md §3.6: the largest singular value of
//! `G(e^{jω_k})` over `ω_k = k π / 1024`, `k = 0..=1024`, each point by a complex LU solve and a
//! complex SVD. The grid includes `ω = 0` and `ω = π`.

use nalgebra::{Complex, DMatrix, SVD};

use crate::norms::NormError;
use crate::norms::TransferMatrix;
use crate::norms::transfer::ComplexForm;

/// Number of intervals of the grid on `[0, π]` (1025 points).
pub const HINF_GRID_INTERVALS: usize = 1024;

/// Iteration cap of the complex SVD.
const SVD_MAX_ITERATIONS: usize = 100_000;

/// The H-infinity norm and the grid frequency where it is reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// `max_k σ_max(G(e^{jω_k}))`.
    pub value: f64,
    /// The maximising `ω_k` (rad per sample); the first one on ties.
    pub omega_rad: f64,
}

/// The grid `ω_k = k π / 1024`, `k = 0..=1024` (rad per sample).
pub fn frequency_grid() -> impl Iterator<Item = f64> {
    (0..=HINF_GRID_INTERVALS).map(|k| k as f64 * std::f64::consts::PI / HINF_GRID_INTERVALS as f64)
}

/// H-infinity norm of the whole matrix.
///
/// # Errors
/// [`NormError::Unstable`] unless `ρ(A) < 1`, [`NormError::Numerical`] if an SVD fails.
pub fn hinf_norm(g: &TransferMatrix) -> Result<HinfNorm, NormError> {
    let blocks = hinf_blocks(g, &[g.n_inputs()])?;
    Ok(blocks.first().map_or(
        HinfNorm {
            value: 0.0,
            omega_rad: 0.0,
        },
        |b| b.matrix,
    ))
}

/// H-infinity norm of each input column: `max_k ||G(e^{jω_k}) e_s||`.
///
/// # Errors
/// As [`hinf_norm`].
pub fn hinf_norm_columns(g: &TransferMatrix) -> Result<Vec<f64>, NormError> {
    let blocks = hinf_blocks(g, &[g.n_inputs()])?;
    Ok(blocks
        .into_iter()
        .next()
        .map(|b| b.columns)
        .unwrap_or_default())
}

/// Grid norms of one block of consecutive input columns.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BlockHinf {
    /// Whole-block norm and its frequency.
    pub(crate) matrix: HinfNorm,
    /// Per-column norms.
    pub(crate) columns: Vec<f64>,
}

/// One sweep of the grid for the input blocks of the given widths (which must add up to the
/// number of inputs): one LU per frequency shared by all blocks.
pub(crate) fn hinf_blocks(
    g: &TransferMatrix,
    widths: &[usize],
) -> Result<Vec<BlockHinf>, NormError> {
    g.require_stable()?;
    let mut out: Vec<BlockHinf> = widths
        .iter()
        .map(|&w| BlockHinf {
            matrix: HinfNorm {
                value: 0.0,
                omega_rad: 0.0,
            },
            columns: vec![0.0; w],
        })
        .collect();
    let form = ComplexForm::new(g);
    for omega_rad in frequency_grid() {
        let response = form.response(omega_rad)?;
        let mut col = 0;
        for (block, &width) in out.iter_mut().zip(widths) {
            if col + width > response.ncols() {
                break;
            }
            let sub = response.columns(col, width).into_owned();
            col += width;
            let sigma = complex_spectral_norm(&sub)?;
            if sigma > block.matrix.value {
                block.matrix = HinfNorm {
                    value: sigma,
                    omega_rad,
                };
            }
            for (best, column) in block.columns.iter_mut().zip(sub.column_iter()) {
                *best = best.max(column.norm());
            }
        }
    }
    Ok(out)
}

/// `σ_max` of a complex matrix by the complex SVD (0 for an empty one).
fn complex_spectral_norm(mat: &DMatrix<Complex<f64>>) -> Result<f64, NormError> {
    if mat.is_empty() {
        return Ok(0.0);
    }
    let svd = SVD::try_new(mat.clone(), false, false, f64::EPSILON, SVD_MAX_ITERATIONS).ok_or(
        NormError::Numerical {
            what: "complex svd of G(e^jw)",
        },
    )?;
    Ok(svd.singular_values.iter().copied().fold(0.0, f64::max))
}
