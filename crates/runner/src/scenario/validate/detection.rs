//! `[thresholds]`, `[mdf]`, `[regimes]` and `[detection]`: the threshold rule, the minimal
//! detectable fault search (whose settings fdd checks once more in [`super::cross`]), the noise
//! scales of the regime study and the residual-evaluation study.

use super::super::detection::{DetectionStudy, DetectorChoice, FaultShape};
use super::super::error::{Doc, Res, quoted};
use super::super::limits;
use super::super::types::{MdfSearch, Regimes, SAMPLE_SECS, ThresholdChoice, ThresholdConfig};
use crate::locate::KeyPath;
use crate::signal::Signal;
use crate::spec::{DetectionToml, MdfToml, RegimesToml, ThresholdsToml};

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

/// `[detection]`: the residual-evaluation study. It reuses the `[mdf]` search (scan points,
/// bisection, detection fraction and signals), so it needs that section.
pub(super) fn detection(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: DetectionToml,
    mdf: Option<&MdfSearch>,
) -> Res<DetectionStudy> {
    if mdf.is_none() {
        return Err(doc.err(
            key,
            "needs an [mdf] section: the study searches its minimal detectable faults with the \
             [mdf] scan, bisection and signals",
        ));
    }
    let detectors = match &toml.detectors {
        None => DetectorChoice::ALL.to_vec(),
        Some(names) => distinct_names(
            doc,
            &key.key("detectors"),
            names,
            DetectorChoice::from_name,
            &DetectorChoice::ALL.map(DetectorChoice::name),
            "detector",
        )?,
    };
    let shapes = match &toml.shapes {
        None => FaultShape::ALL.to_vec(),
        Some(names) => distinct_names(
            doc,
            &key.key("shapes"),
            names,
            |n| FaultShape::ALL.into_iter().find(|s| s.name() == n),
            &FaultShape::ALL.map(FaultShape::name),
            "shape",
        )?,
    };
    if !shapes.contains(&FaultShape::Abrupt) {
        return Err(doc.err(
            &key.key("shapes"),
            "must include `abrupt`: the ROC curves, delays and summary are at its minimal \
             detectable fault",
        ));
    }
    let drift_min_pct_per_min = doc.above(
        &key.key("drift_min_pct_per_min"),
        toml.drift_min_pct_per_min.unwrap_or(0.001),
        0.0,
        1.0e4,
    )?;
    let drift_max_pct_per_min = doc.above(
        &key.key("drift_max_pct_per_min"),
        toml.drift_max_pct_per_min.unwrap_or(100.0),
        0.0,
        1.0e4,
    )?;
    if drift_max_pct_per_min <= drift_min_pct_per_min {
        return Err(doc.err(
            &key.key("drift_max_pct_per_min"),
            format!(
                "must exceed drift_min_pct_per_min = {drift_min_pct_per_min}, got {drift_max_pct_per_min}"
            ),
        ));
    }
    let far_hours = doc.above(
        &key.key("far_hours"),
        toml.far_hours.unwrap_or(24.0),
        0.0,
        limits::MAX_RECORD_SAMPLES as f64 * SAMPLE_SECS / 3600.0,
    )?;
    Ok(DetectionStudy {
        detectors,
        chi2_window_samples: doc.count(
            &key.key("chi2_window_samples"),
            toml.chi2_window_samples.unwrap_or(1),
            1,
            limits::MAX_DETECTOR_WINDOW,
            "samples",
        )?,
        cusum_shift_sigma: doc.above(
            &key.key("cusum_shift_sigma"),
            toml.cusum_shift_sigma.unwrap_or(1.0),
            0.0,
            100.0,
        )?,
        glr_window_samples: doc.count(
            &key.key("glr_window_samples"),
            toml.glr_window_samples.unwrap_or(200),
            1,
            limits::MAX_DETECTOR_WINDOW,
            "samples",
        )?,
        glr_lag_ratio: doc.range(
            &key.key("glr_lag_ratio"),
            toml.glr_lag_ratio.unwrap_or(1.2),
            1.0,
            10.0,
        )?,
        shapes,
        drift_min_pct_per_min,
        drift_max_pct_per_min,
        intermittent_period_secs: doc.span_secs(
            &key.key("intermittent_period_secs"),
            toml.intermittent_period_secs.unwrap_or(10.0),
            3600.0,
        )?,
        intermittent_duty: doc.above(
            &key.key("intermittent_duty"),
            toml.intermittent_duty.unwrap_or(0.5),
            0.0,
            1.0,
        )?,
        far_hours,
        roc_points: doc.count(
            &key.key("roc_points"),
            toml.roc_points.unwrap_or(41),
            20,
            limits::MAX_ROC_POINTS,
            "ROC points",
        )?,
    })
}

/// A list of 1 to `options.len()` distinct names, each one of `options`.
fn distinct_names<T: PartialEq + Copy>(
    doc: &Doc<'_>,
    key: &KeyPath,
    names: &[String],
    parse: impl Fn(&str) -> Option<T>,
    options: &[&str],
    what: &str,
) -> Res<Vec<T>> {
    doc.list_length(
        key,
        names.len(),
        options.len(),
        (&format!("one {what}"), &format!("{what}s")),
    )?;
    let mut out = Vec::with_capacity(names.len());
    for (idx, name) in names.iter().enumerate() {
        let Some(value) = parse(name) else {
            let expected: Vec<String> = options.iter().map(|o| format!("`{o}`")).collect();
            return Err(doc.err(
                &key.index(idx),
                format!(
                    "unknown {what} {}, expected one of {}",
                    quoted(name),
                    expected.join(", ")
                ),
            ));
        };
        if out.contains(&value) {
            return Err(doc.err(&key.index(idx), format!("`{name}` is listed twice")));
        }
        out.push(value);
    }
    Ok(out)
}
