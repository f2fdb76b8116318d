//! `models.json`: the identified model and the residual generators built on it, as a documented,
//! versioned file that `gtfdd run` writes and other commands read back.
//!
//! Units: the model works on normalised data (each channel minus its mean, over its standard
//! deviation, both from the identification record, in `normalisation`); the thresholds are in % of
//! the signal means (decision 6). Matrices are row-major lists of rows. State space (method.md §2):
//! `x(t+1) = A x + B u + E_i d`, `y = C x + d`; generator (§3.1): `x̂(t+1) = A x̂ + B u + K (y - C x̂)`,
//! `r = W (y - C x̂)`.

use serde::{Deserialize, Serialize};

use super::PerRule;
use crate::design::PerDesign;

/// The `schema_version` this build writes and reads.
pub const MODEL_SCHEMA_VERSION: u32 = 1;

/// A matrix as a list of rows.
pub type Matrix = Vec<Vec<f64>>;

/// The whole `models.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Must equal [`MODEL_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// What the file holds, in one paragraph.
    pub description: String,
    /// Where the model comes from (the scenario name).
    pub scenario: String,
    /// Sample time, s.
    pub sample_secs: f64,
    /// Input channel names (`r` of them).
    pub inputs: Vec<String>,
    /// Input units (SI).
    pub input_units: Vec<String>,
    /// Output channel names (`m` of them).
    pub outputs: Vec<String>,
    /// Output units (SI).
    pub output_units: Vec<String>,
    /// Normalisation of the identification data.
    pub normalisation: ChannelStatistics,
    /// The polynomial model (method.md §1.1).
    pub polynomial: Polynomial,
    /// `A` (`n_x x n_x`).
    #[serde(rename = "A")]
    pub a: Matrix,
    /// `B` (`n_x x r`).
    #[serde(rename = "B")]
    pub b: Matrix,
    /// `C` (`m x n_x`).
    #[serde(rename = "C")]
    pub c: Matrix,
    /// `E_i` per region (`n_x x m` each).
    #[serde(rename = "E")]
    pub e: Vec<Matrix>,
    /// The selected `E*` (eq. 10).
    #[serde(rename = "E_star")]
    pub e_star: Option<Matrix>,
    /// The residual generators.
    pub designs: PerDesign<DesignModel>,
}

/// Channel statistics of the identification data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChannelStatistics {
    /// Per input.
    pub inputs: Vec<NormalisationEntry>,
    /// Per output.
    pub outputs: Vec<NormalisationEntry>,
}

/// Mean and standard deviation of one channel (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NormalisationEntry {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
}

/// `Q(z) y = P(z) u + D_i(z) d` with `Q`, `D_i` monic: the coefficient matrices of
/// `z^-1 .. z^-n`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Polynomial {
    /// `Q_1 .. Q_n` (`m x m`).
    #[serde(rename = "Q")]
    pub q: Vec<Matrix>,
    /// `P_1 .. P_n` (`m x r`).
    #[serde(rename = "P")]
    pub p: Vec<Matrix>,
    /// Per region, `D_{i,1} .. D_{i,n}` (`m x m`).
    #[serde(rename = "D")]
    pub d: Vec<Vec<Matrix>>,
    /// Per region, the innovation covariance `Λ_i` (`m x m`).
    #[serde(rename = "Lambda")]
    pub lambda: Vec<Matrix>,
}

/// One residual generator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignModel {
    /// Observer gain `K` (`n_x x m`).
    #[serde(rename = "K")]
    pub k: Matrix,
    /// Residual weighting `W` (`p x m`).
    #[serde(rename = "W")]
    pub w: Matrix,
    /// Spectral radius of `A - K C`.
    pub spectral_radius_a_minus_kc: f64,
    /// Thresholds under each rule, % of the signal means.
    pub thresholds: PerRule<ThresholdSet>,
}

/// A per-component band `μ ± τ`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdSet {
    /// Fault-free mean μ of each component, % of the mean.
    pub mean_pct: Vec<f64>,
    /// Threshold τ of each component, % of the mean.
    pub tau_pct: Vec<f64>,
}
