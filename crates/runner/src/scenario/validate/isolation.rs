//! `[isolation]`, `[isolation.glr]` and `[isolation.signature]`: the fault isolation study of
//! issue 14. Besides the ranges of its own keys it joins four sections, so that a file `gtfdd
//! check` accepts does not fail in the isolation stage: the sizes are multiples of the Table-2
//! MDF (`[mdf]` is required), the window and the onset lags fit in the test horizon
//! (`[records.test]`), the calibration seeds exist (`[records.calibration]`) and resolve the
//! `glr` margin quantile and the firing thresholds of the `signature` scheme under the scenario's
//! threshold rule (`[thresholds]`).

use super::super::error::{Doc, Res};
use super::super::types::{
    CalibrationConfig, GlrSettings, IsolationConfig, IsolationScheme, MdfSearch, SAMPLE_SECS,
    SignatureSettings, TestConfig, ThresholdChoice, ThresholdConfig, samples_in,
};
use crate::locate::KeyPath;
use crate::spec::{IsolationGlrToml, IsolationSignatureToml, IsolationToml};

/// Most size multiples.
const MAX_SIZE_MULTIPLES: usize = 10;
/// Largest size multiple.
const MAX_SIZE_MULTIPLE: f64 = 100.0;
/// Default onset lags `D`, s (fdd's `EstimatorConfig::standard`: 20 samples).
const DEFAULT_ONSET_LAG_SECS: f64 = 2.0;
/// Components of the signature scheme's bank: 6 design residuals and one parity residual per
/// plant input.
pub(crate) const BANK_COMPONENTS: usize = turbine::N_OUTPUTS + turbine::N_INPUTS;

/// The sections `[isolation]` depends on.
pub(super) struct Context<'a> {
    /// `[records.test]`.
    pub(super) test: &'a TestConfig,
    /// `[records.calibration]`.
    pub(super) calibration: &'a CalibrationConfig,
    /// `[thresholds]`.
    pub(super) thresholds: &'a ThresholdConfig,
    /// `[mdf]`.
    pub(super) mdf: Option<&'a MdfSearch>,
}

/// `[isolation]`.
pub(super) fn isolation(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: IsolationToml,
    ctx: &Context<'_>,
) -> Res<IsolationConfig> {
    if ctx.mdf.is_none() {
        return Err(doc.err(
            key,
            "the isolation sizes are multiples of the Table-2 minimal detectable faults: add an [mdf] section",
        ));
    }
    let schemes = schemes(doc, &key.key("schemes"), toml.schemes.as_deref())?;
    let size_multiples = size_multiples(doc, &key.key("size_multiples"), toml.size_multiples)?;
    let horizon_secs = ctx.test.horizon_secs;
    let lag_key = key.key("max_onset_lag_secs");
    let max_onset_lag_secs = doc.range(
        &lag_key,
        toml.max_onset_lag_secs
            .unwrap_or(DEFAULT_ONSET_LAG_SECS.min(horizon_secs / 2.0)),
        0.0,
        horizon_secs,
    )?;
    let lag_samples = samples_in(max_onset_lag_secs);
    let window_key = key.key("window_secs");
    let default_window =
        (ctx.test.horizon_samples().saturating_sub(lag_samples)) as f64 * SAMPLE_SECS;
    let window_secs = doc.span_secs(
        &window_key,
        toml.window_secs.unwrap_or(default_window),
        horizon_secs,
    )?;
    let window_samples = samples_in(window_secs);
    if window_samples + lag_samples > ctx.test.horizon_samples() {
        return Err(doc.err(
            &window_key,
            format!(
                "the window ({window_samples} samples) and the onset lags ({lag_samples} samples) must fit in \
                 the test horizon of {} samples (records.test.horizon_secs): the fault responses and the \
                 fault-free calibration windows start at the onset",
                ctx.test.horizon_samples()
            ),
        ));
    }
    let seeds_key = key.key("calibration_seeds");
    let available = ctx.calibration.seeds as u64;
    let calibration_seeds = doc.count(
        &seeds_key,
        toml.calibration_seeds.unwrap_or(available),
        1,
        available,
        "seeds (records.calibration.seeds)",
    )?;
    let glr = glr(
        doc,
        &key.key("glr"),
        toml.glr.unwrap_or_default(),
        window_samples,
    )?;
    let signature = signature(
        doc,
        &key.key("signature"),
        toml.signature.unwrap_or_default(),
        window_secs,
    )?;
    let config = IsolationConfig {
        schemes,
        size_multiples,
        window_secs,
        max_onset_lag_secs,
        calibration_seeds,
        confidence: confidence(doc, &key.key("confidence"), toml.confidence)?,
        reference_pct: doc.above(
            &key.key("reference_pct"),
            toml.reference_pct.unwrap_or(1.0),
            0.0,
            100.0,
        )?,
        glr,
        signature,
    };
    calibration_records(doc, &seeds_key, &config, ctx)?;
    Ok(config)
}

/// `schemes`: at least one, each once, in report order.
fn schemes(doc: &Doc<'_>, key: &KeyPath, names: Option<&[String]>) -> Res<Vec<IsolationScheme>> {
    let Some(names) = names else {
        return Ok(IsolationScheme::ALL.iter().map(|(s, _)| *s).collect());
    };
    doc.list_length(
        key,
        names.len(),
        IsolationScheme::ALL.len(),
        ("one scheme", "schemes"),
    )?;
    let mut schemes = Vec::with_capacity(names.len());
    for (idx, name) in names.iter().enumerate() {
        let scheme = doc.choice(
            &key.index(idx),
            Some(name),
            IsolationScheme::Glr,
            &IsolationScheme::ALL.map(|(s, n)| (n, s)),
        )?;
        if schemes.contains(&scheme) {
            return Err(doc.err(&key.index(idx), format!("`{name}` is listed twice")));
        }
        schemes.push(scheme);
    }
    schemes.sort();
    Ok(schemes)
}

/// `size_multiples`: 1 to [`MAX_SIZE_MULTIPLES`] distinct values in `(0, 100]`.
fn size_multiples(doc: &Doc<'_>, key: &KeyPath, values: Option<Vec<f64>>) -> Res<Vec<f64>> {
    let Some(values) = values else {
        return Ok(vec![1.0, 2.0, 4.0]);
    };
    doc.list_length(
        key,
        values.len(),
        MAX_SIZE_MULTIPLES,
        ("one multiple", "multiples"),
    )?;
    let mut checked: Vec<f64> = Vec::with_capacity(values.len());
    for (idx, &value) in values.iter().enumerate() {
        let value = doc.above(&key.index(idx), value, 0.0, MAX_SIZE_MULTIPLE)?;
        if checked.contains(&value) {
            return Err(doc.err(&key.index(idx), format!("multiple {value} is listed twice")));
        }
        checked.push(value);
    }
    Ok(checked)
}

/// The confidence level of the size intervals, `0 < c < 1` (default 0.95; also COLUMNS.toml's).
pub(crate) fn confidence(doc: &Doc<'_>, key: &KeyPath, value: Option<f64>) -> Res<f64> {
    doc.between_open(key, value.unwrap_or(0.95), 0.0, 1.0)
}

/// `[isolation.glr]` (also COLUMNS.toml's).
pub(crate) fn glr(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: IsolationGlrToml,
    window_samples: usize,
) -> Res<GlrSettings> {
    Ok(GlrSettings {
        margin_alpha: doc.above(
            &key.key("margin_alpha"),
            toml.margin_alpha.unwrap_or(0.05),
            0.0,
            0.5,
        )?,
        margin_kappa: doc.range(
            &key.key("margin_kappa"),
            toml.margin_kappa.unwrap_or(0.0),
            0.0,
            10.0,
        )?,
        min_samples: doc.count(
            &key.key("min_samples"),
            toml.min_samples.unwrap_or(1),
            1,
            window_samples as u64,
            "samples (the isolation window)",
        )?,
    })
}

/// `[isolation.signature]`.
fn signature(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: IsolationSignatureToml,
    window_secs: f64,
) -> Res<SignatureSettings> {
    let zero_fraction = doc.range(
        &key.key("zero_fraction"),
        toml.zero_fraction.unwrap_or(0.05),
        0.0,
        0.99,
    )?;
    let strong_key = key.key("strong_fraction");
    let strong_fraction = doc.above(&strong_key, toml.strong_fraction.unwrap_or(0.1), 0.0, 1.0)?;
    if strong_fraction <= zero_fraction {
        return Err(doc.err(
            &strong_key,
            format!("must exceed zero_fraction = {zero_fraction}, got {strong_fraction}"),
        ));
    }
    Ok(SignatureSettings {
        settle_secs: doc.range(
            &key.key("settle_secs"),
            toml.settle_secs.unwrap_or(2.0),
            0.0,
            window_secs,
        )?,
        persistence: doc.count(
            &key.key("persistence"),
            toml.persistence.unwrap_or(1),
            1,
            10_000,
            "samples",
        )?,
        zero_fraction,
        strong_fraction,
    })
}

/// The isolation calibration seeds resolve the `glr` margin quantile (`α C >= 1/2` per test
/// load, `fdd::isolate::GlrCalibration::margin`) and the firing thresholds of the `signature`
/// bank under the scenario's rule (the Monte Carlo quantile over the [`BANK_COMPONENTS`] bank
/// outputs, pooled over the test loads, `fdd::evaluate::minimum_records`).
fn calibration_records(
    doc: &Doc<'_>,
    key: &KeyPath,
    config: &IsolationConfig,
    ctx: &Context<'_>,
) -> Res<()> {
    let seeds = config.calibration_seeds;
    if config.schemes.contains(&IsolationScheme::Glr) {
        let alpha = config.glr.margin_alpha;
        let needed = (0.5 / alpha).ceil() as usize;
        if (seeds as f64) * alpha < 0.5 {
            return Err(doc.err(
                key,
                format!(
                    "the glr margin is the 1 - alpha quantile of one fault-free window per seed and load \
                     (isolation.glr.margin_alpha = {alpha}): it needs at least {needed} seeds, got {seeds}"
                ),
            ));
        }
    }
    if config.schemes.contains(&IsolationScheme::Signature)
        && ctx.thresholds.rule == ThresholdChoice::MonteCarlo
    {
        let p_fa = ctx.thresholds.false_alarm_probability;
        let needed = fdd::evaluate::minimum_records(p_fa, BANK_COMPONENTS)
            .map_err(|err| doc.err(key, err.to_string()))?;
        let records = seeds * ctx.test.loads_pct.len();
        if records < needed {
            return Err(doc.err(
                key,
                format!(
                    "the signature firing thresholds are the Monte Carlo quantile at level 1 - P_fa/m over the \
                     {BANK_COMPONENTS} bank outputs (P_fa = {p_fa}): they need at least {needed} calibration \
                     records over the test loads, got {seeds} seeds x {} loads = {records}",
                    ctx.test.loads_pct.len()
                ),
            ));
        }
    }
    Ok(())
}
