//! The H-infinity norm `||G||_∞ = sup_ω σ_max(G(e^{jω}))`, certified (method.md §3.6, exact form
//! of issue 10). The frequency grid of §3.6, `ω_k = k π / 1024`, `k = 0..=1024` (each point by a
//! complex LU solve and a complex SVD, `ω = 0` and `ω = π` included), gives the starting lower
//! bound; the level-set iteration of `levelset.rs` (Hamiltonian test after a bilinear transform)
//! then raises it to the peak and certifies an upper bound within
//! [`HINF_RELATIVE_TOLERANCE`]. A resonance sharper than the grid spacing (a pole pair near the
//! unit circle between two grid points) is found, where the grid alone would return a strict
//! lower bound.

use crate::norms::NormError;
use crate::norms::TransferMatrix;
use crate::norms::levelset::{Peak, certify, sigma_max};
use crate::norms::transfer::ComplexForm;

pub use crate::norms::levelset::HINF_RELATIVE_TOLERANCE;

/// Number of intervals of the starting grid on `[0, π]` (1025 points).
pub const HINF_GRID_INTERVALS: usize = 1024;

/// The certified H-infinity norm: `value <= ||G||_∞ <= upper_bound`, with
/// `upper_bound <= (1 + 2 HINF_RELATIVE_TOLERANCE) value`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// `σ_max(G(e^{jω}))` at `omega_rad`, the largest value found: the norm to within
    /// [`HINF_RELATIVE_TOLERANCE`] (relative), never above it.
    pub value: f64,
    /// The maximising `ω` (rad per sample, in `[0, π]`); the first grid point on ties.
    pub omega_rad: f64,
    /// A level that no singular value of `G(e^{jω})` reaches at any `ω` (the Hamiltonian test
    /// found no crossing).
    pub upper_bound: f64,
    /// `max_k σ_max(G(e^{jω_k}))` over the grid `ω_k = k π / 1024`, the starting lower bound.
    pub grid_lower_bound: f64,
}

/// The grid `ω_k = k π / 1024`, `k = 0..=1024` (rad per sample).
pub fn frequency_grid() -> impl Iterator<Item = f64> {
    (0..=HINF_GRID_INTERVALS).map(|k| k as f64 * std::f64::consts::PI / HINF_GRID_INTERVALS as f64)
}

/// Certified H-infinity norm of the whole matrix.
///
/// # Errors
/// [`NormError::Unstable`] unless `ρ(A) < 1`, [`NormError::Numerical`] if an SVD, a Schur form or
/// the bilinear transform fails, [`NormError::NotCertified`] if the level-set iteration does not
/// terminate.
pub fn hinf_norm(g: &TransferMatrix) -> Result<HinfNorm, NormError> {
    let blocks = hinf_blocks(g, &[g.n_inputs()], &[false])?;
    Ok(blocks.first().map_or(
        HinfNorm {
            value: 0.0,
            omega_rad: 0.0,
            upper_bound: 0.0,
            grid_lower_bound: 0.0,
        },
        |b| b.matrix,
    ))
}

/// Certified H-infinity norm of each input column, `||G e_s||_∞` (the `value` of each).
///
/// # Errors
/// As [`hinf_norm`].
pub fn hinf_norm_columns(g: &TransferMatrix) -> Result<Vec<f64>, NormError> {
    let blocks = hinf_blocks(g, &[g.n_inputs()], &[true])?;
    Ok(blocks
        .into_iter()
        .next()
        .map(|b| b.columns)
        .unwrap_or_default())
}

/// Certified norms of one block of consecutive input columns.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct BlockHinf {
    /// Whole-block norm.
    pub(crate) matrix: HinfNorm,
    /// Per-column norms (`value`), empty unless requested.
    pub(crate) columns: Vec<f64>,
}

/// Certified norms of the input blocks of the given widths (which must add up to the number of
/// inputs), and of their single columns where `with_columns` says so. One sweep of the grid (one
/// LU per frequency shared by all blocks) gives every starting lower bound; each block and
/// column is then certified on its own.
pub(crate) fn hinf_blocks(
    g: &TransferMatrix,
    widths: &[usize],
    with_columns: &[bool],
) -> Result<Vec<BlockHinf>, NormError> {
    g.require_stable()?;
    let grid = grid_peaks(g, widths)?;
    let mut out = Vec::with_capacity(widths.len());
    let mut col = 0;
    for ((&width, (block_peak, column_peaks)), &columns_wanted) in
        widths.iter().zip(grid).zip(with_columns)
    {
        let block = g.columns(col, width).ok_or(NormError::Numerical {
            what: "input block of the H-infinity norm",
        })?;
        let matrix = certified(&block, block_peak)?;
        let mut columns = Vec::new();
        if columns_wanted {
            for (s, peak) in column_peaks.into_iter().enumerate() {
                let column = g.columns(col + s, 1).ok_or(NormError::Numerical {
                    what: "input column of the H-infinity norm",
                })?;
                columns.push(certified(&column, peak)?.value);
            }
        }
        out.push(BlockHinf { matrix, columns });
        col += width;
    }
    Ok(out)
}

/// The certified norm of `g` from its grid peak.
fn certified(g: &TransferMatrix, grid: Peak) -> Result<HinfNorm, NormError> {
    let result = certify(g, grid)?;
    Ok(HinfNorm {
        value: result.lower.value,
        omega_rad: result.lower.omega_rad,
        upper_bound: result.upper_bound,
        grid_lower_bound: grid.value,
    })
}

/// Grid maxima of each block and of each of its columns, with their frequencies.
fn grid_peaks(g: &TransferMatrix, widths: &[usize]) -> Result<Vec<(Peak, Vec<Peak>)>, NormError> {
    let zero = Peak {
        value: 0.0,
        omega_rad: 0.0,
    };
    let mut out: Vec<(Peak, Vec<Peak>)> = widths.iter().map(|&w| (zero, vec![zero; w])).collect();
    let form = ComplexForm::new(g);
    for omega_rad in frequency_grid() {
        let response = form.response(omega_rad)?;
        let mut col = 0;
        for ((block, columns), &width) in out.iter_mut().zip(widths) {
            if col + width > response.ncols() {
                break;
            }
            let sub = response.columns(col, width).into_owned();
            col += width;
            let sigma = sigma_max(&sub)?;
            if sigma > block.value {
                *block = Peak {
                    value: sigma,
                    omega_rad,
                };
            }
            for (best, column) in columns.iter_mut().zip(sub.column_iter()) {
                let value = column.norm();
                if value > best.value {
                    *best = Peak { value, omega_rad };
                }
            }
        }
    }
    Ok(out)
}
