//! The error type of residual generator design and residual generation.

use thiserror::Error;

/// Invalid input to, or infeasibility of, a residual generator design or run.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum DesignError {
    /// A matrix has the wrong shape.
    #[error("{name} has shape {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    Shape {
        /// Which matrix, e.g. `"K"` or `"E_2"`.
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
    /// A vector (one sample, a state or a list) has the wrong length.
    #[error("{name} has length {len}, expected {expected}")]
    Length {
        /// Which vector, e.g. `"u_t"` or `"poles"`.
        name: String,
        /// Length found.
        len: usize,
        /// Length expected.
        expected: usize,
    },
    /// A matrix or a data record has a NaN or infinite entry.
    #[error("{name} has a non-finite entry at row {row}, column {col}")]
    NonFinite {
        /// Which matrix or record.
        name: String,
        /// Row (0-based; the sample index for records).
        row: usize,
        /// Column (0-based; the channel for records).
        col: usize,
    },
    /// A region index is out of range.
    #[error("region {index} is out of range (the system has {n_regions} regions)")]
    Region {
        /// Requested region (0-based).
        index: usize,
        /// Number of regions.
        n_regions: usize,
    },
    /// A requested pole is not finite or not strictly inside the unit circle.
    #[error("requested pole {index} is {value}, must be finite with |pole| < 1")]
    UnstablePole {
        /// Index of the pole (0-based).
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A scalar parameter is out of its range.
    #[error("parameter {name} = {value} is out of range")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// The designed error dynamics `A_c = A - K C` are not strictly stable.
    #[error("the observer is unstable: spectral radius of A - KC is {spectral_radius}")]
    Unstable {
        /// Spectral radius of `A_c`.
        spectral_radius: f64,
    },
    /// The design needs the block companion realisation of method.md §2 (`C = [I 0 .. 0]`).
    #[error(
        "{design} needs the block companion realisation of method.md section 2 (C = [I 0], shift structure)"
    )]
    NotCompanion {
        /// Which design.
        design: &'static str,
    },
    /// Exact disturbance decoupling is structurally impossible (method.md §3.3-3.4): the left null
    /// space of `Ψ` is empty.
    #[error(
        "direct decoupling is infeasible: rank(Psi) = {rank}, a residual needs rank at most {required}"
    )]
    Infeasible {
        /// Numerical rank of `Ψ` found.
        rank: usize,
        /// Largest rank of `Ψ` for which a decoupled residual exists (`2m - 1`).
        required: usize,
    },
    /// The designed gain does not achieve the decoupling it was built for.
    #[error("decoupling check failed: ||H A_c|| = {h_ac:e}, ||H E_d|| = {h_ed:e}, bound {bound:e}")]
    Decoupling {
        /// Frobenius norm of `H A_c`.
        h_ac: f64,
        /// Frobenius norm of `H E_d`.
        h_ed: f64,
        /// The bound both had to meet.
        bound: f64,
    },
    /// Pole placement failed: the eigenvector matrix is singular (unobservable pair or too many
    /// repeated poles) or the placed eigenvalues differ from the requested ones.
    #[error(
        "pole placement failed: eigenvector conditioning {reciprocal_condition:e}, eigenvalue error {max_error:e}"
    )]
    Placement {
        /// Reciprocal condition number of the eigenvector matrix `V`.
        reciprocal_condition: f64,
        /// Largest distance between a placed and a requested eigenvalue (NaN if not computed).
        max_error: f64,
    },
    /// A linear-algebra kernel failed (no convergence or an exactly singular solve).
    #[error("numerical failure in {what}")]
    Numerical {
        /// Which computation.
        what: &'static str,
    },
    /// The input and output records have different numbers of samples.
    #[error("inputs have {n_input_samples} samples but outputs have {n_output_samples}")]
    Samples {
        /// Samples of the inputs.
        n_input_samples: usize,
        /// Samples of the outputs.
        n_output_samples: usize,
    },
}

crate::linalg::from_matrix_error!(DesignError);
