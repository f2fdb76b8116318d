//! Residual thresholds from fault-free calibration data (method.md §5, decision 7).
//!
//! For each residual component `i`, `μ_i` is the mean of `r_i` over the calibration windows of
//! all records, and `τ_i` comes from one of three rules ([`ThresholdRule`]):
//! - **Monte Carlo** (the default): from `C` fault-free records, each inspected over a window
//!   `[t0, t0 + len)` that covers the whole inspected span of a test run, take the per-record
//!   maxima `M_c,i = max_t |r_i(t) - μ_i|`; then `τ_i = (1 + κ) q_i` with `q_i` their quantile at
//!   level `1 - P_fa / m` (a Bonferroni split of the false-alarm probability `P_fa` over the `m`
//!   components; `P_fa = 0.01`, `κ = 0.1`).
//!   *Quantile definition*: with the maxima sorted, `M_(1) ≤ .. ≤ M_(C)`, `q = M_(k)` with
//!   `k = ⌈(1 - α) C⌉ = C - ⌊α C⌋`, `α = P_fa / m` (the inverse of the empirical distribution
//!   function, Hyndman-Fan type 1). It is resolved only if the tail beyond it holds at least half a
//!   record in expectation, `α C ≥ 1/2`: fewer records give an error naming the minimum
//!   `⌈1 / (2α)⌉` (300 for `P_fa = 0.01` and `m = 6`, the `C ≥ 300` of decision 7), and never
//!   fewer than the configured `min_records` (default 300).
//! - **Single record max** (the paper's rule): `τ_i = (1 + κ) max_t |r_i(t) - μ_i|` over the
//!   calibration window; with several records, the maximum over all of them.
//! - **k sigma**: `τ_i = k σ_i`, `σ_i` the pooled sample standard deviation (`k = 4`).
//!
//! Calibration is streaming: a record enters only through its [`RecordSummary`] (per component
//! the count, mean, co-moments, maximum and minimum over the window), from which
//! `max_t |r_i - μ_i| = max(max_t r_i - μ_i, μ_i - min_t r_i)` is exact once `μ_i` is known, so
//! 300 records never need to be in memory together. The quantile is the one every detector uses
//! (`calibrate.rs`), applied per component.

use nalgebra::DMatrix;

use super::calibrate::{check_kappa, quantile_of_maxima};
use super::summary::pool;
use super::{EvalError, RecordSummary, Window, minimum_records};

/// How thresholds are set from the calibration records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ThresholdRule {
    /// Quantile of the per-record maxima at level `1 - p_fa / m`, times `1 + kappa` (decision 7).
    MonteCarlo {
        /// Target false-alarm probability over the window, for all components together.
        p_fa: f64,
        /// Safety margin `κ ≥ 0`.
        kappa: f64,
        /// Fewest records accepted (the quantile may need more).
        min_records: usize,
    },
    /// `(1 + κ) max_t |r - μ|` over the calibration record(s) (the paper's rule).
    SingleRecordMax {
        /// Safety margin `κ ≥ 0`.
        kappa: f64,
    },
    /// `k σ` with the pooled standard deviation.
    KSigma {
        /// Multiplier `k > 0`.
        k: f64,
    },
    /// Thresholds given by the caller ([`Thresholds::fixed`]).
    Fixed,
}

impl ThresholdRule {
    /// Monte Carlo with `P_fa = 0.01`, `κ = 0.1` and at least 300 records.
    #[must_use]
    pub fn monte_carlo() -> Self {
        Self::MonteCarlo {
            p_fa: 0.01,
            kappa: 0.1,
            min_records: 300,
        }
    }

    /// The paper's single-record rule with `κ = 0.1`.
    #[must_use]
    pub fn paper() -> Self {
        Self::SingleRecordMax { kappa: 0.1 }
    }

    /// `4 σ`.
    #[must_use]
    pub fn k_sigma() -> Self {
        Self::KSigma { k: 4.0 }
    }
}

/// Thresholds `τ_i` about means `μ_i`, with the rule that set them.
#[derive(Debug, Clone, PartialEq)]
pub struct Thresholds {
    mean: Vec<f64>,
    tau: Vec<f64>,
    rule: ThresholdRule,
    n_records: usize,
    window_len: usize,
    quantile_rank: Option<usize>,
}

impl Thresholds {
    /// Thresholds given directly. Errors on empty or mismatched lists, non-finite values or a
    /// negative threshold.
    pub fn fixed(mean: Vec<f64>, tau: Vec<f64>) -> Result<Self, EvalError> {
        if mean.is_empty() {
            return Err(EvalError::EmptyResiduals {
                n_samples: 0,
                n_components: 0,
            });
        }
        if tau.len() != mean.len() {
            return Err(EvalError::WidthMismatch {
                expected: mean.len(),
                found: tau.len(),
            });
        }
        for (component_idx, (m, t)) in mean.iter().zip(&tau).enumerate() {
            if !m.is_finite() || !t.is_finite() {
                return Err(EvalError::NonFinite {
                    component_idx,
                    sample_idx: 0,
                });
            }
            if *t < 0.0 {
                return Err(EvalError::Parameter {
                    name: "tau",
                    value: *t,
                    valid: "at least 0",
                });
            }
        }
        Ok(Self {
            mean,
            tau,
            rule: ThresholdRule::Fixed,
            n_records: 0,
            window_len: 0,
            quantile_rank: None,
        })
    }

    /// The paper's rule on one record: `τ_i = (1 + κ) max_t |r_i(t) - μ_i|` over `window`.
    pub fn single_record(
        residuals: &DMatrix<f64>,
        window: Window,
        kappa: f64,
    ) -> Result<Self, EvalError> {
        let mut calibration = ThresholdCalibration::new();
        calibration.add_record(residuals, window)?;
        calibration.thresholds(&ThresholdRule::SingleRecordMax { kappa })
    }

    /// Means `μ_i`.
    #[must_use]
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Thresholds `τ_i` (on `|r_i - μ_i|`).
    #[must_use]
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// The rule and its parameters.
    #[must_use]
    pub fn rule(&self) -> ThresholdRule {
        self.rule
    }

    /// Number of residual components `m`.
    #[must_use]
    pub fn n_components(&self) -> usize {
        self.mean.len()
    }

    /// Calibration records used (0 for fixed thresholds).
    #[must_use]
    pub fn n_records(&self) -> usize {
        self.n_records
    }

    /// Samples per calibration window (0 for fixed thresholds; for several records of different
    /// lengths under the single-record or k-sigma rules, the longest).
    #[must_use]
    pub fn window_len(&self) -> usize {
        self.window_len
    }

    /// For Monte Carlo thresholds, the 1-based rank `k` of the order statistic used.
    #[must_use]
    pub fn quantile_rank(&self) -> Option<usize> {
        self.quantile_rank
    }

    /// Whether `|value - μ_i| > τ_i`.
    #[inline]
    #[must_use]
    pub fn exceeds(&self, component_idx: usize, value: f64) -> bool {
        (value - self.mean[component_idx]).abs() > self.tau[component_idx]
    }
}

/// Streaming collector of fault-free calibration records for the per-component band (named apart
/// from the plant's calibration, `turbine::Calibration`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ThresholdCalibration {
    summaries: Vec<RecordSummary>,
}

impl ThresholdCalibration {
    /// An empty calibration.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds one record (`N x m`), inspected over `window`; only its summary is kept.
    pub fn add_record(
        &mut self,
        residuals: &DMatrix<f64>,
        window: Window,
    ) -> Result<(), EvalError> {
        self.add_summary(RecordSummary::new(residuals, window)?)
    }

    /// Adds the summary of one record. Errors when its width differs from the first record's.
    pub fn add_summary(&mut self, summary: RecordSummary) -> Result<(), EvalError> {
        if let Some(first) = self.summaries.first()
            && summary.n_components() != first.n_components()
        {
            return Err(EvalError::WidthMismatch {
                expected: first.n_components(),
                found: summary.n_components(),
            });
        }
        self.summaries.push(summary);
        Ok(())
    }

    /// Records collected.
    #[must_use]
    pub fn n_records(&self) -> usize {
        self.summaries.len()
    }

    /// The summaries collected, in the order they were added (for [`super::Reference::pooled`]).
    #[must_use]
    pub fn summaries(&self) -> &[RecordSummary] {
        &self.summaries
    }

    /// Pooled per-component mean and sample standard deviation over all windows (record order
    /// fixes the summation order).
    fn pooled(&self) -> Result<(Vec<f64>, Vec<f64>), EvalError> {
        let pooled = pool(&self.summaries)?;
        let dof = pooled.dof();
        let std = (0..pooled.mean.len())
            .map(|i| (pooled.comoment[(i, i)] / dof).sqrt())
            .collect();
        Ok((pooled.mean, std))
    }

    /// Thresholds by `rule` from the records collected so far.
    ///
    /// Errors: no records, a parameter out of range (`κ < 0`, `k ≤ 0`, `P_fa ∉ (0, 1)`), too few
    /// records for the Monte Carlo quantile (naming the minimum), or Monte Carlo records of
    /// different window lengths.
    pub fn thresholds(&self, rule: &ThresholdRule) -> Result<Thresholds, EvalError> {
        let (mean, std) = self.pooled()?;
        let n_records = self.summaries.len();
        let window_len = self
            .summaries
            .iter()
            .map(RecordSummary::n_samples)
            .max()
            .unwrap_or(0);
        let mut quantile_rank = None;
        let tau: Vec<f64> = match *rule {
            ThresholdRule::MonteCarlo {
                p_fa,
                kappa,
                min_records,
            } => {
                check_kappa(kappa)?;
                let minimum = minimum_records(p_fa, mean.len())?.max(min_records);
                if n_records < minimum {
                    return Err(EvalError::TooFewRecords {
                        found: n_records,
                        minimum,
                    });
                }
                if let Some(s) = self
                    .summaries
                    .iter()
                    .find(|s| s.n_samples() != self.summaries[0].n_samples())
                {
                    return Err(EvalError::LengthMismatch {
                        expected: self.summaries[0].n_samples(),
                        found: s.n_samples(),
                    });
                }
                let alpha = p_fa / mean.len() as f64;
                let mut maxima = vec![0.0; n_records];
                (0..mean.len())
                    .map(|i| {
                        for (m, s) in maxima.iter_mut().zip(&self.summaries) {
                            *m = s.max_abs_deviation(i, mean[i]);
                        }
                        let (quantile, rank) = quantile_of_maxima(&mut maxima, alpha);
                        quantile_rank = Some(rank);
                        (1.0 + kappa) * quantile
                    })
                    .collect()
            }
            ThresholdRule::SingleRecordMax { kappa } => {
                check_kappa(kappa)?;
                (0..mean.len())
                    .map(|i| {
                        let worst = self
                            .summaries
                            .iter()
                            .map(|s| s.max_abs_deviation(i, mean[i]))
                            .fold(0.0, f64::max);
                        (1.0 + kappa) * worst
                    })
                    .collect()
            }
            ThresholdRule::KSigma { k } => {
                if !(k > 0.0 && k.is_finite()) {
                    return Err(EvalError::Parameter {
                        name: "k",
                        value: k,
                        valid: "finite, positive",
                    });
                }
                std.iter().map(|s| k * s).collect()
            }
            ThresholdRule::Fixed => {
                return Err(EvalError::Parameter {
                    name: "rule",
                    value: f64::NAN,
                    valid: "a calibration rule, not Fixed",
                });
            }
        };
        Ok(Thresholds {
            mean,
            tau,
            rule: *rule,
            n_records,
            window_len,
            quantile_rank,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summaries_pool_to_the_mean_and_std_of_the_concatenation() {
        let a = DMatrix::from_column_slice(4, 1, &[1.0, 2.0, 3.0, 10.0]);
        let b = DMatrix::from_column_slice(3, 1, &[-1.0, 0.5, 4.0]);
        let mut c = ThresholdCalibration::new();
        c.add_record(&a, Window::whole(4)).unwrap();
        c.add_record(&b, Window::whole(3)).unwrap();
        let all = [1.0, 2.0, 3.0, 10.0, -1.0, 0.5, 4.0];
        let mu = all.iter().sum::<f64>() / 7.0;
        let sd = (all.iter().map(|v| (v - mu) * (v - mu)).sum::<f64>() / 6.0).sqrt();
        let t = c.thresholds(&ThresholdRule::KSigma { k: 2.0 }).unwrap();
        assert!((t.mean()[0] - mu).abs() < 1e-14);
        assert!((t.tau()[0] - 2.0 * sd).abs() < 1e-13);
        let t = c
            .thresholds(&ThresholdRule::SingleRecordMax { kappa: 0.0 })
            .unwrap();
        assert!((t.tau()[0] - (10.0 - mu)).abs() < 1e-14);
    }

    #[test]
    fn monte_carlo_uses_the_documented_order_statistic() {
        // 40 records whose maximum deviation from μ = 0 is c + 1, one component.
        let mut c = ThresholdCalibration::new();
        for rec in 0..40 {
            let v = rec as f64 + 1.0;
            c.add_record(
                &DMatrix::from_column_slice(2, 1, &[v, -v]),
                Window::whole(2),
            )
            .unwrap();
        }
        // α = 0.1: k = 40 - 4 = 36, the 36th smallest maximum is 36.
        let rule = ThresholdRule::MonteCarlo {
            p_fa: 0.1,
            kappa: 0.0,
            min_records: 1,
        };
        let t = c.thresholds(&rule).unwrap();
        assert_eq!(t.quantile_rank(), Some(36));
        assert!((t.tau()[0] - 36.0).abs() < 1e-12);
        assert_eq!(minimum_records(0.01, 6).unwrap(), 300);
        assert_eq!(minimum_records(0.1, 1).unwrap(), 5);
    }
}
