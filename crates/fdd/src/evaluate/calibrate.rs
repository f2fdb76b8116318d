//! The Monte Carlo quantile machinery of decision 7, shared by every detector: from `C`
//! fault-free calibration records, each inspected over a window that covers the whole inspected
//! span of a test run, take per record the maximum `M_c` of a statistic over the window; the
//! threshold is `h = (1 + κ) q`, `q` the empirical quantile of the `M_c` at level `1 - α`.
//!
//! *Quantile definition*: with the maxima sorted, `M_(1) ≤ .. ≤ M_(C)`, `q = M_(k)` with
//! `k = ⌈(1 - α) C⌉ = C - ⌊α C⌋` (the inverse of the empirical distribution function,
//! Hyndman-Fan type 1). It is resolved only if the tail beyond it holds at least half a record in
//! expectation, `α C ≥ 1/2`: fewer records give an error naming the minimum `⌈1 / (2α)⌉`, and
//! never fewer than the configured `min_records`.
//!
//! The per-component band of the baseline ([`super::ThresholdRule::MonteCarlo`]) uses this
//! quantile per component at `α = P_fa / m` (a Bonferroni split over the `m` components); the
//! scalar statistics (`chi2`, `cusum`, `glr`) use it once at `α = P_fa` ([`MonteCarloRule`]).
//! With `κ = 0` and records exchangeable with the test runs, a fresh run alarms in its window with
//! probability `(C - k + 1) / (C + 1) ≈ α` (the order statistic's coverage).

use super::EvalError;

/// Target false-alarm probability per inspected window, margin and record floor of the Monte
/// Carlo calibration of a scalar statistic (decision 7).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonteCarloRule {
    /// Target false-alarm probability `P_fa ∈ (0, 1)` over the inspected window.
    pub p_fa: f64,
    /// Safety margin `κ ≥ 0`: `h = (1 + κ) q`.
    pub kappa: f64,
    /// Fewest records accepted (the quantile may need more: `⌈1 / (2 P_fa)⌉`).
    pub min_records: usize,
}

/// A scalar threshold `h` set by [`MonteCarloRule`] from per-record maxima.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalarThreshold {
    value: f64,
    quantile: f64,
    quantile_rank: usize,
    n_records: usize,
    rule: MonteCarloRule,
}

impl MonteCarloRule {
    /// Decision 7: `P_fa = 0.01`, `κ = 0.1`, at least 300 records.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            p_fa: 0.01,
            kappa: 0.1,
            min_records: 300,
        }
    }

    /// Records needed by this rule: `max(min_records, ⌈1 / (2 P_fa)⌉)`.
    pub fn required_records(&self) -> Result<usize, EvalError> {
        Ok(minimum_records(self.p_fa, 1)?.max(self.min_records))
    }

    /// The threshold from the per-record maxima `M_c` of the statistic (any order: they are
    /// sorted here). Errors: a parameter out of range, too few records, or a non-finite maximum
    /// (naming the record).
    pub fn threshold(&self, maxima: &[f64]) -> Result<ScalarThreshold, EvalError> {
        check_kappa(self.kappa)?;
        let minimum = self.required_records()?;
        if maxima.len() < minimum {
            return Err(EvalError::TooFewRecords {
                found: maxima.len(),
                minimum,
            });
        }
        if let Some(record_idx) = maxima.iter().position(|m| !m.is_finite()) {
            return Err(EvalError::NonFiniteStatistic { record_idx });
        }
        let mut sorted = maxima.to_vec();
        let (quantile, quantile_rank) = quantile_of_maxima(&mut sorted, self.p_fa);
        Ok(ScalarThreshold {
            value: (1.0 + self.kappa) * quantile,
            quantile,
            quantile_rank,
            n_records: maxima.len(),
            rule: *self,
        })
    }
}

impl ScalarThreshold {
    /// A threshold given by the caller (for studies and tests; no rule behind it). Errors unless
    /// `h` is finite and at least 0.
    pub fn fixed(value: f64) -> Result<Self, EvalError> {
        if !(value >= 0.0 && value.is_finite()) {
            return Err(EvalError::Parameter {
                name: "threshold",
                value,
                valid: "finite, at least 0",
            });
        }
        Ok(Self {
            value,
            quantile: value,
            quantile_rank: 0,
            n_records: 0,
            rule: MonteCarloRule {
                p_fa: f64::NAN,
                kappa: 0.0,
                min_records: 0,
            },
        })
    }

    /// The threshold `h = (1 + κ) q`: an alarm is `s(t) > h`.
    #[must_use]
    pub fn value(&self) -> f64 {
        self.value
    }

    /// The quantile `q` before the margin.
    #[must_use]
    pub fn quantile(&self) -> f64 {
        self.quantile
    }

    /// The 1-based rank `k` of the order statistic used (0 for a fixed threshold).
    #[must_use]
    pub fn quantile_rank(&self) -> usize {
        self.quantile_rank
    }

    /// Calibration records used (0 for a fixed threshold).
    #[must_use]
    pub fn n_records(&self) -> usize {
        self.n_records
    }

    /// The rule (its `p_fa` is NaN for a fixed threshold).
    #[must_use]
    pub fn rule(&self) -> MonteCarloRule {
        self.rule
    }
}

/// Fewest calibration records that resolve the Monte Carlo quantile at level `1 - p_fa / m`:
/// `⌈m / (2 p_fa)⌉` (see the module docs). Errors when `p_fa ∉ (0, 1)` or `m = 0`.
pub fn minimum_records(p_fa: f64, n_components: usize) -> Result<usize, EvalError> {
    if !(p_fa > 0.0 && p_fa < 1.0) {
        return Err(EvalError::ProbabilityOutOfRange { p_fa });
    }
    if n_components == 0 {
        return Err(EvalError::EmptyResiduals {
            n_samples: 0,
            n_components,
        });
    }
    let alpha = p_fa / n_components as f64;
    Ok(((0.5 / alpha) - 1e-9).ceil().max(1.0) as usize)
}

/// The quantile of the maxima at level `1 - alpha` and its 1-based rank `k = C - ⌊α C⌋`: sorts
/// `maxima` in place (total order). The caller checked that there is at least one maximum.
pub(crate) fn quantile_of_maxima(maxima: &mut [f64], alpha: f64) -> (f64, usize) {
    let n_records = maxima.len();
    let rank = n_records - ((alpha * n_records as f64) + 1e-9).floor() as usize;
    let rank = rank.clamp(1, n_records.max(1));
    maxima.sort_by(f64::total_cmp);
    (maxima.get(rank - 1).copied().unwrap_or(f64::NAN), rank)
}

/// The threshold and reference accessors of a statistical detector with fields `reference`,
/// `config` (of type `$config`) and `threshold: Option<ScalarThreshold>`.
macro_rules! statistical_accessors {
    ($config:ty) => {
        /// The detector with threshold `h`.
        #[must_use]
        pub fn with_threshold(mut self, threshold: ScalarThreshold) -> Self {
            self.threshold = Some(threshold);
            self
        }

        /// The threshold and how it was set, once calibrated.
        #[must_use]
        pub fn scalar_threshold(&self) -> Option<&ScalarThreshold> {
            self.threshold.as_ref()
        }

        /// The settings.
        #[must_use]
        pub fn config(&self) -> &$config {
            &self.config
        }

        /// The reference.
        #[must_use]
        pub fn reference(&self) -> &Reference {
            &self.reference
        }
    };
}
pub(crate) use statistical_accessors;

/// Errors unless `κ` is finite and at least 0.
pub(crate) fn check_kappa(kappa: f64) -> Result<(), EvalError> {
    if kappa >= 0.0 && kappa.is_finite() {
        Ok(())
    } else {
        Err(EvalError::Parameter {
            name: "kappa",
            value: kappa,
            valid: "finite, at least 0",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scalar_threshold_is_the_documented_order_statistic() {
        // Maxima 1..=40 shuffled; α = 0.1: k = 40 - 4 = 36, q = 36, h = 1.5 q.
        let maxima: Vec<f64> = (0..40).map(|c| ((c * 17) % 40 + 1) as f64).collect();
        let rule = MonteCarloRule {
            p_fa: 0.1,
            kappa: 0.5,
            min_records: 1,
        };
        let t = rule.threshold(&maxima).unwrap();
        assert_eq!(t.quantile_rank(), 36);
        assert_eq!(t.quantile(), 36.0);
        assert_eq!(t.value(), 54.0);
        assert_eq!(t.n_records(), 40);
        assert_eq!(MonteCarloRule::standard().required_records().unwrap(), 300);
        assert_eq!(
            rule.threshold(&maxima[..4]),
            Err(EvalError::TooFewRecords {
                found: 4,
                minimum: 5
            })
        );
        let mut bad = maxima.clone();
        bad[7] = f64::NAN;
        assert_eq!(
            rule.threshold(&bad),
            Err(EvalError::NonFiniteStatistic { record_idx: 7 })
        );
        assert!(ScalarThreshold::fixed(-1.0).is_err());
    }
}
