//! Loading and validation: a scenario file becomes a [`Scenario`] of typed, range-checked values with
//! every default resolved, or a [`ScenarioError`] naming the file, line, column and key.
//!
//! Validation also bounds the work a scenario may ask for ([`limits`]) before anything is allocated.

use std::io::Read as _;
use std::path::Path;

use toml::Spanned;
use toml::de::DeValue;

use crate::locate::{KeyPath, Locator, Seg, line_col};
use crate::signal::{self, Signal};
use crate::spec::{self, SCHEMA_VERSION, ScenarioSpec};

/// Upper bounds on the work a scenario may request, checked before any allocation.
pub mod limits {
    /// Largest scenario file, bytes.
    pub const MAX_FILE_BYTES: usize = 1 << 20;
    /// Longest single record, samples (about 11.6 days at 0.1 s).
    pub const MAX_RECORD_SAMPLES: f64 = 1.0e7;
    /// Most noise seeds in any one set.
    pub const MAX_SEEDS: u64 = 100_000;
    /// Most excitation realisations per calibration load.
    pub const MAX_REALISATIONS: u64 = 1_000;
    /// Most load points in any programme or test list.
    pub const MAX_LOADS: usize = 100;
    /// Most MDF scan points.
    pub const MAX_SCAN_POINTS: u64 = 1_000;
    /// Most explicit fault runs, and most sizes in one sweep.
    pub const MAX_FAULTS: usize = 1_000;
    /// Most regime-study scales.
    pub const MAX_REGIMES: usize = 20;
    /// Most clustering restarts and iterations.
    pub const MAX_ITERATIONS: u64 = 100_000;
    /// Largest model order.
    pub const MAX_ORDER: u64 = 10;
    /// Most operating regions.
    pub const MAX_REGIONS: u64 = 20;
    /// Total residual samples the whole run may generate (all seeds, designs, regimes).
    pub const MAX_TOTAL_SAMPLES: f64 = 2.0e10;
}

/// Sample time of every record, s.
pub const SAMPLE_SECS: f64 = 0.1;

/// Fewest noise seeds of a minimal detectable fault search (decision 8).
pub const MIN_MDF_SEEDS: usize = 20;

/// Residual components of every design (one per output).
const N_RESIDUALS: usize = 6;

/// A scenario error with its position in the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file cannot be read.
    #[error("{path}: cannot read the scenario: {source}")]
    Io {
        /// File path as given.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is malformed or a value is invalid.
    #[error("{path}:{line}:{column}: {key}: {message}")]
    Invalid {
        /// File path as given.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Dotted key path (`records.test.seeds`).
        key: String,
        /// What is wrong.
        message: String,
    },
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
    /// Scheduled inputs plus excitation (the identification experiment, §4a).
    OpenLoop,
    /// Supervisory PI control of P_e and T_ot (§4b).
    ClosedLoop,
}

/// Excitation added to the scheduled inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExcitationKind {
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
    /// Integrator step, s (divides [`SAMPLE_SECS`]).
    pub step_secs: Option<f64>,
    /// Parameter overrides, in file order of their keys (sorted by name).
    pub params: Vec<(String, f64)>,
    /// Unknown-input disturbances.
    pub disturbances: DisturbanceConfig,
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
    /// Excitation kind.
    pub excitation: ExcitationKind,
    /// IGV excitation amplitude, deg.
    pub alpha_amplitude_deg: f64,
    /// IGV excitation clock, s.
    pub alpha_clock_secs: f64,
    /// Fuel excitation amplitude, % of the scheduled flow.
    pub m_f_amplitude_pct: f64,
    /// Fuel excitation clock, s.
    pub m_f_clock_secs: f64,
}

/// A load programme: dwells joined by ramps.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadProgramme {
    /// Load set-points, % of base load.
    pub loads_pct: Vec<f64>,
    /// Dwell per load, s.
    pub dwell_secs: f64,
    /// Ramp between loads, s.
    pub ramp_secs: f64,
}

impl LoadProgramme {
    /// Duration of the whole programme, s.
    #[must_use]
    pub fn duration_secs(&self) -> f64 {
        let n_loads = self.loads_pct.len() as f64;
        n_loads * self.dwell_secs + (n_loads - 1.0).max(0.0) * self.ramp_secs
    }

    /// Number of samples.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        (self.duration_secs() / SAMPLE_SECS).round() as usize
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
    /// Test operating points, % of base load.
    pub loads_pct: Vec<f64>,
    /// Discarded observer transient, s.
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
    /// Samples of the discarded transient.
    #[must_use]
    pub fn transient_samples(&self) -> usize {
        (self.transient_secs / SAMPLE_SECS).round() as usize
    }

    /// Onset sample of a Table-2 fault (end of the pre-onset span).
    #[must_use]
    pub fn onset_sample(&self) -> usize {
        ((self.transient_secs + self.pre_onset_secs) / SAMPLE_SECS).round() as usize
    }

    /// Samples in a whole test record.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        ((self.transient_secs + self.pre_onset_secs + self.horizon_secs) / SAMPLE_SECS).round()
            as usize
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

/// Norm used to score the E candidates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormKind {
    /// H2 (Markov parameters).
    H2,
    /// H-infinity (frequency grid).
    Hinf,
    /// Step-response (DC) gain.
    Dc,
}

impl NormKind {
    /// Name used in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            NormKind::H2 => "h2",
            NormKind::Hinf => "hinf",
            NormKind::Dc => "dc",
        }
    }
}

/// Observer options.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverConfig {
    /// Classical poles (2m values), `None` for the default linspace(0.5, 0.8, 2m).
    pub classical_poles: Option<Vec<f64>>,
    /// E* selection norm.
    pub e_star_norm: NormKind,
    /// Attempt the direct design.
    pub direct: bool,
    /// Direct design null-space tolerance.
    pub direct_tolerance: f64,
}

/// Threshold rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ThresholdRule {
    /// Monte Carlo calibration at a target false-alarm probability (decision 7).
    MonteCarlo,
    /// The paper's single-record (1 + κ) max rule.
    Paper,
    /// k standard deviations.
    Sigma,
}

impl ThresholdRule {
    /// Name used in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ThresholdRule::MonteCarlo => "monte_carlo",
            ThresholdRule::Paper => "paper",
            ThresholdRule::Sigma => "sigma",
        }
    }
}

/// Threshold options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdConfig {
    /// Rule.
    pub rule: ThresholdRule,
    /// Margin κ.
    pub kappa: f64,
    /// Target false-alarm probability over the inspected window.
    pub false_alarm_probability: f64,
    /// Consecutive samples for an alarm.
    pub consecutive_samples: usize,
    /// k of the k·σ rule.
    pub sigma_k: f64,
}

/// Minimal detectable fault search.
#[derive(Debug, Clone, PartialEq)]
pub struct MdfConfig {
    /// Signals swept.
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

/// Fault kinds of the catalogue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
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

impl FaultKind {
    const ALL: [(FaultKind, &'static str); 6] = [
        (FaultKind::SensorBias, "sensor_bias"),
        (FaultKind::SensorDrift, "sensor_drift"),
        (FaultKind::SensorGain, "sensor_gain"),
        (FaultKind::SensorStuck, "sensor_stuck"),
        (FaultKind::ActuatorBias, "actuator_bias"),
        (FaultKind::ActuatorStuck, "actuator_stuck"),
    ];

    /// Scenario name.
    #[must_use]
    pub fn name(self) -> &'static str {
        FaultKind::ALL
            .iter()
            .find(|(kind, _)| *kind == self)
            .map_or("?", |(_, name)| name)
    }

    /// Whether the fault acts on an actuator (input) rather than a sensor.
    #[must_use]
    pub fn is_actuator(self) -> bool {
        matches!(self, FaultKind::ActuatorBias | FaultKind::ActuatorStuck)
    }
}

/// Size of an explicit fault.
#[derive(Debug, Clone, PartialEq)]
pub enum FaultSize {
    /// % of the signal mean (or %/s for a drift, % change for a gain).
    Pct(Vec<f64>),
    /// SI units of the signal (or units/s for a drift).
    Absolute(f64),
}

/// One explicit fault run.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultRun {
    /// Identifier.
    pub name: String,
    /// Kind.
    pub kind: FaultKind,
    /// Signal.
    pub signal: Signal,
    /// Test operating point, % of base load.
    pub load_pct: f64,
    /// Onset, s from the start of the inspected span (the end of the observer transient).
    pub onset_secs: f64,
    /// End, s from the start of the inspected span, if any.
    pub end_secs: Option<f64>,
    /// Size(s).
    pub size: FaultSize,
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
    pub identification_record: LoadProgramme,
    /// Validation record.
    pub validation_record: LoadProgramme,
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
    pub mdf: Option<MdfConfig>,
    /// Regime-study noise scales, if requested.
    pub regimes: Option<Vec<f64>>,
    /// Explicit fault runs.
    pub faults: Vec<FaultRun>,
    /// Outputs.
    pub outputs: OutputConfig,
}

/// Reads and validates a scenario file.
///
/// `check_param` validates one plant parameter override (name, value) and returns a message when it
/// is rejected; the plant crate supplies it.
pub fn load(
    path: &Path,
    check_param: &dyn Fn(&str, f64) -> Result<(), String>,
) -> Result<Scenario, ScenarioError> {
    let shown = path.display().to_string();
    let io_error = |source| ScenarioError::Io {
        path: shown.clone(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io_error)?;
    let file_len = file.metadata().map_or(0, |meta| meta.len());
    // Read at most one byte past the limit: a huge file (or an endless device) is refused unread.
    let mut bytes = Vec::new();
    file.take(limits::MAX_FILE_BYTES as u64 + 1)
        .read_to_end(&mut bytes)
        .map_err(io_error)?;
    if bytes.len() > limits::MAX_FILE_BYTES {
        return Err(too_large(&shown, file_len.max(bytes.len() as u64)));
    }
    let source = match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(err) => {
            let offset = err.utf8_error().valid_up_to();
            let text = String::from_utf8_lossy(err.as_bytes()).into_owned();
            let (line, column) = line_col(&text, offset);
            // The valid prefix is unchanged by the lossy conversion: name the key there.
            let key = Locator::new(&text).path_at(&(offset..offset + 1));
            return Err(ScenarioError::Invalid {
                path: shown,
                line,
                column,
                key: key.to_string(),
                message: "the file is not valid UTF-8".to_owned(),
            });
        }
    };
    parse(&shown, &source, check_param)
}

/// Validates scenario text; `path` is only used in messages.
pub fn parse(
    path: &str,
    source: &str,
    check_param: &dyn Fn(&str, f64) -> Result<(), String>,
) -> Result<Scenario, ScenarioError> {
    if source.len() > limits::MAX_FILE_BYTES {
        return Err(too_large(path, source.len() as u64));
    }
    let ctx = Ctx {
        path,
        source,
        locator: Locator::new(source),
    };
    ctx.no_array_for_a_table()?;
    let spec: ScenarioSpec = toml::from_str(source).map_err(|err| ctx.toml_error(&err))?;
    ctx.validate(spec, check_param)
}

/// The keys whose value is a table of the schema. Serde also reads a struct from an array, by
/// position, so an array given for one of these must be refused before deserialisation (it would
/// otherwise be accepted, `noise = [2.0]` as `noise.scale = 2`, or refused with a misleading message).
const TABLE_KEYS: [&[&str]; 16] = [
    &["plant"],
    &["plant", "disturbances"],
    &["noise"],
    &["programme"],
    &["records"],
    &["records", "identification"],
    &["records", "validation"],
    &["records", "calibration"],
    &["records", "test"],
    &["clustering"],
    &["identification"],
    &["observers"],
    &["thresholds"],
    &["mdf"],
    &["regimes"],
    &["outputs"],
];

/// The error for a file of `len` bytes, over [`limits::MAX_FILE_BYTES`].
fn too_large(path: &str, len: u64) -> ScenarioError {
    ScenarioError::Invalid {
        path: path.to_owned(),
        line: 1,
        column: 1,
        key: KeyPath::root().to_string(),
        message: format!(
            "the file has {len} bytes, more than the limit of {} bytes",
            limits::MAX_FILE_BYTES
        ),
    }
}

struct Ctx<'s> {
    path: &'s str,
    source: &'s str,
    locator: Locator<'s>,
}

type Res<T> = Result<T, ScenarioError>;

impl Ctx<'_> {
    fn err_at(&self, key: &KeyPath, offset: Option<usize>, message: String) -> ScenarioError {
        let (line, column) = offset.map_or((1, 1), |off| line_col(self.source, off));
        ScenarioError::Invalid {
            path: self.path.to_owned(),
            line,
            column,
            key: key.to_string(),
            message,
        }
    }

    fn err(&self, key: &KeyPath, message: impl Into<String>) -> ScenarioError {
        let offset = self.locator.span(key).map(|span| span.start);
        self.err_at(key, offset, message.into())
    }

    fn toml_error(&self, err: &toml::de::Error) -> ScenarioError {
        let span = err.span();
        let mut key = span
            .as_ref()
            .map_or_else(KeyPath::root, |s| self.locator.path_at(s));
        let message = err.message().trim_end_matches('.').to_owned();
        // Missing keys: name the key in the table that lacks it (the error spans that table).
        if let Some(name) = message
            .strip_prefix("missing field `")
            .and_then(|rest| rest.split('`').next())
            && let Some(table) = span.as_ref().and_then(|s| self.locator.table_spanning(s))
        {
            return self.err_at(&table.key(name), span.map(|s| s.start), message);
        }
        // Duplicate keys: the error spans the repeated key; name it within its table.
        if message == "duplicate key"
            && let Some(dup) = span.as_ref()
        {
            let (key, name) = self.duplicate_key(key, dup);
            return self.err_at(&key, Some(dup.start), format!("duplicate key `{name}`"));
        }
        // Unknown keys: point at the key itself (the error usually spans it already).
        if let Some(name) = message
            .strip_prefix("unknown field `")
            .and_then(|rest| rest.split('`').next())
        {
            let candidate = if key.last_key() == Some(name) {
                key.clone()
            } else {
                key.key(name)
            };
            if let Some(found) = self.locator.span(&candidate)
                && self
                    .source
                    .get(found.clone())
                    .is_some_and(|text| text.trim_matches('"') == name)
            {
                return self.err_at(&candidate, Some(found.start), message);
            }
            key = candidate;
        }
        // Anything else outside every key (a syntax error): name the table it is written in.
        if key.0.is_empty()
            && let Some(at) = span.as_ref()
        {
            key = self.locator.header_before(at.start);
        }
        self.err_at(&key, span.map(|s| s.start), message)
    }

    /// Refuses an array where the schema has a table (see [`TABLE_KEYS`]), and a `[[faults]]`
    /// element that is an array.
    fn no_array_for_a_table(&self) -> Res<()> {
        let faults = KeyPath::root().key("faults");
        let n_faults = match self.locator.value(&faults).map(Spanned::get_ref) {
            Some(DeValue::Array(items)) => items.len(),
            _ => 0,
        };
        let tables = TABLE_KEYS
            .iter()
            .map(|segs| segs.iter().fold(KeyPath::root(), |path, seg| path.key(seg)))
            .chain((0..n_faults).map(|idx| faults.index(idx)));
        for path in tables {
            if let Some(DeValue::Array(_)) = self.locator.value(&path).map(Spanned::get_ref) {
                return Err(self.err(&path, "invalid type: array, expected a table"));
            }
        }
        Ok(())
    }

    /// The key path and name of a repeated key at byte span `dup`, given the path `at` of the
    /// deepest entry around it: a repeated `[table]` header is named by its dotted keys, a key
    /// inside an inline table within it, any other key within the last header before it.
    fn duplicate_key(&self, at: KeyPath, dup: &std::ops::Range<usize>) -> (KeyPath, &str) {
        let name = self
            .source
            .get(dup.clone())
            .unwrap_or_default()
            .trim_matches(['"', '\'']);
        let line_start = self
            .source
            .get(..dup.start)
            .and_then(|text| text.rfind('\n'))
            .map_or(0, |at| at + 1);
        let before = self.source.get(line_start..dup.end).unwrap_or_default();
        let key = if let Some(header) = before.trim_start().strip_prefix('[') {
            KeyPath(
                header
                    .trim_start_matches('[')
                    .split('.')
                    .map(|part| Seg::Key(part.trim().trim_matches(['"', '\'']).to_owned()))
                    .collect(),
            )
        } else if at.last_key() == Some(name) {
            at
        } else if at.0.is_empty() {
            self.locator.header_before(dup.start).key(name)
        } else {
            at.key(name)
        };
        (key, name)
    }

    fn validate(
        &self,
        spec: ScenarioSpec,
        check_param: &dyn Fn(&str, f64) -> Result<(), String>,
    ) -> Res<Scenario> {
        let root = KeyPath::root();
        if spec.schema_version != SCHEMA_VERSION {
            return Err(self.err(
                &root.key("schema_version"),
                format!(
                    "schema_version {} is not supported (this build reads {SCHEMA_VERSION})",
                    spec.schema_version
                ),
            ));
        }
        self.identifier(&root.key("name"), &spec.name)?;
        let plant = self.plant(&root.key("plant"), spec.plant, check_param)?;
        let noise = self.noise(&root.key("noise"), spec.noise)?;
        let programme = self.programme(&root.key("programme"), spec.programme)?;
        let records = root.key("records");
        let identification_record =
            self.load_programme(&records.key("identification"), spec.records.identification)?;
        let validation_record = match spec.records.validation {
            Some(rec) => self.load_programme(&records.key("validation"), rec)?,
            None => identification_record.clone(),
        };
        let calibration =
            self.calibration(&records.key("calibration"), spec.records.calibration)?;
        let test = self.test(&records.key("test"), spec.records.test)?;
        let clustering = self.clustering(&root.key("clustering"), spec.clustering)?;
        let identification =
            self.identification(&root.key("identification"), spec.identification)?;
        let observers = self.observers(&root.key("observers"), spec.observers)?;
        let thresholds = self.thresholds(&root.key("thresholds"), spec.thresholds)?;
        let mdf = spec
            .mdf
            .map(|mdf| self.mdf(&root.key("mdf"), mdf))
            .transpose()?;
        let regimes = spec
            .regimes
            .map(|reg| self.regimes(&root.key("regimes"), reg))
            .transpose()?;
        if spec.faults.len() > limits::MAX_FAULTS {
            return Err(self.err(
                &root.key("faults"),
                format!(
                    "{} [[faults]] entries exceed the limit of {}",
                    spec.faults.len(),
                    limits::MAX_FAULTS
                ),
            ));
        }
        let faults = spec
            .faults
            .into_iter()
            .enumerate()
            .map(|(idx, fault)| self.fault(&root.key("faults").index(idx), fault, &test))
            .collect::<Res<Vec<_>>>()?;
        for (idx, fault) in faults.iter().enumerate() {
            if faults[..idx].iter().any(|other| other.name == fault.name) {
                return Err(self.err(
                    &root.key("faults").index(idx).key("name"),
                    format!("fault name `{}` is used twice", fault.name),
                ));
            }
        }
        let outputs = self.outputs(&root.key("outputs"), spec.outputs, &faults)?;
        let scenario = Scenario {
            name: spec.name,
            description: spec.description.unwrap_or_default(),
            seed: spec.seed,
            plant,
            noise,
            programme,
            identification_record,
            validation_record,
            calibration,
            test,
            clustering,
            identification,
            observers,
            thresholds,
            mdf,
            regimes,
            faults,
            outputs,
        };
        self.cross_checks(&scenario)?;
        self.total_work(&scenario)?;
        Ok(scenario)
    }

    fn identifier(&self, key: &KeyPath, value: &str) -> Res<()> {
        let ok = !value.is_empty()
            && value.len() <= 64
            && value
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-');
        if ok {
            Ok(())
        } else {
            Err(self.err(
                key,
                format!("`{value}` must be 1-64 characters of a-z, 0-9, `_` or `-`"),
            ))
        }
    }

    fn finite(&self, key: &KeyPath, value: f64) -> Res<f64> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.err(key, format!("must be a finite number, got {value}")))
        }
    }

    /// `lo <= value <= hi` (use infinities for open ends).
    fn range(&self, key: &KeyPath, value: f64, lo: f64, hi: f64) -> Res<f64> {
        let value = self.finite(key, value)?;
        if value < lo || value > hi {
            let bounds = match (lo.is_finite(), hi.is_finite()) {
                (true, true) => format!("between {lo} and {hi}"),
                (true, false) => format!("at least {lo}"),
                (false, true) => format!("at most {hi}"),
                (false, false) => "finite".to_owned(),
            };
            return Err(self.err(key, format!("must be {bounds}, got {value}")));
        }
        Ok(value)
    }

    /// `value > lo` strictly, `value <= hi`.
    fn above(&self, key: &KeyPath, value: f64, lo: f64, hi: f64) -> Res<f64> {
        let value = self.finite(key, value)?;
        if value <= lo || value > hi {
            let upper = if hi.is_finite() {
                format!(" and at most {hi}")
            } else {
                String::new()
            };
            return Err(self.err(
                key,
                format!("must be greater than {lo}{upper}, got {value}"),
            ));
        }
        Ok(value)
    }

    /// `0 < value < 0.5` (a false-alarm probability).
    fn probability_below_half(&self, key: &KeyPath, value: f64) -> Res<f64> {
        let value = self.finite(key, value)?;
        if value <= 0.0 || value >= 0.5 {
            return Err(self.err(
                key,
                format!("must be greater than 0 and less than 0.5, got {value}"),
            ));
        }
        Ok(value)
    }

    fn count(&self, key: &KeyPath, value: u64, lo: u64, hi: u64, what: &str) -> Res<usize> {
        if value < lo {
            return Err(self.err(key, format!("must be at least {lo}, got {value}")));
        }
        if value > hi {
            return Err(self.err(key, format!("{value} {what} exceeds the limit of {hi}")));
        }
        usize::try_from(value)
            .map_err(|_| self.err(key, format!("{value} does not fit this machine")))
    }

    fn choice<T: Copy>(
        &self,
        key: &KeyPath,
        value: Option<&str>,
        default: T,
        options: &[(&str, T)],
    ) -> Res<T> {
        let Some(value) = value else {
            return Ok(default);
        };
        options
            .iter()
            .find(|(name, _)| *name == value)
            .map(|(_, v)| *v)
            .ok_or_else(|| {
                let names: Vec<String> = options
                    .iter()
                    .map(|(name, _)| format!("`{name}`"))
                    .collect();
                self.err(
                    key,
                    format!(
                        "unknown value `{value}`, expected one of {}",
                        names.join(", ")
                    ),
                )
            })
    }

    fn signal(&self, key: &KeyPath, name: &str) -> Res<Signal> {
        Signal::from_name(name).ok_or_else(|| {
            self.err(
                key,
                format!(
                    "unknown signal `{name}`, expected one of {}",
                    signal::names()
                ),
            )
        })
    }

    fn loads(&self, key: &KeyPath, loads: &[f64]) -> Res<Vec<f64>> {
        if loads.is_empty() {
            return Err(self.err(key, "needs at least one load"));
        }
        if loads.len() > limits::MAX_LOADS {
            return Err(self.err(
                key,
                format!(
                    "{} loads exceed the limit of {}",
                    loads.len(),
                    limits::MAX_LOADS
                ),
            ));
        }
        loads
            .iter()
            .enumerate()
            .map(|(idx, &load)| self.range(&key.index(idx), load, 20.0, 100.0))
            .collect()
    }

    fn record_length(&self, key: &KeyPath, secs: f64) -> Res<()> {
        let samples = secs / SAMPLE_SECS;
        if samples > limits::MAX_RECORD_SAMPLES {
            return Err(self.err(
                key,
                format!(
                    "the record would have {samples:.3e} samples, more than the limit of {:.0e}",
                    limits::MAX_RECORD_SAMPLES
                ),
            ));
        }
        Ok(())
    }

    fn plant(
        &self,
        key: &KeyPath,
        spec: Option<spec::PlantSpec>,
        check_param: &dyn Fn(&str, f64) -> Result<(), String>,
    ) -> Res<PlantConfig> {
        let Some(spec) = spec else {
            return Ok(PlantConfig {
                mode: PlantMode::Grid,
                step_secs: None,
                params: Vec::new(),
                disturbances: self.disturbances(&key.key("disturbances"), None)?,
            });
        };
        let mode = self.choice(
            &key.key("mode"),
            spec.mode.as_deref(),
            PlantMode::Grid,
            &[("grid", PlantMode::Grid), ("islanded", PlantMode::Islanded)],
        )?;
        let step_secs = match spec.step_secs {
            None => None,
            Some(step) => {
                let step = self.above(&key.key("step_secs"), step, 0.0, SAMPLE_SECS)?;
                let ratio = SAMPLE_SECS / step;
                if (ratio - ratio.round()).abs() > 1e-9 * ratio {
                    return Err(self.err(
                        &key.key("step_secs"),
                        format!("must divide the {SAMPLE_SECS} s sample into a whole number of steps, got {step}"),
                    ));
                }
                Some(step)
            }
        };
        let mut params = Vec::new();
        for (name, &value) in &spec.params {
            let param_key = key.key("params").key(name);
            self.finite(&param_key, value)?;
            check_param(name, value).map_err(|message| self.err(&param_key, message))?;
            params.push((name.clone(), value));
        }
        let disturbances = self.disturbances(&key.key("disturbances"), spec.disturbances)?;
        Ok(PlantConfig {
            mode,
            step_secs,
            params,
            disturbances,
        })
    }

    fn disturbances(
        &self,
        key: &KeyPath,
        spec: Option<spec::DisturbancesSpec>,
    ) -> Res<DisturbanceConfig> {
        let spec = spec.unwrap_or(spec::DisturbancesSpec {
            t_amb_drift_k: None,
            p_amb_drift_pa: None,
            drift_period_secs: None,
            grid_frequency_pct: None,
            fouling_flow_pct: None,
            fouling_efficiency_pct: None,
        });
        Ok(DisturbanceConfig {
            t_amb_drift_k: self.range(
                &key.key("t_amb_drift_k"),
                spec.t_amb_drift_k.unwrap_or(0.0),
                -30.0,
                30.0,
            )?,
            p_amb_drift_pa: self.range(
                &key.key("p_amb_drift_pa"),
                spec.p_amb_drift_pa.unwrap_or(0.0),
                -5000.0,
                5000.0,
            )?,
            drift_period_secs: self.above(
                &key.key("drift_period_secs"),
                spec.drift_period_secs.unwrap_or(3600.0),
                0.0,
                1.0e7,
            )?,
            grid_frequency_pct: self.range(
                &key.key("grid_frequency_pct"),
                spec.grid_frequency_pct.unwrap_or(0.0),
                -5.0,
                5.0,
            )?,
            fouling_flow_pct: self.range(
                &key.key("fouling_flow_pct"),
                spec.fouling_flow_pct.unwrap_or(0.0),
                -20.0,
                5.0,
            )?,
            fouling_efficiency_pct: self.range(
                &key.key("fouling_efficiency_pct"),
                spec.fouling_efficiency_pct.unwrap_or(0.0),
                -20.0,
                5.0,
            )?,
        })
    }

    fn noise(&self, key: &KeyPath, spec: Option<spec::NoiseSpec>) -> Res<NoiseConfig> {
        let Some(spec) = spec else {
            return Ok(NoiseConfig {
                scale: 1.0,
                sigma: Vec::new(),
                sigma_pct: Vec::new(),
            });
        };
        let scale = self.range(&key.key("scale"), spec.scale.unwrap_or(1.0), 0.0, 1000.0)?;
        let mut sigma = Vec::new();
        for (name, &value) in &spec.sigma {
            let entry = key.key("sigma").key(name);
            let sig = self.signal(&entry, name)?;
            sigma.push((sig, self.range(&entry, value, 0.0, f64::INFINITY)?));
        }
        let mut sigma_pct = Vec::new();
        for (name, &value) in &spec.sigma_pct {
            let entry = key.key("sigma_pct").key(name);
            let sig = self.signal(&entry, name)?;
            if sigma.iter().any(|(other, _)| *other == sig) {
                return Err(self.err(
                    &entry,
                    format!("`{name}` is set both in noise.sigma and noise.sigma_pct"),
                ));
            }
            sigma_pct.push((sig, self.range(&entry, value, 0.0, 100.0)?));
        }
        Ok(NoiseConfig {
            scale,
            sigma,
            sigma_pct,
        })
    }

    fn programme(&self, key: &KeyPath, spec: Option<spec::ProgrammeSpec>) -> Res<ProgrammeConfig> {
        let spec = spec.unwrap_or(spec::ProgrammeSpec {
            control: None,
            excitation: None,
            alpha_amplitude_deg: None,
            alpha_clock_secs: None,
            m_f_amplitude_pct: None,
            m_f_clock_secs: None,
        });
        Ok(ProgrammeConfig {
            control: self.choice(
                &key.key("control"),
                spec.control.as_deref(),
                Control::OpenLoop,
                &[
                    ("open_loop", Control::OpenLoop),
                    ("closed_loop", Control::ClosedLoop),
                ],
            )?,
            excitation: self.choice(
                &key.key("excitation"),
                spec.excitation.as_deref(),
                ExcitationKind::Prbs,
                &[
                    ("prbs", ExcitationKind::Prbs),
                    ("multilevel", ExcitationKind::Multilevel),
                    ("none", ExcitationKind::None),
                ],
            )?,
            alpha_amplitude_deg: self.range(
                &key.key("alpha_amplitude_deg"),
                spec.alpha_amplitude_deg.unwrap_or(1.0),
                0.0,
                10.0,
            )?,
            alpha_clock_secs: self.range(
                &key.key("alpha_clock_secs"),
                spec.alpha_clock_secs.unwrap_or(3.0),
                SAMPLE_SECS,
                3600.0,
            )?,
            m_f_amplitude_pct: self.range(
                &key.key("m_f_amplitude_pct"),
                spec.m_f_amplitude_pct.unwrap_or(2.0),
                0.0,
                20.0,
            )?,
            m_f_clock_secs: self.range(
                &key.key("m_f_clock_secs"),
                spec.m_f_clock_secs.unwrap_or(2.0),
                SAMPLE_SECS,
                3600.0,
            )?,
        })
    }

    fn load_programme(&self, key: &KeyPath, spec: spec::ProgrammeRecordSpec) -> Res<LoadProgramme> {
        let loads_pct = self.loads(&key.key("loads_pct"), &spec.loads_pct)?;
        let dwell_secs = self.above(&key.key("dwell_secs"), spec.dwell_secs, 0.0, f64::INFINITY)?;
        let ramp_secs = self.range(
            &key.key("ramp_secs"),
            spec.ramp_secs.unwrap_or(60.0),
            0.0,
            f64::INFINITY,
        )?;
        let programme = LoadProgramme {
            loads_pct,
            dwell_secs,
            ramp_secs,
        };
        self.record_length(&key.key("dwell_secs"), programme.duration_secs())?;
        if programme.n_samples() < 100 {
            return Err(self.err(
                &key.key("dwell_secs"),
                format!(
                    "the record has {} samples, fewer than the minimum of 100",
                    programme.n_samples()
                ),
            ));
        }
        Ok(programme)
    }

    fn calibration(
        &self,
        key: &KeyPath,
        spec: Option<spec::CalibrationSpec>,
    ) -> Res<CalibrationConfig> {
        let (seeds, realisations) =
            spec.map_or((None, None), |s| (s.seeds, s.excitation_realisations));
        let seeds = self.count(
            &key.key("seeds"),
            seeds.unwrap_or(300),
            1,
            limits::MAX_SEEDS,
            "seeds",
        )?;
        let excitation_realisations = self.count(
            &key.key("excitation_realisations"),
            realisations.unwrap_or(1),
            1,
            limits::MAX_REALISATIONS,
            "realisations",
        )?;
        if excitation_realisations > seeds {
            return Err(self.err(
                &key.key("excitation_realisations"),
                format!("{excitation_realisations} realisations need at least as many seeds, got {seeds}"),
            ));
        }
        Ok(CalibrationConfig {
            seeds,
            excitation_realisations,
        })
    }

    fn test(&self, key: &KeyPath, spec: Option<spec::TestSpec>) -> Res<TestConfig> {
        let spec = spec.unwrap_or(spec::TestSpec {
            loads_pct: None,
            transient_secs: None,
            pre_onset_secs: None,
            horizon_secs: None,
            seeds: None,
            false_alarm_seeds: None,
        });
        let loads_pct = match spec.loads_pct {
            Some(loads) => self.loads(&key.key("loads_pct"), &loads)?,
            None => vec![100.0, 75.0, 50.0],
        };
        let test = TestConfig {
            loads_pct,
            transient_secs: self.range(
                &key.key("transient_secs"),
                spec.transient_secs.unwrap_or(10.0),
                0.0,
                1.0e6,
            )?,
            pre_onset_secs: self.above(
                &key.key("pre_onset_secs"),
                spec.pre_onset_secs.unwrap_or(60.0),
                0.0,
                1.0e6,
            )?,
            horizon_secs: self.above(
                &key.key("horizon_secs"),
                spec.horizon_secs.unwrap_or(60.0),
                0.0,
                1.0e6,
            )?,
            seeds: self.count(
                &key.key("seeds"),
                spec.seeds.unwrap_or(20),
                1,
                limits::MAX_SEEDS,
                "seeds",
            )?,
            false_alarm_seeds: self.count(
                &key.key("false_alarm_seeds"),
                spec.false_alarm_seeds.unwrap_or(300),
                1,
                limits::MAX_SEEDS,
                "seeds",
            )?,
        };
        self.record_length(
            &key.key("horizon_secs"),
            test.n_samples() as f64 * SAMPLE_SECS,
        )?;
        Ok(test)
    }

    fn clustering(
        &self,
        key: &KeyPath,
        spec: Option<spec::ClusteringSpec>,
    ) -> Res<ClusteringConfig> {
        let spec = spec.unwrap_or(spec::ClusteringSpec {
            method: None,
            regions: None,
            fuzzifier: None,
            restarts: None,
            max_iterations: None,
            tolerance: None,
            weights: None,
        });
        Ok(ClusteringConfig {
            method: self.choice(
                &key.key("method"),
                spec.method.as_deref(),
                ClusterMethod::Fcm,
                &[("fcm", ClusterMethod::Fcm), ("gk", ClusterMethod::Gk)],
            )?,
            regions: self.count(
                &key.key("regions"),
                spec.regions.unwrap_or(3),
                1,
                limits::MAX_REGIONS,
                "regions",
            )?,
            fuzzifier: self.above(
                &key.key("fuzzifier"),
                spec.fuzzifier.unwrap_or(2.0),
                1.0,
                10.0,
            )?,
            restarts: self.count(
                &key.key("restarts"),
                spec.restarts.unwrap_or(10),
                1,
                limits::MAX_ITERATIONS,
                "restarts",
            )?,
            max_iterations: self.count(
                &key.key("max_iterations"),
                spec.max_iterations.unwrap_or(300),
                1,
                limits::MAX_ITERATIONS,
                "iterations",
            )?,
            tolerance: self.above(
                &key.key("tolerance"),
                spec.tolerance.unwrap_or(1e-6),
                0.0,
                1.0,
            )?,
            weights: self.choice(
                &key.key("weights"),
                spec.weights.as_deref(),
                WeightKind::Hard,
                &[("hard", WeightKind::Hard), ("fuzzy", WeightKind::Fuzzy)],
            )?,
        })
    }

    fn identification(
        &self,
        key: &KeyPath,
        spec: Option<spec::IdentificationSpec>,
    ) -> Res<IdentificationConfig> {
        let spec = spec.unwrap_or(spec::IdentificationSpec {
            order: None,
            arx_lags: None,
            max_iterations: None,
            stage_c: None,
        });
        let order = self.count(
            &key.key("order"),
            spec.order.unwrap_or(2),
            1,
            limits::MAX_ORDER,
            "order",
        )?;
        let arx_lags = self.count(
            &key.key("arx_lags"),
            spec.arx_lags.unwrap_or(10),
            1,
            200,
            "lags",
        )?;
        if arx_lags <= order {
            return Err(self.err(
                &key.key("arx_lags"),
                format!("must exceed the model order {order}, got {arx_lags}"),
            ));
        }
        Ok(IdentificationConfig {
            order,
            arx_lags,
            max_iterations: self.count(
                &key.key("max_iterations"),
                spec.max_iterations.unwrap_or(50),
                1,
                limits::MAX_ITERATIONS,
                "iterations",
            )?,
            stage_c: spec.stage_c.unwrap_or(false),
        })
    }

    fn observers(&self, key: &KeyPath, spec: Option<spec::ObserversSpec>) -> Res<ObserverConfig> {
        let spec = spec.unwrap_or(spec::ObserversSpec {
            classical_poles: None,
            e_star_norm: None,
            direct: None,
            direct_tolerance: None,
        });
        let classical_poles = match spec.classical_poles {
            None => None,
            Some(poles) => {
                let poles_key = key.key("classical_poles");
                if poles.is_empty() || poles.len() > 2 * limits::MAX_ORDER as usize * 6 {
                    return Err(self.err(
                        &poles_key,
                        format!("needs 2m = 12 poles, got {}", poles.len()),
                    ));
                }
                let poles = poles
                    .iter()
                    .enumerate()
                    .map(|(idx, &pole)| {
                        let pole_key = poles_key.index(idx);
                        let pole = self.finite(&pole_key, pole)?;
                        if pole.abs() >= 1.0 {
                            return Err(self.err(
                                &pole_key,
                                format!("pole {pole} is not inside the unit circle"),
                            ));
                        }
                        Ok(pole)
                    })
                    .collect::<Res<Vec<_>>>()?;
                Some(poles)
            }
        };
        Ok(ObserverConfig {
            classical_poles,
            e_star_norm: self.choice(
                &key.key("e_star_norm"),
                spec.e_star_norm.as_deref(),
                NormKind::H2,
                &[
                    ("h2", NormKind::H2),
                    ("hinf", NormKind::Hinf),
                    ("dc", NormKind::Dc),
                ],
            )?,
            direct: spec.direct.unwrap_or(true),
            direct_tolerance: self.above(
                &key.key("direct_tolerance"),
                spec.direct_tolerance.unwrap_or(1e-10),
                0.0,
                1.0,
            )?,
        })
    }

    fn thresholds(
        &self,
        key: &KeyPath,
        spec: Option<spec::ThresholdsSpec>,
    ) -> Res<ThresholdConfig> {
        let spec = spec.unwrap_or(spec::ThresholdsSpec {
            rule: None,
            kappa: None,
            false_alarm_probability: None,
            consecutive_samples: None,
            sigma_k: None,
        });
        Ok(ThresholdConfig {
            rule: self.choice(
                &key.key("rule"),
                spec.rule.as_deref(),
                ThresholdRule::MonteCarlo,
                &[
                    ("monte_carlo", ThresholdRule::MonteCarlo),
                    ("paper", ThresholdRule::Paper),
                    ("sigma", ThresholdRule::Sigma),
                ],
            )?,
            kappa: self.range(&key.key("kappa"), spec.kappa.unwrap_or(0.1), 0.0, 10.0)?,
            false_alarm_probability: self.probability_below_half(
                &key.key("false_alarm_probability"),
                spec.false_alarm_probability.unwrap_or(0.01),
            )?,
            consecutive_samples: self.count(
                &key.key("consecutive_samples"),
                spec.consecutive_samples.unwrap_or(1),
                1,
                10_000,
                "samples",
            )?,
            sigma_k: self.above(&key.key("sigma_k"), spec.sigma_k.unwrap_or(4.0), 0.0, 100.0)?,
        })
    }

    fn mdf(&self, key: &KeyPath, spec: spec::MdfSpec) -> Res<MdfConfig> {
        let signals = match spec.signals {
            None => Signal::ALL.to_vec(),
            Some(names) => {
                if names.is_empty() {
                    return Err(self.err(&key.key("signals"), "needs at least one signal"));
                }
                let mut signals = Vec::new();
                for (idx, name) in names.iter().enumerate() {
                    let sig = self.signal(&key.key("signals").index(idx), name)?;
                    if signals.contains(&sig) {
                        return Err(self.err(
                            &key.key("signals").index(idx),
                            format!("`{name}` is listed twice"),
                        ));
                    }
                    signals.push(sig);
                }
                signals
            }
        };
        let min_pct = self.above(
            &key.key("min_pct"),
            spec.min_pct.unwrap_or(0.001),
            0.0,
            1.0e4,
        )?;
        let max_pct = self.above(
            &key.key("max_pct"),
            spec.max_pct.unwrap_or(100.0),
            0.0,
            1.0e4,
        )?;
        if max_pct <= min_pct {
            return Err(self.err(
                &key.key("max_pct"),
                format!("must exceed min_pct = {min_pct}, got {max_pct}"),
            ));
        }
        Ok(MdfConfig {
            signals,
            min_pct,
            max_pct,
            scan_points: self.count(
                &key.key("scan_points"),
                spec.scan_points.unwrap_or(26),
                2,
                limits::MAX_SCAN_POINTS,
                "scan points",
            )?,
            bisection_rel_tol: self.above(
                &key.key("bisection_rel_tol"),
                spec.bisection_rel_tol.unwrap_or(0.01),
                0.0,
                1.0,
            )?,
            detection_fraction: self.above(
                &key.key("detection_fraction"),
                spec.detection_fraction.unwrap_or(0.95),
                0.0,
                1.0,
            )?,
        })
    }

    fn regimes(&self, key: &KeyPath, spec: spec::RegimesSpec) -> Res<Vec<f64>> {
        let scales_key = key.key("noise_scales");
        if spec.noise_scales.is_empty() {
            return Err(self.err(&scales_key, "needs at least one scale"));
        }
        if spec.noise_scales.len() > limits::MAX_REGIMES {
            return Err(self.err(
                &scales_key,
                format!(
                    "{} scales exceed the limit of {}",
                    spec.noise_scales.len(),
                    limits::MAX_REGIMES
                ),
            ));
        }
        spec.noise_scales
            .iter()
            .enumerate()
            .map(|(idx, &scale)| self.above(&scales_key.index(idx), scale, 0.0, 1000.0))
            .collect()
    }

    fn fault(&self, key: &KeyPath, spec: spec::FaultSpec, test: &TestConfig) -> Res<FaultRun> {
        self.identifier(&key.key("name"), &spec.name)?;
        let kind = FaultKind::ALL
            .iter()
            .find(|(_, name)| *name == spec.kind)
            .map(|(kind, _)| *kind)
            .ok_or_else(|| {
                let names: Vec<String> = FaultKind::ALL
                    .iter()
                    .map(|(_, n)| format!("`{n}`"))
                    .collect();
                self.err(
                    &key.key("kind"),
                    format!(
                        "unknown fault kind `{}`, expected one of {}",
                        spec.kind,
                        names.join(", ")
                    ),
                )
            })?;
        let sig = self.signal(&key.key("signal"), &spec.signal)?;
        if kind.is_actuator() != signal::is_input(sig) {
            let expected = if kind.is_actuator() {
                "an actuator (alpha, m_f)"
            } else {
                "a sensor (p_ic, p_oc, p_ot, t_oc, t_ot, p_e)"
            };
            return Err(self.err(
                &key.key("signal"),
                format!(
                    "a `{}` fault needs {expected}, got `{}`",
                    kind.name(),
                    sig.name()
                ),
            ));
        }
        let load_pct = match spec.load_pct {
            Some(load) => self.range(&key.key("load_pct"), load, 20.0, 100.0)?,
            None => test.loads_pct.first().copied().unwrap_or(100.0),
        };
        // Onsets count from the end of the observer transient, the start of the inspected span.
        let inspected_secs = test.pre_onset_secs + test.horizon_secs;
        let onset_secs = match spec.onset_secs {
            Some(onset) => self.range(&key.key("onset_secs"), onset, 0.0, f64::INFINITY)?,
            None => test.pre_onset_secs,
        };
        if onset_secs >= inspected_secs {
            return Err(self.err(
                &key.key("onset_secs"),
                format!(
                    "onset {onset_secs} s is not before the end of the {inspected_secs} s inspected span \
                     (records.test.pre_onset_secs + horizon_secs)"
                ),
            ));
        }
        let end_secs = match spec.end_secs {
            None => None,
            Some(end) => {
                let end = self.finite(&key.key("end_secs"), end)?;
                if end <= onset_secs {
                    return Err(self.err(
                        &key.key("end_secs"),
                        format!("end {end} s is not after the onset {onset_secs} s"),
                    ));
                }
                Some(end)
            }
        };
        let given = [
            spec.size_pct.is_some(),
            spec.size.is_some(),
            spec.sizes_pct.is_some(),
        ];
        if given.iter().filter(|&&set| set).count() != 1 {
            return Err(self.err(key, "give exactly one of `size_pct`, `size` or `sizes_pct`"));
        }
        let signed = matches!(
            kind,
            FaultKind::SensorGain | FaultKind::SensorStuck | FaultKind::ActuatorStuck
        );
        let check_pct = |pct_key: &KeyPath, pct: f64| -> Res<f64> {
            let pct = self.finite(pct_key, pct)?;
            if !signed && pct <= 0.0 {
                return Err(self.err(pct_key, format!("fault size must be positive, got {pct}")));
            }
            if pct.abs() > 1.0e4 {
                return Err(self.err(
                    pct_key,
                    format!("fault size {pct} % exceeds the limit of 10000 %"),
                ));
            }
            Ok(pct)
        };
        let size = if let Some(pct) = spec.size_pct {
            FaultSize::Pct(vec![check_pct(&key.key("size_pct"), pct)?])
        } else if let Some(abs) = spec.size {
            let abs = self.finite(&key.key("size"), abs)?;
            if !signed && abs <= 0.0 {
                return Err(self.err(
                    &key.key("size"),
                    format!("fault size must be positive, got {abs}"),
                ));
            }
            FaultSize::Absolute(abs)
        } else {
            let sizes = spec.sizes_pct.unwrap_or_default();
            let sizes_key = key.key("sizes_pct");
            if sizes.is_empty() {
                return Err(self.err(&sizes_key, "needs at least one size"));
            }
            if sizes.len() > limits::MAX_FAULTS {
                return Err(self.err(
                    &sizes_key,
                    format!(
                        "{} sizes exceed the limit of {}",
                        sizes.len(),
                        limits::MAX_FAULTS
                    ),
                ));
            }
            FaultSize::Pct(
                sizes
                    .iter()
                    .enumerate()
                    .map(|(idx, &pct)| check_pct(&sizes_key.index(idx), pct))
                    .collect::<Res<Vec<_>>>()?,
            )
        };
        Ok(FaultRun {
            name: spec.name,
            kind,
            signal: sig,
            load_pct,
            onset_secs,
            end_secs,
            size,
            log: spec.log.unwrap_or(false),
        })
    }

    fn outputs(
        &self,
        key: &KeyPath,
        spec: Option<spec::OutputsSpec>,
        faults: &[FaultRun],
    ) -> Res<OutputConfig> {
        let spec = spec.unwrap_or(spec::OutputsSpec {
            rrd: None,
            rrd_table2: None,
            decimation: None,
            figures: None,
            figure_fault: None,
        });
        let figure_fault = match spec.figure_fault {
            None => None,
            Some(name) => {
                if !faults.iter().any(|fault| fault.name == name) {
                    let names: Vec<String> =
                        faults.iter().map(|f| format!("`{}`", f.name)).collect();
                    return Err(self.err(
                        &key.key("figure_fault"),
                        format!(
                            "no [[faults]] entry is named `{name}` (known: {})",
                            if names.is_empty() {
                                "none".to_owned()
                            } else {
                                names.join(", ")
                            }
                        ),
                    ));
                }
                Some(name)
            }
        };
        Ok(OutputConfig {
            rrd: spec.rrd.unwrap_or(true),
            rrd_table2: spec.rrd_table2.unwrap_or(false),
            decimation: self.count(
                &key.key("decimation"),
                spec.decimation.unwrap_or(1),
                1,
                1_000_000,
                "samples",
            )?,
            figures: spec.figures.unwrap_or(true),
            figure_fault,
        })
    }

    /// Checks between sections: enough seeds for the statistics asked for, fault loads among the
    /// test loads, and Rerun recordings available in this build.
    fn cross_checks(&self, scn: &Scenario) -> Res<()> {
        let root = KeyPath::root();
        if scn.mdf.is_some() && scn.test.seeds < MIN_MDF_SEEDS {
            return Err(self.err(
                &root.key("records").key("test").key("seeds"),
                format!(
                    "the minimal detectable fault search needs at least {MIN_MDF_SEEDS} seeds (decision 8), got {}",
                    scn.test.seeds
                ),
            ));
        }
        if scn.thresholds.rule == ThresholdRule::MonteCarlo {
            let p_fa = scn.thresholds.false_alarm_probability;
            let needed = (N_RESIDUALS as f64 / (2.0 * p_fa)).ceil() as usize;
            if scn.calibration.seeds < needed {
                return Err(self.err(
                    &root.key("records").key("calibration").key("seeds"),
                    format!(
                        "the Monte Carlo quantile at level 1 - P_fa/m (P_fa = {p_fa}, m = {N_RESIDUALS}) needs at least \
                         {needed} calibration seeds, got {}",
                        scn.calibration.seeds
                    ),
                ));
            }
        }
        for (idx, fault) in scn.faults.iter().enumerate() {
            if !scn
                .test
                .loads_pct
                .iter()
                .any(|&l| (l - fault.load_pct).abs() < 1e-9)
            {
                return Err(self.err(
                    &root.key("faults").index(idx).key("load_pct"),
                    format!(
                        "load {} % is not one of the test loads {:?} (records.test.loads_pct)",
                        fault.load_pct, scn.test.loads_pct
                    ),
                ));
            }
        }
        if scn.outputs.rrd_table2 {
            let key = root.key("outputs").key("rrd_table2");
            if scn.mdf.is_none() {
                return Err(self.err(
                    &key,
                    "the Table-2 recordings need a [mdf] section (the minimal detectable faults they show)",
                ));
            }
            if !crate::recording::ENABLED {
                return Err(self.err(
                    &key,
                    "this gtfdd was built without the `rrd` feature: set outputs.rrd_table2 = false or rebuild with default features",
                ));
            }
        }
        if scn.outputs.rrd && !crate::recording::ENABLED && scn.faults.iter().any(|f| f.log) {
            return Err(self.err(
                &root.key("outputs").key("rrd"),
                "this gtfdd was built without the `rrd` feature: set outputs.rrd = false or rebuild with default features",
            ));
        }
        Ok(())
    }

    /// Rejects scenarios whose total residual work exceeds [`limits::MAX_TOTAL_SAMPLES`].
    fn total_work(&self, scenario: &Scenario) -> Res<()> {
        let test = &scenario.test;
        let n_loads = test.loads_pct.len() as f64;
        let window = test.n_samples() as f64;
        let calibration = scenario.calibration.seeds as f64 * n_loads * window;
        let false_alarm = test.false_alarm_seeds as f64 * n_loads * window;
        let mdf = scenario.mdf.as_ref().map_or(0.0, |mdf| {
            // One noise residual per seed and test point; the sweeps reuse them.
            (mdf.signals.len() as f64 + test.seeds as f64) * n_loads * window
        });
        let records = (scenario.identification_record.n_samples()
            + scenario.validation_record.n_samples()) as f64;
        let per_regime = (calibration + false_alarm + mdf + records) * 3.0;
        let regimes = scenario
            .regimes
            .as_ref()
            .map_or(1.0, |scales| scales.len() as f64 + 1.0);
        // The explicit fault runs: every size over the test seeds, in the main regime only.
        let fault_sizes: usize = scenario
            .faults
            .iter()
            .map(|fault| match &fault.size {
                FaultSize::Pct(sizes) => sizes.len(),
                FaultSize::Absolute(_) => 1,
            })
            .sum();
        let fault_runs = fault_sizes as f64 * test.seeds as f64 * window * 3.0;
        let total = per_regime * regimes + fault_runs;
        if total > limits::MAX_TOTAL_SAMPLES {
            return Err(self.err(
                &KeyPath::root().key("records"),
                format!(
                    "the scenario asks for about {total:.2e} residual samples, more than the limit of {:.0e}: use fewer seeds or shorter records",
                    limits::MAX_TOTAL_SAMPLES
                ),
            ));
        }
        Ok(())
    }
}
