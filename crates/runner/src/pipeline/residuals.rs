//! Residuals of a design on plant data, in % of the signal mean (decision 6), by the
//! explicit path (measured record -> normalisation -> generator) and by the superposition fast path
//! that the open-loop protocol uses. [`Residualiser`] works for any `r >= 1` inputs and
//! `m >= 1` outputs (the turbine's 2 x 6, or a user's measured plant); only the noise draws and the
//! record adapters ([`NoiseMatrices`], [`Residualiser::run_record`]) are the turbine's.
//!
//! Every generator starts from the steady state of the mean of its first [`INIT_SAMPLES`] samples,
//! `x̂(0) = (I - A_c)^{-1} (B ū + K ȳ)`, so that a record starting at an operating point far from the
//! identification mean has no large start-up transient. `x̂(0)` is linear in the data, which keeps the residual
//! linear in the data: `r(clean + noise + fault) = r(clean) + r(noise) + r(fault)` exactly (up to
//! rounding), the identity the fast path relies on and the tests check.

use crate::design::{Design, PerDesign};
use anyhow::Context;
use fdd::data::ChannelStats;
use fdd::{Normalisation, ResidualGenerator};
use nalgebra::{DMatrix, DVector};
use turbine::{N_INPUTS, N_OUTPUTS, NoiseSigmas, NoiseStream, Record, Trajectory};

/// Samples averaged for the steady-state initial observer state.
pub const INIT_SAMPLES: usize = 20;

/// A generator with what turns its residuals into % of the signal means, for any plant with
/// `r >= 1` inputs and `m >= 1` outputs (one residual per output: `W` is `m x m`).
#[derive(Debug, Clone)]
pub struct Residualiser {
    /// The generator (normalised units).
    pub generator: ResidualGenerator,
    /// `(I - A_c)^{-1} [B K]`: the steady state of a constant sample `[u; y]`.
    steady_gain: DMatrix<f64>,
    /// Per output: % of the mean per normalised unit.
    pct_per_unit: Vec<f64>,
    /// Normalisation of the identification data.
    norm: Normalisation,
}

impl Residualiser {
    /// Wraps `generator`; `norm` is the normalisation of the identification data.
    ///
    /// # Errors
    /// When `norm` does not have the generator's `r` inputs and `m` outputs, the generator does
    /// not have one residual per output (`W` of `m` rows), an output mean is zero (its % is
    /// undefined) or `I - A_c` is singular.
    pub fn new(generator: ResidualGenerator, norm: &Normalisation) -> anyhow::Result<Self> {
        let (r, m) = (generator.n_inputs(), generator.n_outputs());
        if norm.inputs().len() != r || norm.outputs().len() != m {
            anyhow::bail!(
                "the normalisation has {} inputs and {} outputs, the residual generator {r} and {m}",
                norm.inputs().len(),
                norm.outputs().len()
            );
        }
        if generator.n_residuals() != m {
            anyhow::bail!(
                "residuals in % of the signal means need one residual per output: W has {} rows, the model {m} outputs",
                generator.n_residuals()
            );
        }
        let n_x = generator.n_states();
        let lhs = DMatrix::<f64>::identity(n_x, n_x) - generator.a_c();
        let mut rhs = DMatrix::zeros(n_x, r + m);
        rhs.columns_mut(0, r).copy_from(generator.b());
        rhs.columns_mut(r, m).copy_from(generator.k());
        let steady_gain = lhs
            .lu()
            .solve(&rhs)
            .context("I - A_c is singular: the residual generator has a pole at z = 1")?;
        let pct_per_unit = (0..m)
            .map(|k| {
                norm.output_pct_per_unit(k)
                    .with_context(|| format!("output {k}"))
            })
            .collect::<anyhow::Result<Vec<f64>>>()?;
        Ok(Self {
            generator,
            steady_gain,
            pct_per_unit,
            norm: norm.clone(),
        })
    }

    /// Number of inputs `r`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.generator.n_inputs()
    }

    /// Number of outputs (and residuals) `m`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.generator.n_outputs()
    }

    /// The normalisation of the identification data.
    #[must_use]
    pub fn normalisation(&self) -> &Normalisation {
        &self.norm
    }

    /// Residuals (`N x m`, % of mean) of normalised-unit data `u` (`N x r`), `y` (`N x m`), the
    /// generator starting from the steady state of the mean of the first samples.
    pub fn run_normalised(
        &self,
        u: &DMatrix<f64>,
        y: &DMatrix<f64>,
    ) -> anyhow::Result<DMatrix<f64>> {
        let (r, m) = (self.n_inputs(), self.n_outputs());
        check_widths(u, y, r, m)?;
        let n_init = u.nrows().min(INIT_SAMPLES);
        let mut first = DVector::zeros(r + m);
        for t in 0..n_init {
            for l in 0..r {
                first[l] += u[(t, l)] / n_init as f64;
            }
            for k in 0..m {
                first[r + k] += y[(t, k)] / n_init as f64;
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
        for (mut col, pct) in res.column_iter_mut().zip(&self.pct_per_unit) {
            col *= *pct;
        }
        Ok(res)
    }

    /// Residuals of raw (SI) inputs and outputs, normalised with the identification statistics.
    pub fn run_raw(&self, u: &DMatrix<f64>, y: &DMatrix<f64>) -> anyhow::Result<DMatrix<f64>> {
        let (u_n, y_n) = self.normalise(u, y, true)?;
        self.run_normalised(&u_n, &y_n)
    }

    /// [`Self::run_raw`] of every design of `designs` on one record, normalising the data once
    /// for the designs that share the first design's normalisation (every design of one
    /// identification does): the same numbers as `run_raw` per design, without two copies of
    /// the record.
    ///
    /// # Errors
    /// As [`Self::run_raw`], naming the design.
    pub fn run_raw_all(
        designs: &PerDesign<Self>,
        u: &DMatrix<f64>,
        y: &DMatrix<f64>,
    ) -> anyhow::Result<PerDesign<DMatrix<f64>>> {
        let shared = &designs[Design::ALL[0]];
        let (u_n, y_n) = shared.normalise(u, y, true)?;
        PerDesign::try_from_fn(|design| {
            let residualiser = &designs[design];
            let res = if residualiser.norm == shared.norm {
                residualiser.run_normalised(&u_n, &y_n)
            } else {
                residualiser.run_raw(u, y)
            };
            res.with_context(|| format!("residuals of the {} design", design.name()))
        })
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
        let (u_n, y_n) = self.normalise(&noise.u, &noise.y, false)?;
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
        let increment: Vec<f64> = (0..n_samples)
            .map(|t| {
                if t >= onset_idx {
                    mean_abs / 100.0
                } else {
                    0.0
                }
            })
            .collect();
        self.sensor_response(output_idx, &increment)
    }

    /// Residual response to an additive increment `increment[t]` (raw units, one value per sample)
    /// of output `output_idx`: the superposition unit of any additive sensor fault (bias, drift,
    /// intermittent bias).
    pub fn sensor_response(
        &self,
        output_idx: usize,
        increment: &[f64],
    ) -> anyhow::Result<DMatrix<f64>> {
        let n_samples = increment.len();
        let (r, m) = (self.n_inputs(), self.n_outputs());
        if output_idx >= m {
            anyhow::bail!("output {output_idx} does not exist (the model has {m})");
        }
        let u = DMatrix::zeros(n_samples, r);
        let mut y = DMatrix::zeros(n_samples, m);
        for (t, v) in increment.iter().enumerate() {
            y[(t, output_idx)] = *v;
        }
        let (u_n, y_n) = self.normalise(&u, &y, false)?;
        self.run_normalised(&u_n, &y_n)
    }

    /// Maps raw units to normalised units; `affine = false` applies only the scaling (for noise and
    /// fault increments, which have no mean).
    fn normalise(
        &self,
        u: &DMatrix<f64>,
        y: &DMatrix<f64>,
        affine: bool,
    ) -> anyhow::Result<(DMatrix<f64>, DMatrix<f64>)> {
        check_widths(u, y, self.n_inputs(), self.n_outputs())?;
        let scale = |m: &DMatrix<f64>, stats: &[ChannelStats]| {
            let mut out = m.clone();
            for (mut col, s) in out.column_iter_mut().zip(stats) {
                let shift = if affine { s.mean } else { 0.0 };
                col.apply(|v| *v = (*v - shift) / s.std);
            }
            out
        };
        Ok((scale(u, self.norm.inputs()), scale(y, self.norm.outputs())))
    }
}

/// Checks that `u` is `N x r` and `y` is `N x m`.
fn check_widths(u: &DMatrix<f64>, y: &DMatrix<f64>, r: usize, m: usize) -> anyhow::Result<()> {
    if u.ncols() != r || y.ncols() != m || u.nrows() != y.nrows() {
        anyhow::bail!(
            "data of {} x {} inputs and {} x {} outputs for a model of {r} inputs and {m} outputs",
            u.nrows(),
            u.ncols(),
            y.nrows(),
            y.ncols()
        );
    }
    Ok(())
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

/// Column vectors (one per channel, all of the outputs' length) to `N x r` and `N x m` matrices.
#[must_use]
pub fn columns_to_matrices(
    inputs: &[Vec<f64>],
    outputs: &[Vec<f64>],
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = outputs.first().map_or(0, Vec::len);
    let matrix = |columns: &[Vec<f64>]| {
        let mut m = DMatrix::zeros(n, columns.len());
        for (mut col, values) in m.column_iter_mut().zip(columns) {
            for (dst, src) in col.iter_mut().zip(values) {
                *dst = *src;
            }
        }
        m
    };
    (matrix(inputs), matrix(outputs))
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
