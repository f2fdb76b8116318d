//! Directional least-squares estimation of a step fault's size against a hypothesis's dynamic
//! signature, weighted by the residual covariance (the inner problem of the generalised
//! likelihood ratio test of Willsky & Jones 1976; Basseville & Nikiforov 1993, §7.2).
//!
//! With the whitened residual `r̃(t) = L^{-1} (r(t) - μ)` and the whitened signature
//! `g̃_j(τ) = L^{-1} g_j(τ)` ([`NoiseModel`]), a fault of hypothesis `j` and size `f` with onset
//! `θ` predicts `r̃(t) = f g̃_j(t - θ) + w(t)`. From the alarm at `t_a`, after `n` samples
//! (`t = t_a .. t_a + n - 1`) and for an onset `δ` samples before the alarm (`θ = t_a - δ`,
//! `0 <= δ <= D`, the **onset lags**, which absorb the detection delay while the signature is
//! still in its transient):
//!
//! - `N_j(δ) = Σ_{t=θ}^{t_a+n-1} g̃_j(t - θ)^T r̃(t)`,  `E_j(n + δ) = Σ_{τ < n+δ} ||g̃_j(τ)||²`;
//! - the size `f̂_j = N_j / E_j`, the log-likelihood ratio against "no fault"
//!   `ℓ_j(δ) = N_j² / E_j` (twice the log of the Gaussian likelihood ratio), maximised over `δ`
//!   (`ℓ_j = max_δ ℓ_j(δ)`, smallest `δ` on ties);
//! - the standard error of `f̂_j` is `sqrt(κ_j(n + δ̂) / E_j)`: `1 / sqrt(E_j)` for white
//!   residuals, times the **variance inflation** `κ_j(n')`, the mean of `ℓ_j(0)` after `n'`
//!   samples over fault-free calibration windows, indexed by the samples in the fit (`n' = n + δ̂`,
//!   capped at `L`; `E[ℓ_j(0)] = 1` for white noise; the residuals of an observer are coloured,
//!   and `κ` measures by how much the least-squares variance differs). The interval
//!   is `f̂ ± z_{(1+c)/2} · se` at confidence `c` (normal quantile from `statrs`). Without
//!   calibration `κ = 1`.
//!
//! The update per sample costs `s p (D + 1)` multiply-adds: each new whitened sample adds
//! `r̃_i(t) g̃_ji(n - 1 + δ)` to `N_j(δ)` for all lags at once (contiguous in `δ`).

use nalgebra::DMatrix;
use statrs::distribution::{ContinuousCDF, Normal};

use crate::isolate::error::{check_parameter, check_sample, check_width};
use crate::isolate::{FaultResponse, IsolateError, NoiseModel};
use crate::observer::FaultSignal;

/// Lags per register block of the update.
const LANES: usize = 8;

/// Window and interval settings of the size estimator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorConfig {
    /// Samples from the alarm on that the estimate may use, `L >= 1` (default 600).
    pub window_samples: usize,
    /// Largest onset lag `D` before the alarm (default 20 samples).
    pub max_onset_lag: usize,
    /// Confidence level `c` of the size interval, `0 < c < 1` (default 0.95).
    pub confidence: f64,
}

impl EstimatorConfig {
    /// A 600-sample window, onset lags up to 20 samples, 95 % intervals.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            window_samples: 600,
            max_onset_lag: 20,
            confidence: 0.95,
        }
    }
}

/// A fault size estimate with its confidence interval, in the units of the fault direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeEstimate {
    /// `f̂`.
    pub value: f64,
    /// Standard error `sqrt(κ / E)` (infinite for a hypothesis with a zero signature).
    pub std_error: f64,
    /// Lower end of the interval.
    pub lower: f64,
    /// Upper end of the interval.
    pub upper: f64,
    /// Confidence level of the interval.
    pub confidence: f64,
    /// The fitted onset sample `t_a - δ̂`.
    pub onset_idx: usize,
    /// Samples in the fit, `n + δ̂`.
    pub n_samples: usize,
}

/// The directional least-squares estimator of every hypothesis of a [`FaultResponse`].
#[derive(Debug, Clone, PartialEq)]
pub struct SizeEstimator {
    signals: Vec<FaultSignal>,
    n_components: usize,
    window_samples: usize,
    max_lag: usize,
    /// `L + D`: lags of the whitened signatures kept.
    n_taps: usize,
    noise: NoiseModel,
    /// `g̃_ji(τ)` at `[(j p + i) (n_taps + LANES) + τ]` (rows padded with zeros).
    whitened: Vec<f64>,
    /// `E_j(n)` at `[j (n_taps + 1) + n]`, `n = 0 ..= n_taps`.
    energy: Vec<f64>,
    /// `1 / E_j(n)`, 0 where `E_j(n) = 0`.
    inv_energy: Vec<f64>,
    /// `κ_j(n)` at `[j (L + 1) + n]`, `n = 0 ..= L`.
    inflation: Vec<f64>,
    z: f64,
    confidence: f64,
}

/// The last `D` whitened samples before the current one (ring buffer).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct History {
    p: usize,
    capacity: usize,
    buf: Vec<f64>,
    len: usize,
    /// Slot of the next write.
    head: usize,
}

/// The running sums of one isolation window.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LsState {
    alarm_idx: usize,
    /// Samples pushed since the alarm (the alarm sample included).
    n: usize,
    /// `min(D, history) + 1`.
    n_lags: usize,
    /// `N_j(δ)` at `[j (D + 1) + δ]`.
    numer: Vec<f64>,
}

/// History, whitening scratch and the window state: what an online isolator tracks per record.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tracker {
    history: History,
    session: Option<LsState>,
    whitened: Vec<f64>,
}

impl SizeEstimator {
    /// The estimator of `response`'s hypotheses under `noise`.
    ///
    /// # Errors
    /// [`IsolateError::Parameter`] for `L = 0` or a confidence outside `(0, 1)`,
    /// [`IsolateError::Length`] if `noise` has another number of components,
    /// [`IsolateError::ResponseTooShort`] if the response has fewer than `L + D` lags.
    pub fn new(
        response: &FaultResponse,
        noise: NoiseModel,
        config: &EstimatorConfig,
    ) -> Result<Self, IsolateError> {
        let window = config.window_samples;
        if window == 0 {
            return Err(IsolateError::Parameter {
                name: "window_samples",
                value: 0.0,
                valid: "at least 1",
            });
        }
        check_parameter("confidence", config.confidence, "0 < c < 1", |c| {
            c > 0.0 && c < 1.0
        })?;
        let p = response.n_components();
        if noise.n_components() != p {
            return Err(IsolateError::Length {
                name: "noise model components",
                len: noise.n_components(),
                expected: p,
            });
        }
        let max_lag = config.max_onset_lag;
        let n_taps = window.saturating_add(max_lag);
        if response.n_samples() < n_taps {
            return Err(IsolateError::ResponseTooShort {
                len: response.n_samples(),
                required: n_taps,
            });
        }
        let s = response.n_hypotheses();
        let row_len = n_taps + LANES;
        let mut whitened = vec![0.0; s * p * row_len];
        let mut energy = vec![0.0; s * (n_taps + 1)];
        let (mut g, mut g_w) = (vec![0.0; p], vec![0.0; p]);
        for j in 0..s {
            let Some(step) = response.step_response(j) else {
                return Err(IsolateError::NoHypothesis);
            };
            let mut acc = 0.0;
            for tau in 0..n_taps {
                for (i, g_i) in g.iter_mut().enumerate() {
                    *g_i = step[(tau, i)];
                }
                noise.whiten_direction(&g, &mut g_w);
                for (i, &v) in g_w.iter().enumerate() {
                    whitened[(j * p + i) * row_len + tau] = v;
                    acc += v * v;
                }
                energy[j * (n_taps + 1) + tau + 1] = acc;
            }
        }
        let inv_energy = energy
            .iter()
            .map(|&e| if e > 0.0 { 1.0 / e } else { 0.0 })
            .collect();
        let normal = Normal::new(0.0, 1.0).map_err(|_| IsolateError::Numerical {
            what: "standard normal distribution",
        })?;
        let z = normal.inverse_cdf(0.5 + 0.5 * config.confidence);
        Ok(Self {
            signals: response.signals().to_vec(),
            n_components: p,
            window_samples: window,
            max_lag,
            n_taps,
            noise,
            whitened,
            energy,
            inv_energy,
            inflation: vec![1.0; s * (window + 1)],
            z,
            confidence: config.confidence,
        })
    }

    /// The hypotheses.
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
        self.n_components
    }

    /// The window `L` (samples from the alarm on).
    #[must_use]
    pub fn window_samples(&self) -> usize {
        self.window_samples
    }

    /// The largest onset lag `D`.
    #[must_use]
    pub fn max_onset_lag(&self) -> usize {
        self.max_lag
    }

    /// The noise model.
    #[must_use]
    pub fn noise(&self) -> &NoiseModel {
        &self.noise
    }

    /// The confidence level of the intervals.
    #[must_use]
    pub fn confidence(&self) -> f64 {
        self.confidence
    }

    /// The variance inflation `κ_j(n)` of a fit over `n` samples (`1 <= n <= L`; 1 until
    /// calibrated, and where the signature has no energy yet), or `None` out of range.
    #[must_use]
    pub fn inflation(&self, hypothesis_idx: usize, n_samples: usize) -> Option<f64> {
        if hypothesis_idx >= self.n_hypotheses() || n_samples > self.window_samples {
            return None;
        }
        self.inflation
            .get(hypothesis_idx * (self.window_samples + 1) + n_samples)
            .copied()
    }

    /// The estimate of hypothesis `hypothesis_idx` from the first `n_samples` samples from
    /// `alarm_idx` on of the residual record `residuals` (`N x p`, `1 <= n_samples <= L`), the
    /// onset lags using the samples before the alarm (batch form of the online estimate).
    ///
    /// # Errors
    /// [`IsolateError::Parameter`] for a hypothesis or a sample count out of range,
    /// [`IsolateError::AlarmOutOfRange`] if the samples do not fit in the record, and the
    /// errors of the samples ([`IsolateError::Length`], [`IsolateError::NonFinite`]).
    pub fn estimate(
        &self,
        residuals: &DMatrix<f64>,
        alarm_idx: usize,
        hypothesis_idx: usize,
        n_samples: usize,
    ) -> Result<SizeEstimate, IsolateError> {
        if hypothesis_idx >= self.n_hypotheses() {
            return Err(IsolateError::Parameter {
                name: "hypothesis index",
                value: hypothesis_idx as f64,
                valid: "below the number of hypotheses",
            });
        }
        if n_samples == 0 || n_samples > self.window_samples {
            return Err(IsolateError::Parameter {
                name: "n_samples",
                value: n_samples as f64,
                valid: "1 ..= window_samples",
            });
        }
        let end = alarm_idx.saturating_add(n_samples);
        check_window(residuals, self.n_components, alarm_idx, n_samples)?;
        let mut tracker = self.tracker();
        let mut row = vec![0.0; self.n_components];
        for t in alarm_idx.saturating_sub(self.max_lag)..end {
            copy_row(residuals, t, &mut row);
            tracker.push(self, &row, t, t == alarm_idx)?;
        }
        tracker
            .session()
            .map(|state| self.estimate_of(state, hypothesis_idx))
            .ok_or(IsolateError::Numerical {
                what: "isolation window",
            })
    }

    /// The estimator with the variance inflation `κ_j(n)` of an earlier calibration (e.g. a
    /// stored [`crate::isolate::GlrCalibration::glr`]): `s (L + 1)` values, `κ_j(n)` at
    /// `[j (L + 1) + n]` as [`Self::inflation`] reads them. Where the signature has no energy
    /// yet, or a value is not finite, `κ = 1` is kept (as the calibration does).
    ///
    /// # Errors
    /// [`IsolateError::Length`] for another number of values.
    pub fn with_inflation(mut self, inflation: Vec<f64>) -> Result<Self, IsolateError> {
        if inflation.len() != self.inflation.len() {
            return Err(IsolateError::Length {
                name: "variance inflation",
                len: inflation.len(),
                expected: self.inflation.len(),
            });
        }
        self.set_inflation(inflation);
        Ok(self)
    }

    /// Replaces the variance inflation (`s (L + 1)` values, checked by the caller); where the
    /// signature has no energy yet (`E_j(n) = 0`, e.g. the first lag of an input fault, which
    /// has no direct feedthrough) the statistic carries no information and `κ = 1` is kept.
    pub(crate) fn set_inflation(&mut self, inflation: Vec<f64>) {
        if inflation.len() != self.inflation.len() {
            return;
        }
        let window = self.window_samples;
        for (idx, (slot, value)) in self.inflation.iter_mut().zip(inflation).enumerate() {
            let (j, n) = (idx / (window + 1), idx % (window + 1));
            let energy = self
                .energy
                .get(j * (self.n_taps + 1) + n)
                .copied()
                .unwrap_or(0.0);
            *slot = if energy > 0.0 && value.is_finite() {
                value
            } else {
                1.0
            };
        }
    }

    /// A fresh tracker (empty history, no window open).
    pub(crate) fn tracker(&self) -> Tracker {
        Tracker {
            history: History::new(self.n_components, self.max_lag),
            session: None,
            whitened: vec![0.0; self.n_components],
        }
    }

    /// Opens a window at `alarm_idx` with the lags the history allows.
    fn start(&self, history: &History, alarm_idx: usize) -> LsState {
        let (p, s, lags) = (self.n_components, self.n_hypotheses(), self.lag_stride());
        let n_lags = self.max_lag.min(history.len) + 1;
        let mut numer = vec![0.0; s * lags];
        for j in 0..s {
            for delta in 1..n_lags {
                let mut acc = 0.0;
                for back in 1..=delta {
                    let sample = history.back(back);
                    for (i, &x_i) in sample.iter().enumerate().take(p) {
                        acc += self.whitened[(j * p + i) * self.row_len() + delta - back] * x_i;
                    }
                }
                numer[j * lags + delta] = acc;
            }
        }
        LsState {
            alarm_idx,
            n: 0,
            n_lags,
            numer,
        }
    }

    /// Adds the whitened sample `x` to an open window (ignored once the window is full).
    ///
    /// The lags are processed in blocks of [`LANES`] kept in registers over the `p` components
    /// (each `N_j(δ)` still accumulates its terms in component order, so the sums are those of
    /// the plain loop). The lag storage is padded to whole blocks and the signature rows by
    /// `LANES` zeros, so a block never reads past its row; lanes beyond the lags in use
    /// accumulate values that are never read.
    #[inline]
    fn push_whitened(&self, state: &mut LsState, x: &[f64]) {
        if state.n >= self.window_samples {
            return;
        }
        let (p, stride) = (self.n_components, self.lag_stride());
        let n_blocks = state.n_lags.div_ceil(LANES);
        let row_len = self.row_len();
        for (j, numer) in state.numer.chunks_exact_mut(stride).enumerate() {
            let base = j * p * row_len + state.n;
            for (block_idx, block) in numer.chunks_exact_mut(LANES).take(n_blocks).enumerate() {
                let Some(block) = block.first_chunk_mut::<LANES>() else {
                    continue;
                };
                let mut acc = *block;
                for (i, &x_i) in x.iter().enumerate().take(p) {
                    let start = base + i * row_len + block_idx * LANES;
                    let Some(g) = self
                        .whitened
                        .get(start..)
                        .and_then(|row| row.first_chunk::<LANES>())
                    else {
                        continue;
                    };
                    for (a, &g_v) in acc.iter_mut().zip(g) {
                        *a += x_i * g_v;
                    }
                }
                *block = acc;
            }
        }
        state.n += 1;
    }

    /// Stride of the lag sums of one hypothesis: `D + 1` rounded up to whole blocks.
    fn lag_stride(&self) -> usize {
        (self.max_lag + 1).div_ceil(LANES) * LANES
    }

    /// Length of one padded signature row, `n_taps + LANES`.
    fn row_len(&self) -> usize {
        self.n_taps + LANES
    }

    /// `(ℓ_j, δ̂_j)`: the log-likelihood ratio of hypothesis `j` maximised over the onset lags.
    #[inline]
    pub(crate) fn llr(&self, state: &LsState, hypothesis_idx: usize) -> (f64, usize) {
        let (numer, inv) = self.lag_terms(state, hypothesis_idx);
        let mut best = (0.0, 0);
        for (delta, (&n_v, &inv_v)) in numer.iter().zip(inv).enumerate() {
            let value = n_v * n_v * inv_v;
            if value > best.0 {
                best = (value, delta);
            }
        }
        best
    }

    /// `ℓ_j = max_δ ℓ_j(δ)` alone (the ranking needs no lag; the same maximum as [`Self::llr`]).
    #[inline]
    pub(crate) fn llr_value(&self, state: &LsState, hypothesis_idx: usize) -> f64 {
        let (numer, inv) = self.lag_terms(state, hypothesis_idx);
        numer
            .iter()
            .zip(inv)
            .map(|(&n_v, &inv_v)| n_v * n_v * inv_v)
            .fold(0.0, |best, v| if v > best { v } else { best })
    }

    /// `N_j(δ)` and `1 / E_j(n + δ)` for the lags in use.
    #[inline]
    fn lag_terms<'s>(
        &'s self,
        state: &'s LsState,
        hypothesis_idx: usize,
    ) -> (&'s [f64], &'s [f64]) {
        let lags = self.lag_stride();
        let base = hypothesis_idx * (self.n_taps + 1) + state.n;
        let numer = state
            .numer
            .get(hypothesis_idx * lags..hypothesis_idx * lags + state.n_lags)
            .unwrap_or(&[]);
        let inv = self
            .inv_energy
            .get(base..base + state.n_lags)
            .unwrap_or(&[]);
        (numer, inv)
    }

    /// `ℓ_j(0)`, the statistic at the alarm-aligned onset (for the variance inflation).
    pub(crate) fn llr_at_alarm(&self, state: &LsState, hypothesis_idx: usize) -> f64 {
        let numer = state
            .numer
            .get(hypothesis_idx * self.lag_stride())
            .copied()
            .unwrap_or(0.0);
        let inv = self
            .inv_energy
            .get(hypothesis_idx * (self.n_taps + 1) + state.n)
            .copied()
            .unwrap_or(0.0);
        numer * numer * inv
    }

    /// The size estimate of hypothesis `j` at the best onset lag.
    pub(crate) fn estimate_of(&self, state: &LsState, hypothesis_idx: usize) -> SizeEstimate {
        let (_, delta) = self.llr(state, hypothesis_idx);
        let numer = state
            .numer
            .get(hypothesis_idx * self.lag_stride() + delta)
            .copied()
            .unwrap_or(0.0);
        let energy = self
            .energy
            .get(hypothesis_idx * (self.n_taps + 1) + state.n + delta)
            .copied()
            .unwrap_or(0.0);
        let onset_idx = state.alarm_idx.saturating_sub(delta);
        let n_samples = state.n + delta;
        let inflation = self
            .inflation(hypothesis_idx, n_samples.min(self.window_samples))
            .unwrap_or(1.0);
        if energy > 0.0 {
            let value = numer / energy;
            let std_error = (inflation / energy).sqrt();
            SizeEstimate {
                value,
                std_error,
                lower: value - self.z * std_error,
                upper: value + self.z * std_error,
                confidence: self.confidence,
                onset_idx,
                n_samples,
            }
        } else {
            SizeEstimate {
                value: 0.0,
                std_error: f64::INFINITY,
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                confidence: self.confidence,
                onset_idx,
                n_samples,
            }
        }
    }
}

impl History {
    fn new(p: usize, capacity: usize) -> Self {
        Self {
            p,
            capacity,
            buf: vec![0.0; p * capacity],
            len: 0,
            head: 0,
        }
    }

    fn push(&mut self, x: &[f64]) {
        if self.capacity == 0 {
            return;
        }
        if let Some(slot) = self
            .buf
            .get_mut(self.head * self.p..(self.head + 1) * self.p)
        {
            slot.copy_from_slice(x);
        }
        self.head = (self.head + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// The sample `back` steps before the current one (`1 <= back <= len`).
    fn back(&self, back: usize) -> &[f64] {
        if back == 0 || back > self.len {
            return &[];
        }
        let slot = (self.head + self.capacity - back) % self.capacity;
        self.buf
            .get(slot * self.p..(slot + 1) * self.p)
            .unwrap_or(&[])
    }
}

impl Tracker {
    /// Takes sample `r_t` (index `sample_idx`): before the alarm it goes to the history; at
    /// `alarm` (if no window is open) a window opens with it as its first sample; afterwards it
    /// is added to the window. Returns whether the sample entered a window.
    ///
    /// # Errors
    /// [`IsolateError::Length`] or [`IsolateError::NonFinite`] for a bad sample.
    pub(crate) fn push(
        &mut self,
        estimator: &SizeEstimator,
        r_t: &[f64],
        sample_idx: usize,
        alarm: bool,
    ) -> Result<bool, IsolateError> {
        check_sample("residual sample", r_t, estimator.n_components, sample_idx)?;
        estimator.noise.whiten_sample(r_t, &mut self.whitened);
        if self.session.is_none() && alarm {
            self.session = Some(estimator.start(&self.history, sample_idx));
        }
        match &mut self.session {
            Some(state) => {
                estimator.push_whitened(state, &self.whitened);
                Ok(true)
            }
            None => {
                self.history.push(&self.whitened);
                Ok(false)
            }
        }
    }

    /// The open window, if any.
    pub(crate) fn session(&self) -> Option<&LsState> {
        self.session.as_ref()
    }
}

impl LsState {
    /// Samples since the alarm, the alarm sample included.
    pub(crate) fn n_samples(&self) -> usize {
        self.n
    }

    /// The alarm sample.
    pub(crate) fn alarm_idx(&self) -> usize {
        self.alarm_idx
    }
}

/// Copies row `t` of `mat` into `out` (`out.len() = mat.ncols()`, `t < mat.nrows()`, checked by
/// the callers).
pub(crate) fn copy_row(mat: &DMatrix<f64>, t: usize, out: &mut [f64]) {
    let n_rows = mat.nrows();
    for (i, slot) in out.iter_mut().enumerate() {
        *slot = mat
            .as_slice()
            .get(i * n_rows + t)
            .copied()
            .unwrap_or(f64::NAN);
    }
}

/// Errors unless the record has `p` columns and `alarm_idx + n_samples <= N`.
pub(crate) fn check_window(
    residuals: &DMatrix<f64>,
    p: usize,
    alarm_idx: usize,
    n_samples: usize,
) -> Result<(), IsolateError> {
    check_width("residuals", residuals, p)?;
    if alarm_idx
        .checked_add(n_samples)
        .is_none_or(|end| end > residuals.nrows())
    {
        return Err(IsolateError::AlarmOutOfRange {
            alarm_idx,
            window_samples: n_samples,
            n_samples: residuals.nrows(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One hypothesis on two residuals: `g(τ) = [1 - 0.5^(τ+1), 0.5]`, white unit noise.
    fn estimator(window: usize, max_lag: usize) -> SizeEstimator {
        let n_taps = window + max_lag;
        let step = DMatrix::from_fn(n_taps, 2, |tau, i| {
            if i == 0 {
                1.0 - 0.5_f64.powi(tau as i32 + 1)
            } else {
                0.5
            }
        });
        let dc = DMatrix::from_row_slice(2, 1, &[1.0, 0.5]);
        let response = FaultResponse::new(vec![FaultSignal::Sensor(0)], vec![step], dc).unwrap();
        let noise = NoiseModel::new(vec![0.0, 0.0], DMatrix::identity(2, 2)).unwrap();
        let config = EstimatorConfig {
            window_samples: window,
            max_onset_lag: max_lag,
            confidence: 0.95,
        };
        SizeEstimator::new(&response, noise, &config).unwrap()
    }

    /// A noise-free record with a fault of `size` from `onset` on.
    fn record(est: &SizeEstimator, n: usize, onset: usize, size: f64) -> DMatrix<f64> {
        let mut r = DMatrix::zeros(n, 2);
        for t in onset..n {
            let tau = t - onset;
            r[(t, 0)] = size * (1.0 - 0.5_f64.powi(tau as i32 + 1));
            r[(t, 1)] = size * 0.5;
        }
        assert_eq!(est.n_components(), 2);
        r
    }

    #[test]
    fn a_stored_inflation_gives_back_the_same_estimator() {
        let est = estimator(20, 2);
        let (s, window) = (est.n_hypotheses(), est.window_samples());
        let values: Vec<f64> = (0..s * (window + 1))
            .map(|i| 1.0 + i as f64 / 8.0)
            .collect();
        let mut calibrated = est.clone();
        calibrated.set_inflation(values.clone());
        let stored: Vec<f64> = (0..s)
            .flat_map(|j| (0..=window).map(move |n| (j, n)))
            .map(|(j, n)| calibrated.inflation(j, n).unwrap())
            .collect();
        // n = 0 has no energy yet: κ = 1 is kept, the rest is the given table.
        assert_eq!(stored[0], 1.0);
        assert_eq!(&stored[1..], &values[1..]);
        assert_eq!(est.clone().with_inflation(stored).unwrap(), calibrated);
        assert!(matches!(
            est.with_inflation(vec![1.0; 3]),
            Err(IsolateError::Length { len: 3, .. })
        ));
    }

    #[test]
    fn exact_data_give_the_exact_size_and_the_least_squares_variance() {
        let est = estimator(20, 0);
        let r = record(&est, 40, 10, 0.7);
        let estimate = est.estimate(&r, 10, 0, 20).unwrap();
        assert!((estimate.value - 0.7).abs() < 1e-14);
        // White unit noise: se = 1 / sqrt(Σ ||g(τ)||²).
        let energy: f64 = (0..20)
            .map(|tau| (1.0 - 0.5_f64.powi(tau + 1)).powi(2) + 0.25)
            .sum();
        assert!((estimate.std_error - energy.powf(-0.5)).abs() < 1e-14);
        let half = estimate.upper - estimate.value;
        assert!((half - 1.959_963_984_540_054 * estimate.std_error).abs() < 1e-12);
        assert_eq!((estimate.onset_idx, estimate.n_samples), (10, 20));
    }

    #[test]
    fn onset_lags_recover_a_late_alarm() {
        let est = estimator(20, 5);
        let r = record(&est, 60, 30, -1.3);
        for delay in 0..=5 {
            let estimate = est.estimate(&r, 30 + delay, 0, 10).unwrap();
            assert_eq!(estimate.onset_idx, 30, "delay {delay}");
            assert!((estimate.value + 1.3).abs() < 1e-13, "delay {delay}");
        }
        // Without lags the transient is misaligned and the size is biased.
        let no_lag = estimator(20, 0);
        let biased = no_lag.estimate(&r, 33, 0, 10).unwrap();
        assert!((biased.value + 1.3).abs() > 1e-3);
    }

    #[test]
    fn history_returns_the_newest_sample_first() {
        let mut history = History::new(1, 3);
        for v in 1..=5 {
            history.push(&[f64::from(v)]);
        }
        assert_eq!(history.len, 3);
        assert_eq!(history.back(1), &[5.0]);
        assert_eq!(history.back(3), &[3.0]);
        assert!(history.back(4).is_empty());
    }

    #[test]
    fn short_responses_and_bad_settings_are_errors() {
        let est = estimator(20, 5);
        let r = record(&est, 30, 10, 1.0);
        assert!(matches!(
            est.estimate(&r, 25, 0, 10),
            Err(IsolateError::AlarmOutOfRange { .. })
        ));
        assert!(matches!(
            est.estimate(&r, 5, 1, 10),
            Err(IsolateError::Parameter { .. })
        ));
        let step = DMatrix::zeros(10, 2);
        let response = FaultResponse::new(
            vec![FaultSignal::Sensor(0)],
            vec![step],
            DMatrix::zeros(2, 1),
        )
        .unwrap();
        let noise = NoiseModel::new(vec![0.0, 0.0], DMatrix::identity(2, 2)).unwrap();
        let config = EstimatorConfig::standard();
        assert!(matches!(
            SizeEstimator::new(&response, noise, &config),
            Err(IsolateError::ResponseTooShort {
                len: 10,
                required: 620
            })
        ));
    }
}
