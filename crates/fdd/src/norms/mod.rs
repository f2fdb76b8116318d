//! Transfer-matrix norms and the choice of the optimal disturbance distribution `E*`
//! (method.md §3.6, decision 5), all exact: H2 by the discrete Lyapunov (Stein) equation,
//! H-infinity certified by the level-set (Hamiltonian) method from the frequency grid
//! `ω_k = k π / 1024`, the step-response (DC) gain, and the ratio criterion
//! `J(i) = max_j ||G_d(i,j)|| / ||G_f(i)||` over the candidates `E_1 .. E_M` and their mean.

mod dc;
mod error;
mod h2;
mod hinf;
mod levelset;
mod select;
mod transfer;

pub use dc::{dc_gain, dc_norm, dc_norm_columns};
pub use error::NormError;
pub use h2::{h2_norm, h2_norm_columns};
pub use hinf::{
    HINF_GRID_INTERVALS, HINF_RELATIVE_TOLERANCE, HinfNorm, frequency_grid, hinf_norm,
    hinf_norm_columns,
};
pub use select::{
    Candidate, CandidateId, DEFAULT_MAX_SPECTRAL_RADIUS, DesignScore, NormKind, NormTriple,
    RegionAggregate, SelectConfig, Selection, score_design, select_optimal_e,
};
pub use transfer::TransferMatrix;
