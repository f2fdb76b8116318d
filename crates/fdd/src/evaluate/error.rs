//! Errors of residual evaluation (method.md §5, decisions 7-8): bad residual records, windows,
//! probabilities, covariances, detector settings and search settings.

use thiserror::Error;

/// Invalid input to thresholds, detectors, alarms, verdicts or the minimal detectable fault search.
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
    /// A calibration maximum of a statistic is NaN or infinite.
    #[error("the maximum of the statistic over calibration record {record_idx} is not finite")]
    NonFiniteStatistic {
        /// Position of the record in the list of maxima, 0-based.
        record_idx: usize,
    },
    /// A residual covariance is not positive definite (or so close to singular that whitening
    /// would amplify rounding): component `component_idx` is, to relative precision
    /// `conditional_variance_ratio`, a linear combination of the components before it.
    #[error(
        "residual covariance is singular at component {component_idx} (conditional over marginal variance {conditional_variance_ratio:e})"
    )]
    SingularCovariance {
        /// Component whose conditional variance vanishes, 0-based.
        component_idx: usize,
        /// Its variance given the components before it over its own variance (0 if not positive).
        conditional_variance_ratio: f64,
    },
    /// A detector that needs a calibrated threshold has none yet.
    #[error("the {detector} detector has no threshold yet: calibrate it first")]
    NotCalibrated {
        /// Detector name (`chi2`, `cusum`, `glr`).
        detector: &'static str,
    },
}
