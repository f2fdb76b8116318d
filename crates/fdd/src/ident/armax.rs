//! MISO ARMAX by the prediction error method (method.md §1.1-1.3) and the global MIMO fit of
//! stage A (§1.4): with diagonal monic `Q(z)`, `D(z)` and full `P(z)` the MIMO model splits into
//! one MISO problem per output, each initialised by Hannan-Rissanen and refined by Gauss-Newton.

use nalgebra::DMatrix;

use super::error::{IdentError, Scope};
use super::init::hannan_rissanen;
use super::pem::{PemConfig, PemSummary, minimise};
use super::poly;
use super::predictor::PredictionProblem;
use super::regression::RowSet;
use crate::data::IoData;
use crate::model::MimoArmax;

/// Coefficients of one MISO ARMAX model of order `n` with `r` inputs:
/// `y(t) + Σ_j a_j y(t-j) = Σ_l Σ_j b_{l,j} u_l(t-j) + e(t) + Σ_j c_j e(t-j)`, `j = 1..n`.
#[derive(Debug, Clone, PartialEq)]
pub struct MisoArmaxParams {
    a: Vec<f64>,
    b: Vec<Vec<f64>>,
    c: Vec<f64>,
}

impl MisoArmaxParams {
    /// Builds the parameters from `a` (`n`), `b` (`r` rows of `n`) and `c` (`n`).
    pub fn new(a: Vec<f64>, b: Vec<Vec<f64>>, c: Vec<f64>) -> Result<Self, IdentError> {
        let n = a.len();
        if n == 0 {
            return Err(IdentError::InvalidConfig {
                name: "order",
                value: 0.0,
            });
        }
        if c.len() != n {
            return Err(IdentError::Dimension {
                what: "c coefficients vs order",
                expected: n,
                found: c.len(),
            });
        }
        if let Some(b_l) = b.iter().find(|b_l| b_l.len() != n) {
            return Err(IdentError::Dimension {
                what: "b coefficients of an input vs order",
                expected: n,
                found: b_l.len(),
            });
        }
        if let Some(v) = a
            .iter()
            .chain(b.iter().flatten())
            .chain(&c)
            .find(|v| !v.is_finite())
        {
            return Err(IdentError::InvalidConfig {
                name: "coefficient",
                value: *v,
            });
        }
        Ok(Self { a, b, c })
    }

    /// Splits `θ = [a, b_1, .., b_r, c]` (the order of the fit and of its covariance).
    pub(crate) fn from_theta(theta: &[f64], order: usize, n_inputs: usize) -> Self {
        let a = theta[..order].to_vec();
        let b = (0..n_inputs)
            .map(|l| theta[order * (1 + l)..order * (2 + l)].to_vec())
            .collect();
        let c = theta[order * (1 + n_inputs)..order * (2 + n_inputs)].to_vec();
        Self { a, b, c }
    }

    /// Order `n`.
    #[must_use]
    pub fn order(&self) -> usize {
        self.a.len()
    }

    /// Number of inputs `r`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.b.len()
    }

    /// `a_1 .. a_n` (the diagonal entries of `Q_1 .. Q_n` for this output).
    #[must_use]
    pub fn a(&self) -> &[f64] {
        &self.a
    }

    /// `b_{l,1} .. b_{l,n}` for every input `l` (the row of `P_1 .. P_n` for this output).
    #[must_use]
    pub fn b(&self) -> &[Vec<f64>] {
        &self.b
    }

    /// `c_1 .. c_n` (the diagonal entries of `D_1 .. D_n` for this output).
    #[must_use]
    pub fn c(&self) -> &[f64] {
        &self.c
    }

    /// `θ = [a_1..a_n, b_{1,1..n}, .., b_{r,1..n}, c_1..c_n]`.
    #[must_use]
    pub fn theta(&self) -> Vec<f64> {
        self.a
            .iter()
            .chain(self.b.iter().flatten())
            .chain(&self.c)
            .copied()
            .collect()
    }
}

/// Result of one MISO prediction-error fit.
#[derive(Debug, Clone, PartialEq)]
pub struct MisoArmaxFit {
    /// The estimate.
    pub params: MisoArmaxParams,
    /// The initial estimate (after root reflection).
    pub init: MisoArmaxParams,
    /// Iterations, stopping rule, cost, `λ̂` and `Cov(θ̂)` (order of [`MisoArmaxParams::theta`]).
    pub summary: PemSummary,
}

/// Result of the global MIMO fit (stage A): one model region with `D_0`, `Λ_0`.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmaxFit {
    /// `Q`, `P`, the global `D_0` and `Λ_0 = Σ ε ε^T / N_eff` (full, the innovations may be correlated).
    pub model: MimoArmax,
    /// The per-output fits.
    pub outputs: Vec<MisoArmaxFit>,
}

/// Fits the MISO ARMAX model of order `order` for output `output_idx` of `data` (normalised data
/// expected: the model has no constant term), initialised by Hannan-Rissanen.
///
/// `weights` (one per sample, non-negative) weight the cost `Σ w ε^2`; `None` means unit weights.
pub fn armax_miso(
    data: &IoData,
    output_idx: usize,
    order: usize,
    weights: Option<&[f64]>,
    config: &PemConfig,
) -> Result<MisoArmaxFit, IdentError> {
    check_config(order, config)?;
    let (y, inputs) = signals(data, output_idx)?;
    let rows = cost_rows(data.n_samples(), order, weights)?;
    Ok(fit_miso(y, &inputs, order, &rows, None, config, output_idx)?.0)
}

/// Like [`armax_miso`], but starts the Gauss-Newton iteration from `init` (its `c` reflected into
/// the unit circle if unstable; a root on the unit circle gives [`IdentError::UnstableInit`]).
pub fn armax_miso_from(
    data: &IoData,
    output_idx: usize,
    init: &MisoArmaxParams,
    weights: Option<&[f64]>,
    config: &PemConfig,
) -> Result<MisoArmaxFit, IdentError> {
    let order = init.order();
    config.validate()?;
    let (y, inputs) = signals(data, output_idx)?;
    if init.n_inputs() != inputs.len() {
        return Err(IdentError::Dimension {
            what: "inputs of the initial model vs data",
            expected: inputs.len(),
            found: init.n_inputs(),
        });
    }
    let rows = cost_rows(data.n_samples(), order, weights)?;
    Ok(fit_miso(
        y,
        &inputs,
        order,
        &rows,
        Some(init.theta()),
        config,
        output_idx,
    )?
    .0)
}

/// Stage A: fits every output of `data` with unit weights and assembles the MIMO model.
pub fn armax(data: &IoData, order: usize, config: &PemConfig) -> Result<ArmaxFit, IdentError> {
    check_config(order, config)?;
    let rows = cost_rows(data.n_samples(), order, None)?;
    let mut outputs = Vec::with_capacity(data.n_outputs());
    let mut residuals = Vec::with_capacity(data.n_outputs());
    for output_idx in 0..data.n_outputs() {
        let (y, inputs) = signals(data, output_idx)?;
        let (fit, eps) = fit_miso(y, &inputs, order, &rows, None, config, output_idx)?;
        outputs.push(fit);
        residuals.push(eps);
    }
    let lambda = rows.second_moment(&residuals.iter().map(Vec::as_slice).collect::<Vec<_>>());
    let params: Vec<&MisoArmaxParams> = outputs.iter().map(|f| &f.params).collect();
    let c: Vec<&[f64]> = params.iter().map(|p| p.c()).collect();
    let model = mimo_model(&params, &[c], vec![lambda], data.n_inputs())?;
    Ok(ArmaxFit { model, outputs })
}

/// Builds `MimoArmax` from per-output `a`, `b` and per-region, per-output noise coefficients.
pub(crate) fn mimo_model(
    params: &[&MisoArmaxParams],
    region_c: &[Vec<&[f64]>],
    lambda: Vec<DMatrix<f64>>,
    n_inputs: usize,
) -> Result<MimoArmax, IdentError> {
    let m = params.len();
    let n = params.first().map_or(0, |p| p.order());
    let q = (0..n)
        .map(|j| DMatrix::from_fn(m, m, |i, k| if i == k { params[i].a()[j] } else { 0.0 }))
        .collect();
    let p = (0..n)
        .map(|j| DMatrix::from_fn(m, n_inputs, |i, l| params[i].b()[l][j]))
        .collect();
    let d = region_c
        .iter()
        .map(|c| {
            (0..n)
                .map(|j| DMatrix::from_fn(m, m, |i, k| if i == k { c[i][j] } else { 0.0 }))
                .collect()
        })
        .collect();
    Ok(MimoArmax::new(q, p, d, lambda)?)
}

/// Fits one output from `θ_0` (or Hannan-Rissanen) and returns the fit and its prediction errors.
pub(crate) fn fit_miso(
    y: &[f64],
    inputs: &[&[f64]],
    order: usize,
    rows: &RowSet,
    init: Option<Vec<f64>>,
    config: &PemConfig,
    output_idx: usize,
) -> Result<(MisoArmaxFit, Vec<f64>), IdentError> {
    let scope = Scope {
        output_idx,
        region_idx: None,
    };
    let n_inputs = inputs.len();
    let n_params = order * (2 + n_inputs);
    if rows.len() <= n_params {
        return Err(IdentError::TooFewSamples {
            output_idx,
            region_idx: None,
            n_rows: rows.len(),
            required: n_params + 1,
        });
    }
    let theta0 = match init {
        Some(mut theta) => {
            let c_start = order * (1 + n_inputs);
            let c = super::init::stabilised(&theta[c_start..], config.stability_margin, scope)?;
            theta[c_start..].copy_from_slice(&c);
            theta
        }
        None => hannan_rissanen(y, inputs, order, rows, config, scope)?,
    };
    debug_assert!(poly::is_stable(
        &theta0[order * (1 + n_inputs)..],
        config.stability_margin
    ));
    let mut problem = PredictionProblem::new(
        y,
        inputs.to_vec(),
        [order, order, order],
        vec![rows.clone()],
        output_idx,
    );
    let (theta, summary) = minimise(&mut problem, theta0.clone(), config, scope)?;
    let eps = problem.residuals(&theta, 0).to_vec();
    let fit = MisoArmaxFit {
        params: MisoArmaxParams::from_theta(&theta, order, n_inputs),
        init: MisoArmaxParams::from_theta(&theta0, order, n_inputs),
        summary,
    };
    Ok((fit, eps))
}

pub(crate) fn check_config(order: usize, config: &PemConfig) -> Result<(), IdentError> {
    config.validate()?;
    check_order(order)?;
    if config.init_lags < order {
        return Err(IdentError::InvalidConfig {
            name: "init_lags (must be at least the order)",
            value: config.init_lags as f64,
        });
    }
    Ok(())
}

pub(crate) fn check_order(order: usize) -> Result<(), IdentError> {
    if order == 0 {
        return Err(IdentError::InvalidConfig {
            name: "order",
            value: 0.0,
        });
    }
    Ok(())
}

/// The output `output_idx` and all inputs of `data` as slices.
pub(crate) fn signals(
    data: &IoData,
    output_idx: usize,
) -> Result<(&[f64], Vec<&[f64]>), IdentError> {
    let y = data.output(output_idx).ok_or(IdentError::OutputIndex {
        output_idx,
        n_outputs: data.n_outputs(),
    })?;
    let inputs = (0..data.n_inputs()).filter_map(|l| data.input(l)).collect();
    Ok((y, inputs))
}

/// Cost rows `t >= order` with validated optional weights.
pub(crate) fn cost_rows(
    n_samples: usize,
    order: usize,
    weights: Option<&[f64]>,
) -> Result<RowSet, IdentError> {
    if let Some(w) = weights {
        if w.len() != n_samples {
            return Err(IdentError::Dimension {
                what: "weights vs samples",
                expected: n_samples,
                found: w.len(),
            });
        }
        if let Some((sample_idx, &value)) = w
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(IdentError::InvalidWeight {
                region_idx: 0,
                sample_idx,
                value,
            });
        }
    }
    Ok(RowSet::new(n_samples, order, weights))
}
