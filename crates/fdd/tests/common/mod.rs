//! Simulated plants shared by the cross-module tests: a three-output, two-input linear MIMO
//! ARMAX plant of order 2 (diagonal `Q`, full `P`) with three operating regions, each with its own
//! diagonal noise polynomial `D_i` and its own input level plateau, so that the region is visible
//! in `[u; y]` and the clusters of `[u; y]` are the regions (method.md §1.1, §1.4, §6).
//!
//! Raw signals are affine around an operating point: `Q(z) (y - y_op) = P(z) (u - u_op) +
//! D_{ℓ(t)}(z) d(t)` with `E[d d^T] = noise_scale^2 Λ`; the switched noise polynomial uses the
//! region of sample `t`, as the switched predictor of `fdd::ident::prediction_errors` does.

use fdd::data::IoData;
use fdd::model::MimoArmax;
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Number of outputs `m`.
pub(crate) const N_OUTPUTS: usize = 3;
/// Number of inputs `r`.
pub(crate) const N_INPUTS: usize = 2;
/// Number of regions `M`.
pub(crate) const N_REGIONS: usize = 3;
/// Polynomial order `n`.
pub(crate) const ORDER: usize = 2;

/// `[q_k1, q_k2]` of output `k` (stable, complex roots of radius 0.71, 0.63, 0.55).
const Q_COEFFS: [[f64; 2]; N_OUTPUTS] = [[-1.2, 0.5], [-1.0, 0.4], [-0.8, 0.3]];
/// `[p_kl,1, p_kl,2]` of output `k`, input `l`.
const P_COEFFS: [[[f64; 2]; N_INPUTS]; N_OUTPUTS] = [
    [[0.8, 0.3], [-0.5, 0.4]],
    [[0.3, 0.2], [0.6, -0.2]],
    [[-0.4, 0.5], [0.5, 0.3]],
];
/// Innovation variances `λ_k` at noise scale 1.
pub(crate) const LAMBDA: [f64; N_OUTPUTS] = [0.04, 0.02, 0.03];
/// Raw operating point of the outputs (the means of the raw outputs are close to these).
const OUTPUT_OP: [f64; N_OUTPUTS] = [100.0, 60.0, 40.0];
/// Raw operating point of the inputs.
const INPUT_OP: [f64; N_INPUTS] = [10.0, 5.0];
/// Input level plateau of each region, relative to the operating point; `u_1` increases with the
/// region index, so clusters sorted on feature 0 (`u_1`) carry the region's index.
const LEVELS: [[f64; N_INPUTS]; N_REGIONS] = [[-6.0, -4.0], [0.0, 0.0], [6.0, 4.0]];
/// Amplitude of the ±1 PRBS excitation on top of the level plateaus.
const EXCITATION: f64 = 0.5;
/// Samples simulated and dropped before a record starts (the plant settles at its first level).
const BURN_IN: usize = 300;

/// `[q_k1, q_k2]` of output `k`.
#[must_use]
pub(crate) fn q_coeffs(k: usize) -> [f64; 2] {
    Q_COEFFS[k]
}

/// `[δ_k1, δ_k2]` of output `k` in region `region_idx` (all minimum phase).
#[must_use]
pub(crate) fn noise_coeffs(region_idx: usize, k: usize) -> [f64; 2] {
    let kf = k as f64;
    match region_idx {
        0 => [0.6 - 0.1 * kf, 0.2],
        1 => [-0.3, 0.1 + 0.05 * kf],
        _ => [0.1 + 0.1 * kf, -0.4],
    }
}

/// The true plant: common `Q`, `P`, one diagonal `D_i` per region, `Λ_i = diag(LAMBDA)`.
#[must_use]
pub(crate) fn true_model() -> MimoArmax {
    let diag = |f: &dyn Fn(usize) -> f64| {
        DMatrix::from_fn(N_OUTPUTS, N_OUTPUTS, |r, c| if r == c { f(r) } else { 0.0 })
    };
    let q = (0..ORDER).map(|j| diag(&|k| Q_COEFFS[k][j])).collect();
    let p = (0..ORDER)
        .map(|j| DMatrix::from_fn(N_OUTPUTS, N_INPUTS, |k, l| P_COEFFS[k][l][j]))
        .collect();
    let d = (0..N_REGIONS)
        .map(|i| {
            (0..ORDER)
                .map(|j| diag(&|k| noise_coeffs(i, k)[j]))
                .collect()
        })
        .collect();
    let lambda = vec![diag(&|k| LAMBDA[k]); N_REGIONS];
    MimoArmax::new(q, p, d, lambda).unwrap()
}

/// `Q(z) y = P(z) u + D_{ℓ(t)}(z) d` from zero prehistory (full coefficient matrices).
#[must_use]
pub(crate) fn simulate(
    model: &MimoArmax,
    u: &DMatrix<f64>,
    d: &DMatrix<f64>,
    labels: &[usize],
) -> DMatrix<f64> {
    let m = model.n_outputs();
    let mut y = DMatrix::zeros(u.nrows(), m);
    for t in 0..u.nrows() {
        let d_t = model.d(labels[t]).unwrap();
        for k in 0..m {
            let mut v = d[(t, k)];
            for j in 1..=model.order().min(t) {
                let (q_j, p_j, d_tj) = (&model.q()[j - 1], &model.p()[j - 1], &d_t[j - 1]);
                for l in 0..u.ncols() {
                    v += p_j[(k, l)] * u[(t - j, l)];
                }
                for i in 0..m {
                    v += d_tj[(k, i)] * d[(t - j, i)] - q_j[(k, i)] * y[(t - j, i)];
                }
            }
            y[(t, k)] = v;
        }
    }
    y
}

/// One label per sample of a schedule of `(region, samples)` segments.
#[must_use]
pub(crate) fn schedule_labels(schedule: &[(usize, usize)]) -> Vec<usize> {
    schedule
        .iter()
        .flat_map(|&(region, len)| std::iter::repeat_n(region, len))
        .collect()
}

/// A simulated raw record with its truth.
pub(crate) struct Record {
    /// Raw inputs and outputs.
    pub(crate) raw: IoData,
    /// True region of every sample.
    pub(crate) labels: Vec<usize>,
}

/// Simulates the plant over `schedule` with seed `seed` and innovations scaled by `noise_scale`
/// (the excitation and the noise come from one seeded stream, so equal seeds give equal inputs
/// and noise shapes at every scale).
#[must_use]
pub(crate) fn record(schedule: &[(usize, usize)], seed: u64, noise_scale: f64) -> Record {
    let model = true_model();
    let mut full = vec![(schedule[0].0, BURN_IN)];
    full.extend_from_slice(schedule);
    let labels = schedule_labels(&full);
    let n = labels.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let u_dev = DMatrix::from_fn(n, N_INPUTS, |t, l| {
        let prbs = if rng.random::<bool>() { 1.0 } else { -1.0 };
        LEVELS[labels[t]][l] + EXCITATION * prbs
    });
    let d = DMatrix::from_fn(n, N_OUTPUTS, |_, k| {
        noise_scale * LAMBDA[k].sqrt() * rng.sample::<f64, _>(StandardNormal)
    });
    let y_dev = simulate(&model, &u_dev, &d, &labels);
    let keep = |mat: &DMatrix<f64>, op: &[f64]| {
        DMatrix::from_fn(n - BURN_IN, mat.ncols(), |t, c| {
            mat[(t + BURN_IN, c)] + op[c]
        })
    };
    let raw = IoData::unnamed(keep(&u_dev, &INPUT_OP), keep(&y_dev, &OUTPUT_OP), 1.0).unwrap();
    Record {
        raw,
        labels: labels[BURN_IN..].to_vec(),
    }
}

/// The clustering features `z(t) = [u(t); y(t)]` (`N x (r + m)`) of a record.
#[must_use]
pub(crate) fn features(data: &IoData) -> DMatrix<f64> {
    let (n, r, m) = (data.n_samples(), data.n_inputs(), data.n_outputs());
    DMatrix::from_fn(n, r + m, |t, c| {
        if c < r {
            data.inputs()[(t, c)]
        } else {
            data.outputs()[(t, c - r)]
        }
    })
}
