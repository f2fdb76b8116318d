//! Errors of identification: every variant names the output (and the region where one is involved)
//! so that a failure on a 6-output, 3-region fit says where it happened.

use std::fmt;

use thiserror::Error;

use super::StopReason;
use crate::model::ModelError;

/// Why a regressor matrix is rank-deficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RankCause {
    /// Input `input_idx` (0-based) is constant over the record, so its lagged columns are collinear.
    ConstantInput {
        /// The constant input.
        input_idx: usize,
    },
    /// The fitted signal itself (output or equation error) is constant over the record.
    ConstantSignal,
    /// The column is a linear combination of the others (collinear inputs, too low excitation).
    Collinear,
}

impl fmt::Display for RankCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::ConstantInput { input_idx } => write!(f, "input {input_idx} is constant"),
            Self::ConstantSignal => f.write_str("the fitted signal is constant"),
            Self::Collinear => f.write_str("it is a linear combination of the other columns"),
        }
    }
}

/// Identification failure.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum IdentError {
    /// The identified coefficients do not form a valid model.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// A configuration value is out of range.
    #[error("invalid setting {name} = {value}")]
    InvalidConfig {
        /// The setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Two sizes that must agree differ.
    #[error("{what}: found {found}, expected {expected}")]
    Dimension {
        /// What was compared, e.g. `"weight rows vs samples"`.
        what: &'static str,
        /// The size required.
        expected: usize,
        /// The size found.
        found: usize,
    },
    /// An output index is out of range.
    #[error("output {output_idx} does not exist (the data has {n_outputs} outputs)")]
    OutputIndex {
        /// The requested output.
        output_idx: usize,
        /// Outputs of the data.
        n_outputs: usize,
    },
    /// The record is too short for the order and the initialisation lags.
    #[error("output {output_idx}{}: {n_rows} usable samples, at least {required} needed for the order and lags", region(*.region_idx))]
    TooFewSamples {
        /// The output being fitted.
        output_idx: usize,
        /// The region, for regional fits.
        region_idx: Option<usize>,
        /// Samples with positive weight inside the fit range.
        n_rows: usize,
        /// Samples required.
        required: usize,
    },
    /// The regressor (or gradient) matrix is rank-deficient.
    #[error("rank-deficient regressor for output {output_idx}{}: column {column_idx} ({column}) of {n_columns} is dependent because {cause}", region(*.region_idx))]
    RankDeficient {
        /// The output being fitted.
        output_idx: usize,
        /// The region, for regional fits.
        region_idx: Option<usize>,
        /// The first dependent column (0-based).
        column_idx: usize,
        /// A readable name of that column with 0-based signal indices, e.g. `"u[1](t-2)"`.
        column: String,
        /// Columns of the regressor.
        n_columns: usize,
        /// The diagnosed cause.
        cause: RankCause,
    },
    /// The initial noise polynomial `D` has roots on the unit circle, which root reflection cannot move.
    #[error("output {output_idx}{}: the initial D(z) has a root of modulus {max_root_modulus} that reflection cannot make strictly stable", region(*.region_idx))]
    UnstableInit {
        /// The output being fitted.
        output_idx: usize,
        /// The region, for regional fits.
        region_idx: Option<usize>,
        /// Largest root modulus after reflection (NaN if the roots could not be computed).
        max_root_modulus: f64,
    },
    /// The cost is NaN or infinite at the initial estimate.
    #[error("output {output_idx}{}: the prediction-error cost is not finite at the initial estimate", region(*.region_idx))]
    NonFiniteCost {
        /// The output being fitted.
        output_idx: usize,
        /// The region, for regional fits.
        region_idx: Option<usize>,
    },
    /// Strict mode: the iteration stopped without meeting a convergence test.
    #[error("output {output_idx}{}: no convergence after {iterations} iterations (stopped by {stop_reason})", region(*.region_idx))]
    NotConverged {
        /// The output being fitted.
        output_idx: usize,
        /// The region, for regional fits.
        region_idx: Option<usize>,
        /// Iterations done.
        iterations: usize,
        /// The rule that stopped the iteration.
        stop_reason: StopReason,
    },
    /// A region weight is negative or not finite.
    #[error(
        "weight of region {region_idx} at sample {sample_idx} is {value}, it must be finite and non-negative"
    )]
    InvalidWeight {
        /// The region.
        region_idx: usize,
        /// The sample.
        sample_idx: usize,
        /// The value found.
        value: f64,
    },
    /// A membership is outside `[0, 1]` or not finite.
    #[error(
        "membership of region {region_idx} at sample {sample_idx} is {value}, it must lie in [0, 1]"
    )]
    InvalidMembership {
        /// The region.
        region_idx: usize,
        /// The sample.
        sample_idx: usize,
        /// The value found.
        value: f64,
    },
    /// A region label is out of range.
    #[error("label {label} at sample {sample_idx} is not a region (there are {n_regions})")]
    Label {
        /// The sample.
        sample_idx: usize,
        /// The label found.
        label: usize,
        /// Regions available.
        n_regions: usize,
    },
}

fn region(region_idx: Option<usize>) -> String {
    region_idx
        .map(|i| format!(", region {i}"))
        .unwrap_or_default()
}

/// Where an error happened: the output and, for regional fits, the region.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Scope {
    pub(crate) output_idx: usize,
    pub(crate) region_idx: Option<usize>,
}
