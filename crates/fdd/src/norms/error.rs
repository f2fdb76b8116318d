//! The error type of the norm computations and of the optimal-E selection.

use thiserror::Error;

use crate::linalg::MatrixError;
use crate::observer::DesignError;

/// Invalid input to, or failure of, a norm computation.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum NormError {
    /// Invalid matrices (shape, non-finite entries) or a failed candidate design.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The system is not strictly stable, so its H2, H-infinity and DC norms are not finite.
    #[error("the transfer matrix is unstable: spectral radius {spectral_radius}")]
    Unstable {
        /// Spectral radius of its state matrix.
        spectral_radius: f64,
    },
    /// `(e^{jω} I - A)` or `(I - A)` could not be factorised.
    #[error("singular resolvent at omega = {omega_rad} rad/sample")]
    Singular {
        /// Frequency (rad per sample).
        omega_rad: f64,
    },
    /// A linear-algebra kernel did not converge.
    #[error("numerical failure in {what}")]
    Numerical {
        /// Which computation.
        what: &'static str,
    },
    /// The level-set iteration of the H-infinity norm did not certify its value.
    #[error(
        "the H-infinity norm was not certified after {iterations} level-set iterations (lower bound {lower_bound})"
    )]
    NotCertified {
        /// The largest `σ_max(G(e^{jω}))` found.
        lower_bound: f64,
        /// Iterations run.
        iterations: usize,
    },
    /// The region weights do not match the regions.
    #[error("{len} region weights given for {expected} regions")]
    RegionWeightsLength {
        /// Weights given.
        len: usize,
        /// Regions of the system.
        expected: usize,
    },
    /// A region weight is negative or non-finite, or all weights are zero.
    #[error(
        "region weight {index} is {value}: weights must be finite, non-negative and not all zero"
    )]
    RegionWeight {
        /// Offending weight (0-based).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The region-weighted aggregate was requested without weights.
    #[error("the region-weighted criterion needs region weights")]
    MissingRegionWeights,
    /// No candidate distribution gives an observer with a spectral radius below the bound.
    #[error(
        "none of the {n_candidates} candidate distributions gives an observer with spectral radius below {max_spectral_radius}"
    )]
    NoStableCandidate {
        /// Number of candidates tried.
        n_candidates: usize,
        /// The bound ([`crate::norms::SelectConfig::max_spectral_radius`]).
        max_spectral_radius: f64,
    },
}

impl From<MatrixError> for NormError {
    fn from(err: MatrixError) -> Self {
        Self::Design(DesignError::from(err))
    }
}
