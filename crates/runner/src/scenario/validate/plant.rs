//! `[plant]`, `[plant.params]`, `[plant.disturbances]`, `[noise]` and `[programme]`. The parameter
//! overrides and the integrator step are checked by the plant crate itself: each override by
//! `turbine::PlantSpec::set`, the whole set by `PlantSpec::validate` and by building the plant
//! (`turbine::Plant::new`, which calibrates it and trims its load schedule), the step by
//! `turbine::IntegratorSettings::validate` on the settings [`PlantConfig::integrator`] gives.

use std::collections::BTreeMap;

use super::super::error::{Doc, Res, quoted};
use super::super::types::{
    Control, DisturbanceConfig, ExcitationShape, NoiseConfig, PlantConfig, PlantMode,
    ProcessNoiseConfig, ProgrammeConfig, SAMPLE_SECS,
};
use crate::locate::KeyPath;
use crate::spec::{DisturbancesToml, NoiseToml, PlantToml, ProcessNoiseToml, ProgrammeToml};

/// `[plant]`.
pub(super) fn plant(doc: &Doc<'_>, key: &KeyPath, toml: Option<PlantToml>) -> Res<PlantConfig> {
    let toml = toml.unwrap_or_default();
    let mode = doc.choice(
        &key.key("mode"),
        toml.mode.as_deref(),
        PlantMode::Grid,
        &[("grid", PlantMode::Grid), ("islanded", PlantMode::Islanded)],
    )?;
    let step_key = key.key("step_secs");
    let step_secs = match toml.step_secs {
        None => None,
        Some(step) => {
            let step = doc.above(&step_key, step, 0.0, SAMPLE_SECS)?;
            let ratio = SAMPLE_SECS / step;
            if (ratio - ratio.round()).abs() > 1e-9 * ratio {
                return Err(doc.err(
                    &step_key,
                    format!(
                        "must divide the {SAMPLE_SECS} s sample into a whole number of steps, got {step}"
                    ),
                ));
            }
            Some(step)
        }
    };
    let config = PlantConfig {
        mode,
        step_secs,
        params: params(doc, &key.key("params"), &toml.params)?,
        disturbances: disturbances(doc, &key.key("disturbances"), toml.disturbances)?,
        process_noise: process_noise(doc, &key.key("process_noise"), toml.process_noise)?,
    };
    if let Some(step) = step_secs {
        // The plant's own rule (one source of truth): the sub-steps per sample it accepts.
        turbine::IntegratorSettings::for_step_secs(step).map_err(|err| {
            doc.err(
                &step_key,
                format!(
                    "{step} s gives {} integrator sub-steps per {SAMPLE_SECS} s sample, which the plant refuses: {err}",
                    (SAMPLE_SECS / step).round()
                ),
            )
        })?;
    }
    Ok(config)
}

/// `[plant.params]`: each override, then the whole parameter set and the plant built from it.
fn params(doc: &Doc<'_>, key: &KeyPath, toml: &BTreeMap<String, f64>) -> Res<Vec<(String, f64)>> {
    let mut spec = turbine::PlantSpec::nominal();
    let mut params = Vec::with_capacity(toml.len());
    for (name, &value) in toml {
        let param_key = key.key(name);
        doc.finite(&param_key, value)?;
        spec.set(name, value).map_err(|err| match err {
            turbine::TurbineError::UnknownParameter { .. } => doc.err(
                &param_key,
                format!(
                    "unknown plant parameter {} (`gtfdd params` lists them)",
                    quoted(name)
                ),
            ),
            other => doc.err(&param_key, other.to_string()),
        })?;
        params.push((name.clone(), value));
    }
    if params.is_empty() {
        return Ok(params);
    }
    // A relation between parameters names one of them: blame it where it is overridden, else an
    // override the message names (`must exceed base_pr`), else the table of overrides.
    spec.validate().map_err(|err| {
        let text = err.to_string();
        let named = match &err {
            turbine::TurbineError::InvalidParameter { name, .. } if toml.contains_key(name) => {
                Some(name.as_str())
            }
            _ => toml
                .keys()
                .find(|name| text.contains(name.as_str()))
                .map(String::as_str),
        };
        doc.err(
            &named.map_or_else(|| key.clone(), |name| key.key(name)),
            text,
        )
    })?;
    turbine::Plant::new(spec).map_err(|err| {
        doc.err(
            key,
            format!("the plant cannot be built with these overrides: {err}"),
        )
    })?;
    Ok(params)
}

/// `[plant.disturbances]`.
fn disturbances(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<DisturbancesToml>,
) -> Res<DisturbanceConfig> {
    let toml = toml.unwrap_or_default();
    let symmetric = |name: &str, value: Option<f64>, bound: f64| {
        doc.range(&key.key(name), value.unwrap_or(0.0), -bound, bound)
    };
    let fouling = |name: &str, value: Option<f64>| {
        doc.range(&key.key(name), value.unwrap_or(0.0), -20.0, 5.0)
    };
    Ok(DisturbanceConfig {
        t_amb_drift_k: symmetric("t_amb_drift_k", toml.t_amb_drift_k, 30.0)?,
        p_amb_drift_pa: symmetric("p_amb_drift_pa", toml.p_amb_drift_pa, 5000.0)?,
        drift_period_secs: doc.above(
            &key.key("drift_period_secs"),
            toml.drift_period_secs.unwrap_or(3600.0),
            0.0,
            1.0e7,
        )?,
        grid_frequency_pct: symmetric("grid_frequency_pct", toml.grid_frequency_pct, 5.0)?,
        fouling_flow_pct: fouling("fouling_flow_pct", toml.fouling_flow_pct)?,
        fouling_efficiency_pct: fouling("fouling_efficiency_pct", toml.fouling_efficiency_pct)?,
    })
}

/// `[plant.process_noise]`: the scale in `[0, 100]` and per-input overrides of `tau_secs` (in
/// `(0, 1e6]` s) and `sigma` (in `[0, bound]`, the bound in the input's unit); the plant checks the
/// whole set again (`turbine::ProcessNoise::validate`).
fn process_noise(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<ProcessNoiseToml>,
) -> Res<ProcessNoiseConfig> {
    let toml = toml.unwrap_or_default();
    let scale = doc.range(&key.key("scale"), toml.scale.unwrap_or(0.0), 0.0, 100.0)?;
    let mut processes = turbine::ProcessNoise::section_4_1(0).processes;
    // Bounds on sigma far above any plausible level, in each input's unit (K, Pa, fractions).
    let overrides = [
        ("t_amb", &toml.t_amb, 50.0),
        ("p_amb", &toml.p_amb, 5000.0),
        ("lhv", &toml.lhv, 0.2),
        ("f_grid", &toml.f_grid, 0.05),
        ("eta_b", &toml.eta_b, 0.1),
    ];
    for (process, (name, spec, bound)) in processes.iter_mut().zip(overrides) {
        let Some(spec) = spec else { continue };
        let sub = key.key(name);
        if let Some(tau) = spec.tau_secs {
            process.tau_secs = doc.above(&sub.key("tau_secs"), tau, 0.0, 1.0e6)?;
        }
        if let Some(sigma) = spec.sigma {
            process.sigma = doc.range(&sub.key("sigma"), sigma, 0.0, bound)?;
        }
    }
    let config = ProcessNoiseConfig { scale, processes };
    turbine::ProcessNoise {
        processes,
        scale,
        seed: 0,
    }
    .validate()
    .map_err(|err| doc.err(key, err.to_string()))?;
    Ok(config)
}

/// `[noise]`.
pub(super) fn noise(doc: &Doc<'_>, key: &KeyPath, toml: Option<NoiseToml>) -> Res<NoiseConfig> {
    let toml = toml.unwrap_or_default();
    let scale = doc.range(&key.key("scale"), toml.scale.unwrap_or(1.0), 0.0, 1000.0)?;
    let mut sigma = Vec::new();
    for (name, &value) in &toml.sigma {
        let entry = key.key("sigma").key(name);
        let sig = doc.signal(&entry, name)?;
        sigma.push((sig, doc.range(&entry, value, 0.0, f64::INFINITY)?));
    }
    let mut sigma_pct = Vec::new();
    for (name, &value) in &toml.sigma_pct {
        let entry = key.key("sigma_pct").key(name);
        let sig = doc.signal(&entry, name)?;
        if sigma.iter().any(|(other, _)| *other == sig) {
            return Err(doc.err(
                &entry,
                format!("`{name}` is set both in noise.sigma and noise.sigma_pct"),
            ));
        }
        sigma_pct.push((sig, doc.range(&entry, value, 0.0, 100.0)?));
    }
    Ok(NoiseConfig {
        scale,
        sigma,
        sigma_pct,
    })
}

/// `[programme]`.
pub(super) fn programme(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<ProgrammeToml>,
) -> Res<ProgrammeConfig> {
    let toml = toml.unwrap_or_default();
    let clock = |name: &str, value: Option<f64>, default: f64| {
        doc.range(
            &key.key(name),
            value.unwrap_or(default),
            SAMPLE_SECS,
            3600.0,
        )
    };
    Ok(ProgrammeConfig {
        control: doc.choice(
            &key.key("control"),
            toml.control.as_deref(),
            Control::OpenLoop,
            &[
                ("open_loop", Control::OpenLoop),
                ("closed_loop", Control::ClosedLoop),
            ],
        )?,
        excitation: doc.choice(
            &key.key("excitation"),
            toml.excitation.as_deref(),
            ExcitationShape::Prbs,
            &[
                ("prbs", ExcitationShape::Prbs),
                ("multilevel", ExcitationShape::Multilevel),
                ("none", ExcitationShape::None),
            ],
        )?,
        alpha_amplitude_deg: doc.range(
            &key.key("alpha_amplitude_deg"),
            toml.alpha_amplitude_deg.unwrap_or(1.0),
            0.0,
            10.0,
        )?,
        alpha_clock_secs: clock("alpha_clock_secs", toml.alpha_clock_secs, 3.0)?,
        m_f_amplitude_pct: doc.range(
            &key.key("m_f_amplitude_pct"),
            toml.m_f_amplitude_pct.unwrap_or(2.0),
            0.0,
            20.0,
        )?,
        m_f_clock_secs: clock("m_f_clock_secs", toml.m_f_clock_secs, 2.0)?,
    })
}
