//! Errors of residual evaluation (method.md §5, decisions 7-8): bad residual records, windows,
//! probabilities and search settings.

use thiserror::Error;

/// Invalid input to thresholds, alarms, verdicts or the minimal detectable fault search.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum EvalError {
    /// A residual record has no samples or no components.
    #[error("residual record is empty ({n_samples} samples x {n_components} components)")]
    EmptyResiduals {
        /// Rows found.
        n_samples: usize,
        /// Columns found.
        n_components: usize,
    },
    /// A record (or a threshold set, or a unit response) has another number of components.
    #[error("residual has {found} components, expected {expected}")]
    WidthMismatch {
        /// Components expected.
        expected: usize,
        /// Components found.
        found: usize,
    },
    /// Two records that must have the same length do not.
    #[error("record has {found} samples, expected {expected}")]
    LengthMismatch {
        /// Samples expected.
        expected: usize,
        /// Samples found.
        found: usize,
    },
    /// A residual value is NaN or infinite.
    #[error("residual component {component_idx} is not finite at sample {sample_idx}")]
    NonFinite {
        /// Column (component) index, 0-based.
        component_idx: usize,
        /// Row (sample) index, 0-based.
        sample_idx: usize,
    },
    /// A window `[start, start + len)` is empty or does not fit in the record.
    #[error(
        "window of {len} samples from sample {start_idx} does not fit in a record of {n_samples} samples"
    )]
    WindowOutOfRange {
        /// First sample of the window.
        start_idx: usize,
        /// Window length.
        len: usize,
        /// Record length.
        n_samples: usize,
    },
    /// The inspected start, the onset and the record length are out of order.
    #[error(
        "need inspected start {inspect_start_idx} <= onset {onset_idx} < record length {n_samples}"
    )]
    OnsetOutOfRange {
        /// First inspected sample `T0`.
        inspect_start_idx: usize,
        /// Fault onset sample `t_f`.
        onset_idx: usize,
        /// Record length.
        n_samples: usize,
    },
    /// A false-alarm probability is outside `(0, 1)`.
    #[error("false-alarm probability {p_fa} is outside (0, 1)")]
    ProbabilityOutOfRange {
        /// The value given.
        p_fa: f64,
    },
    /// Too few calibration records to resolve the threshold quantile.
    #[error("{found} calibration records are too few: at least {minimum} are needed")]
    TooFewRecords {
        /// Records given.
        found: usize,
        /// Records needed.
        minimum: usize,
    },
    /// Too few noise seeds for the minimal detectable fault search.
    #[error(
        "{found} seeds are too few for the minimal detectable fault search: at least {minimum} are needed"
    )]
    TooFewSeeds {
        /// Seeds configured.
        found: usize,
        /// Seeds needed.
        minimum: usize,
    },
    /// A parameter is out of its valid range.
    #[error("parameter {name} = {value} is out of range ({valid})")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Valid range in words.
        valid: &'static str,
    },
}
