//! Residuals of a design on plant data, in % of the signal mean (decision 6), by the
//! explicit path (measured record -> normalisation -> generator) and by the superposition fast path
//! that the open-loop protocol uses.
//!
//! Every generator starts from the steady state of the mean of its first [`INIT_SAMPLES`] samples,
//! `x̂(0) = (I - A_c)^{-1} (B ū + K ȳ)`, so that a record starting at an operating point far from the
//! identification mean has no large start-up transient. `x̂(0)` is linear in the data, which keeps the residual
//! linear in the data: `r(clean + noise + fault) = r(clean) + r(noise) + r(fault)` exactly (up to
//! rounding), the identity the fast path relies on and the tests check.

use anyhow::Context;
use fdd::{Normalisation, ResidualGenerator};
use nalgebra::{DMatrix, DVector};
use turbine::{N_INPUTS, N_OUTPUTS, NoiseSigmas, NoiseStream, Record, Trajectory};

/// Samples averaged for the steady-state initial observer state.
pub const INIT_SAMPLES: usize = 20;

/// A generator with what turns its residuals into % of the signal means.
#[derive(Debug, Clone)]
pub struct Residualiser {
    /// The generator (normalised units).
    pub generator: ResidualGenerator,
    /// `(I - A_c)^{-1} [B K]`: the steady state of a constant sample `[u; y]`.
    steady_gain: DMatrix<f64>,
    /// Per output: % of the mean per normalised unit.
    pct_per_unit: [f64; N_OUTPUTS],
    /// Normalisation of the identification data.
    norm: Normalisation,
}

impl Residualiser {
    /// Wraps `generator`; `norm` is the normalisation of the identification data.
    pub fn new(generator: ResidualGenerator, norm: &Normalisation) -> anyhow::Result<Self> {
        let n_x = generator.n_states();
        let a_c = generator.a_c();
        let lhs = DMatrix::<f64>::identity(n_x, n_x) - a_c;
        let mut rhs = DMatrix::zeros(n_x, N_INPUTS + N_OUTPUTS);
        rhs.columns_mut(0, N_INPUTS).copy_from(generator.b());
        rhs.columns_mut(N_INPUTS, N_OUTPUTS)
            .copy_from(generator.k());
        let steady_gain = lhs
            .lu()
            .solve(&rhs)
            .context("I - A_c is singular: the residual generator has a pole at z = 1")?;
        let mut pct_per_unit = [0.0; N_OUTPUTS];
        for (k, pct) in pct_per_unit.iter_mut().enumerate() {
            *pct = norm
                .output_pct_per_unit(k)
                .with_context(|| format!("output {k}"))?;
        }
        Ok(Self {
            generator,
            steady_gain,
            pct_per_unit,
            norm: norm.clone(),
        })
    }

    /// Residuals (`N x m`, % of mean) of normalised-unit data `u` (`N x r`), `y` (`N x m`), the
    /// generator starting from the steady state of the mean of the first samples.
    pub fn run_normalised(
        &self,
        u: &DMatrix<f64>,
        y: &DMatrix<f64>,
    ) -> anyhow::Result<DMatrix<f64>> {
        let n_init = u.nrows().min(INIT_SAMPLES);
        let mut first = DVector::zeros(N_INPUTS + N_OUTPUTS);
        for t in 0..n_init {
            for l in 0..N_INPUTS {
                first[l] += u[(t, l)] / n_init as f64;
            }
            for k in 0..N_OUTPUTS {
                first[N_INPUTS + k] += y[(t, k)] / n_init as f64;
            }
        }
        let x0 = &self.steady_gain * first;
        let mut state = self
            .generator
            .state_from(x0.as_slice())
            .context("initial observer state")?;
        let mut res = self
            .generator
            .run_from(&mut state, u, y)
            .context("running the residual generator")?;
        for (k, mut col) in res.column_iter_mut().enumerate() {
            col *= self.pct_per_unit[k];
        }
        Ok(res)
    }

    /// Residuals of raw (SI) inputs and outputs, normalised with the identification statistics.
    pub fn run_raw(&self, u: &DMatrix<f64>, y: &DMatrix<f64>) -> anyhow::Result<DMatrix<f64>> {
        let (u_n, y_n) = self.normalise(u, y, true);
        self.run_normalised(&u_n, &y_n)
    }

    /// Residuals of a measured record (explicit path).
    pub fn run_record(&self, record: &Record) -> anyhow::Result<DMatrix<f64>> {
        let (u, y) = columns_to_matrices(&record.measured_inputs, &record.measured_outputs);
        self.run_raw(&u, &y)
    }

    /// Residuals of the noise-free trajectory (commanded inputs, true outputs).
    pub fn run_clean(&self, trajectory: &Trajectory) -> anyhow::Result<DMatrix<f64>> {
        let (u, y) = columns_to_matrices(&trajectory.commanded_inputs, &trajectory.true_outputs);
        self.run_raw(&u, &y)
    }

    /// Residuals of measurement noise alone (seed `seed`, `n_samples` samples): the linear part of
    /// the generator applied to the noise in normalised units.
    pub fn run_noise(&self, noise: &NoiseMatrices) -> anyhow::Result<DMatrix<f64>> {
        let (u_n, y_n) = self.normalise(&noise.u, &noise.y, false);
        self.run_normalised(&u_n, &y_n)
    }

    /// Residual response to a unit step of 1 % of `mean_abs` on output `output_idx` from sample
    /// `onset_idx` on (`n_samples` samples): the superposition unit of an additive sensor bias.
    pub fn sensor_step_response(
        &self,
        output_idx: usize,
        mean_abs: f64,
        onset_idx: usize,
        n_samples: usize,
    ) -> anyhow::Result<DMatrix<f64>> {
        let u = DMatrix::zeros(n_samples, N_INPUTS);
        let mut y = DMatrix::zeros(n_samples, N_OUTPUTS);
        for t in onset_idx..n_samples {
            y[(t, output_idx)] = mean_abs / 100.0;
        }
        let (u_n, y_n) = self.normalise(&u, &y, false);
        self.run_normalised(&u_n, &y_n)
    }

    /// Maps raw units to normalised units; `affine = false` applies only the scaling (for noise and
    /// fault increments, which have no mean).
    fn normalise(
        &self,
        u: &DMatrix<f64>,
        y: &DMatrix<f64>,
        affine: bool,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let mut u_n = u.clone();
        for (l, mut col) in u_n.column_iter_mut().enumerate() {
            let stats = &self.norm.inputs()[l];
            let shift = if affine { stats.mean } else { 0.0 };
            col.apply(|v| *v = (*v - shift) / stats.std);
        }
        let mut y_n = y.clone();
        for (k, mut col) in y_n.column_iter_mut().enumerate() {
            let stats = &self.norm.outputs()[k];
            let shift = if affine { stats.mean } else { 0.0 };
            col.apply(|v| *v = (*v - shift) / stats.std);
        }
        (u_n, y_n)
    }
}

/// Measurement noise of one seed in raw units: exactly what `turbine::measure` adds.
#[derive(Debug, Clone)]
pub struct NoiseMatrices {
    /// Input noise, `N x r`.
    pub u: DMatrix<f64>,
    /// Output noise, `N x m`.
    pub y: DMatrix<f64>,
}

impl NoiseMatrices {
    /// Draws `n_samples` samples of the noise stream `seed` (the stream `turbine::measure` uses).
    #[must_use]
    pub fn draw(sigmas: &NoiseSigmas, seed: u64, n_samples: usize) -> Self {
        let mut stream = NoiseStream::new(sigmas, seed);
        let mut u = DMatrix::zeros(n_samples, N_INPUTS);
        let mut y = DMatrix::zeros(n_samples, N_OUTPUTS);
        for t in 0..n_samples {
            let sample = stream.next_sample();
            for l in 0..N_INPUTS {
                u[(t, l)] = sample[l];
            }
            for k in 0..N_OUTPUTS {
                y[(t, k)] = sample[N_INPUTS + k];
            }
        }
        Self { u, y }
    }
}

/// Column vectors (one per channel) to `N x r` and `N x m` matrices.
#[must_use]
pub fn columns_to_matrices(
    inputs: &[Vec<f64>; N_INPUTS],
    outputs: &[Vec<f64>; N_OUTPUTS],
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = outputs[0].len();
    let u = DMatrix::from_fn(n, N_INPUTS, |t, l| inputs[l][t]);
    let y = DMatrix::from_fn(n, N_OUTPUTS, |t, k| outputs[k][t]);
    (u, y)
}

/// Mean square per column over rows `from..`, %² (Table 1).
#[must_use]
pub fn mean_squares(residuals: &DMatrix<f64>, from: usize) -> Vec<f64> {
    residuals
        .column_iter()
        .map(|col| {
            let tail = col.rows_range(from.min(col.len())..);
            if tail.is_empty() {
                f64::NAN
            } else {
                tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64
            }
        })
        .collect()
}
