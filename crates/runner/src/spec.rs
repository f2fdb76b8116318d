//! The scenario file format: serde types only, mirroring the TOML schema documented in
//! `scenarios/README.md`.
//!
//! Every table denies unknown keys, every optional key is an `Option` resolved (with its documented
//! default) by [`crate::scenario::validate`], and nothing outside the scenario loader sees these types.

use std::collections::BTreeMap;

use serde::Deserialize;

/// The schema version this build reads.
pub const SCHEMA_VERSION: u32 = 1;

/// A whole scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioSpec {
    /// Must equal [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Short identifier, used in file names and recording ids (`[a-z0-9_-]`).
    pub name: String,
    /// Free text.
    pub description: Option<String>,
    /// Master seed; every random stream of the run is derived from it.
    pub seed: u64,
    /// Plant parameter overrides and plant options.
    pub plant: Option<PlantSpec>,
    /// Measurement noise.
    pub noise: Option<NoiseSpec>,
    /// Operating programme shared by all records (control mode, excitation).
    pub programme: Option<ProgrammeSpec>,
    /// Records: identification, validation, calibration, test.
    pub records: RecordsSpec,
    /// Operating-point clustering.
    pub clustering: Option<ClusteringSpec>,
    /// Model identification.
    pub identification: Option<IdentificationSpec>,
    /// Residual generator designs.
    pub observers: Option<ObserversSpec>,
    /// Threshold rule.
    pub thresholds: Option<ThresholdsSpec>,
    /// Minimal detectable fault search (Table 2); absent: no Table 2.
    pub mdf: Option<MdfSpec>,
    /// Noise-scale regime study; absent: no regime study.
    pub regimes: Option<RegimesSpec>,
    /// Explicit fault runs (logged runs, figures, size sweeps).
    #[serde(default)]
    pub faults: Vec<FaultSpec>,
    /// What to write.
    pub outputs: Option<OutputsSpec>,
}

/// `[plant]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// `"grid"` (grid-connected, N = 1) or `"islanded"`.
    pub mode: Option<String>,
    /// Integrator step in seconds (must divide the 0.1 s sample).
    pub step_secs: Option<f64>,
    /// Parameter overrides by name (see `gtfdd params`).
    #[serde(default)]
    pub params: BTreeMap<String, f64>,
    /// Unknown-input disturbances.
    pub disturbances: Option<DisturbancesSpec>,
}

/// `[plant.disturbances]`: slow unknown inputs acting on the plant.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbancesSpec {
    /// Amplitude of the ambient-temperature drift, K.
    pub t_amb_drift_k: Option<f64>,
    /// Amplitude of the ambient-pressure drift, Pa.
    pub p_amb_drift_pa: Option<f64>,
    /// Period of both ambient drifts, s.
    pub drift_period_secs: Option<f64>,
    /// Amplitude of the grid-frequency deviation, % of nominal.
    pub grid_frequency_pct: Option<f64>,
    /// Compressor fouling: flow multiplier change, % (negative = fouled).
    pub fouling_flow_pct: Option<f64>,
    /// Compressor fouling: efficiency multiplier change, % (negative = fouled).
    pub fouling_efficiency_pct: Option<f64>,
}

/// `[noise]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    /// Scale factor on every standard deviation.
    pub scale: Option<f64>,
    /// Absolute standard deviations by signal, in the signal's SI unit.
    #[serde(default)]
    pub sigma: BTreeMap<String, f64>,
    /// Standard deviations by signal in percent of the signal's operating value.
    #[serde(default)]
    pub sigma_pct: BTreeMap<String, f64>,
}

/// `[programme]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgrammeSpec {
    /// `"open_loop"` (scheduled inputs plus excitation) or `"closed_loop"` (supervisory PI control).
    pub control: Option<String>,
    /// `"prbs"`, `"multilevel"` or `"none"`.
    pub excitation: Option<String>,
    /// IGV excitation amplitude, deg.
    pub alpha_amplitude_deg: Option<f64>,
    /// IGV excitation clock, s.
    pub alpha_clock_secs: Option<f64>,
    /// Fuel excitation amplitude, % of the scheduled fuel flow.
    pub m_f_amplitude_pct: Option<f64>,
    /// Fuel excitation clock, s.
    pub m_f_clock_secs: Option<f64>,
}

/// `[records]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordsSpec {
    /// Fault-free identification record.
    pub identification: ProgrammeRecordSpec,
    /// Fault-free validation record (Table 1).
    pub validation: Option<ProgrammeRecordSpec>,
    /// Fault-free calibration records (thresholds).
    pub calibration: Option<CalibrationSpec>,
    /// Test records (fault injection).
    pub test: Option<TestSpec>,
}

/// A record that runs a load programme: one dwell per load, joined by ramps.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgrammeRecordSpec {
    /// Load set-points in % of base load, visited in order.
    pub loads_pct: Vec<f64>,
    /// Dwell at each load, s.
    pub dwell_secs: f64,
    /// Ramp between consecutive loads, s.
    pub ramp_secs: Option<f64>,
}

/// `[records.calibration]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// Fault-free noise seeds per test load (C).
    pub seeds: Option<u64>,
    /// Independent excitation realisations (plant trajectories) per test load; the seeds are dealt
    /// to them in turn.
    pub excitation_realisations: Option<u64>,
}

/// `[records.test]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TestSpec {
    /// Test operating points, % of base load (one steady dwell each).
    pub loads_pct: Option<Vec<f64>>,
    /// Observer transient discarded at the start of every test and calibration window, s.
    pub transient_secs: Option<f64>,
    /// Inspected span before the fault onset (after the observer transient), s.
    pub pre_onset_secs: Option<f64>,
    /// Detection horizon after the onset, s.
    pub horizon_secs: Option<f64>,
    /// Noise seeds per test point (S).
    pub seeds: Option<u64>,
    /// Separate fault-free noise seeds for the measured false-alarm fraction.
    pub false_alarm_seeds: Option<u64>,
}

/// `[clustering]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClusteringSpec {
    /// `"fcm"` or `"gk"`.
    pub method: Option<String>,
    /// Number of regions M.
    pub regions: Option<u64>,
    /// Fuzzifier m_f (> 1).
    pub fuzzifier: Option<f64>,
    /// Seeded restarts.
    pub restarts: Option<u64>,
    /// Iteration cap per run.
    pub max_iterations: Option<u64>,
    /// Convergence tolerance on the memberships.
    pub tolerance: Option<f64>,
    /// `"hard"` or `"fuzzy"` region weights.
    pub weights: Option<String>,
}

/// `[identification]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdentificationSpec {
    /// Polynomial order n.
    pub order: Option<u64>,
    /// Lags of the high-order ARX initialiser.
    pub arx_lags: Option<u64>,
    /// Gauss-Newton iteration cap.
    pub max_iterations: Option<u64>,
    /// Run the optional joint refinement (stage C).
    pub stage_c: Option<bool>,
}

/// `[observers]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserversSpec {
    /// Luenberger poles for `classical`, 2m values in (-1, 1); default linspace(0.5, 0.8, 2m).
    pub classical_poles: Option<Vec<f64>>,
    /// Norm used to select E*: `"h2"`, `"hinf"` or `"dc"`.
    pub e_star_norm: Option<String>,
    /// Attempt the direct Chen-Patton design and report its feasibility.
    pub direct: Option<bool>,
    /// Relative singular-value tolerance of the direct design's null space.
    pub direct_tolerance: Option<f64>,
}

/// `[thresholds]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThresholdsSpec {
    /// `"monte_carlo"` (default), `"paper"` or `"sigma"`.
    pub rule: Option<String>,
    /// Margin κ of the max rules.
    pub kappa: Option<f64>,
    /// Target false-alarm probability over the inspected window.
    pub false_alarm_probability: Option<f64>,
    /// Consecutive samples above threshold for an alarm.
    pub consecutive_samples: Option<u64>,
    /// k of the k·σ rule.
    pub sigma_k: Option<f64>,
}

/// `[mdf]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MdfSpec {
    /// Signals to sweep (default all eight).
    pub signals: Option<Vec<String>>,
    /// Lower end of the scan, % of mean.
    pub min_pct: Option<f64>,
    /// Upper end (cap) of the scan, % of mean.
    pub max_pct: Option<f64>,
    /// Logarithmically spaced scan points.
    pub scan_points: Option<u64>,
    /// Relative bracket width at which bisection stops.
    pub bisection_rel_tol: Option<f64>,
    /// Detection fraction over seeds that counts as detected.
    pub detection_fraction: Option<f64>,
}

/// `[regimes]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegimesSpec {
    /// Measurement-noise scales relative to `[noise]`.
    pub noise_scales: Vec<f64>,
}

/// One `[[faults]]` entry: an explicit fault run.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultSpec {
    /// Identifier (`[a-z0-9_-]`), used in file names.
    pub name: String,
    /// `sensor_bias`, `sensor_drift`, `sensor_gain`, `sensor_stuck`, `actuator_bias` or `actuator_stuck`.
    pub kind: String,
    /// Signal name (`alpha`, `m_f`, `p_ic`, `p_oc`, `p_ot`, `t_oc`, `t_ot`, `p_e`).
    pub signal: String,
    /// Test operating point, % of base load.
    pub load_pct: Option<f64>,
    /// Onset, s from the start of the inspected span, after the observer transient (default: the
    /// pre-onset span).
    pub onset_secs: Option<f64>,
    /// End, s from the start of the inspected span (default: never).
    pub end_secs: Option<f64>,
    /// Size in % of the signal mean (bias, stuck offset), %/s for a drift, % gain change.
    pub size_pct: Option<f64>,
    /// Size in SI units of the signal (alternative to `size_pct`).
    pub size: Option<f64>,
    /// Several sizes in % (a sweep; alternative to `size_pct`).
    pub sizes_pct: Option<Vec<f64>>,
    /// Write a Rerun recording of the first seed.
    pub log: Option<bool>,
}

/// `[outputs]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputsSpec {
    /// Write `.rrd` recordings of the logged runs.
    pub rrd: Option<bool>,
    /// Write the Table-2 recordings (one per `[mdf]` signal).
    pub rrd_table2: Option<bool>,
    /// Log every n-th sample to the recordings.
    pub decimation: Option<u64>,
    /// Draw the PNG figures.
    pub figures: Option<bool>,
    /// Fault (by name) drawn in Figures 2-3.
    pub figure_fault: Option<String>,
}
