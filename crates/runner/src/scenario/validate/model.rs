//! `[clustering]`, `[identification]` and `[observers]`: the settings of the model and of the
//! residual generator designs, with the rules fdd applies to them once the data exist (cluster
//! settings, `arx_lags` against the order and the identification record, one classical pole per
//! state of the realised model).

use super::super::error::{Doc, Res};
use super::super::limits;
use super::super::types::{
    ClusterMethod, ClusteringConfig, EStarNorm, IdentificationConfig, ObserverConfig, WeightKind,
};
use crate::locate::KeyPath;
use crate::spec::{ClusteringToml, IdentificationToml, ObserversToml};

/// `[clustering]` (fdd's `ClusterConfig`: `M >= 1`, `m_f > 1`, a positive tolerance, at least one
/// iteration and one restart).
pub(crate) fn clustering(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<ClusteringToml>,
) -> Res<ClusteringConfig> {
    let toml = toml.unwrap_or_default();
    Ok(ClusteringConfig {
        method: doc.choice(
            &key.key("method"),
            toml.method.as_deref(),
            ClusterMethod::Fcm,
            &[("fcm", ClusterMethod::Fcm), ("gk", ClusterMethod::Gk)],
        )?,
        regions: doc.count(
            &key.key("regions"),
            toml.regions.unwrap_or(3),
            1,
            limits::MAX_REGIONS,
            "regions",
        )?,
        fuzzifier: doc.above(
            &key.key("fuzzifier"),
            toml.fuzzifier.unwrap_or(2.0),
            1.0,
            10.0,
        )?,
        restarts: doc.count(
            &key.key("restarts"),
            toml.restarts.unwrap_or(10),
            1,
            limits::MAX_ITERATIONS,
            "restarts",
        )?,
        max_iterations: doc.count(
            &key.key("max_iterations"),
            toml.max_iterations.unwrap_or(300),
            1,
            limits::MAX_ITERATIONS,
            "iterations",
        )?,
        tolerance: doc.above(
            &key.key("tolerance"),
            toml.tolerance.unwrap_or(1e-6),
            0.0,
            1.0,
        )?,
        weights: doc.choice(
            &key.key("weights"),
            toml.weights.as_deref(),
            WeightKind::Hard,
            &[("hard", WeightKind::Hard), ("fuzzy", WeightKind::Fuzzy)],
        )?,
    })
}

/// `[identification]`; `n_samples` are the samples of the identification record the ARX
/// initialiser fits (when known before the data are read), `n_inputs` the plant's inputs.
pub(crate) fn identification(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<IdentificationToml>,
    n_samples: Option<usize>,
    n_inputs: usize,
) -> Res<IdentificationConfig> {
    let toml = toml.unwrap_or_default();
    let order = doc.count(
        &key.key("order"),
        toml.order.unwrap_or(2),
        1,
        limits::MAX_ORDER,
        "order",
    )?;
    let lags_key = key.key("arx_lags");
    let arx_lags = doc.count(
        &lags_key,
        toml.arx_lags.unwrap_or(10),
        1,
        limits::MAX_ARX_LAGS,
        "lags",
    )?;
    if arx_lags <= order {
        return Err(doc.err(
            &lags_key,
            format!("must exceed the model order {order}, got {arx_lags}"),
        ));
    }
    // Hannan-Rissanen stage 1 (method.md §1.3): per output, `L (1 + r)` coefficients from the
    // `N - L` samples after the first `L` lags; least squares needs more samples than coefficients.
    let n_coefficients = arx_lags * (1 + n_inputs);
    if let Some(n_samples) = n_samples
        && n_samples.saturating_sub(arx_lags) <= n_coefficients
    {
        return Err(doc.err(
            &lags_key,
            format!(
                "the ARX initialiser fits {n_coefficients} coefficients per output from the {} samples of \
                 records.identification after its {arx_lags} lags, which is too few: use fewer than {} lags or a \
                 longer record",
                n_samples.saturating_sub(arx_lags),
                n_samples.div_ceil(2 + n_inputs)
            ),
        ));
    }
    Ok(IdentificationConfig {
        order,
        arx_lags,
        max_iterations: doc.count(
            &key.key("max_iterations"),
            toml.max_iterations.unwrap_or(50),
            1,
            limits::MAX_ITERATIONS,
            "iterations",
        )?,
        stage_c: toml.stage_c.unwrap_or(false),
    })
}

/// `[observers]`; `identification` and the `n_outputs` of the plant fix the number of classical
/// poles (one per state of the realised model, `order x m`, method.md §2).
pub(crate) fn observers(
    doc: &Doc<'_>,
    key: &KeyPath,
    toml: Option<ObserversToml>,
    identification: &IdentificationConfig,
    n_outputs: usize,
) -> Res<ObserverConfig> {
    let toml = toml.unwrap_or_default();
    let classical_poles = match toml.classical_poles {
        None => None,
        Some(poles) => Some(classical_poles(
            doc,
            &key.key("classical_poles"),
            &poles,
            identification,
            n_outputs,
        )?),
    };
    Ok(ObserverConfig {
        classical_poles,
        e_star_norm: doc.choice(
            &key.key("e_star_norm"),
            toml.e_star_norm.as_deref(),
            EStarNorm::H2,
            &[
                ("h2", EStarNorm::H2),
                ("hinf", EStarNorm::Hinf),
                ("dc", EStarNorm::Dc),
            ],
        )?,
        direct: toml.direct.unwrap_or(true),
        direct_tolerance: doc.above(
            &key.key("direct_tolerance"),
            toml.direct_tolerance.unwrap_or(1e-10),
            0.0,
            1.0,
        )?,
    })
}

/// The classical poles (fdd's `classical`: exactly `n_states` real poles, each `|π| < 1`).
fn classical_poles(
    doc: &Doc<'_>,
    key: &KeyPath,
    poles: &[f64],
    identification: &IdentificationConfig,
    n_outputs: usize,
) -> Res<Vec<f64>> {
    let required = identification.order * n_outputs;
    if poles.len() != required {
        return Err(doc.err(
            key,
            format!(
                "needs order x outputs = {} x {} = {required} poles (one per state of the model, {} per output), got {}",
                identification.order,
                n_outputs,
                identification.order,
                poles.len()
            ),
        ));
    }
    poles
        .iter()
        .enumerate()
        .map(|(idx, &pole)| {
            let pole_key = key.index(idx);
            let pole = doc.finite(&pole_key, pole)?;
            if pole.abs() >= 1.0 {
                return Err(doc.err(
                    &pole_key,
                    format!("pole {pole} is not inside the unit circle"),
                ));
            }
            Ok(pole)
        })
        .collect()
}
