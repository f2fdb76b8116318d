//! The COLUMNS.toml format: serde types only (documented key by key in the README's section on
//! measured data). The model, threshold and observer tables are the scenario's own
//! ([`crate::spec`]), so a setting means the same in `gtfdd run` and `gtfdd identify`; every
//! table denies unknown keys and every optional key is resolved with its default by
//! [`super::columns`].

use serde::Deserialize;

use crate::spec::{
    ClusteringToml, IdentificationToml, IsolationGlrToml, ObserversToml, ThresholdsToml,
};

/// The schema version of COLUMNS.toml this build reads.
pub(crate) const COLUMNS_SCHEMA_VERSION: u32 = 1;

/// A whole COLUMNS.toml.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ColumnsToml {
    /// Must equal [`COLUMNS_SCHEMA_VERSION`].
    pub(crate) schema_version: u32,
    /// Sample time, s (required with a mapping).
    pub(crate) sample_secs: Option<f64>,
    /// The column of the time stamps, s.
    pub(crate) time_column: Option<String>,
    /// Longest gap (missing cells or missing rows) filled by linear interpolation, samples.
    pub(crate) max_gap_samples: Option<u64>,
    /// Master seed of the clustering restarts and of the bootstrap.
    pub(crate) seed: Option<u64>,
    /// The input channels (`[[inputs]]`).
    #[serde(default)]
    pub(crate) inputs: Vec<ChannelToml>,
    /// The output channels (`[[outputs]]`).
    #[serde(default)]
    pub(crate) outputs: Vec<ChannelToml>,
    /// Operating-point clustering (as in scenarios).
    pub(crate) clustering: Option<ClusteringToml>,
    /// Model identification (as in scenarios).
    pub(crate) identification: Option<IdentificationToml>,
    /// Residual generator designs (as in scenarios).
    pub(crate) observers: Option<ObserversToml>,
    /// Threshold rule (as in scenarios).
    pub(crate) thresholds: Option<ThresholdsToml>,
    /// Threshold calibration from the data.
    pub(crate) calibration: Option<CalibrationToml>,
    /// Fault isolation calibrated from the data.
    pub(crate) isolation: Option<IsolationToml>,
}

/// One `[[inputs]]` or `[[outputs]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ChannelToml {
    /// The CSV column (its header text).
    pub(crate) column: String,
    /// Channel name in the model and the outputs (default: the column).
    pub(crate) name: Option<String>,
    /// Unit of the column's values (SI, free text).
    pub(crate) unit: String,
}

/// `[calibration]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CalibrationToml {
    /// `"held_out"` or `"block_bootstrap"`.
    pub(crate) method: Option<String>,
    /// Fraction of every `--data` record held out (its end) when no `--holdout` file is given.
    pub(crate) holdout_fraction: Option<f64>,
    /// Inspected span the false-alarm probability refers to, s.
    pub(crate) window_secs: Option<f64>,
    /// Block length of the bootstrap, s (default: automatic).
    pub(crate) block_secs: Option<f64>,
    /// Bootstrap replicates.
    pub(crate) replicates: Option<u64>,
}

/// `[isolation]`: the `glr` isolator calibrated on the held-out data.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct IsolationToml {
    /// Calibrate and store the isolator (default true).
    pub(crate) enabled: Option<bool>,
    /// Isolation window `L` after the alarm, s.
    pub(crate) window_secs: Option<f64>,
    /// Largest onset lag `D` before the alarm, s.
    pub(crate) max_onset_lag_secs: Option<f64>,
    /// Confidence level of the size intervals.
    pub(crate) confidence: Option<f64>,
    /// `glr` settings (the scenario's `[isolation.glr]`).
    pub(crate) glr: Option<IsolationGlrToml>,
}
