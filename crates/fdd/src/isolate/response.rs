//! The fault-to-residual transfer of a residual generator for each fault hypothesis (method.md
//! §3.1): with the fault directions `R1`, `R2` of [`FaultDirections`] the estimation error obeys
//! `e(t+1) = A_c e + (R1 - K R2) f` and the residual is `r = H e + W R2 f`, so a unit step of
//! hypothesis `j` starting at lag `τ = 0` from `e(0) = 0` gives the **dynamic signature**
//!
//! `g_j(0) = W R2 e_j`,  `g_j(τ) = W R2 e_j + H Σ_{i<τ} A_c^i (R1 - K R2) e_j`,
//!
//! and the **static signature** (the step response at `τ → ∞`, the DC gain of `G_f` of §3.6)
//! `G_f(1) e_j = W R2 e_j + H (I - A_c)^{-1} (R1 - K R2) e_j`.
//!
//! Because every residual generator is linear, the residual of a run with a step fault of size
//! `f` from sample `t_f` is the fault-free residual plus `f g_j(t - t_f)` (the superposition of
//! decision 8). [`FaultResponse`] can also hold measured unit responses (for example an actuator
//! fault through a non-linear plant: the response of the faulty run minus the fault-free run,
//! per unit size), so that the isolation schemes work on the plant's signatures as well as the
//! model's.

use nalgebra::DMatrix;

use crate::isolate::IsolateError;
use crate::isolate::error::check_matrix;
use crate::norms::{TransferMatrix, dc_gain};
use crate::observer::{FaultDirections, FaultSignal, ResidualGenerator};

/// Step responses and static gains of `s` fault hypotheses on `p` residual components.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultResponse {
    signals: Vec<FaultSignal>,
    /// One `L x p` matrix per hypothesis: row `τ` is `g_j(τ)`.
    step: Vec<DMatrix<f64>>,
    /// `p x s`: column `j` is the static signature of hypothesis `j`.
    dc: DMatrix<f64>,
}

impl FaultResponse {
    /// The model-based signatures of `generator` for the hypotheses `faults`, over
    /// `n_samples` lags (`τ = 0 .. n_samples - 1`), in the generator's residual units per unit
    /// fault (the units of the fault direction: normalised units of the faulty signal for the
    /// directions of [`FaultDirections`]).
    ///
    /// # Errors
    /// [`IsolateError::Parameter`] for `n_samples = 0`, [`IsolateError::Norm`] for a shape
    /// mismatch between `faults` and `generator`, an unstable generator or a singular `I - A_c`.
    pub fn from_generator(
        generator: &ResidualGenerator,
        faults: &FaultDirections,
        n_samples: usize,
    ) -> Result<Self, IsolateError> {
        if n_samples == 0 {
            return Err(IsolateError::Parameter {
                name: "n_samples",
                value: 0.0,
                valid: "at least 1",
            });
        }
        let transfer = TransferMatrix::fault(generator, faults)?;
        let dc = dc_gain(&transfer)?;
        let (n_x, s, p) = (
            transfer.n_states(),
            transfer.n_inputs(),
            transfer.n_outputs(),
        );
        let mut step = vec![DMatrix::zeros(n_samples, p); s];
        let mut e = DMatrix::zeros(n_x, s);
        for tau in 0..n_samples {
            let r = transfer.c() * &e + transfer.d();
            for (j, g_j) in step.iter_mut().enumerate() {
                g_j.row_mut(tau).copy_from(&r.column(j).transpose());
            }
            e = transfer.a() * e + transfer.b();
        }
        Ok(Self {
            signals: faults.signals().to_vec(),
            step,
            dc,
        })
    }

    /// Signatures given directly: `step[j]` is the `L x p` step response of hypothesis `j`
    /// (row `τ` = lag `τ` from the onset) and column `j` of `dc` (`p x s`) its static gain.
    ///
    /// # Errors
    /// [`IsolateError::NoHypothesis`] for no signal, [`IsolateError::Length`] if the lists differ
    /// in length, [`IsolateError::Shape`] or [`IsolateError::NonFinite`] for a bad matrix (all
    /// step responses must share one shape with `L, p >= 1`).
    pub fn new(
        signals: Vec<FaultSignal>,
        step: Vec<DMatrix<f64>>,
        dc: DMatrix<f64>,
    ) -> Result<Self, IsolateError> {
        let Some(first) = step.first() else {
            return Err(IsolateError::NoHypothesis);
        };
        if signals.len() != step.len() {
            return Err(IsolateError::Length {
                name: "fault signals",
                len: signals.len(),
                expected: step.len(),
            });
        }
        let (n_samples, p) = first.shape();
        if n_samples == 0 || p == 0 {
            return Err(IsolateError::Shape {
                name: "step response",
                rows: n_samples,
                cols: p,
                expected_rows: n_samples.max(1),
                expected_cols: p.max(1),
            });
        }
        for g_j in &step {
            check_matrix("step response", g_j, n_samples, p)?;
        }
        check_matrix("static gain", &dc, p, step.len())?;
        Ok(Self { signals, step, dc })
    }

    /// Measured unit responses (`L x p` each) with the last sample taken as the static gain:
    /// for responses long enough to have settled.
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn from_steps(
        signals: Vec<FaultSignal>,
        step: Vec<DMatrix<f64>>,
    ) -> Result<Self, IsolateError> {
        let n_cols = step.len();
        let p = step.first().map_or(0, DMatrix::ncols);
        let mut dc = DMatrix::zeros(p, n_cols);
        for (j, g_j) in step.iter().enumerate() {
            if let Some(last) = g_j.nrows().checked_sub(1)
                && g_j.ncols() == p
            {
                dc.set_column(j, &g_j.row(last).transpose());
            }
        }
        Self::new(signals, step, dc)
    }

    /// The hypotheses, one per column.
    #[must_use]
    pub fn signals(&self) -> &[FaultSignal] {
        &self.signals
    }

    /// Number of hypotheses `s`.
    #[must_use]
    pub fn n_hypotheses(&self) -> usize {
        self.signals.len()
    }

    /// Number of residual components `p`.
    #[must_use]
    pub fn n_components(&self) -> usize {
        self.dc.nrows()
    }

    /// Number of lags `L` of the step responses.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.step.first().map_or(0, DMatrix::nrows)
    }

    /// The `L x p` step response `g_j(τ)` of hypothesis `j`, or `None` out of range.
    #[must_use]
    pub fn step_response(&self, hypothesis_idx: usize) -> Option<&DMatrix<f64>> {
        self.step.get(hypothesis_idx)
    }

    /// The static signature matrix `G_f(1)` (`p x s`, residual shift per unit fault at steady
    /// state).
    #[must_use]
    pub fn dc_gain(&self) -> &DMatrix<f64> {
        &self.dc
    }

    /// The peak signature matrix (`p x s`): `max_τ |g_ij(τ)|` over the window, which also sees
    /// a residual that responds only transiently.
    #[must_use]
    pub fn peak_gain(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.n_components(), self.n_hypotheses(), |i, j| {
            self.step.get(j).map_or(0.0, |g_j| g_j.column(i).amax())
        })
    }

    /// The same signatures with residual component `i` multiplied by `scale[i]` (for residuals
    /// reported in other units, e.g. % of the signal mean).
    ///
    /// # Errors
    /// [`IsolateError::Length`] or [`IsolateError::Parameter`] for a bad scale.
    pub fn scale_residuals(&self, scale: &[f64]) -> Result<Self, IsolateError> {
        check_scale("residual scale", scale, self.n_components())?;
        let mut res = self.clone();
        for g_j in &mut res.step {
            for (mut col, &c) in g_j.column_iter_mut().zip(scale) {
                col *= c;
            }
        }
        for (mut row, &c) in res.dc.row_iter_mut().zip(scale) {
            row *= c;
        }
        Ok(res)
    }

    /// The same signatures per `1 / scale[j]` units of fault `j`: the response to a fault of
    /// `scale[j]` direction units becomes the unit, so sizes are then estimated in the new
    /// units (e.g. `scale[j]` = normalised units per 1 % of the signal mean gives sizes in %).
    ///
    /// # Errors
    /// [`IsolateError::Length`] or [`IsolateError::Parameter`] for a bad scale.
    pub fn scale_faults(&self, scale: &[f64]) -> Result<Self, IsolateError> {
        check_scale("fault scale", scale, self.n_hypotheses())?;
        let mut res = self.clone();
        for (g_j, &c) in res.step.iter_mut().zip(scale) {
            *g_j *= c;
        }
        for (mut col, &c) in res.dc.column_iter_mut().zip(scale) {
            col *= c;
        }
        Ok(res)
    }

    /// The hypotheses `indices` only, in that order.
    ///
    /// # Errors
    /// [`IsolateError::NoHypothesis`] for an empty list, [`IsolateError::Parameter`] for an
    /// index out of range.
    pub fn select(&self, indices: &[usize]) -> Result<Self, IsolateError> {
        let mut signals = Vec::with_capacity(indices.len());
        let mut step = Vec::with_capacity(indices.len());
        for &j in indices {
            let (Some(signal), Some(g_j)) = (self.signals.get(j), self.step.get(j)) else {
                return Err(IsolateError::Parameter {
                    name: "hypothesis index",
                    value: j as f64,
                    valid: "below the number of hypotheses",
                });
            };
            signals.push(*signal);
            step.push(g_j.clone());
        }
        let dc = self.dc.select_columns(indices);
        Self::new(signals, step, dc)
    }

    /// Replaces the signatures (same shapes, checked by the caller).
    pub(crate) fn with_parts(&self, step: Vec<DMatrix<f64>>, dc: DMatrix<f64>) -> Self {
        Self {
            signals: self.signals.clone(),
            step,
            dc,
        }
    }
}

/// A scale vector must have the right length, finite and non-zero entries.
fn check_scale(name: &'static str, scale: &[f64], expected: usize) -> Result<(), IsolateError> {
    if scale.len() != expected {
        return Err(IsolateError::Length {
            name,
            len: scale.len(),
            expected,
        });
    }
    match scale.iter().find(|c| !c.is_finite() || **c == 0.0) {
        None => Ok(()),
        Some(&value) => Err(IsolateError::Parameter {
            name,
            value,
            valid: "finite and non-zero",
        }),
    }
}
