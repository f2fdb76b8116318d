//! Left-eigenstructure assignment (Chen-Patton, method.md §3.2): one concern, three files that
//! import in one direction only, `subspace` ← `placement` ← `assignment`.
//!
//! - `subspace`: the attainable left eigenvectors of `A - K C` for a given eigenvalue, the
//!   projection of a desired vector on them and the gain `K = -V^{-T} W_v^T` of `n_x` pairs;
//! - `placement`: the dual pole placement for general realisations (greedy, well-conditioned
//!   choice of the eigenvectors), used by `classical` and `direct`;
//! - `assignment`: the approximate assignment of §3.5c, a diagnostic of the robust design.

mod assignment;
mod placement;
mod subspace;

pub use assignment::{EigvecConfig, EigvecDiagnostic, approximate_assignment};
pub(crate) use placement::place_observer_poles;
pub use subspace::{
    LeftEigenvector, attainable_subspace, gain_from_left_eigenvectors, project_left_eigenvector,
};
