//! COLUMNS.toml: which CSV columns are the `r` inputs and `m` outputs (with their units), the
//! sample time and optional time column, the interpolation policy, and the settings of
//! `gtfdd identify` (the scenario's `[clustering]`, `[identification]`, `[observers]` and
//! `[thresholds]` tables, validated by the scenario's own rules, plus `[calibration]` and
//! `[isolation]`, whose `[isolation.glr]` is the scenario's too). A record
//! written by `gtfdd simulate --csv` needs no mapping: [`ColumnMap::simulate_record`] is its header.
//!
//! Errors name the file, line, column and key, as for scenarios.

use std::path::Path;

use toml::Spanned;
use toml::de::DeValue;

use super::spec::{
    COLUMNS_SCHEMA_VERSION, CalibrationToml, ChannelToml, ColumnsToml, IsolationToml,
};
use crate::locate::KeyPath;
use crate::pipeline::model::ModelSettings;
use crate::results::ModelFile;
use crate::scenario::limits::MAX_FILE_BYTES;
use crate::scenario::{
    Doc, GlrSettings, ScenarioError, ThresholdConfig, quoted, toml_error, validate_detection,
    validate_isolation, validate_model,
};

/// Most input or output channels of a mapping.
pub const MAX_CHANNELS: usize = 100;

/// The time column of a `gtfdd simulate` record.
pub const SIMULATE_TIME_COLUMN: &str = "time_secs";

/// Default master seed of the clustering restarts and the bootstrap.
pub const DEFAULT_SEED: u64 = 1;

/// One channel: the CSV column it is read from, its name in the model, its unit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelColumn {
    /// Header text of the column.
    pub column: String,
    /// Channel name.
    pub name: String,
    /// Unit of the values.
    pub unit: String,
}

/// How the columns of a CSV file make an `r`-input, `m`-output data set.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnMap {
    /// The column of the time stamps (s), if any.
    pub time: Option<String>,
    /// Sample time, s.
    pub sample_secs: f64,
    /// The inputs, `r >= 1`.
    pub inputs: Vec<ChannelColumn>,
    /// The outputs, `m >= 1`.
    pub outputs: Vec<ChannelColumn>,
    /// Longest gap filled by linear interpolation, samples (0: none).
    pub max_gap_samples: usize,
}

impl ColumnMap {
    /// The header of a `gtfdd simulate --csv` record: `time_secs`, the measured inputs
    /// `<name>_meas` and the measured outputs `<name>_meas`, in the turbine's units, at 0.1 s.
    #[must_use]
    pub fn simulate_record() -> Self {
        let channels = |names: &[&str], units: &[&str]| {
            names
                .iter()
                .zip(units)
                .map(|(name, unit)| ChannelColumn {
                    column: format!("{name}_meas"),
                    name: (*name).to_owned(),
                    unit: (*unit).to_owned(),
                })
                .collect()
        };
        Self {
            time: Some(SIMULATE_TIME_COLUMN.to_owned()),
            sample_secs: turbine::SAMPLE_TIME_SECS,
            inputs: channels(&turbine::INPUT_NAMES, &turbine::INPUT_UNITS),
            outputs: channels(&turbine::OUTPUT_NAMES, &turbine::OUTPUT_UNITS),
            max_gap_samples: 0,
        }
    }

    /// The mapping a model was identified with (its `columns`, channel names and units).
    #[must_use]
    pub fn of_model(model: &ModelFile) -> Self {
        let channels = |columns: &[String], names: &[String], units: &[String]| {
            columns
                .iter()
                .zip(names)
                .zip(units)
                .map(|((column, name), unit)| ChannelColumn {
                    column: column.clone(),
                    name: name.clone(),
                    unit: unit.clone(),
                })
                .collect()
        };
        Self {
            time: model.columns.time.clone(),
            sample_secs: model.sample_secs,
            inputs: channels(&model.columns.inputs, &model.inputs, &model.input_units),
            outputs: channels(&model.columns.outputs, &model.outputs, &model.output_units),
            max_gap_samples: 0,
        }
    }

    /// Number of inputs `r`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.inputs.len()
    }

    /// Number of outputs `m`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The `fdd` channels of the inputs.
    #[must_use]
    pub fn input_channels(&self) -> Vec<fdd::Channel> {
        self.inputs
            .iter()
            .map(|c| fdd::Channel::new(&c.name, &c.unit))
            .collect()
    }

    /// The `fdd` channels of the outputs.
    #[must_use]
    pub fn output_channels(&self) -> Vec<fdd::Channel> {
        self.outputs
            .iter()
            .map(|c| fdd::Channel::new(&c.name, &c.unit))
            .collect()
    }
}

/// How thresholds are calibrated from measured data (no simulator, so no Monte Carlo).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CalibrationMethod {
    /// Disjoint windows of the held-out fault-free data, one calibration record each.
    HeldOut,
    /// Windows assembled from blocks of the held-out residuals drawn at random (moving-block
    /// bootstrap).
    BlockBootstrap,
}

impl CalibrationMethod {
    /// Name in files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            CalibrationMethod::HeldOut => "held_out",
            CalibrationMethod::BlockBootstrap => "block_bootstrap",
        }
    }
}

/// `[calibration]` resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DataCalibration {
    /// The method.
    pub method: CalibrationMethod,
    /// Fraction of each `--data` record held out when no `--holdout` file is given.
    pub holdout_fraction: f64,
    /// Inspected window of one calibration record, samples.
    pub window_samples: usize,
    /// Bootstrap block length, samples (`None`: automatic).
    pub block_samples: Option<usize>,
    /// Bootstrap replicates.
    pub replicates: usize,
}

/// Everything COLUMNS.toml says.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnsConfig {
    /// The mapping (the `gtfdd simulate` header when the file has no `[[inputs]]`).
    pub map: ColumnMap,
    /// Clustering, identification and observer settings.
    pub model: ModelSettings,
    /// Threshold rule and settings.
    pub thresholds: ThresholdConfig,
    /// Calibration from the data.
    pub calibration: DataCalibration,
    /// The isolator's settings (`None`: `[isolation] enabled = false`).
    pub isolation: Option<DataIsolation>,
    /// Master seed.
    pub seed: u64,
}

/// `[isolation]` resolved: the `glr` scheme's settings, in samples.
#[derive(Debug, Clone, PartialEq)]
pub struct DataIsolation {
    /// Isolation window `L` from the alarm, samples.
    pub window_samples: usize,
    /// Largest onset lag `D` before the alarm, samples.
    pub max_onset_lag_samples: usize,
    /// Confidence level of the size intervals, `0 < c < 1`.
    pub confidence: f64,
    /// The margin rule and `n_min` (`[isolation.glr]`, as in scenarios).
    pub glr: GlrSettings,
    /// The COLUMNS.toml whose `[isolation]` table asks for the isolator: then held-out data too
    /// short for it are an error naming that file; without the table (`None`), `gtfdd identify`
    /// writes the model without isolation and says why.
    pub required_by: Option<String>,
}

impl ColumnsConfig {
    /// The settings without a COLUMNS.toml: the `gtfdd simulate` header and every default.
    ///
    /// # Errors
    /// Never in practice (the defaults are valid); a failure is a bug reported as an error.
    pub fn defaults() -> Result<Self, ScenarioError> {
        parse("(defaults)", "schema_version = 1\n")
    }
}

/// Reads and validates a COLUMNS.toml (at most [`MAX_FILE_BYTES`], checked before reading).
///
/// # Errors
/// [`ScenarioError::Io`] if it cannot be read, [`ScenarioError::Invalid`] with file, line, column
/// and key otherwise.
pub fn load(path: &Path) -> Result<ColumnsConfig, ScenarioError> {
    let shown = path.display().to_string();
    let bytes = super::csv::read_bounded(path, MAX_FILE_BYTES as u64).map_err(|err| match err {
        super::csv::Bounded::Io(source) => ScenarioError::Io {
            path: shown.clone(),
            source,
        },
        super::csv::Bounded::TooLarge(len) => ScenarioError::Invalid {
            path: shown.clone(),
            line: 1,
            column: 1,
            key: KeyPath::root().to_string(),
            message: format!(
                "the file has {len} bytes, more than the limit of {MAX_FILE_BYTES} bytes"
            ),
        },
    })?;
    let text = String::from_utf8(bytes).map_err(|err| ScenarioError::Invalid {
        path: shown.clone(),
        line: 1,
        column: 1,
        key: KeyPath::root().to_string(),
        message: format!(
            "the file is not valid UTF-8 (byte {})",
            err.utf8_error().valid_up_to()
        ),
    })?;
    parse(&shown, &text)
}

/// Validates COLUMNS.toml text; `path` is only used in messages.
///
/// # Errors
/// [`ScenarioError::Invalid`] naming the file, line, column and key of the first problem.
pub fn parse(path: &str, source: &str) -> Result<ColumnsConfig, ScenarioError> {
    let doc = Doc::new(path, source);
    check_shapes(&doc)?;
    let toml: ColumnsToml = toml::from_str(source).map_err(|err| toml_error(&doc, &err))?;
    let root = KeyPath::root();
    if toml.schema_version != COLUMNS_SCHEMA_VERSION {
        return Err(doc.err(
            &root.key("schema_version"),
            format!(
                "schema_version {} is not supported (this build reads {COLUMNS_SCHEMA_VERSION})",
                toml.schema_version
            ),
        ));
    }
    let max_gap_samples = doc.count(
        &root.key("max_gap_samples"),
        toml.max_gap_samples.unwrap_or(0),
        0,
        10_000,
        "samples",
    )?;
    let map = mapping(&doc, &toml, max_gap_samples)?;
    let seed = toml.seed.unwrap_or(DEFAULT_SEED);
    let clustering = validate_model::clustering(&doc, &root.key("clustering"), toml.clustering)?;
    let identification = validate_model::identification(
        &doc,
        &root.key("identification"),
        toml.identification,
        None,
        map.n_inputs(),
    )?;
    let observers = validate_model::observers(
        &doc,
        &root.key("observers"),
        toml.observers,
        &identification,
        map.n_outputs(),
    )?;
    let thresholds =
        validate_detection::thresholds(&doc, &root.key("thresholds"), toml.thresholds)?;
    let calibration = calibration(
        &doc,
        &root.key("calibration"),
        toml.calibration.unwrap_or_default(),
        &map,
        &thresholds,
    )?;
    let isolation = isolation(
        &doc,
        &root.key("isolation"),
        toml.isolation.unwrap_or_default(),
        &map,
        &calibration,
    )?;
    Ok(ColumnsConfig {
        model: ModelSettings::new(seed, clustering, identification, observers),
        map,
        thresholds,
        calibration,
        isolation,
        seed,
    })
}

/// Tables must be tables and channels arrays of tables (serde would read a struct from an array
/// by position).
fn check_shapes(doc: &Doc<'_>) -> Result<(), ScenarioError> {
    let root = KeyPath::root();
    for key in [
        "clustering",
        "identification",
        "observers",
        "thresholds",
        "calibration",
        "isolation",
    ] {
        if let Some(DeValue::Array(_)) = doc.locator.value(&root.key(key)).map(Spanned::get_ref) {
            return Err(doc.err(
                &root.key(key),
                format!("invalid type: array, expected a table: write `[{key}]`"),
            ));
        }
    }
    let glr = root.key("isolation").key("glr");
    if let Some(DeValue::Array(_)) = doc.locator.value(&glr).map(Spanned::get_ref) {
        return Err(doc.err(
            &glr,
            "invalid type: array, expected a table: write `[isolation.glr]`",
        ));
    }
    for key in ["inputs", "outputs"] {
        match doc.locator.value(&root.key(key)).map(Spanned::get_ref) {
            Some(DeValue::Table(_)) => {
                return Err(doc.err(
                    &root.key(key),
                    format!("`{key}` must be an array of tables: write `[[{key}]]`"),
                ));
            }
            Some(DeValue::Array(items)) => {
                for (idx, item) in items.iter().enumerate() {
                    if !matches!(item.get_ref(), DeValue::Table(_)) {
                        return Err(doc.err(
                            &root.key(key).index(idx),
                            format!(
                                "invalid type: expected a table with `column` and `unit`: write `[[{key}]]`"
                            ),
                        ));
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// The mapping, or the `gtfdd simulate` header when the file has no channels.
fn mapping(
    doc: &Doc<'_>,
    toml: &ColumnsToml,
    max_gap_samples: usize,
) -> Result<ColumnMap, ScenarioError> {
    let root = KeyPath::root();
    if toml.inputs.is_empty() && toml.outputs.is_empty() {
        for (key, given) in [
            ("sample_secs", toml.sample_secs.is_some()),
            ("time_column", toml.time_column.is_some()),
        ] {
            if given {
                return Err(doc.err(
                    &root.key(key),
                    "applies only with a mapping ([[inputs]] and [[outputs]]); without one the data \
                     must be a `gtfdd simulate` record (time_secs at 0.1 s)",
                ));
            }
        }
        let mut map = ColumnMap::simulate_record();
        map.max_gap_samples = max_gap_samples;
        return Ok(map);
    }
    for (key, list) in [("inputs", &toml.inputs), ("outputs", &toml.outputs)] {
        if list.is_empty() {
            return Err(doc.err(
                &root.key(key),
                format!(
                    "the mapping needs at least one {} channel: add a [[{key}]] table",
                    &key[..key.len() - 1]
                ),
            ));
        }
        if list.len() > MAX_CHANNELS {
            return Err(doc.err(
                &root.key(key),
                format!("{} channels exceed the limit of {MAX_CHANNELS}", list.len()),
            ));
        }
    }
    let sample_key = root.key("sample_secs");
    let Some(sample_secs) = toml.sample_secs else {
        return Err(doc.err(
            &sample_key,
            "missing key `sample_secs`: a mapping needs the sample time in seconds",
        ));
    };
    let sample_secs = doc.above(&sample_key, sample_secs, 0.0, 86_400.0)?;
    let time = toml
        .time_column
        .as_deref()
        .map(|column| {
            text(doc, &root.key("time_column"), column, "a column name")?;
            Ok(column.to_owned())
        })
        .transpose()?;
    let mut seen_columns: Vec<(String, KeyPath)> = time
        .iter()
        .map(|c| (c.clone(), root.key("time_column")))
        .collect();
    let mut seen_names: Vec<String> = Vec::new();
    let mut channels = |key: &str,
                        list: &[ChannelToml]|
     -> Result<Vec<ChannelColumn>, ScenarioError> {
        list.iter()
            .enumerate()
            .map(|(idx, entry)| {
                let at = root.key(key).index(idx);
                text(doc, &at.key("column"), &entry.column, "a column name")?;
                if let Some((_, first)) = seen_columns.iter().find(|(c, _)| *c == entry.column) {
                    return Err(doc.err(
                        &at.key("column"),
                        format!(
                            "column {} is already mapped at {first}",
                            quoted(&entry.column)
                        ),
                    ));
                }
                seen_columns.push((entry.column.clone(), at.key("column")));
                let name = entry.name.clone().unwrap_or_else(|| entry.column.clone());
                text(doc, &at.key("name"), &name, "a channel name")?;
                if seen_names.contains(&name) {
                    return Err(doc.err(
                        &at.key("name"),
                        format!("channel name {} is used twice", quoted(&name)),
                    ));
                }
                seen_names.push(name.clone());
                text(doc, &at.key("unit"), &entry.unit, "a unit")?;
                Ok(ChannelColumn {
                    column: entry.column.clone(),
                    name,
                    unit: entry.unit.clone(),
                })
            })
            .collect()
    };
    let inputs = channels("inputs", &toml.inputs)?;
    let outputs = channels("outputs", &toml.outputs)?;
    Ok(ColumnMap {
        time,
        sample_secs,
        inputs,
        outputs,
        max_gap_samples,
    })
}

/// A column name, channel name or unit: 1-64 characters, no control characters.
fn text(doc: &Doc<'_>, key: &KeyPath, value: &str, what: &str) -> Result<(), ScenarioError> {
    let n_chars = value.chars().count();
    if value.trim().is_empty() || n_chars > 64 || value.chars().any(char::is_control) {
        return Err(doc.err(
            key,
            format!(
                "{} is not {what}: 1-64 characters, not blank, no control characters",
                quoted(value)
            ),
        ));
    }
    Ok(())
}

/// `[calibration]`: the method, the held-out fraction, the window and the bootstrap settings.
fn calibration(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: CalibrationToml,
    map: &ColumnMap,
    thresholds: &ThresholdConfig,
) -> Result<DataCalibration, ScenarioError> {
    let method = doc.choice(
        &key.key("method"),
        toml.method.as_deref(),
        CalibrationMethod::HeldOut,
        &[
            ("held_out", CalibrationMethod::HeldOut),
            ("block_bootstrap", CalibrationMethod::BlockBootstrap),
        ],
    )?;
    let holdout_fraction = doc.above(
        &key.key("holdout_fraction"),
        toml.holdout_fraction.unwrap_or(0.3),
        0.0,
        0.9,
    )?;
    let samples_of = |secs: f64| (secs / map.sample_secs).round().max(1.0) as usize;
    let window_secs = doc.above(
        &key.key("window_secs"),
        toml.window_secs.unwrap_or(120.0),
        0.0,
        1.0e6,
    )?;
    let block_samples = toml
        .block_secs
        .map(|secs| {
            doc.above(&key.key("block_secs"), secs, 0.0, 1.0e6)
                .map(samples_of)
        })
        .transpose()?;
    let minimum =
        fdd::evaluate::minimum_records(thresholds.false_alarm_probability, map.n_outputs())
            .map_err(|err| doc.err(&KeyPath::root().key("thresholds"), err.to_string()))?;
    let replicates_key = key.key("replicates");
    let replicates = doc.count(
        &replicates_key,
        toml.replicates.unwrap_or(1_000),
        1,
        crate::scenario::limits::MAX_SEEDS,
        "replicates",
    )?;
    if method == CalibrationMethod::BlockBootstrap && replicates < minimum {
        return Err(doc.err(
            &replicates_key,
            format!(
                "the quantile at 1 - P_fa/m = 1 - {}/{} needs at least {minimum} replicates, got {replicates}",
                thresholds.false_alarm_probability,
                map.n_outputs()
            ),
        ));
    }
    Ok(DataCalibration {
        method,
        holdout_fraction,
        window_samples: samples_of(window_secs),
        block_samples,
        replicates,
    })
}

/// Default onset lags `D` of the isolator, samples (fdd's `EstimatorConfig::standard`).
const DEFAULT_ONSET_LAG_SAMPLES: usize = 20;

/// Default longest isolation window `L`, samples (fdd's `EstimatorConfig::standard`).
const DEFAULT_ISOLATION_WINDOW_SAMPLES: usize = 600;

/// `[isolation]`: by default `D = min(20, W / 4)` samples and `L = min(600, W - D)` samples for
/// the calibration window `W`, so that every calibration window holds one isolation window.
fn isolation(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: IsolationToml,
    map: &ColumnMap,
    calibration: &DataCalibration,
) -> Result<Option<DataIsolation>, ScenarioError> {
    if toml.enabled == Some(false) {
        return Ok(None);
    }
    let required_by = doc.locator.value(key).map(|_| doc.path.to_owned());
    let step = map.sample_secs;
    let samples_of = |secs: f64| (secs / step).round() as usize;
    let w = calibration.window_samples;
    let lag_default = DEFAULT_ONSET_LAG_SAMPLES.min(w / 4);
    let max_onset_lag_samples = samples_of(doc.range(
        &key.key("max_onset_lag_secs"),
        toml.max_onset_lag_secs.unwrap_or(lag_default as f64 * step),
        0.0,
        1.0e6,
    )?);
    let window_default =
        DEFAULT_ISOLATION_WINDOW_SAMPLES.min(w.saturating_sub(max_onset_lag_samples));
    let window_samples = samples_of(
        doc.above(
            &key.key("window_secs"),
            toml.window_secs
                .unwrap_or(window_default.max(1) as f64 * step),
            0.0,
            1.0e6,
        )?,
    )
    .max(1);
    Ok(Some(DataIsolation {
        window_samples,
        max_onset_lag_samples,
        confidence: validate_isolation::confidence(doc, &key.key("confidence"), toml.confidence)?,
        glr: validate_isolation::glr(
            doc,
            &key.key("glr"),
            toml.glr.unwrap_or_default(),
            window_samples,
        )?,
        required_by,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_a_mapping_the_simulate_header_and_the_scenario_defaults_apply() {
        let config = ColumnsConfig::defaults().unwrap();
        assert_eq!(config.map, ColumnMap::simulate_record());
        assert_eq!(config.map.n_inputs(), 2);
        assert_eq!(config.map.outputs[5].column, "p_e_meas");
        assert_eq!(config.model.identification.order, 2);
        assert_eq!(config.model.clustering.regions, 3);
        assert_eq!(config.calibration.method, CalibrationMethod::HeldOut);
        assert_eq!(config.calibration.window_samples, 1200);
        assert_eq!(config.seed, DEFAULT_SEED);
    }

    #[test]
    fn a_mapping_of_one_input_and_two_outputs() {
        let text = "schema_version = 1\nsample_secs = 0.5\ntime_column = \"t\"\nmax_gap_samples = 2\n\
                    [[inputs]]\ncolumn = \"valve\"\nunit = \"%\"\n\
                    [[outputs]]\ncolumn = \"T1\"\nname = \"temp\"\nunit = \"K\"\n\
                    [[outputs]]\ncolumn = \"P1\"\nunit = \"Pa\"\n\
                    [observers]\nclassical_poles = [0.5, 0.6, 0.7, 0.8]\n\
                    [calibration]\nmethod = \"block_bootstrap\"\nwindow_secs = 50.0\nblock_secs = 10.0\n";
        let config = parse("c.toml", text).unwrap();
        assert_eq!(config.map.time.as_deref(), Some("t"));
        assert_eq!(config.map.n_inputs(), 1);
        assert_eq!(config.map.outputs[0].name, "temp");
        assert_eq!(config.map.outputs[1].name, "P1");
        assert_eq!(config.map.max_gap_samples, 2);
        assert_eq!(config.calibration.window_samples, 100);
        assert_eq!(config.calibration.block_samples, Some(20));
        // The poles are counted against order x m = 2 x 2, not the turbine's 2 x 6.
        let err = parse(
            "c.toml",
            &text.replace("[0.5, 0.6, 0.7, 0.8]", "[0.5, 0.6]"),
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("observers.classical_poles"), "{err}");
        assert!(err.contains("2 x 2 = 4 poles"), "{err}");
    }
}
