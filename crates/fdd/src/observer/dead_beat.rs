//! The literal dead-beat observer of decision 4 (method.md §3.5b): `K_db = -[Q_1; ..; Q_n]`, so
//! that `A_c = A - K_db C` is the block shift, nilpotent (`A_c^n = 0`, finite memory of `n`
//! samples), `D_K = I` and, from `x̂(0) = 0`, the residual is the equation error
//! `r = Q(z) y - P(z) u` (`W = I`; with diagonal `D_i` the SVD weighting of §3.5b is vacuous).

use nalgebra::DMatrix;

use crate::observer::{DesignError, ResidualGenerator};
use crate::realise::StateSpace;

/// The dead-beat generator of a block companion realisation.
///
/// # Errors
/// [`DesignError::NotCompanion`] for a general realisation (placing every eigenvalue at zero
/// needs a canonical form).
pub fn dead_beat(sys: &StateSpace) -> Result<ResidualGenerator, DesignError> {
    if sys.companion_order().is_none() {
        return Err(DesignError::NotCompanion {
            design: "dead_beat",
        });
    }
    let m = sys.n_outputs();
    // The first block column of A is -[Q_1; ..; Q_n].
    let k_db = sys.a().columns(0, m).into_owned();
    ResidualGenerator::new(sys, k_db, DMatrix::identity(m, m))
}
