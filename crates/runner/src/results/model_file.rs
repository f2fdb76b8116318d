//! `models.json` / `model.json`: the identified model, the residual generators built on it and
//! what evaluating their residuals needs, as a documented, versioned file. `gtfdd run` writes it
//! (`models.json`, the main cell), `gtfdd identify` writes it from measured data, and
//! `gtfdd diagnose` and `gtfdd validate` read it back ([`ModelFile::parse`]).
//!
//! # Units and conventions
//!
//! The model works on normalised data (each channel minus its mean, over its standard deviation,
//! both from the identification data, in `normalisation`); the thresholds are in % of the signal
//! means (decision 6). Matrices are row-major lists of rows. State space (method.md §2):
//! `x(t+1) = A x + B u + E_i d`, `y = C x + d`; generator (§3.1): `x̂(t+1) = A x̂ + B u + K (y - C x̂)`,
//! `r = W (y - C x̂)`. With `r` inputs, `m` outputs, order `n`, `n_x = n m` states and `M` regions:
//!
//! # Keys (schema version 3)
//!
//! | key | what |
//! |---|---|
//! | `schema_version` | `3`; version 2 (the same keys without `isolation`) is still read, as a model without isolation; another version is refused (version 1 lacked `columns`, `regions`, `detection`, `calibration`, `data`: rerun `gtfdd run` or `gtfdd identify`) |
//! | `description` | what the file holds, one paragraph (free text) |
//! | `scenario` | where the model comes from: the scenario name (`gtfdd run`) or `measured` (`gtfdd identify`) |
//! | `sample_secs` | sample time of the data, s (finite, positive) |
//! | `inputs`, `input_units` | the `r` input channel names and their units |
//! | `outputs`, `output_units` | the `m` output channel names and their units |
//! | `columns.time` | the CSV column of the time stamps, s (`null`: none) |
//! | `columns.inputs`, `columns.outputs` | the CSV column of each input and output channel (`r` and `m` names): what `diagnose` and `validate` read when no COLUMNS.toml is given |
//! | `normalisation.inputs[l]`, `normalisation.outputs[k]` | `{mean, std}` of every channel over the identification data, SI units (`std > 0`; an output mean must be non-zero, residuals are % of it) |
//! | `regions.method` | `fcm` or `gk` |
//! | `regions.fuzzifier` | `m_f > 1` |
//! | `regions.feature_mean`, `regions.feature_std` | standardisation of the clustering features `[u; y]` (normalised units, `r + m` each) |
//! | `regions.centres` | `M x (r + m)`, standardised units, regions sorted by the last output |
//! | `regions.norm_matrices` | GK only: `M` matrices `A_i` (`(r + m) x (r + m)`, positive definite); `null` for FCM |
//! | `polynomial.Q`, `polynomial.P` | `Q_1 .. Q_n` (`m x m`), `P_1 .. P_n` (`m x r`) of `Q(z) y = P(z) u + D_i(z) d` (method.md §1.1) |
//! | `polynomial.D`, `polynomial.Lambda` | per region `D_{i,1} .. D_{i,n}` (`m x m`) and `Λ_i` (`m x m`, symmetric positive semidefinite) |
//! | `A`, `B`, `C` | the realisation (`n_x x n_x`, `n_x x r`, `m x n_x`); checked against `polynomial` |
//! | `E` | `E_i` per region (`n_x x m`) |
//! | `E_star` | the selected `E*` (`n_x x m`, eq. 10), `null` if none was stable |
//! | `designs.classical`, `designs.decoupled`, `designs.dead_beat` | one residual generator each: |
//! | `designs.*.K` | observer gain (`n_x x m`); `A - K C` must be stable |
//! | `designs.*.W` | residual weighting (`m x m`: one residual per output) |
//! | `designs.*.spectral_radius_a_minus_kc` | `ρ(A - K C)`, checked against `A`, `C` and `K` |
//! | `designs.*.thresholds.{monte_carlo,paper,sigma}` | `{mean_pct, tau_pct}`: the band `μ ± τ` of every residual component under each rule, % of the mean (`m` values each, `τ >= 0`) |
//! | `detection.rule` | the rule `diagnose` applies: `monte_carlo` (the quantile rule of decision 7), `paper` or `sigma` |
//! | `detection.consecutive_samples` | samples out of band in a row for an alarm (`>= 1`) |
//! | `detection.transient_samples` | samples discarded at the start of every record (the observer transient T0 of method.md §5) |
//! | `detection.window_samples` | the inspected span the false-alarm probability refers to, samples |
//! | `calibration.method` | how the thresholds were set: `monte_carlo` (simulated fault-free seeds, `gtfdd run`), `held_out` (disjoint windows of held-out fault-free data) or `block_bootstrap` (moving-block bootstrap of held-out residuals) |
//! | `calibration.assumptions` | the assumptions of that method, in words |
//! | `calibration.records` | calibration records (seeds, windows or bootstrap replicates) |
//! | `calibration.window_samples` | samples of each calibration record's inspected window |
//! | `calibration.false_alarm_probability`, `calibration.kappa`, `calibration.sigma_k` | the threshold settings (`[thresholds]`) |
//! | `calibration.block_samples`, `calibration.replicates`, `calibration.seed` | the bootstrap's block length, replicates and seed (`null` otherwise) |
//! | `calibration.held_out_samples` | samples of held-out data used (`null` for `monte_carlo`) |
//! | `data[]` | measured data the model was identified from: `{file, role, rows, interpolated_samples}` (`role` is `identification` or `held_out`; empty for `gtfdd run`) |
//! | `isolation` | the `glr` fault isolator, calibrated by `gtfdd identify` on the held-out data, by `gtfdd run` (with the `glr` scheme in `[isolation]`) on the fault-free calibration records of its main cell (`null`: none, e.g. `[isolation] enabled = false`, a scenario without `glr`, too few fault-free windows): |
//! | `isolation.scheme` | `glr` (the generalised likelihood ratio over the hypotheses, `fdd::isolate::Glr`) |
//! | `isolation.hypotheses[]` | `{name, kind, unit}`: an `actuator` bias on each input, then a `sensor` bias on each output, in channel order, named and sized (`unit`) as the channel |
//! | `isolation.window_samples` | isolation window `L` from the alarm, samples (`>= 1`) |
//! | `isolation.max_onset_lag_samples` | largest onset lag `D` before the alarm, samples |
//! | `isolation.confidence` | confidence level of the size intervals, in `(0, 1)` |
//! | `isolation.min_samples` | samples from the alarm before a fault can be named (`1 ..= L`) |
//! | `isolation.margin_alpha`, `isolation.margin_kappa` | the margin rule: the margin is `1 + κ` times the quantile `1 - α` of the largest best-to-second gap over fault-free windows (`0 < α < 1`, `κ >= 0`) |
//! | `isolation.calibration_windows` | fault-free windows the margin and the inflation were calibrated on |
//! | `isolation.designs.*.noise_mean`, `isolation.designs.*.noise_covariance` | mean (`m`) and covariance (`m x m`) of the fault-free residual, % of the output means |
//! | `isolation.designs.*.margin` | the calibrated margin `h >= 0` |
//! | `isolation.designs.*.inflation` | variance inflation `κ_j(n)` of the size intervals: one row of `L + 1` values per hypothesis (`n = 0 ..= L` samples in the fit) |
//!
//! Every key is required (`null` where the table says so) and no other key is accepted: a
//! mistake names the key path, e.g. `designs.decoupled.K[3][1]: expected a number, got null`.

use serde::Serialize;
use serde_json::{Map, Value};

mod isolation;

pub use self::isolation::{
    GLR_SCHEME, GlrDesign, HypothesisEntry, IsolationModel, standard_hypotheses,
};
use super::PerRule;
use crate::design::{Design, PerDesign};
use crate::scenario::ThresholdChoice;

/// The `schema_version` this build writes and reads.
pub const MODEL_SCHEMA_VERSION: u32 = 3;

/// The earlier version this build still reads (without `isolation`).
pub const MODEL_SCHEMA_VERSION_NO_ISOLATION: u32 = 2;

/// Largest model file read, bytes.
pub const MAX_MODEL_BYTES: usize = 64 << 20;

/// A matrix as a list of rows.
pub type Matrix = Vec<Vec<f64>>;

/// The whole model file (see the module docs for every key).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelFile {
    /// Must equal [`MODEL_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// What the file holds, in one paragraph.
    pub description: String,
    /// Where the model comes from (the scenario name, or `measured`).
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
    /// The CSV columns of the channels.
    pub columns: ColumnNames,
    /// Normalisation of the identification data.
    pub normalisation: ChannelStatistics,
    /// The operating regions (to label new samples).
    pub regions: RegionModel,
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
    /// How residuals are evaluated.
    pub detection: DetectionSettings,
    /// How the thresholds were calibrated.
    pub calibration: CalibrationInfo,
    /// The measured data the model comes from (empty for `gtfdd run`).
    pub data: Vec<DataSource>,
    /// The calibrated fault isolator (`None`: isolation not available).
    pub isolation: Option<IsolationModel>,
}

/// The CSV columns of the time stamps and of every channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ColumnNames {
    /// Time stamps, s (none: samples are taken as uniform).
    pub time: Option<String>,
    /// One per input channel.
    pub inputs: Vec<String>,
    /// One per output channel.
    pub outputs: Vec<String>,
}

/// Channel statistics of the identification data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelStatistics {
    /// Per input.
    pub inputs: Vec<NormalisationEntry>,
    /// Per output.
    pub outputs: Vec<NormalisationEntry>,
}

/// Mean and standard deviation of one channel (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NormalisationEntry {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
}

/// The fuzzy partition into operating regions (method.md §6) in standardised feature units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegionModel {
    /// `fcm` or `gk`.
    pub method: String,
    /// Fuzzifier `m_f`.
    pub fuzzifier: f64,
    /// Mean of every feature `[u; y]` (normalised units).
    pub feature_mean: Vec<f64>,
    /// Standard deviation of every feature.
    pub feature_std: Vec<f64>,
    /// Centres, one row per region.
    pub centres: Matrix,
    /// GK norm matrices `A_i`; `None` for FCM.
    pub norm_matrices: Option<Vec<Matrix>>,
}

/// `Q(z) y = P(z) u + D_i(z) d` with `Q`, `D_i` monic: the coefficient matrices of
/// `z^-1 .. z^-n`.
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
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
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ThresholdSet {
    /// Fault-free mean μ of each component, % of the mean.
    pub mean_pct: Vec<f64>,
    /// Threshold τ of each component, % of the mean.
    pub tau_pct: Vec<f64>,
}

/// How residuals are evaluated (method.md §5).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DetectionSettings {
    /// The threshold rule applied: `monte_carlo`, `paper` or `sigma`.
    pub rule: String,
    /// Samples out of band in a row for an alarm.
    pub consecutive_samples: usize,
    /// Samples discarded at the start of a record (observer transient T0).
    pub transient_samples: usize,
    /// The inspected span the false-alarm probability refers to, samples.
    pub window_samples: usize,
}

/// How the thresholds were calibrated.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationInfo {
    /// `monte_carlo`, `held_out` or `block_bootstrap`.
    pub method: String,
    /// The method's assumptions, in words.
    pub assumptions: String,
    /// Calibration records (seeds, windows or replicates).
    pub records: usize,
    /// Samples of each record's inspected window.
    pub window_samples: usize,
    /// Target false-alarm probability over one window (all components).
    pub false_alarm_probability: f64,
    /// Margin κ of the max rules.
    pub kappa: f64,
    /// k of the k σ rule.
    pub sigma_k: f64,
    /// Block length of the bootstrap, samples.
    pub block_samples: Option<usize>,
    /// Bootstrap replicates.
    pub replicates: Option<usize>,
    /// Seed of the bootstrap's block draws.
    pub seed: Option<u64>,
    /// Samples of held-out data used.
    pub held_out_samples: Option<usize>,
}

/// One data file a model was identified from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DataSource {
    /// The file as given.
    pub file: String,
    /// `identification` or `held_out`.
    pub role: String,
    /// Rows (samples) used.
    pub rows: usize,
    /// Samples filled by linear interpolation.
    pub interpolated_samples: usize,
}

/// The calibration methods a model file may name.
pub const CALIBRATION_METHODS: [&str; 3] = ["monte_carlo", "held_out", "block_bootstrap"];

/// A model file that cannot be used: the key at fault and what is wrong with it.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct ModelKeyError {
    /// Dotted key path (`designs.classical.K[3][1]`), empty for the whole file.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

type Res<T> = Result<T, ModelKeyError>;

fn key_err(key: &str, message: impl Into<String>) -> ModelKeyError {
    ModelKeyError {
        key: key.to_owned(),
        message: message.into(),
    }
}

impl ModelFile {
    /// The design models and thresholds of `rule`, in design order.
    #[must_use]
    pub fn thresholds(&self, rule: ThresholdChoice) -> PerDesign<&ThresholdSet> {
        self.designs.map(|_, d| d.thresholds.get(rule))
    }

    /// Parses a model file and checks its structure: the version, every key (no unknown, none
    /// missing), the types, every matrix's shape against `r`, `m`, `n`, `n_x = n m` and `M`, the
    /// finiteness of every number and the ranges of the settings. Stability and the consistency
    /// of the realisation need the numerics of `fdd` and are checked where the model is built
    /// (`measured::model`).
    ///
    /// # Errors
    /// A [`ModelKeyError`] naming the first key at fault.
    pub fn parse(json: &[u8]) -> Res<Self> {
        if json.len() > MAX_MODEL_BYTES {
            return Err(key_err(
                "",
                format!(
                    "the file has {} bytes, more than the limit of {MAX_MODEL_BYTES} bytes",
                    json.len()
                ),
            ));
        }
        let value: Value = serde_json::from_slice(json).map_err(|err| {
            key_err(
                "",
                format!(
                    "not valid JSON at line {} column {}: {err}",
                    err.line(),
                    err.column()
                ),
            )
        })?;
        Self::from_value(&value)
    }

    /// [`ModelFile::parse`] on a parsed JSON value.
    ///
    /// # Errors
    /// As [`ModelFile::parse`].
    pub fn from_value(value: &Value) -> Res<Self> {
        let root = Obj::new("", value)?;
        let version: u64 = root.uint("schema_version")?;
        let with_isolation = version == u64::from(MODEL_SCHEMA_VERSION);
        if !with_isolation && version != u64::from(MODEL_SCHEMA_VERSION_NO_ISOLATION) {
            return Err(key_err(
                "schema_version",
                format!(
                    "schema_version {version} is not supported (this build reads {MODEL_SCHEMA_VERSION} \
                     and {MODEL_SCHEMA_VERSION_NO_ISOLATION}; \
                     rerun `gtfdd run` or `gtfdd identify` to write the current version)"
                ),
            ));
        }
        let keys = [
            "schema_version",
            "description",
            "scenario",
            "sample_secs",
            "inputs",
            "input_units",
            "outputs",
            "output_units",
            "columns",
            "normalisation",
            "regions",
            "polynomial",
            "A",
            "B",
            "C",
            "E",
            "E_star",
            "designs",
            "detection",
            "calibration",
            "data",
            "isolation",
        ];
        // Version 2 files have every key but `isolation`.
        root.known(if with_isolation {
            &keys
        } else {
            &keys[..keys.len() - 1]
        })?;
        let inputs = root.strings("inputs")?;
        let outputs = root.strings("outputs")?;
        let (r, m) = (inputs.len(), outputs.len());
        if m == 0 {
            return Err(key_err("outputs", "the model needs at least one output"));
        }
        if r == 0 {
            return Err(key_err("inputs", "the model needs at least one input"));
        }
        let sample_secs = root.number("sample_secs")?;
        if sample_secs <= 0.0 {
            return Err(key_err(
                "sample_secs",
                format!("must be positive, got {sample_secs}"),
            ));
        }
        let input_units = root.strings("input_units")?;
        root.check_len("input_units", input_units.len(), r, "one per input")?;
        let output_units = root.strings("output_units")?;
        root.check_len("output_units", output_units.len(), m, "one per output")?;
        let columns = column_names(&root.obj("columns")?, r, m)?;
        let normalisation = normalisation(&root.obj("normalisation")?, r, m)?;
        let regions = region_model(&root.obj("regions")?, r + m)?;
        let n_regions = regions.centres.len();
        let polynomial = polynomial(&root.obj("polynomial")?, r, m, n_regions)?;
        let n_x = polynomial.q.len() * m;
        let a = root.matrix("A", n_x, n_x)?;
        let b = root.matrix("B", n_x, r)?;
        let c = root.matrix("C", m, n_x)?;
        let e = root.matrices("E", n_x, m)?;
        root.check_len("E", e.len(), n_regions, "one per region")?;
        let e_star = root.opt_matrix("E_star", n_x, m)?;
        let designs_obj = root.obj("designs")?;
        designs_obj.known(&Design::ALL.map(Design::name))?;
        let designs = PerDesign::try_from_fn(|design| {
            design_model(&designs_obj.obj(design.name())?, n_x, m)
        })?;
        let detection = detection(&root.obj("detection")?)?;
        let calibration = calibration(&root.obj("calibration")?)?;
        let data = root
            .array("data")?
            .iter()
            .enumerate()
            .map(|(idx, item)| data_source(&Obj::new(&format!("data[{idx}]"), item)?))
            .collect::<Res<Vec<_>>>()?;
        let isolation = if with_isolation {
            let expected = standard_hypotheses(&inputs, &input_units, &outputs, &output_units);
            isolation::isolation(&root, &expected, m)?
        } else {
            None
        };
        Ok(Self {
            schema_version: MODEL_SCHEMA_VERSION,
            description: root.string("description")?,
            scenario: root.string("scenario")?,
            sample_secs,
            inputs,
            input_units,
            outputs,
            output_units,
            columns,
            normalisation,
            regions,
            polynomial,
            a,
            b,
            c,
            e,
            e_star,
            designs,
            detection,
            calibration,
            data,
            isolation,
        })
    }
}

/// `serde` support for [`ModelFile`] inside other result types: the same checked reading as
/// [`ModelFile::parse`].
///
/// # Errors
/// The deserialiser's error carrying the [`ModelKeyError`] text.
pub fn deserialize<'de, D: serde::Deserializer<'de>>(
    deserializer: D,
) -> Result<ModelFile, D::Error> {
    let value = <Value as serde::Deserialize>::deserialize(deserializer)?;
    ModelFile::from_value(&value).map_err(serde::de::Error::custom)
}

fn column_names(obj: &Obj<'_>, r: usize, m: usize) -> Res<ColumnNames> {
    obj.known(&["time", "inputs", "outputs"])?;
    let time = match obj.get("time")? {
        Value::Null => None,
        _ => Some(obj.string("time")?),
    };
    let inputs = obj.strings("inputs")?;
    obj.check_len("inputs", inputs.len(), r, "one per input")?;
    let outputs = obj.strings("outputs")?;
    obj.check_len("outputs", outputs.len(), m, "one per output")?;
    let mut seen: Vec<&str> = time.iter().map(String::as_str).collect();
    for (list, names) in [("inputs", &inputs), ("outputs", &outputs)] {
        for (idx, name) in names.iter().enumerate() {
            if name.is_empty() {
                return Err(key_err(&obj.path(&format!("{list}[{idx}]")), "is empty"));
            }
            if seen.contains(&name.as_str()) {
                return Err(key_err(
                    &obj.path(&format!("{list}[{idx}]")),
                    format!("column `{name}` is named twice"),
                ));
            }
            seen.push(name);
        }
    }
    Ok(ColumnNames {
        time,
        inputs,
        outputs,
    })
}

fn normalisation(obj: &Obj<'_>, r: usize, m: usize) -> Res<ChannelStatistics> {
    obj.known(&["inputs", "outputs"])?;
    let entries = |key: &str, n: usize, what: &str| -> Res<Vec<NormalisationEntry>> {
        let items = obj.array(key)?;
        obj.check_len(key, items.len(), n, what)?;
        items
            .iter()
            .enumerate()
            .map(|(idx, item)| {
                let entry = Obj::new(&obj.path(&format!("{key}[{idx}]")), item)?;
                entry.known(&["mean", "std"])?;
                let std = entry.number("std")?;
                if std <= 0.0 {
                    return Err(key_err(
                        &entry.path("std"),
                        format!("must be positive, got {std}"),
                    ));
                }
                Ok(NormalisationEntry {
                    mean: entry.number("mean")?,
                    std,
                })
            })
            .collect()
    };
    let inputs = entries("inputs", r, "one per input")?;
    let outputs = entries("outputs", m, "one per output")?;
    for (k, entry) in outputs.iter().enumerate() {
        if entry.mean == 0.0 {
            return Err(key_err(
                &obj.path(&format!("outputs[{k}].mean")),
                "is 0: residuals are in % of the output means, which must be non-zero",
            ));
        }
    }
    Ok(ChannelStatistics { inputs, outputs })
}

fn region_model(obj: &Obj<'_>, p: usize) -> Res<RegionModel> {
    obj.known(&[
        "method",
        "fuzzifier",
        "feature_mean",
        "feature_std",
        "centres",
        "norm_matrices",
    ])?;
    let method = obj.string("method")?;
    if !["fcm", "gk"].contains(&method.as_str()) {
        return Err(key_err(
            &obj.path("method"),
            format!("must be `fcm` or `gk`, got `{method}`"),
        ));
    }
    let fuzzifier = obj.number("fuzzifier")?;
    if fuzzifier <= 1.0 {
        return Err(key_err(
            &obj.path("fuzzifier"),
            format!("must exceed 1, got {fuzzifier}"),
        ));
    }
    let feature_mean = obj.numbers("feature_mean")?;
    obj.check_len(
        "feature_mean",
        feature_mean.len(),
        p,
        "one per input and output",
    )?;
    let feature_std = obj.numbers("feature_std")?;
    obj.check_len(
        "feature_std",
        feature_std.len(),
        p,
        "one per input and output",
    )?;
    if let Some(idx) = feature_std.iter().position(|s| *s <= 0.0) {
        return Err(key_err(
            &obj.path(&format!("feature_std[{idx}]")),
            "must be positive",
        ));
    }
    let centres = obj.matrix_rows("centres", p)?;
    if centres.is_empty() {
        return Err(key_err(&obj.path("centres"), "needs at least one region"));
    }
    let norm_matrices = match obj.get("norm_matrices")? {
        Value::Null => None,
        _ => {
            let list = obj.matrices("norm_matrices", p, p)?;
            obj.check_len("norm_matrices", list.len(), centres.len(), "one per region")?;
            Some(list)
        }
    };
    if (method == "gk") != norm_matrices.is_some() {
        return Err(key_err(
            &obj.path("norm_matrices"),
            "GK regions need their norm matrices, FCM regions none (`null`)",
        ));
    }
    Ok(RegionModel {
        method,
        fuzzifier,
        feature_mean,
        feature_std,
        centres,
        norm_matrices,
    })
}

fn polynomial(obj: &Obj<'_>, r: usize, m: usize, n_regions: usize) -> Res<Polynomial> {
    obj.known(&["Q", "P", "D", "Lambda"])?;
    let q = obj.matrices("Q", m, m)?;
    let n = q.len();
    if n == 0 {
        return Err(key_err(
            &obj.path("Q"),
            "needs at least one coefficient (order n >= 1)",
        ));
    }
    let p = obj.matrices("P", m, r)?;
    obj.check_len("P", p.len(), n, "one per order, as Q")?;
    let d_items = obj.array("D")?;
    obj.check_len("D", d_items.len(), n_regions, "one list per region")?;
    let d = d_items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let key = obj.path(&format!("D[{i}]"));
            let list = matrices_of(&key, item, m, m)?;
            if list.len() != n {
                return Err(key_err(
                    &key,
                    format!("has {} coefficients, the order is {n}", list.len()),
                ));
            }
            Ok(list)
        })
        .collect::<Res<Vec<_>>>()?;
    let lambda = obj.matrices("Lambda", m, m)?;
    obj.check_len("Lambda", lambda.len(), n_regions, "one per region")?;
    Ok(Polynomial { q, p, d, lambda })
}

fn design_model(obj: &Obj<'_>, n_x: usize, m: usize) -> Res<DesignModel> {
    obj.known(&["K", "W", "spectral_radius_a_minus_kc", "thresholds"])?;
    let thresholds_obj = obj.obj("thresholds")?;
    thresholds_obj.known(&PerRule::<()>::RULES.map(ThresholdChoice::name))?;
    let thresholds = PerRule::try_from_fn(|rule| -> Res<ThresholdSet> {
        let set = thresholds_obj.obj(rule.name())?;
        set.known(&["mean_pct", "tau_pct"])?;
        let mean_pct = set.numbers("mean_pct")?;
        set.check_len("mean_pct", mean_pct.len(), m, "one per residual component")?;
        let tau_pct = set.numbers("tau_pct")?;
        set.check_len("tau_pct", tau_pct.len(), m, "one per residual component")?;
        if let Some(idx) = tau_pct.iter().position(|t| *t < 0.0) {
            return Err(key_err(
                &set.path(&format!("tau_pct[{idx}]")),
                "must be at least 0",
            ));
        }
        Ok(ThresholdSet { mean_pct, tau_pct })
    })?;
    Ok(DesignModel {
        k: obj.matrix("K", n_x, m)?,
        w: obj.matrix("W", m, m)?,
        spectral_radius_a_minus_kc: obj.number("spectral_radius_a_minus_kc")?,
        thresholds,
    })
}

fn detection(obj: &Obj<'_>) -> Res<DetectionSettings> {
    obj.known(&[
        "rule",
        "consecutive_samples",
        "transient_samples",
        "window_samples",
    ])?;
    let rule = obj.string("rule")?;
    if ThresholdChoice::from_name(&rule).is_none() {
        return Err(key_err(
            &obj.path("rule"),
            format!("must be `monte_carlo`, `paper` or `sigma`, got `{rule}`"),
        ));
    }
    let consecutive_samples = obj.count("consecutive_samples")?;
    if consecutive_samples == 0 {
        return Err(key_err(
            &obj.path("consecutive_samples"),
            "must be at least 1",
        ));
    }
    let window_samples = obj.count("window_samples")?;
    if window_samples == 0 {
        return Err(key_err(&obj.path("window_samples"), "must be at least 1"));
    }
    Ok(DetectionSettings {
        rule,
        consecutive_samples,
        transient_samples: obj.count("transient_samples")?,
        window_samples,
    })
}

fn calibration(obj: &Obj<'_>) -> Res<CalibrationInfo> {
    obj.known(&[
        "method",
        "assumptions",
        "records",
        "window_samples",
        "false_alarm_probability",
        "kappa",
        "sigma_k",
        "block_samples",
        "replicates",
        "seed",
        "held_out_samples",
    ])?;
    let method = obj.string("method")?;
    if !CALIBRATION_METHODS.contains(&method.as_str()) {
        return Err(key_err(
            &obj.path("method"),
            format!(
                "must be one of {}, got `{method}`",
                CALIBRATION_METHODS.map(|m| format!("`{m}`")).join(", ")
            ),
        ));
    }
    let p_fa = obj.number("false_alarm_probability")?;
    if !(p_fa > 0.0 && p_fa < 1.0) {
        return Err(key_err(
            &obj.path("false_alarm_probability"),
            format!("must lie in (0, 1), got {p_fa}"),
        ));
    }
    let opt_count = |key: &str| -> Res<Option<usize>> {
        match obj.get(key)? {
            Value::Null => Ok(None),
            _ => obj.count(key).map(Some),
        }
    };
    Ok(CalibrationInfo {
        method,
        assumptions: obj.string("assumptions")?,
        records: obj.count("records")?,
        window_samples: obj.count("window_samples")?,
        false_alarm_probability: p_fa,
        kappa: obj.number("kappa")?,
        sigma_k: obj.number("sigma_k")?,
        block_samples: opt_count("block_samples")?,
        replicates: opt_count("replicates")?,
        seed: match obj.get("seed")? {
            Value::Null => None,
            _ => Some(obj.uint("seed")?),
        },
        held_out_samples: opt_count("held_out_samples")?,
    })
}

fn data_source(obj: &Obj<'_>) -> Res<DataSource> {
    obj.known(&["file", "role", "rows", "interpolated_samples"])?;
    let role = obj.string("role")?;
    if !["identification", "held_out"].contains(&role.as_str()) {
        return Err(key_err(
            &obj.path("role"),
            format!("must be `identification` or `held_out`, got `{role}`"),
        ));
    }
    Ok(DataSource {
        file: obj.string("file")?,
        role,
        rows: obj.count("rows")?,
        interpolated_samples: obj.count("interpolated_samples")?,
    })
}

/// A JSON object being read, with its key path for messages.
struct Obj<'v> {
    path: String,
    map: &'v Map<String, Value>,
}

/// What a JSON value is, for messages.
fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// A finite number at `key`.
fn number_at(key: &str, value: &Value) -> Res<f64> {
    match value.as_f64() {
        Some(v) if v.is_finite() => Ok(v),
        _ => Err(key_err(
            key,
            format!("expected a finite number, got {}", kind(value)),
        )),
    }
}

/// A matrix of `rows x cols` finite numbers at `key` (`rows = None`: any number of rows).
fn matrix_at(key: &str, value: &Value, rows: Option<usize>, cols: usize) -> Res<Matrix> {
    let Value::Array(items) = value else {
        return Err(key_err(
            key,
            format!("expected a matrix (an array of rows), got {}", kind(value)),
        ));
    };
    if let Some(rows) = rows
        && items.len() != rows
    {
        return Err(key_err(
            key,
            format!("has {} rows, expected {rows}", items.len()),
        ));
    }
    items
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let row_key = format!("{key}[{i}]");
            let Value::Array(cells) = row else {
                return Err(key_err(
                    &row_key,
                    format!("expected a row (an array of numbers), got {}", kind(row)),
                ));
            };
            if cells.len() != cols {
                return Err(key_err(
                    &row_key,
                    format!("has {} columns, expected {cols}", cells.len()),
                ));
            }
            cells
                .iter()
                .enumerate()
                .map(|(j, cell)| number_at(&format!("{row_key}[{j}]"), cell))
                .collect()
        })
        .collect()
}

/// A list of `rows x cols` matrices at `key`.
fn matrices_of(key: &str, value: &Value, rows: usize, cols: usize) -> Res<Vec<Matrix>> {
    let Value::Array(items) = value else {
        return Err(key_err(
            key,
            format!("expected an array of matrices, got {}", kind(value)),
        ));
    };
    items
        .iter()
        .enumerate()
        .map(|(i, item)| matrix_at(&format!("{key}[{i}]"), item, Some(rows), cols))
        .collect()
}

impl<'v> Obj<'v> {
    fn new(path: &str, value: &'v Value) -> Res<Self> {
        match value {
            Value::Object(map) => Ok(Self {
                path: path.to_owned(),
                map,
            }),
            other => Err(key_err(
                if path.is_empty() { "" } else { path },
                format!("expected an object, got {}", kind(other)),
            )),
        }
    }

    /// The path of `key` in this object.
    fn path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_owned()
        } else {
            format!("{}.{key}", self.path)
        }
    }

    /// Refuses keys outside `keys` (the first in file order).
    fn known(&self, keys: &[&str]) -> Res<()> {
        match self.map.keys().find(|k| !keys.contains(&k.as_str())) {
            Some(unknown) => Err(key_err(
                &self.path(&crate::locate::shorten(unknown)),
                format!(
                    "unknown key; the keys here are {}",
                    keys.iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
            None => Ok(()),
        }
    }

    fn get(&self, key: &str) -> Res<&'v Value> {
        self.map
            .get(key)
            .ok_or_else(|| key_err(&self.path(key), "missing key"))
    }

    fn obj(&self, key: &str) -> Res<Obj<'v>> {
        Obj::new(&self.path(key), self.get(key)?)
    }

    fn array(&self, key: &str) -> Res<&'v [Value]> {
        match self.get(key)? {
            Value::Array(items) => Ok(items),
            other => Err(key_err(
                &self.path(key),
                format!("expected an array, got {}", kind(other)),
            )),
        }
    }

    fn string(&self, key: &str) -> Res<String> {
        match self.get(key)? {
            Value::String(text) => Ok(text.clone()),
            other => Err(key_err(
                &self.path(key),
                format!("expected a string, got {}", kind(other)),
            )),
        }
    }

    fn strings(&self, key: &str) -> Res<Vec<String>> {
        self.array(key)?
            .iter()
            .enumerate()
            .map(|(idx, item)| match item {
                Value::String(text) => Ok(text.clone()),
                other => Err(key_err(
                    &self.path(&format!("{key}[{idx}]")),
                    format!("expected a string, got {}", kind(other)),
                )),
            })
            .collect()
    }

    fn number(&self, key: &str) -> Res<f64> {
        number_at(&self.path(key), self.get(key)?)
    }

    fn numbers(&self, key: &str) -> Res<Vec<f64>> {
        self.array(key)?
            .iter()
            .enumerate()
            .map(|(idx, item)| number_at(&self.path(&format!("{key}[{idx}]")), item))
            .collect()
    }

    fn uint(&self, key: &str) -> Res<u64> {
        let value = self.get(key)?;
        value.as_u64().ok_or_else(|| {
            key_err(
                &self.path(key),
                format!("expected a non-negative integer, got {}", kind(value)),
            )
        })
    }

    fn count(&self, key: &str) -> Res<usize> {
        let value = self.uint(key)?;
        usize::try_from(value)
            .map_err(|_| key_err(&self.path(key), format!("{value} is too large")))
    }

    fn matrix(&self, key: &str, rows: usize, cols: usize) -> Res<Matrix> {
        matrix_at(&self.path(key), self.get(key)?, Some(rows), cols)
    }

    fn matrix_rows(&self, key: &str, cols: usize) -> Res<Matrix> {
        matrix_at(&self.path(key), self.get(key)?, None, cols)
    }

    fn opt_matrix(&self, key: &str, rows: usize, cols: usize) -> Res<Option<Matrix>> {
        match self.get(key)? {
            Value::Null => Ok(None),
            value => matrix_at(&self.path(key), value, Some(rows), cols).map(Some),
        }
    }

    fn matrices(&self, key: &str, rows: usize, cols: usize) -> Res<Vec<Matrix>> {
        matrices_of(&self.path(key), self.get(key)?, rows, cols)
    }

    fn check_len(&self, key: &str, len: usize, expected: usize, what: &str) -> Res<()> {
        if len == expected {
            Ok(())
        } else {
            Err(key_err(
                &self.path(key),
                format!("has {len} entries, expected {expected} ({what})"),
            ))
        }
    }
}
