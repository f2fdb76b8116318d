//! The error type of the classification statistics.

use thiserror::Error;

/// Invalid input to a statistic.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum StatsError {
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
    /// A fault class index is out of range.
    #[error("fault class {index} is out of range (the matrix has {n_faults} fault classes)")]
    Class {
        /// The index given.
        index: usize,
        /// Number of fault classes.
        n_faults: usize,
    },
    /// More successes than trials.
    #[error("{successes} successes out of {trials} trials")]
    Count {
        /// Successes.
        successes: u64,
        /// Trials.
        trials: u64,
    },
    /// A proportion or a rate needs at least one trial.
    #[error("no trials")]
    NoTrials,
    /// A quantile of no values.
    #[error("no values")]
    Empty,
    /// A value is NaN or infinite.
    #[error("value {index} is not finite")]
    NonFinite {
        /// Its position.
        index: usize,
    },
    /// A distribution quantile could not be computed.
    #[error("numerical failure in {what}")]
    Numerical {
        /// Which computation.
        what: &'static str,
    },
}

/// Errors unless `0 < confidence < 1`.
pub(crate) fn check_confidence(confidence: f64) -> Result<(), StatsError> {
    if confidence > 0.0 && confidence < 1.0 {
        Ok(())
    } else {
        Err(StatsError::Parameter {
            name: "confidence",
            value: confidence,
            valid: "0 < c < 1",
        })
    }
}
