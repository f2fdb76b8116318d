//! The validated scenario: every value typed, range-checked and defaulted. Only
//! [`crate::scenario::load`] and [`crate::scenario::parse`] build a [`Scenario`]; the rest of the
//! runner reads it and never sees the file-format types of [`crate::spec`].
//!
//! Names say which crate a type belongs to where `turbine` or `fdd` have a type of the same role:
//! [`SignalFaultKind`] (turbine's `FaultKind` is bias/drift/gain/stuck without a target),
//! [`FaultSizes`], [`ExcitationShape`], [`LoadStaircase`], [`MdfSearch`] (fdd's `MdfConfig` is
//! built from it by [`MdfSearch::search_config`]), [`EStarNorm`] and [`ThresholdChoice`].

use crate::signal::Signal;

/// Sample time of every record, s (the plant's, turbine-model.md §3.4).
pub const SAMPLE_SECS: f64 = turbine::SAMPLE_TIME_SECS;

/// Samples in `secs`, rounded to the nearest sample as the pipeline lays out its records.
#[must_use]
pub(crate) fn samples_in(secs: f64) -> usize {
    (secs / SAMPLE_SECS).round() as usize
}

/// Grid-connected or islanded plant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantMode {
    /// Shaft speed held at 1 p.u. by the grid.
    Grid,
    /// Shaft speed is a state.
    Islanded,
}

/// Open- or closed-loop operation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Scheduled inputs plus excitation (the identification experiment, turbine-model.md §4a).
    OpenLoop,
    /// Supervisory PI control of P_e and T_ot (turbine-model.md §4b).
    ClosedLoop,
}

/// Shape of the excitation added to the scheduled inputs (turbine's `ExcitationKind` adds the
/// register length or the number of levels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExcitationShape {
    /// Pseudo-random binary sequences.
    Prbs,
    /// Random multilevel sequences.
    Multilevel,
    /// No excitation.
    None,
}

/// Plant options and overrides.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantConfig {
    /// Grid or islanded.
    pub mode: PlantMode,
    /// Integrator step, s (divides [`SAMPLE_SECS`]; `None`: the plant's fast setting).
    pub step_secs: Option<f64>,
    /// Parameter overrides, sorted by name.
    pub params: Vec<(String, f64)>,
    /// Unknown-input disturbances.
    pub disturbances: DisturbanceConfig,
    /// Stochastic process disturbances.
    pub process_noise: ProcessNoiseConfig,
}

/// The stochastic process disturbances of turbine-model.md §4.1: the five processes (the table's
/// values with the scenario's overrides) at scale 1, and the scale of the main protocol.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcessNoiseConfig {
    /// Scale factor of the main protocol (0: off, the default).
    pub scale: f64,
    /// The processes at scale 1, in `turbine::UnknownInput` order.
    pub processes: [turbine::OuProcess; turbine::N_UNKNOWN_INPUTS],
}

/// The regime study: the protocol repeated at every pair (noise scale, process scale).
#[derive(Debug, Clone, PartialEq)]
pub struct Regimes {
    /// Measurement-noise scales relative to `[noise]`.
    pub noise_scales: Vec<f64>,
    /// Process-disturbance scales (`[plant.process_noise].scale` alone unless a map is asked for).
    pub process_scales: Vec<f64>,
}

/// Unknown-input disturbances (all zero by default).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceConfig {
    /// Ambient-temperature drift amplitude, K.
    pub t_amb_drift_k: f64,
    /// Ambient-pressure drift amplitude, Pa.
    pub p_amb_drift_pa: f64,
    /// Period of the ambient drifts, s.
    pub drift_period_secs: f64,
    /// Grid-frequency deviation amplitude, %.
    pub grid_frequency_pct: f64,
    /// Compressor flow multiplier change, %.
    pub fouling_flow_pct: f64,
    /// Compressor efficiency multiplier change, %.
    pub fouling_efficiency_pct: f64,
}

/// Measurement noise.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseConfig {
    /// Scale factor on every standard deviation.
    pub scale: f64,
    /// Absolute standard deviations (SI), overriding the defaults.
    pub sigma: Vec<(Signal, f64)>,
    /// Standard deviations in % of the signal, overriding the defaults.
    pub sigma_pct: Vec<(Signal, f64)>,
}

/// Control mode and excitation shared by all records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProgrammeConfig {
    /// Open or closed loop.
    pub control: Control,
    /// Excitation shape.
    pub excitation: ExcitationShape,
    /// IGV excitation amplitude, deg.
    pub alpha_amplitude_deg: f64,
    /// IGV excitation clock, s.
    pub alpha_clock_secs: f64,
    /// Fuel excitation amplitude, % of the scheduled flow.
    pub m_f_amplitude_pct: f64,
    /// Fuel excitation clock, s.
    pub m_f_clock_secs: f64,
}

/// The load staircase of an identification or validation record: dwells joined by ramps (turbine's
/// `LoadProgramme` is the piecewise-linear set-point built from it).
#[derive(Debug, Clone, PartialEq)]
pub struct LoadStaircase {
    /// Load set-points, % of base load.
    pub loads_pct: Vec<f64>,
    /// Dwell per load, s.
    pub dwell_secs: f64,
    /// Ramp between loads, s.
    pub ramp_secs: f64,
}

impl LoadStaircase {
    /// Duration of the whole staircase, `n dwell + (n - 1) ramp`, s.
    #[must_use]
    pub fn duration_secs(&self) -> f64 {
        let n_loads = self.loads_pct.len() as f64;
        n_loads * self.dwell_secs + (n_loads - 1.0).max(0.0) * self.ramp_secs
    }

    /// Number of samples.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        samples_in(self.duration_secs())
    }
}

/// Calibration records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationConfig {
    /// Noise seeds per test load (C).
    pub seeds: usize,
    /// Excitation realisations per test load; seed `k` runs on realisation `k mod R`.
    pub excitation_realisations: usize,
}

/// Test records.
#[derive(Debug, Clone, PartialEq)]
pub struct TestConfig {
    /// Test operating points, % of base load (distinct).
    pub loads_pct: Vec<f64>,
    /// Discarded observer transient, s (the run lengthens it for slow observers, method.md §5).
    pub transient_secs: f64,
    /// Inspected span before the onset, s.
    pub pre_onset_secs: f64,
    /// Detection horizon, s.
    pub horizon_secs: f64,
    /// Noise seeds per test point (S).
    pub seeds: usize,
    /// Fault-free seeds for the measured false-alarm fraction.
    pub false_alarm_seeds: usize,
}

impl TestConfig {
    /// Samples of the discarded transient, as written in the file.
    #[must_use]
    pub fn transient_samples(&self) -> usize {
        samples_in(self.transient_secs)
    }

    /// Samples of the inspected span before the onset.
    #[must_use]
    pub fn pre_onset_samples(&self) -> usize {
        samples_in(self.pre_onset_secs)
    }

    /// Samples of the detection horizon.
    #[must_use]
    pub fn horizon_samples(&self) -> usize {
        samples_in(self.horizon_secs)
    }

    /// Onset sample of a Table-2 fault (end of the pre-onset span), with the file's transient.
    #[must_use]
    pub fn onset_sample(&self) -> usize {
        samples_in(self.transient_secs + self.pre_onset_secs)
    }

    /// Samples in a whole test record, with the file's transient.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        samples_in(self.transient_secs + self.pre_onset_secs + self.horizon_secs)
    }
}

/// Clustering method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClusterMethod {
    /// Fuzzy c-means.
    Fcm,
    /// Gustafson-Kessel.
    Gk,
}

/// Region weights from memberships.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WeightKind {
    /// Hard labels with the run-length rule.
    Hard,
    /// Memberships to the power m_f.
    Fuzzy,
}

/// Clustering options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClusteringConfig {
    /// FCM or GK.
    pub method: ClusterMethod,
    /// Number of regions M.
    pub regions: usize,
    /// Fuzzifier m_f.
    pub fuzzifier: f64,
    /// Seeded restarts.
    pub restarts: usize,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Membership tolerance.
    pub tolerance: f64,
    /// Weight kind.
    pub weights: WeightKind,
}

/// Identification options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdentificationConfig {
    /// Polynomial order n.
    pub order: usize,
    /// High-order ARX lags.
    pub arx_lags: usize,
    /// Gauss-Newton iteration cap.
    pub max_iterations: usize,
    /// Joint refinement (stage C).
    pub stage_c: bool,
}

impl IdentificationConfig {
    /// States of the realised model, `n m` with `m` = 6 outputs (method.md §2): the number of
    /// classical observer poles.
    #[must_use]
    pub fn n_states(&self) -> usize {
        self.order * turbine::N_OUTPUTS
    }
}

/// Norm that scores the E candidates (fdd's `NormKind` also serves other uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EStarNorm {
    /// H2 (Markov parameters).
    H2,
    /// H-infinity (frequency grid).
    Hinf,
    /// Step-response (DC) gain.
    Dc,
}

impl EStarNorm {
    /// Name used in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            EStarNorm::H2 => "h2",
            EStarNorm::Hinf => "hinf",
            EStarNorm::Dc => "dc",
        }
    }
}

/// Observer options.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverConfig {
    /// Classical poles (`order x 6` values, `order` per output), `None` for the default
    /// `linspace(0.5, 0.8, order x 6)`.
    pub classical_poles: Option<Vec<f64>>,
    /// E* selection norm.
    pub e_star_norm: EStarNorm,
    /// Attempt the direct design.
    pub direct: bool,
    /// Direct design null-space tolerance.
    pub direct_tolerance: f64,
}

/// The threshold rule the detections use (fdd's `ThresholdRule` carries the rule's parameters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThresholdChoice {
    /// Monte Carlo calibration at a target false-alarm probability (decision 7).
    MonteCarlo,
    /// The paper's single-record (1 + κ) max rule.
    Paper,
    /// k standard deviations.
    Sigma,
}

impl ThresholdChoice {
    /// Name used in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ThresholdChoice::MonteCarlo => "monte_carlo",
            ThresholdChoice::Paper => "paper",
            ThresholdChoice::Sigma => "sigma",
        }
    }

    /// The rule of a name used in files.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        [
            ThresholdChoice::MonteCarlo,
            ThresholdChoice::Paper,
            ThresholdChoice::Sigma,
        ]
        .into_iter()
        .find(|rule| rule.name() == name)
    }
}

/// Threshold options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdConfig {
    /// Rule.
    pub rule: ThresholdChoice,
    /// Margin κ.
    pub kappa: f64,
    /// Target false-alarm probability over the inspected window.
    pub false_alarm_probability: f64,
    /// Consecutive samples for an alarm.
    pub consecutive_samples: usize,
    /// k of the k·σ rule.
    pub sigma_k: f64,
}

/// The minimal detectable fault search of Table 2 (decision 8).
#[derive(Debug, Clone, PartialEq)]
pub struct MdfSearch {
    /// Signals swept (distinct).
    pub signals: Vec<Signal>,
    /// Scan start, %.
    pub min_pct: f64,
    /// Scan end (cap), %.
    pub max_pct: f64,
    /// Scan points.
    pub scan_points: usize,
    /// Bisection stop, relative.
    pub bisection_rel_tol: f64,
    /// Required detection fraction.
    pub detection_fraction: f64,
}

impl MdfSearch {
    /// The settings of fdd's search over `n_seeds` noise seeds: this scan, the rest as
    /// [`fdd::evaluate::MdfConfig::standard`].
    #[must_use]
    pub fn search_config(&self, n_seeds: usize) -> fdd::evaluate::MdfConfig {
        fdd::evaluate::MdfConfig {
            min_size_pct: self.min_pct,
            max_size_pct: self.max_pct,
            n_scan_points: self.scan_points,
            rel_tol: self.bisection_rel_tol,
            required_fraction: self.detection_fraction,
            ..fdd::evaluate::MdfConfig::standard(n_seeds)
        }
    }
}

/// An isolation scheme (`fdd::isolate::Isolator` has one variant per scheme).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum IsolationScheme {
    /// Structured residuals and pattern matching (`fdd::isolate::SignatureIsolator`).
    Signature,
    /// Directional generalised likelihood ratio (`fdd::isolate::Glr`).
    Glr,
}

impl IsolationScheme {
    /// Every scheme with its name in files, in report order.
    pub const ALL: [(IsolationScheme, &'static str); 2] = [
        (IsolationScheme::Signature, "signature"),
        (IsolationScheme::Glr, "glr"),
    ];

    /// Name in files (`signature`, `glr`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            IsolationScheme::Signature => "signature",
            IsolationScheme::Glr => "glr",
        }
    }
}

/// `[isolation.glr]`: the margin rule of the `glr` scheme (`fdd::isolate::MarginRule`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GlrSettings {
    /// Target fraction `α` of fault-free windows in which a fault is named.
    pub margin_alpha: f64,
    /// Safety factor `κ`: margin `(1 + κ) q`.
    pub margin_kappa: f64,
    /// Samples from the alarm (included) before a fault can be named, `n_min`.
    pub min_samples: usize,
}

/// `[isolation.signature]`: the settings of the `signature` scheme
/// (`fdd::isolate::SignatureConfig`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignatureSettings {
    /// How long a unique exact match must hold before it is decided, s.
    pub settle_secs: f64,
    /// Consecutive samples beyond the firing threshold for a residual to fire.
    pub persistence: usize,
    /// `ε_0`: entries at most this fraction of their column's largest are structural zeros.
    pub zero_fraction: f64,
    /// Entries at least this fraction of their column's largest are expected to fire.
    pub strong_fraction: f64,
}

/// `[isolation]`: the fault isolation study of issue 14 (sizes from Table 2, per design and load).
#[derive(Debug, Clone, PartialEq)]
pub struct IsolationConfig {
    /// The schemes to run (distinct, in [`IsolationScheme::ALL`] order).
    pub schemes: Vec<IsolationScheme>,
    /// Fault sizes as multiples of each signal's Table-2 MDF (distinct, in file order).
    pub size_multiples: Vec<f64>,
    /// Isolation window `L` after the alarm, s.
    pub window_secs: f64,
    /// Largest onset lag `D` before the alarm of the size fit, s.
    pub max_onset_lag_secs: f64,
    /// Calibration seeds per test load used by isolation (the first of `records.calibration`).
    pub calibration_seeds: usize,
    /// Confidence level of the size intervals.
    pub confidence: f64,
    /// Size of the actuator bias whose measured response is the actuator signature, % of the
    /// mean.
    pub reference_pct: f64,
    /// `glr` settings.
    pub glr: GlrSettings,
    /// `signature` settings.
    pub signature: SignatureSettings,
}

impl IsolationConfig {
    /// The isolation window `L`, samples.
    #[must_use]
    pub fn window_samples(&self) -> usize {
        samples_in(self.window_secs)
    }

    /// The largest onset lag `D`, samples.
    #[must_use]
    pub fn max_onset_lag_samples(&self) -> usize {
        samples_in(self.max_onset_lag_secs)
    }

    /// Samples a unique exact signature match must hold.
    #[must_use]
    pub fn settle_samples(&self) -> usize {
        samples_in(self.signature.settle_secs)
    }
}

/// Fault kinds of the catalogue: the plant's fault kind together with its target (sensor or
/// actuator).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignalFaultKind {
    /// Sensor bias (abrupt step).
    SensorBias,
    /// Sensor drift (ramp).
    SensorDrift,
    /// Sensor gain change.
    SensorGain,
    /// Sensor stuck at its value at onset (plus an optional offset).
    SensorStuck,
    /// Actuator bias.
    ActuatorBias,
    /// Actuator stuck at its position at onset (plus an optional offset).
    ActuatorStuck,
}

impl SignalFaultKind {
    /// Every kind with its name in files.
    pub const ALL: [(SignalFaultKind, &'static str); 6] = [
        (SignalFaultKind::SensorBias, "sensor_bias"),
        (SignalFaultKind::SensorDrift, "sensor_drift"),
        (SignalFaultKind::SensorGain, "sensor_gain"),
        (SignalFaultKind::SensorStuck, "sensor_stuck"),
        (SignalFaultKind::ActuatorBias, "actuator_bias"),
        (SignalFaultKind::ActuatorStuck, "actuator_stuck"),
    ];

    /// Scenario name.
    #[must_use]
    pub fn name(self) -> &'static str {
        SignalFaultKind::ALL
            .iter()
            .find(|(kind, _)| *kind == self)
            .map_or("?", |(_, name)| name)
    }

    /// The kind named `name` in files.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        SignalFaultKind::ALL
            .iter()
            .find(|(_, known)| *known == name)
            .map(|(kind, _)| *kind)
    }

    /// Whether the fault acts on an actuator (input) rather than a sensor.
    #[must_use]
    pub fn is_actuator(self) -> bool {
        matches!(
            self,
            SignalFaultKind::ActuatorBias | SignalFaultKind::ActuatorStuck
        )
    }

    /// Whether the size must be non-zero: a bias or a drift of size 0 injects nothing. Gains and
    /// stuck-ats take any size (a stuck-at with offset 0 freezes the signal at its onset value; a
    /// gain change of 0 % is a control run).
    #[must_use]
    pub fn needs_nonzero_size(self) -> bool {
        matches!(
            self,
            SignalFaultKind::SensorBias
                | SignalFaultKind::SensorDrift
                | SignalFaultKind::ActuatorBias
        )
    }
}

/// The size or sizes of an explicit fault run, of either sign.
#[derive(Debug, Clone, PartialEq)]
pub enum FaultSizes {
    /// % of the signal mean (or %/s for a drift, % change for a gain), one run per size.
    Pct(Vec<f64>),
    /// SI units of the signal (or units/s for a drift).
    Absolute(f64),
}

impl FaultSizes {
    /// Number of sizes (runs over the test seeds).
    #[must_use]
    pub fn len(&self) -> usize {
        match self {
            FaultSizes::Pct(sizes) => sizes.len(),
            FaultSizes::Absolute(_) => 1,
        }
    }

    /// Whether there is no size (never, for a validated scenario).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One explicit fault run.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultRun {
    /// Identifier.
    pub name: String,
    /// Kind.
    pub kind: SignalFaultKind,
    /// Signal.
    pub signal: Signal,
    /// Test operating point, % of base load (one of the test loads).
    pub load_pct: f64,
    /// Onset, s from the start of the inspected span (the end of the observer transient).
    pub onset_secs: f64,
    /// End, s from the start of the inspected span, if any.
    pub end_secs: Option<f64>,
    /// Size(s).
    pub size: FaultSizes,
    /// Write a recording.
    pub log: bool,
}

/// What to write.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputConfig {
    /// Write `.rrd` recordings.
    pub rrd: bool,
    /// Write the Table-2 recordings (one per `[mdf]` signal, each design at its minimal detectable
    /// fault).
    pub rrd_table2: bool,
    /// Log every n-th sample.
    pub decimation: usize,
    /// Draw PNG figures.
    pub figures: bool,
    /// The fault drawn in Figures 2-3.
    pub figure_fault: Option<String>,
}

/// A validated scenario: every value typed, range-checked and defaulted.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Identifier.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Master seed.
    pub seed: u64,
    /// Plant.
    pub plant: PlantConfig,
    /// Noise.
    pub noise: NoiseConfig,
    /// Control and excitation.
    pub programme: ProgrammeConfig,
    /// Identification record.
    pub identification_record: LoadStaircase,
    /// Validation record.
    pub validation_record: LoadStaircase,
    /// Calibration records.
    pub calibration: CalibrationConfig,
    /// Test records.
    pub test: TestConfig,
    /// Clustering.
    pub clustering: ClusteringConfig,
    /// Identification.
    pub identification: IdentificationConfig,
    /// Observers.
    pub observers: ObserverConfig,
    /// Thresholds.
    pub thresholds: ThresholdConfig,
    /// Table 2 search, if requested.
    pub mdf: Option<MdfSearch>,
    /// Regime-study noise scales (distinct), if requested.
    pub regimes: Option<Regimes>,
    /// The residual-evaluation study (issue 15), if requested.
    pub detection: Option<super::detection::DetectionStudy>,
    /// The fault isolation study, if requested.
    pub isolation: Option<IsolationConfig>,
    /// Explicit fault runs.
    pub faults: Vec<FaultRun>,
    /// Outputs.
    pub outputs: OutputConfig,
}
