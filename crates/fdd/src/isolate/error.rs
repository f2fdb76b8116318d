//! The error type of fault isolation: fault responses, incidence matrices, the structured residual
//! bank, the residual noise model, the size estimator and the two isolation schemes.

use thiserror::Error;

use crate::evaluate::EvalError;
use crate::norms::NormError;
use crate::observer::DesignError;

/// Invalid input to, or failure of, a fault isolation computation.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum IsolateError {
    /// Invalid generator or fault directions (shape, non-finite entries).
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The static gain could not be computed (unstable generator, singular `I - A_c`).
    #[error(transparent)]
    Norm(#[from] NormError),
    /// Invalid residual records, windows or thresholds.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// No fault hypothesis was given.
    #[error("fault isolation needs at least one hypothesis")]
    NoHypothesis,
    /// A matrix has the wrong shape.
    #[error("{name} has shape {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    Shape {
        /// Which matrix.
        name: &'static str,
        /// Rows found.
        rows: usize,
        /// Columns found.
        cols: usize,
        /// Rows expected.
        expected_rows: usize,
        /// Columns expected.
        expected_cols: usize,
    },
    /// A vector (one sample, a list of scales or levels) has the wrong length.
    #[error("{name} has length {len}, expected {expected}")]
    Length {
        /// Which vector.
        name: &'static str,
        /// Length found.
        len: usize,
        /// Length expected.
        expected: usize,
    },
    /// A matrix, a record or a sample has a NaN or infinite entry.
    #[error("{name} has a non-finite entry at row {row}, column {col}")]
    NonFinite {
        /// Which matrix or record.
        name: &'static str,
        /// Row (0-based; the sample index for records).
        row: usize,
        /// Column (0-based; the component for records).
        col: usize,
    },
    /// A scalar parameter is out of its range.
    #[error("parameter {name} = {value} is out of range ({valid})")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The valid range.
        valid: &'static str,
    },
    /// A fault response is shorter than the isolation window needs.
    #[error("fault response has {len} samples, the isolation needs {required}")]
    ResponseTooShort {
        /// Samples of the response.
        len: usize,
        /// Samples needed (window plus onset lags).
        required: usize,
    },
    /// The residual covariance is not symmetric positive definite, so it cannot weight the
    /// least-squares fit.
    #[error(
        "residual covariance is not positive definite (asymmetry {asymmetry:e}, smallest eigenvalue {min_eigenvalue:e})"
    )]
    Covariance {
        /// Largest `|Σ - Σ^T|` entry.
        asymmetry: f64,
        /// Smallest eigenvalue of the symmetric part (NaN if not computed).
        min_eigenvalue: f64,
    },
    /// Too few calibration records (or windows) for the requested quantile or covariance.
    #[error("calibration has {found} records, at least {required} are needed")]
    TooFewRecords {
        /// Records found.
        found: usize,
        /// Records needed.
        required: usize,
    },
    /// An alarm index outside the record, or a window that does not fit after it.
    #[error(
        "alarm at sample {alarm_idx} with a window of {window_samples} samples does not fit in a record of {n_samples} samples"
    )]
    AlarmOutOfRange {
        /// Alarm sample.
        alarm_idx: usize,
        /// Samples the computation needs from the alarm on (1 for isolation, the window for
        /// calibration).
        window_samples: usize,
        /// Record length.
        n_samples: usize,
    },
    /// The structured residual bank needs the block companion realisation of method.md §2 and
    /// an invertible square weighting `W`.
    #[error("the structured residual bank needs {what}")]
    Unsupported {
        /// What is missing.
        what: &'static str,
    },
    /// No output combination is insensitive to input `input_idx`: the columns of
    /// `P_1 .. P_n` for that input span the whole output space.
    #[error(
        "no parity residual is insensitive to input {input_idx}: its P columns have rank {rank} in {n_outputs} outputs"
    )]
    NoParityResidual {
        /// Input (0-based).
        input_idx: usize,
        /// Rank of `[P_1 e_l .. P_n e_l]`.
        rank: usize,
        /// Number of outputs `m`.
        n_outputs: usize,
    },
    /// The common filter `1 / φ(z)` of the parity residuals is not strictly stable.
    #[error("the parity filter is unstable: spectral radius {spectral_radius}")]
    UnstableFilter {
        /// Spectral radius of the companion matrix of `φ`.
        spectral_radius: f64,
    },
    /// A linear-algebra kernel failed.
    #[error("numerical failure in {what}")]
    Numerical {
        /// Which computation.
        what: &'static str,
    },
}

/// Checks the shape and the finiteness of a matrix.
pub(crate) fn check_matrix(
    name: &'static str,
    mat: &nalgebra::DMatrix<f64>,
    expected_rows: usize,
    expected_cols: usize,
) -> Result<(), IsolateError> {
    if mat.nrows() != expected_rows || mat.ncols() != expected_cols {
        return Err(IsolateError::Shape {
            name,
            rows: mat.nrows(),
            cols: mat.ncols(),
            expected_rows,
            expected_cols,
        });
    }
    match mat.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(idx) => Err(IsolateError::NonFinite {
            name,
            row: idx % mat.nrows().max(1),
            col: idx / mat.nrows().max(1),
        }),
    }
}

/// Errors unless the record `residuals` has `expected_cols` columns.
pub(crate) fn check_width(
    name: &'static str,
    residuals: &nalgebra::DMatrix<f64>,
    expected_cols: usize,
) -> Result<(), IsolateError> {
    if residuals.ncols() == expected_cols {
        Ok(())
    } else {
        Err(IsolateError::Shape {
            name,
            rows: residuals.nrows(),
            cols: residuals.ncols(),
            expected_rows: residuals.nrows(),
            expected_cols,
        })
    }
}

/// Checks the length and the finiteness of one sample.
pub(crate) fn check_sample(
    name: &'static str,
    values: &[f64],
    expected: usize,
    row: usize,
) -> Result<(), IsolateError> {
    if values.len() != expected {
        return Err(IsolateError::Length {
            name,
            len: values.len(),
            expected,
        });
    }
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(col) => Err(IsolateError::NonFinite { name, row, col }),
    }
}

/// Errors unless `value` is finite and `valid(value)` holds.
pub(crate) fn check_parameter(
    name: &'static str,
    value: f64,
    valid: &'static str,
    ok: impl Fn(f64) -> bool,
) -> Result<(), IsolateError> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(IsolateError::Parameter { name, value, valid })
    }
}
