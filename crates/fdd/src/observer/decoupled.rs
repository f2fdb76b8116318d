//! The `decoupled` design of decision 4 (method.md §3.5a), the paper's robust observer: `K = E*`,
//! `W = I_m`. With `y = C x + d` the disturbance reaches the estimation error through `E - K`, so
//! in the region whose distribution is `E*` the state-coupled term vanishes and `r = d` exactly
//! (after the transient of `x̂(0)`, decaying like the largest zero of `D*`); elsewhere
//! `r = D*(z)^{-1} D_j(z) d`.

use nalgebra::DMatrix;

use crate::linalg;
use crate::observer::{DesignError, ResidualGenerator};
use crate::realise::StateSpace;

/// The innovation-matched generator `K = e_star` (`n_x x m`), `W = I_m`.
///
/// # Errors
/// [`DesignError::Shape`]/[`DesignError::NonFinite`], and [`DesignError::Unstable`] if
/// `A - E* C` is not strictly stable (`D*` not minimum phase).
pub fn decoupled(
    sys: &StateSpace,
    e_star: &DMatrix<f64>,
) -> Result<ResidualGenerator, DesignError> {
    let m = sys.n_outputs();
    linalg::check_matrix("E*", e_star, sys.n_states(), m)?;
    let generator = ResidualGenerator::new(sys, e_star.clone(), DMatrix::identity(m, m))?;
    generator.require_stable()?;
    Ok(generator)
}

/// [`decoupled`] with `E* = E_i` of region `region_idx` (0-based).
///
/// # Errors
/// [`DesignError::Region`] out of range, otherwise as [`decoupled`].
pub fn decoupled_for_region(
    sys: &StateSpace,
    region_idx: usize,
) -> Result<ResidualGenerator, DesignError> {
    let e = sys.e(region_idx).ok_or(DesignError::Region {
        index: region_idx,
        n_regions: sys.n_regions(),
    })?;
    decoupled(sys, e)
}
