//! Observer-based residual generators (method.md §3-4, decisions 4-5), one framework: a gain `K`
//! and a weighting `W` on the plant `(A, B, C)`, run by [`ResidualGenerator`] over records or
//! sample by sample. Designs: [`classical`] (Luenberger pole placement), [`decoupled`]
//! (`K = E*`, the paper's robust design), [`dead_beat`] (`K_db`, finite memory), [`direct`] (the
//! general Chen-Patton design with its existence test) and the left-eigenvector diagnostic
//! [`approximate_assignment`] (the left-eigenstructure primitives in `eigenstructure/`);
//! [`FaultDirections`] gives `R1`, `R2` of §3.1.

mod classical;
mod dead_beat;
mod decoupled;
mod direct;
mod eigenstructure;
mod error;
mod fault;
mod generator;
mod kernel;

pub use classical::{classical, default_poles};
pub use dead_beat::dead_beat;
pub use decoupled::{decoupled, decoupled_for_region};
pub use direct::{DirectConfig, DirectDesign, DirectForm, direct, psi_left_null_space};
pub use eigenstructure::{
    EigvecConfig, EigvecDiagnostic, LeftEigenvector, approximate_assignment, attainable_subspace,
    gain_from_left_eigenvectors, project_left_eigenvector,
};
pub use error::DesignError;
pub use fault::{FaultDirections, FaultSignal, InputFaultKind};
pub use generator::{GeneratorState, MIN_TRANSIENT_SAMPLES, ResidualGenerator};

/// Checks that every requested pole is finite and strictly inside the unit circle.
pub(crate) fn check_poles(poles: &[f64]) -> Result<(), DesignError> {
    match poles.iter().position(|p| !p.is_finite() || p.abs() >= 1.0) {
        None => Ok(()),
        Some(index) => Err(DesignError::UnstablePole {
            index,
            value: poles.get(index).copied().unwrap_or(f64::NAN),
        }),
    }
}
