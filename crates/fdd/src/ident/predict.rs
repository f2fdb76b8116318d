//! Simulation and one-step-ahead prediction with a [`MimoArmax`] model (method.md §0, §1.2), for
//! validation: `Q(z) ŷ = P(z) u` (noise-free simulation) and `D_i(z) ε = Q(z) y - P(z) u`
//! (prediction errors, `ŷ = y - ε`), with zero initial conditions and full coefficient matrices.
//!
//! With region labels the predictor switches: `ε(t) = v(t) - Σ_j D_{ℓ(t),j} ε(t-j)` uses the noise
//! polynomial of the region of sample `t`, as an online predictor would.

use nalgebra::DMatrix;

use super::error::IdentError;
use crate::data::IoData;
use crate::model::MimoArmax;

/// Noise-free simulation `Q(z) ŷ(t) = P(z) u(t)` for an `N x r` input matrix; returns `N x m`.
pub fn simulate(model: &MimoArmax, inputs: &DMatrix<f64>) -> Result<DMatrix<f64>, IdentError> {
    if inputs.ncols() != model.n_inputs() {
        return Err(IdentError::Dimension {
            what: "input columns vs model inputs",
            expected: model.n_inputs(),
            found: inputs.ncols(),
        });
    }
    let (n, m) = (inputs.nrows(), model.n_outputs());
    let mut y = DMatrix::zeros(n, m);
    for t in 0..n {
        for (j, (q_j, p_j)) in model.q().iter().zip(model.p()).enumerate() {
            let lag = j + 1;
            if t < lag {
                break;
            }
            for k in 0..m {
                let mut s = 0.0;
                for i in 0..m {
                    s -= q_j[(k, i)] * y[(t - lag, i)];
                }
                for l in 0..inputs.ncols() {
                    s += p_j[(k, l)] * inputs[(t - lag, l)];
                }
                y[(t, k)] += s;
            }
        }
    }
    Ok(y)
}

/// One-step-ahead prediction errors `ε` (`N x m`) of `model` on `data`; without labels every
/// sample uses region 0, with labels sample `t` uses `D_{ℓ(t)}`.
pub fn prediction_errors(
    model: &MimoArmax,
    data: &IoData,
    labels: Option<&[usize]>,
) -> Result<DMatrix<f64>, IdentError> {
    check_data(model, data)?;
    let n = data.n_samples();
    if let Some(labels) = labels {
        if labels.len() != n {
            return Err(IdentError::Dimension {
                what: "labels vs samples",
                expected: n,
                found: labels.len(),
            });
        }
        if let Some((sample_idx, &label)) = labels
            .iter()
            .enumerate()
            .find(|(_, l)| **l >= model.n_regions())
        {
            return Err(IdentError::Label {
                sample_idx,
                label,
                n_regions: model.n_regions(),
            });
        }
    }
    let m = model.n_outputs();
    let (y, u) = (data.outputs(), data.inputs());
    // Equation error v = Q(z) y - P(z) u.
    let mut eps = y.clone();
    for t in 0..n {
        for (j, (q_j, p_j)) in model.q().iter().zip(model.p()).enumerate() {
            let lag = j + 1;
            if t < lag {
                break;
            }
            for k in 0..m {
                let mut s = 0.0;
                for i in 0..m {
                    s += q_j[(k, i)] * y[(t - lag, i)];
                }
                for l in 0..u.ncols() {
                    s -= p_j[(k, l)] * u[(t - lag, l)];
                }
                eps[(t, k)] += s;
            }
        }
    }
    // ε(t) = v(t) - Σ_j D_{ℓ(t),j} ε(t-j), in place (ε(t-j) is final when sample t is reached).
    for t in 0..n {
        let region = labels.and_then(|l| l.get(t).copied()).unwrap_or(0);
        let Some(d) = model.d(region) else { continue };
        for (j, d_j) in d.iter().enumerate() {
            let lag = j + 1;
            if t < lag {
                break;
            }
            for k in 0..m {
                let mut s = 0.0;
                for i in 0..m {
                    s += d_j[(k, i)] * eps[(t - lag, i)];
                }
                eps[(t, k)] -= s;
            }
        }
    }
    Ok(eps)
}

/// One-step-ahead predictions `ŷ = y - ε` (`N x m`), see [`prediction_errors`].
pub fn predict_one_step(
    model: &MimoArmax,
    data: &IoData,
    labels: Option<&[usize]>,
) -> Result<DMatrix<f64>, IdentError> {
    Ok(data.outputs() - prediction_errors(model, data, labels)?)
}

pub(crate) fn check_data(model: &MimoArmax, data: &IoData) -> Result<(), IdentError> {
    if data.n_outputs() != model.n_outputs() {
        return Err(IdentError::Dimension {
            what: "data outputs vs model outputs",
            expected: model.n_outputs(),
            found: data.n_outputs(),
        });
    }
    if data.n_inputs() != model.n_inputs() {
        return Err(IdentError::Dimension {
            what: "data inputs vs model inputs",
            expected: model.n_inputs(),
            found: data.n_inputs(),
        });
    }
    Ok(())
}
