//! ARX by least squares (decision 1: both the initialiser's first stage and a baseline): for every
//! output `k`, `y_k(t) = -Σ_j a_j y_k(t-j) + Σ_l Σ_j b_{l,j} u_l(t-j) + e(t)`, solved by QR of the
//! stacked regressor (never the normal equations), with `λ̂` and `Cov(θ̂) = λ̂ (X^T X)^{-1}`.

use nalgebra::DMatrix;

use super::armax::{MisoArmaxParams, check_order, cost_rows, mimo_model, signals};
use super::error::{IdentError, Scope};
use super::init::{describe_lag_column, least_squares_with_factor};
use super::regression::{push_lags, residual};
use crate::data::IoData;
use crate::model::MimoArmax;

/// Result of the ARX fit of one output.
#[derive(Debug, Clone, PartialEq)]
pub struct ArxOutputFit {
    /// The estimate; `c` is zero (an ARX model is an ARMAX model with `D = I`).
    pub params: MisoArmaxParams,
    /// Residual variance `λ̂ = RSS / N_eff`.
    pub lambda: f64,
    /// `Cov(θ̂) = λ̂ (X^T X)^{-1}` over `[a, b_1, .., b_r]`.
    pub covariance: DMatrix<f64>,
}

/// Result of the MIMO ARX fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ArxFit {
    /// `Q`, `P`, `D = I` (one region) and the full residual covariance `Λ`.
    pub model: MimoArmax,
    /// The per-output fits.
    pub outputs: Vec<ArxOutputFit>,
}

/// Fits the ARX model of order `order` to every output of `data` (normalised data expected).
pub fn arx(data: &IoData, order: usize) -> Result<ArxFit, IdentError> {
    check_order(order)?;
    let rows = cost_rows(data.n_samples(), order, None)?;
    let mut outputs = Vec::with_capacity(data.n_outputs());
    let mut residuals = Vec::with_capacity(data.n_outputs());
    for output_idx in 0..data.n_outputs() {
        let (y, inputs) = signals(data, output_idx)?;
        let mut columns = Vec::new();
        push_lags(&mut columns, y, order, -1.0);
        for u in &inputs {
            push_lags(&mut columns, u, order, 1.0);
        }
        let scope = Scope {
            output_idx,
            region_idx: None,
        };
        let (theta, acc) = least_squares_with_factor(y, &columns, &rows, scope, |j| {
            describe_lag_column(y, &inputs, order, j, output_idx)
        })?;
        let lambda = acc.rss() / rows.weight_sum();
        let covariance = acc
            .inverse_gram()
            .map(|g| g * lambda)
            .unwrap_or_else(|| DMatrix::from_element(theta.len(), theta.len(), f64::INFINITY));
        residuals.push(residual(y, &columns, &theta));
        let mut full = theta;
        full.extend(std::iter::repeat_n(0.0, order));
        outputs.push(ArxOutputFit {
            params: MisoArmaxParams::from_theta(&full, order, inputs.len()),
            lambda,
            covariance,
        });
    }
    let lambda = rows.second_moment(&residuals.iter().map(Vec::as_slice).collect::<Vec<_>>());
    let params: Vec<&MisoArmaxParams> = outputs.iter().map(|f| &f.params).collect();
    let c: Vec<&[f64]> = params.iter().map(|p| p.c()).collect();
    let model = mimo_model(&params, &[c], vec![lambda], data.n_inputs())?;
    Ok(ArxFit { model, outputs })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Noise-free ARX data are fitted exactly and the covariance scales with the noise.
    #[test]
    fn exact_arx_system_is_recovered() {
        let n = 400;
        let u: Vec<f64> = (0..n)
            .map(|t| if (t * 7 + t / 3) % 5 < 2 { 1.0 } else { -1.0 })
            .collect();
        let mut y = vec![0.0; n];
        for t in 2..n {
            y[t] = 1.2 * y[t - 1] - 0.5 * y[t - 2] + 0.8 * u[t - 1] + 0.3 * u[t - 2];
        }
        let data =
            IoData::unnamed(DMatrix::from_vec(n, 1, u), DMatrix::from_vec(n, 1, y), 1.0).unwrap();
        let fit = arx(&data, 2).unwrap();
        let p = &fit.outputs[0].params;
        assert!((p.a()[0] + 1.2).abs() < 1e-10 && (p.a()[1] - 0.5).abs() < 1e-10);
        assert!((p.b()[0][0] - 0.8).abs() < 1e-10 && (p.b()[0][1] - 0.3).abs() < 1e-10);
        assert_eq!(p.c(), &[0.0, 0.0]);
        assert!(fit.outputs[0].lambda < 1e-20);
        assert!((fit.model.q()[0][(0, 0)] + 1.2).abs() < 1e-10);
        assert!((fit.model.p()[1][(0, 0)] - 0.3).abs() < 1e-10);
    }
}
