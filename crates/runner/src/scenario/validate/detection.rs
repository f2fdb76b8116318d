//! `[thresholds]`, `[mdf]` and `[regimes]`: the threshold rule, the minimal detectable fault
//! search (whose settings fdd checks once more in [`super::cross`]) and the noise scales of the
//! regime study.

use super::super::error::{Doc, Res};
use super::super::limits;
use super::super::types::{MdfSearch, Regimes, ThresholdChoice, ThresholdConfig};
use crate::locate::KeyPath;
use crate::signal::Signal;
use crate::spec::{MdfToml, RegimesToml, ThresholdsToml};

/// `[thresholds]` (also COLUMNS.toml's, for `gtfdd identify`).
pub(crate) fn thresholds(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<ThresholdsToml>,
) -> Res<ThresholdConfig> {
    let toml = toml.unwrap_or_default();
    Ok(ThresholdConfig {
        rule: doc.choice(
            &key.key("rule"),
            toml.rule.as_deref(),
            ThresholdChoice::MonteCarlo,
            &[
                ("monte_carlo", ThresholdChoice::MonteCarlo),
                ("paper", ThresholdChoice::Paper),
                ("sigma", ThresholdChoice::Sigma),
            ],
        )?,
        kappa: doc.range(&key.key("kappa"), toml.kappa.unwrap_or(0.1), 0.0, 10.0)?,
        false_alarm_probability: doc.between_open(
            &key.key("false_alarm_probability"),
            toml.false_alarm_probability.unwrap_or(0.01),
            0.0,
            0.5,
        )?,
        consecutive_samples: doc.count(
            &key.key("consecutive_samples"),
            toml.consecutive_samples.unwrap_or(1),
            1,
            10_000,
            "samples",
        )?,
        sigma_k: doc.above(&key.key("sigma_k"), toml.sigma_k.unwrap_or(4.0), 0.0, 100.0)?,
    })
}

/// `[mdf]`.
pub(super) fn mdf(doc: &Doc<'_>, key: &KeyPath, toml: MdfToml) -> Res<MdfSearch> {
    let signals = match toml.signals {
        None => Signal::ALL.to_vec(),
        Some(names) => mdf_signals(doc, &key.key("signals"), &names)?,
    };
    let min_pct = doc.above(
        &key.key("min_pct"),
        toml.min_pct.unwrap_or(0.001),
        0.0,
        1.0e4,
    )?;
    let max_pct = doc.above(
        &key.key("max_pct"),
        toml.max_pct.unwrap_or(100.0),
        0.0,
        1.0e4,
    )?;
    if max_pct <= min_pct {
        return Err(doc.err(
            &key.key("max_pct"),
            format!("must exceed min_pct = {min_pct}, got {max_pct}"),
        ));
    }
    Ok(MdfSearch {
        signals,
        min_pct,
        max_pct,
        scan_points: doc.count(
            &key.key("scan_points"),
            toml.scan_points.unwrap_or(26),
            2,
            limits::MAX_SCAN_POINTS,
            "scan points",
        )?,
        bisection_rel_tol: doc.between_open(
            &key.key("bisection_rel_tol"),
            toml.bisection_rel_tol.unwrap_or(0.01),
            0.0,
            1.0,
        )?,
        detection_fraction: doc.above(
            &key.key("detection_fraction"),
            toml.detection_fraction.unwrap_or(0.95),
            0.0,
            1.0,
        )?,
    })
}

/// `[mdf].signals`: at least one, each once.
fn mdf_signals(doc: &Doc<'_>, key: &KeyPath, names: &[String]) -> Res<Vec<Signal>> {
    doc.list_length(
        key,
        names.len(),
        Signal::ALL.len(),
        ("one signal", "signals"),
    )?;
    let mut signals = Vec::with_capacity(names.len());
    for (idx, name) in names.iter().enumerate() {
        let sig = doc.signal(&key.index(idx), name)?;
        if signals.contains(&sig) {
            return Err(doc.err(&key.index(idx), format!("`{name}` is listed twice")));
        }
        signals.push(sig);
    }
    Ok(signals)
}

/// `[regimes]`: 1 to [`limits::MAX_REGIMES`] distinct noise scales in `(0, 1000]`, and 1 to
/// [`limits::MAX_REGIMES`] distinct process scales in `[0, 100]` (default: `main_process_scale`
/// alone, the one-axis study).
pub(super) fn regimes(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: RegimesToml,
    main_process_scale: f64,
) -> Res<Regimes> {
    let noise_scales = distinct_scales(
        doc,
        &key.key("noise_scales"),
        &toml.noise_scales,
        "noise",
        (0.0, 1000.0),
    )?;
    let process_scales = match &toml.process_scales {
        None => vec![main_process_scale],
        Some(scales) => distinct_scales(
            doc,
            &key.key("process_scales"),
            scales,
            "process",
            (0.0, 100.0),
        )?,
    };
    Ok(Regimes {
        noise_scales,
        process_scales,
    })
}

/// A list of 1 to [`limits::MAX_REGIMES`] distinct scales; noise scales must be positive, process
/// scales may be 0 (off).
fn distinct_scales(
    doc: &Doc<'_>,
    key: &KeyPath,
    values: &[f64],
    what: &str,
    (lo, hi): (f64, f64),
) -> Res<Vec<f64>> {
    doc.list_length(
        key,
        values.len(),
        limits::MAX_REGIMES,
        ("one scale", "scales"),
    )?;
    let mut scales: Vec<f64> = Vec::with_capacity(values.len());
    for (idx, &scale) in values.iter().enumerate() {
        let scale = if what == "noise" {
            doc.above(&key.index(idx), scale, lo, hi)?
        } else {
            doc.range(&key.index(idx), scale, lo, hi)?
        };
        if scales.contains(&scale) {
            return Err(doc.err(
                &key.index(idx),
                format!("{what} scale {scale} is listed twice"),
            ));
        }
        scales.push(scale);
    }
    Ok(scales)
}
