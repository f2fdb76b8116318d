//! The `isolation` key of a model file (schema version 3): what `gtfdd diagnose` needs to run the
//! `glr` isolator of every design, as `gtfdd identify` calibrated it on the held-out data (the
//! keys are documented in the parent module's table).

use serde::Serialize;
use serde_json::Value;

use super::{Matrix, Obj, Res, key_err};
use crate::design::{Design, PerDesign};

/// The isolation scheme stored.
pub const GLR_SCHEME: &str = "glr";

/// One fault hypothesis: an additive bias on one channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HypothesisEntry {
    /// The channel's name (the class `alarms.csv` names).
    pub name: String,
    /// `actuator` (a bias on an input) or `sensor` (a bias on an output sensor).
    pub kind: String,
    /// Unit of the size estimates (the channel's unit).
    pub unit: String,
}

/// The calibrated `glr` isolator of one design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GlrDesign {
    /// Mean of the fault-free residual, % of the output means (`m` values).
    pub noise_mean: Vec<f64>,
    /// Covariance of the fault-free residual (`m x m`, positive definite).
    pub noise_covariance: Matrix,
    /// Margin `h >= 0` between the best and the second-best hypothesis.
    pub margin: f64,
    /// Variance inflation `κ_j(n)` of the size intervals, one row of `L + 1` values per
    /// hypothesis.
    pub inflation: Matrix,
}

/// The `isolation` object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IsolationModel {
    /// `glr`.
    pub scheme: String,
    /// The hypotheses: a bias on each input, then on each output, in channel order.
    pub hypotheses: Vec<HypothesisEntry>,
    /// Isolation window `L` from the alarm, samples.
    pub window_samples: usize,
    /// Largest onset lag `D` before the alarm, samples.
    pub max_onset_lag_samples: usize,
    /// Confidence level of the size intervals.
    pub confidence: f64,
    /// Samples from the alarm before a fault can be named.
    pub min_samples: usize,
    /// Margin quantile: fraction of fault-free windows in which a fault is named.
    pub margin_alpha: f64,
    /// Safety factor on the margin.
    pub margin_kappa: f64,
    /// Fault-free windows the margin and inflation were calibrated on.
    pub calibration_windows: usize,
    /// The isolator of every design.
    pub designs: PerDesign<GlrDesign>,
}

/// The hypotheses of a model with these channels: an actuator bias on each input, then a sensor
/// bias on each output.
#[must_use]
pub fn standard_hypotheses(
    inputs: &[String],
    input_units: &[String],
    outputs: &[String],
    output_units: &[String],
) -> Vec<HypothesisEntry> {
    let entry = |kind: &'static str| {
        move |(name, unit): (&String, &String)| HypothesisEntry {
            name: name.clone(),
            kind: kind.to_owned(),
            unit: unit.clone(),
        }
    };
    inputs
        .iter()
        .zip(input_units)
        .map(entry("actuator"))
        .chain(outputs.iter().zip(output_units).map(entry("sensor")))
        .collect()
}

/// Reads `isolation` (`null`: none) of a model with the `expected` hypotheses and `m` outputs.
pub(super) fn isolation(
    root: &Obj<'_>,
    expected: &[HypothesisEntry],
    m: usize,
) -> Res<Option<IsolationModel>> {
    if matches!(root.get("isolation")?, Value::Null) {
        return Ok(None);
    }
    let obj = root.obj("isolation")?;
    obj.known(&[
        "scheme",
        "hypotheses",
        "window_samples",
        "max_onset_lag_samples",
        "confidence",
        "min_samples",
        "margin_alpha",
        "margin_kappa",
        "calibration_windows",
        "designs",
    ])?;
    let scheme = obj.string("scheme")?;
    if scheme != GLR_SCHEME {
        return Err(key_err(
            &obj.path("scheme"),
            format!("must be `{GLR_SCHEME}`, got `{scheme}`"),
        ));
    }
    let items = obj.array("hypotheses")?;
    obj.check_len(
        "hypotheses",
        items.len(),
        expected.len(),
        "a bias on each input, then on each output",
    )?;
    let mut hypotheses = Vec::with_capacity(items.len());
    for (idx, (item, want)) in items.iter().zip(expected).enumerate() {
        let entry = Obj::new(&obj.path(&format!("hypotheses[{idx}]")), item)?;
        entry.known(&["name", "kind", "unit"])?;
        let got = HypothesisEntry {
            name: entry.string("name")?,
            kind: entry.string("kind")?,
            unit: entry.string("unit")?,
        };
        if got != *want {
            return Err(key_err(
                &obj.path(&format!("hypotheses[{idx}]")),
                format!(
                    "is {} `{}` in `{}`, expected the {} `{}` in `{}` (a bias on each input, then on each output, in channel order)",
                    got.kind, got.name, got.unit, want.kind, want.name, want.unit
                ),
            ));
        }
        hypotheses.push(got);
    }
    let window_samples = obj.count("window_samples")?;
    if window_samples == 0 {
        return Err(key_err(&obj.path("window_samples"), "must be at least 1"));
    }
    let min_samples = obj.count("min_samples")?;
    if min_samples == 0 || min_samples > window_samples {
        return Err(key_err(
            &obj.path("min_samples"),
            format!("must lie in 1 ..= window_samples = {window_samples}, got {min_samples}"),
        ));
    }
    let open_unit = |key: &str| -> Res<f64> {
        let value = obj.number(key)?;
        if value > 0.0 && value < 1.0 {
            Ok(value)
        } else {
            Err(key_err(
                &obj.path(key),
                format!("must lie in (0, 1), got {value}"),
            ))
        }
    };
    let confidence = open_unit("confidence")?;
    let margin_alpha = open_unit("margin_alpha")?;
    let margin_kappa = obj.number("margin_kappa")?;
    if margin_kappa < 0.0 {
        return Err(key_err(&obj.path("margin_kappa"), "must be at least 0"));
    }
    let designs_obj = obj.obj("designs")?;
    designs_obj.known(&Design::ALL.map(Design::name))?;
    let designs = PerDesign::try_from_fn(|design| {
        let d = designs_obj.obj(design.name())?;
        d.known(&["noise_mean", "noise_covariance", "margin", "inflation"])?;
        let noise_mean = d.numbers("noise_mean")?;
        d.check_len(
            "noise_mean",
            noise_mean.len(),
            m,
            "one per residual component",
        )?;
        let margin = d.number("margin")?;
        if margin < 0.0 {
            return Err(key_err(&d.path("margin"), "must be at least 0"));
        }
        let inflation = d.matrix("inflation", expected.len(), window_samples + 1)?;
        Ok(GlrDesign {
            noise_mean,
            noise_covariance: d.matrix("noise_covariance", m, m)?,
            margin,
            inflation,
        })
    })?;
    Ok(Some(IsolationModel {
        scheme,
        hypotheses,
        window_samples,
        max_onset_lag_samples: obj.count("max_onset_lag_samples")?,
        confidence,
        min_samples,
        margin_alpha,
        margin_kappa,
        calibration_windows: obj.count("calibration_windows")?,
        designs,
    }))
}
