//! Common `Q`, `P` with region-specific `D_i` (method.md §1.4), the structure the paper states.
//!
//! - Stage A: the global PEM on all data gives `Q`, `P` (and a global `D_0`).
//! - Stage B: with `Q`, `P` fixed, the equation error `v(t) = Q(z) y(t) - P(z) u(t)` is computed
//!   over the whole record; for each region `i` and output `k`, `v_k = D_{i,kk}(z) d_k` is an MA(n)
//!   process fitted by weighted PEM (`ε = v_k / D`, `ψ = [ε(t-1..n)] / D`, cost `Σ w_i ε^2`),
//!   initialised by Durbin's method. `Λ_i` is the weighted second moment of the `ε` of region `i`.
//! - Stage C (optional): `Σ_i Σ_t w_i(t) ε^{(i)}(t)^2` is minimised jointly over `[Q_kk, P_k, D_1..D_M]`
//!   per output, the rows of all regions stacked into one Gauss-Newton problem.

use super::armax::{ArmaxFit, MisoArmaxParams, armax, cost_rows, mimo_model, signals};
use super::error::{IdentError, Scope};
use super::init::durbin;
use super::pem::{PemConfig, PemSummary, minimise};
use super::predictor::{PredictionProblem, equation_error};
use super::regression::RowSet;
use super::weights::RegionWeights;
use crate::data::IoData;
use crate::model::MimoArmax;

/// Settings of the regional identification.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionalConfig {
    /// Polynomial order `n` of `Q`, `P` and every `D_i`.
    pub order: usize,
    /// Prediction-error settings of every stage.
    pub pem: PemConfig,
    /// AR order of Durbin's initialisation of stage B (20).
    pub durbin_lags: usize,
    /// Run stage C, the joint refinement of `Q`, `P` and all `D_i`.
    pub joint_refinement: bool,
}

impl RegionalConfig {
    /// method.md §1.4 for order `order`: standard PEM settings, AR(20) for Durbin, no stage C.
    #[must_use]
    pub fn standard(order: usize) -> Self {
        Self {
            order,
            pem: PemConfig::standard(),
            durbin_lags: 20,
            joint_refinement: false,
        }
    }
}

/// Stage B result for one region and output: the MA fit of the equation error.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionOutputFit {
    /// `δ^{(i)}_{k,1..n}`, the diagonal entries of `D_{i,1..n}` for this output.
    pub c: Vec<f64>,
    /// Durbin's initial estimate (after root reflection).
    pub init: Vec<f64>,
    /// Iterations, stopping rule, cost, `λ̂` and the covariance of `c`.
    pub summary: PemSummary,
}

/// Stage C result for one output.
#[derive(Debug, Clone, PartialEq)]
pub struct JointOutputFit {
    /// The refined `a`, `b` (common) with the `c` of region 0.
    pub params: MisoArmaxParams,
    /// The refined `c` of every region.
    pub region_c: Vec<Vec<f64>>,
    /// Diagnostics; the covariance is over `[a, b, c^(1), .., c^(M)]`.
    pub summary: PemSummary,
}

/// Result of the regional identification.
#[derive(Debug, Clone, PartialEq)]
pub struct RegionalFit {
    /// Common `Q`, `P`, per-region `D_i` and `Λ_i`.
    pub model: MimoArmax,
    /// Stage A, the global fit.
    pub global: ArmaxFit,
    /// Stage B, indexed `[region][output]`.
    pub regions: Vec<Vec<RegionOutputFit>>,
    /// Stage C per output, when requested.
    pub joint: Option<Vec<JointOutputFit>>,
}

/// Identifies common `Q`, `P` and per-region `D_i`, `Λ_i` from `data` (normalised, fault-free) and
/// the region weights (`N x M`, e.g. [`RegionWeights::hard`] or [`RegionWeights::fuzzy`]).
pub fn regional_armax(
    data: &IoData,
    weights: &RegionWeights,
    config: &RegionalConfig,
) -> Result<RegionalFit, IdentError> {
    let order = config.order;
    let n_samples = data.n_samples();
    if weights.n_samples() != n_samples {
        return Err(IdentError::Dimension {
            what: "weight rows vs samples",
            expected: n_samples,
            found: weights.n_samples(),
        });
    }
    if config.durbin_lags < order {
        return Err(IdentError::InvalidConfig {
            name: "durbin_lags (must be at least the order)",
            value: config.durbin_lags as f64,
        });
    }
    let global = armax(data, order, &config.pem)?;
    let n_regions = weights.n_regions();
    let region_rows: Vec<RowSet> = (0..n_regions)
        .map(|i| cost_rows(n_samples, order, weights.region(i)))
        .collect::<Result<_, _>>()?;
    let regions = stage_b(data, &global, &region_rows, config)?;
    let joint = if config.joint_refinement {
        Some(stage_c(data, &global, &regions, &region_rows, config)?)
    } else {
        None
    };

    // Assemble the model and the innovation covariances Λ_i.
    let (common, region_c): (Vec<&MisoArmaxParams>, Vec<Vec<&[f64]>>) = match &joint {
        Some(j) => (
            j.iter().map(|f| &f.params).collect(),
            (0..n_regions)
                .map(|i| j.iter().map(|f| f.region_c[i].as_slice()).collect())
                .collect(),
        ),
        None => (
            global.outputs.iter().map(|f| &f.params).collect(),
            regions
                .iter()
                .map(|fits| fits.iter().map(|f| f.c.as_slice()).collect())
                .collect(),
        ),
    };
    let lambda = innovation_covariances(data, &common, &region_c, &region_rows, order)?;
    let model = mimo_model(&common, &region_c, lambda, data.n_inputs())?;
    Ok(RegionalFit {
        model,
        global,
        regions,
        joint,
    })
}

/// Stage B: with the global `Q`, `P` fixed, the MA(n) fit of the equation error of every output,
/// region by region (Durbin's start, weighted PEM); indexed `[region][output]`.
fn stage_b(
    data: &IoData,
    global: &ArmaxFit,
    region_rows: &[RowSet],
    config: &RegionalConfig,
) -> Result<Vec<Vec<RegionOutputFit>>, IdentError> {
    let order = config.order;
    let n_samples = data.n_samples();
    let margin = config.pem.stability_margin;
    let mut equation_errors = Vec::with_capacity(data.n_outputs());
    for (output_idx, fit) in global.outputs.iter().enumerate() {
        let (y, inputs) = signals(data, output_idx)?;
        let mut v = vec![0.0; n_samples];
        equation_error(
            y,
            &inputs,
            fit.params.a(),
            &fit.params.b().concat(),
            order,
            &mut v,
        );
        equation_errors.push(v);
    }
    let mut regions = Vec::with_capacity(region_rows.len());
    for (region_idx, rows) in region_rows.iter().enumerate() {
        let mut fits = Vec::with_capacity(data.n_outputs());
        for (output_idx, v) in equation_errors.iter().enumerate() {
            let scope = Scope {
                output_idx,
                region_idx: Some(region_idx),
            };
            let init = durbin(v, order, config.durbin_lags, rows, margin, scope)?;
            let mut problem = PredictionProblem::new(
                v,
                Vec::new(),
                [0, 0, order],
                vec![rows.clone()],
                output_idx,
            );
            let (c, summary) = minimise(&mut problem, init.clone(), &config.pem, scope)?;
            fits.push(RegionOutputFit { c, init, summary });
        }
        regions.push(fits);
    }
    Ok(regions)
}

/// Stage C: the joint refinement of `[Q_kk, P_k, D_1..D_M]`, output by output, from the stage A
/// and B estimates.
fn stage_c(
    data: &IoData,
    global: &ArmaxFit,
    regions: &[Vec<RegionOutputFit>],
    region_rows: &[RowSet],
    config: &RegionalConfig,
) -> Result<Vec<JointOutputFit>, IdentError> {
    let order = config.order;
    let mut res = Vec::with_capacity(data.n_outputs());
    for (output_idx, fit) in global.outputs.iter().enumerate() {
        let (y, inputs) = signals(data, output_idx)?;
        let mut theta0 = fit.params.theta();
        theta0.truncate(order * (1 + inputs.len()));
        for fits in regions {
            theta0.extend_from_slice(&fits[output_idx].c);
        }
        let scope = Scope {
            output_idx,
            region_idx: None,
        };
        let mut problem = PredictionProblem::new(
            y,
            inputs.clone(),
            [order, order, order],
            region_rows.to_vec(),
            output_idx,
        );
        let (theta, summary) = minimise(&mut problem, theta0, &config.pem, scope)?;
        let n_common = order * (1 + inputs.len());
        let region_c: Vec<Vec<f64>> = theta[n_common..]
            .chunks(order)
            .map(<[f64]>::to_vec)
            .collect();
        let params = MisoArmaxParams::from_theta(&theta[..n_common + order], order, inputs.len());
        res.push(JointOutputFit {
            params,
            region_c,
            summary,
        });
    }
    Ok(res)
}

/// `Λ_i`: the weighted second moment of the one-step errors of region `i`'s model over its rows.
fn innovation_covariances(
    data: &IoData,
    common: &[&MisoArmaxParams],
    region_c: &[Vec<&[f64]>],
    region_rows: &[RowSet],
    order: usize,
) -> Result<Vec<nalgebra::DMatrix<f64>>, IdentError> {
    let mut lambda = Vec::with_capacity(region_rows.len());
    for (region_idx, rows) in region_rows.iter().enumerate() {
        let mut eps = Vec::with_capacity(data.n_outputs());
        for (output_idx, params) in common.iter().enumerate() {
            let (y, inputs) = signals(data, output_idx)?;
            let mut theta = params.theta();
            theta.truncate(order * (1 + inputs.len()));
            theta.extend_from_slice(region_c[region_idx][output_idx]);
            let mut problem = PredictionProblem::new(
                y,
                inputs,
                [order, order, order],
                vec![rows.clone()],
                output_idx,
            );
            eps.push(problem.residuals(&theta, 0).to_vec());
        }
        lambda.push(rows.second_moment(&eps.iter().map(Vec::as_slice).collect::<Vec<_>>()));
    }
    Ok(lambda)
}
