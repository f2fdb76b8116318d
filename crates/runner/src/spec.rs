//! The scenario file format: serde types only, mirroring the TOML schema documented in
//! `scenarios/README.md`. Each type is named after its table with the suffix `Toml`
//! (`[plant]` is `PlantToml`), so that none is mistaken for the plant's or fdd's types of the
//! same role (`turbine::PlantSpec`, `turbine::NoiseSpec`).
//!
//! Every table denies unknown keys, every optional key is an `Option` resolved (with its documented
//! default) by the scenario validation, and nothing outside the scenario loader sees these types.

use std::collections::BTreeMap;

use serde::Deserialize;

/// The schema version this build reads.
pub(crate) const SCHEMA_VERSION: u32 = 1;

/// A whole scenario file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ScenarioToml {
    /// Must equal [`SCHEMA_VERSION`].
    pub(crate) schema_version: u32,
    /// Short identifier, used in file names and recording ids (`[a-z0-9_-]`).
    pub(crate) name: String,
    /// Free text.
    pub(crate) description: Option<String>,
    /// Master seed; every random stream of the run is derived from it.
    pub(crate) seed: u64,
    /// Plant parameter overrides and plant options.
    pub(crate) plant: Option<PlantToml>,
    /// Measurement noise.
    pub(crate) noise: Option<NoiseToml>,
    /// Operating programme shared by all records (control mode, excitation).
    pub(crate) programme: Option<ProgrammeToml>,
    /// Records: identification, validation, calibration, test.
    pub(crate) records: RecordsToml,
    /// Operating-point clustering.
    pub(crate) clustering: Option<ClusteringToml>,
    /// Model identification.
    pub(crate) identification: Option<IdentificationToml>,
    /// Residual generator designs.
    pub(crate) observers: Option<ObserversToml>,
    /// Threshold rule.
    pub(crate) thresholds: Option<ThresholdsToml>,
    /// Minimal detectable fault search (Table 2); absent: no Table 2.
    pub(crate) mdf: Option<MdfToml>,
    /// Noise-scale regime study; absent: no regime study.
    pub(crate) regimes: Option<RegimesToml>,
    /// Residual-evaluation study (issue 15); absent: no detection study.
    pub(crate) detection: Option<DetectionToml>,
    /// Fault isolation study (issue 14); absent: no isolation.
    pub(crate) isolation: Option<IsolationToml>,
    /// Explicit fault runs (logged runs, figures, size sweeps).
    #[serde(default)]
    pub(crate) faults: Vec<FaultToml>,
    /// What to write.
    pub(crate) outputs: Option<OutputsToml>,
}

/// `[plant]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PlantToml {
    /// `"grid"` (grid-connected, N = 1) or `"islanded"`.
    pub(crate) mode: Option<String>,
    /// Integrator step in seconds (must divide the 0.1 s sample).
    pub(crate) step_secs: Option<f64>,
    /// Parameter overrides by name (see `gtfdd params`).
    #[serde(default)]
    pub(crate) params: BTreeMap<String, f64>,
    /// Unknown-input disturbances.
    pub(crate) disturbances: Option<DisturbancesToml>,
    /// Stochastic process disturbances (turbine-model.md §4.1).
    pub(crate) process_noise: Option<ProcessNoiseToml>,
}

/// `[plant.process_noise]`: the five Ornstein-Uhlenbeck unknown inputs of turbine-model.md §4.1.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ProcessNoiseToml {
    /// Scale factor on every sigma (0 turns them off; 1 gives the levels of §4.1).
    pub(crate) scale: Option<f64>,
    /// Ambient temperature, sigma in K.
    pub(crate) t_amb: Option<OuProcessToml>,
    /// Ambient pressure, sigma in Pa.
    pub(crate) p_amb: Option<OuProcessToml>,
    /// Fuel lower heating value, sigma as a fraction (0.003 = 0.3 %).
    pub(crate) lhv: Option<OuProcessToml>,
    /// Grid frequency (shaft speed), sigma as a fraction.
    pub(crate) f_grid: Option<OuProcessToml>,
    /// Combustion efficiency, sigma as a fraction.
    pub(crate) eta_b: Option<OuProcessToml>,
}

/// One process's overrides.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OuProcessToml {
    /// Correlation time, s.
    pub(crate) tau_secs: Option<f64>,
    /// Stationary standard deviation at scale 1.
    pub(crate) sigma: Option<f64>,
}

/// `[plant.disturbances]`: slow unknown inputs acting on the plant.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DisturbancesToml {
    /// Amplitude of the ambient-temperature drift, K.
    pub(crate) t_amb_drift_k: Option<f64>,
    /// Amplitude of the ambient-pressure drift, Pa.
    pub(crate) p_amb_drift_pa: Option<f64>,
    /// Period of both ambient drifts, s.
    pub(crate) drift_period_secs: Option<f64>,
    /// Amplitude of the grid-frequency deviation, % of nominal.
    pub(crate) grid_frequency_pct: Option<f64>,
    /// Compressor fouling: flow multiplier change, % (negative = fouled).
    pub(crate) fouling_flow_pct: Option<f64>,
    /// Compressor fouling: efficiency multiplier change, % (negative = fouled).
    pub(crate) fouling_efficiency_pct: Option<f64>,
}

/// `[noise]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NoiseToml {
    /// Scale factor on every standard deviation.
    pub(crate) scale: Option<f64>,
    /// Absolute standard deviations by signal, in the signal's SI unit.
    #[serde(default)]
    pub(crate) sigma: BTreeMap<String, f64>,
    /// Standard deviations by signal in percent of the signal's operating value.
    #[serde(default)]
    pub(crate) sigma_pct: BTreeMap<String, f64>,
}

/// `[programme]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ProgrammeToml {
    /// `"open_loop"` (scheduled inputs plus excitation) or `"closed_loop"` (supervisory PI control).
    pub(crate) control: Option<String>,
    /// `"prbs"`, `"multilevel"` or `"none"`.
    pub(crate) excitation: Option<String>,
    /// IGV excitation amplitude, deg.
    pub(crate) alpha_amplitude_deg: Option<f64>,
    /// IGV excitation clock, s.
    pub(crate) alpha_clock_secs: Option<f64>,
    /// Fuel excitation amplitude, % of the scheduled fuel flow.
    pub(crate) m_f_amplitude_pct: Option<f64>,
    /// Fuel excitation clock, s.
    pub(crate) m_f_clock_secs: Option<f64>,
}

/// `[records]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RecordsToml {
    /// Fault-free identification record.
    pub(crate) identification: StaircaseRecordToml,
    /// Fault-free validation record (Table 1).
    pub(crate) validation: Option<StaircaseRecordToml>,
    /// Fault-free calibration records (thresholds).
    pub(crate) calibration: Option<CalibrationToml>,
    /// Test records (fault injection).
    pub(crate) test: Option<TestToml>,
}

/// A record that runs a load programme: one dwell per load, joined by ramps.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StaircaseRecordToml {
    /// Load set-points in % of base load, visited in order.
    pub(crate) loads_pct: Vec<f64>,
    /// Dwell at each load, s.
    pub(crate) dwell_secs: f64,
    /// Ramp between consecutive loads, s.
    pub(crate) ramp_secs: Option<f64>,
}

/// `[records.calibration]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CalibrationToml {
    /// Fault-free noise seeds per test load (C).
    pub(crate) seeds: Option<u64>,
    /// Independent excitation realisations (plant trajectories) per test load; the seeds are dealt
    /// to them in turn.
    pub(crate) excitation_realisations: Option<u64>,
}

/// `[records.test]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TestToml {
    /// Test operating points, % of base load (one steady dwell each).
    pub(crate) loads_pct: Option<Vec<f64>>,
    /// Observer transient discarded at the start of every test and calibration window, s.
    pub(crate) transient_secs: Option<f64>,
    /// Inspected span before the fault onset (after the observer transient), s.
    pub(crate) pre_onset_secs: Option<f64>,
    /// Detection horizon after the onset, s.
    pub(crate) horizon_secs: Option<f64>,
    /// Noise seeds per test point (S).
    pub(crate) seeds: Option<u64>,
    /// Separate fault-free noise seeds for the measured false-alarm fraction.
    pub(crate) false_alarm_seeds: Option<u64>,
}

/// `[clustering]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ClusteringToml {
    /// `"fcm"` or `"gk"`.
    pub(crate) method: Option<String>,
    /// Number of regions M.
    pub(crate) regions: Option<u64>,
    /// Fuzzifier m_f (> 1).
    pub(crate) fuzzifier: Option<f64>,
    /// Seeded restarts.
    pub(crate) restarts: Option<u64>,
    /// Iteration cap per run.
    pub(crate) max_iterations: Option<u64>,
    /// Convergence tolerance on the memberships.
    pub(crate) tolerance: Option<f64>,
    /// `"hard"` or `"fuzzy"` region weights.
    pub(crate) weights: Option<String>,
}

/// `[identification]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct IdentificationToml {
    /// Polynomial order n.
    pub(crate) order: Option<u64>,
    /// Lags of the high-order ARX initialiser.
    pub(crate) arx_lags: Option<u64>,
    /// Gauss-Newton iteration cap.
    pub(crate) max_iterations: Option<u64>,
    /// Run the optional joint refinement (stage C).
    pub(crate) stage_c: Option<bool>,
}

/// `[observers]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObserversToml {
    /// Luenberger poles for `classical`: `order x 6` values in (-1, 1), `order` per output; default
    /// linspace(0.5, 0.8, order x 6).
    pub(crate) classical_poles: Option<Vec<f64>>,
    /// Norm used to select E*: `"h2"`, `"hinf"` or `"dc"`.
    pub(crate) e_star_norm: Option<String>,
    /// Attempt the direct Chen-Patton design and report its feasibility.
    pub(crate) direct: Option<bool>,
    /// Relative singular-value tolerance of the direct design's null space.
    pub(crate) direct_tolerance: Option<f64>,
}

/// `[thresholds]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ThresholdsToml {
    /// `"monte_carlo"` (default), `"paper"` or `"sigma"`.
    pub(crate) rule: Option<String>,
    /// Margin κ of the max rules.
    pub(crate) kappa: Option<f64>,
    /// Target false-alarm probability over the inspected window.
    pub(crate) false_alarm_probability: Option<f64>,
    /// Consecutive samples above threshold for an alarm.
    pub(crate) consecutive_samples: Option<u64>,
    /// k of the k·σ rule.
    pub(crate) sigma_k: Option<f64>,
}

/// `[mdf]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MdfToml {
    /// Signals to sweep (default all eight).
    pub(crate) signals: Option<Vec<String>>,
    /// Lower end of the scan, % of mean.
    pub(crate) min_pct: Option<f64>,
    /// Upper end (cap) of the scan, % of mean.
    pub(crate) max_pct: Option<f64>,
    /// Logarithmically spaced scan points.
    pub(crate) scan_points: Option<u64>,
    /// Relative bracket width at which bisection stops.
    pub(crate) bisection_rel_tol: Option<f64>,
    /// Detection fraction over seeds that counts as detected.
    pub(crate) detection_fraction: Option<f64>,
}

/// `[detection]`: the residual-evaluation study (detectors, fault shapes, statistics).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DetectionToml {
    /// Detectors to evaluate (default all: paper, threshold, chi2, cusum, cusum_chi2, glr).
    pub(crate) detectors: Option<Vec<String>>,
    /// Moving window of the chi-square statistic, samples.
    pub(crate) chi2_window_samples: Option<u64>,
    /// Shift the CUSUMs are tuned to, in standard deviations (drift = half of it).
    pub(crate) cusum_shift_sigma: Option<f64>,
    /// Longest onset lag of the GLR, samples.
    pub(crate) glr_window_samples: Option<u64>,
    /// Spacing of the GLR's candidate lags.
    pub(crate) glr_lag_ratio: Option<f64>,
    /// Fault shapes (default all: abrupt, drift, intermittent).
    pub(crate) shapes: Option<Vec<String>>,
    /// Lower end of the drift-rate scan, % of mean per minute.
    pub(crate) drift_min_pct_per_min: Option<f64>,
    /// Upper end (cap) of the drift-rate scan, % of mean per minute.
    pub(crate) drift_max_pct_per_min: Option<f64>,
    /// Burst period of the intermittent fault, s.
    pub(crate) intermittent_period_secs: Option<f64>,
    /// Fraction of each period the intermittent fault is on.
    pub(crate) intermittent_duty: Option<f64>,
    /// Fault-free duration of the false-alarm-rate runs, hours.
    pub(crate) far_hours: Option<f64>,
    /// Thresholds of each ROC curve.
    pub(crate) roc_points: Option<u64>,
}

/// `[regimes]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RegimesToml {
    /// Measurement-noise scales relative to `[noise]`.
    pub(crate) noise_scales: Vec<f64>,
    /// Process-disturbance scales (the second axis of the map; default: the `[plant.process_noise]`
    /// scale alone).
    pub(crate) process_scales: Option<Vec<f64>>,
}

/// `[isolation]`: the fault isolation study.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct IsolationToml {
    /// Schemes to run: `"signature"`, `"glr"` (default both).
    pub(crate) schemes: Option<Vec<String>>,
    /// Fault sizes as multiples of each signal's Table-2 MDF (default `[1, 2, 4]`).
    pub(crate) size_multiples: Option<Vec<f64>>,
    /// Isolation window after the alarm, s (default: the horizon less the onset lags).
    pub(crate) window_secs: Option<f64>,
    /// Largest onset lag before the alarm the size fit may place the onset at, s.
    pub(crate) max_onset_lag_secs: Option<f64>,
    /// Calibration seeds per test load for the noise model, the margin and the firing thresholds.
    pub(crate) calibration_seeds: Option<u64>,
    /// Confidence level of the size intervals.
    pub(crate) confidence: Option<f64>,
    /// Size of the actuator bias whose measured plant response is the actuator signature, % of
    /// the mean.
    pub(crate) reference_pct: Option<f64>,
    /// `glr` settings.
    pub(crate) glr: Option<IsolationGlrToml>,
    /// `signature` settings.
    pub(crate) signature: Option<IsolationSignatureToml>,
}

/// `[isolation.glr]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct IsolationGlrToml {
    /// Target fraction of fault-free windows in which a fault is named (margin quantile).
    pub(crate) margin_alpha: Option<f64>,
    /// Safety factor on the margin.
    pub(crate) margin_kappa: Option<f64>,
    /// Samples from the alarm before a fault can be named.
    pub(crate) min_samples: Option<u64>,
}

/// `[isolation.signature]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct IsolationSignatureToml {
    /// How long a unique exact match must hold before it is decided, s.
    pub(crate) settle_secs: Option<f64>,
    /// Consecutive samples beyond the firing threshold for a residual to fire.
    pub(crate) persistence: Option<u64>,
    /// Entries at most this fraction of their column's largest are structural zeros.
    pub(crate) zero_fraction: Option<f64>,
    /// Entries at least this fraction of their column's largest are expected to fire.
    pub(crate) strong_fraction: Option<f64>,
}

/// One `[[faults]]` entry: an explicit fault run.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FaultToml {
    /// Identifier (`[a-z0-9_-]`), used in file names.
    pub(crate) name: String,
    /// `sensor_bias`, `sensor_drift`, `sensor_gain`, `sensor_stuck`, `actuator_bias` or `actuator_stuck`.
    pub(crate) kind: String,
    /// Signal name (`alpha`, `m_f`, `p_ic`, `p_oc`, `p_ot`, `t_oc`, `t_ot`, `p_e`).
    pub(crate) signal: String,
    /// Test operating point, % of base load.
    pub(crate) load_pct: Option<f64>,
    /// Onset, s from the start of the inspected span, after the observer transient (default: the
    /// pre-onset span).
    pub(crate) onset_secs: Option<f64>,
    /// End, s from the start of the inspected span (default: never).
    pub(crate) end_secs: Option<f64>,
    /// Size in % of the signal mean (bias, stuck offset), %/s for a drift, % gain change; either
    /// sign, non-zero for biases and drifts.
    pub(crate) size_pct: Option<f64>,
    /// Size in SI units of the signal (alternative to `size_pct`).
    pub(crate) size: Option<f64>,
    /// Several sizes in % (a sweep; alternative to `size_pct`).
    pub(crate) sizes_pct: Option<Vec<f64>>,
    /// Write a Rerun recording of the first seed.
    pub(crate) log: Option<bool>,
}

/// `[outputs]`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutputsToml {
    /// Write `.rrd` recordings of the logged runs.
    pub(crate) rrd: Option<bool>,
    /// Write the Table-2 recordings (one per `[mdf]` signal).
    pub(crate) rrd_table2: Option<bool>,
    /// Log every n-th sample to the recordings.
    pub(crate) decimation: Option<u64>,
    /// Draw the PNG figures.
    pub(crate) figures: Option<bool>,
    /// Fault (by name) drawn in Figures 2-3.
    pub(crate) figure_fault: Option<String>,
}
