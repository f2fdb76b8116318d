//! The error type of the state-space realisation and of [`crate::realise::StateSpace::new`].

use thiserror::Error;

/// Invalid input to, or failure of, a realisation.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum RealiseError {
    /// A matrix has the wrong shape.
    #[error("{name} has shape {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    Shape {
        /// Which matrix, e.g. `"B"` or `"E_2"`.
        name: String,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
    },
    /// A matrix has a NaN or infinite entry.
    #[error("{name} has a non-finite entry at row {row}, column {col}")]
    NonFinite {
        /// Which matrix.
        name: String,
        /// Row (0-based).
        row: usize,
        /// Column (0-based).
        col: usize,
    },
    /// A system has no state, no output or no disturbance.
    #[error(
        "a system needs n_x, m, q >= 1 (found n_x = {n_states}, m = {n_outputs}, q = {n_disturbances})"
    )]
    Empty {
        /// Number of states.
        n_states: usize,
        /// Number of outputs.
        n_outputs: usize,
        /// Number of disturbances.
        n_disturbances: usize,
    },
    /// No region (no `E_i`) was given.
    #[error("a system needs at least one region (one E_i)")]
    NoRegion,
    /// The model has no noise polynomial or covariance for a region it reports.
    #[error("region {index} is missing from the model (it reports {n_regions} regions)")]
    Region {
        /// Region (0-based).
        index: usize,
        /// Number of regions reported.
        n_regions: usize,
    },
    /// A covariance matrix is not symmetric positive semidefinite.
    #[error(
        "{name} is not symmetric positive semidefinite (asymmetry {asymmetry:e}, smallest eigenvalue {min_eigenvalue:e})"
    )]
    NotPositiveSemidefinite {
        /// Which matrix.
        name: String,
        /// Largest `|L - L^T|` entry.
        asymmetry: f64,
        /// Smallest eigenvalue of the symmetric part.
        min_eigenvalue: f64,
    },
    /// A linear-algebra kernel failed (no convergence).
    #[error("numerical failure in {what}")]
    Numerical {
        /// Which computation.
        what: &'static str,
    },
}

crate::linalg::from_matrix_error!(RealiseError);
