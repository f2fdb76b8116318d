//! The exact (Garwood 1936) confidence interval for the mean of a Poisson count, for event rates
//! such as false alarms per hour: with `k` events and `α = 1 - c`,
//!
//! `lower = χ²_{α/2}(2k) / 2` (0 for `k = 0`),  `upper = χ²_{1-α/2}(2k + 2) / 2`,
//!
//! where `χ²_q(ν)` is the `q` quantile of the chi-square distribution with `ν` degrees of freedom
//! (from `statrs`). It is the interval obtained by inverting the two one-sided Poisson tests, and
//! covers the mean with probability at least `c`. Divide by the exposure (e.g. hours observed)
//! for a rate.

use statrs::distribution::{ChiSquared, ContinuousCDF};

use crate::stats::StatsError;
use crate::stats::error::check_confidence;

/// A Poisson count with the exact interval of its mean.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CountInterval {
    /// The count `k`.
    pub count: u64,
    /// Lower end of the interval for the mean.
    pub lower: f64,
    /// Upper end of the interval for the mean.
    pub upper: f64,
    /// Confidence level `c`.
    pub confidence: f64,
}

/// A rate `count / exposure` with the interval of the count divided by the exposure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateInterval {
    /// `count / exposure`.
    pub rate: f64,
    /// Lower end.
    pub lower: f64,
    /// Upper end.
    pub upper: f64,
    /// Confidence level `c`.
    pub confidence: f64,
}

impl CountInterval {
    /// The interval of the rate `count / exposure` (`exposure > 0`, e.g. hours).
    ///
    /// # Errors
    /// [`StatsError::Parameter`] for a non-positive or non-finite exposure.
    pub fn rate(&self, exposure: f64) -> Result<RateInterval, StatsError> {
        if !(exposure > 0.0 && exposure.is_finite()) {
            return Err(StatsError::Parameter {
                name: "exposure",
                value: exposure,
                valid: "positive and finite",
            });
        }
        Ok(RateInterval {
            rate: self.count as f64 / exposure,
            lower: self.lower / exposure,
            upper: self.upper / exposure,
            confidence: self.confidence,
        })
    }
}

/// The exact interval of the Poisson mean for `count` events at confidence `c` (e.g. 0.95).
///
/// # Errors
/// [`StatsError::Parameter`] for `c` outside `(0, 1)`, [`StatsError::Numerical`] if a
/// chi-square distribution cannot be built.
pub fn poisson_interval(count: u64, confidence: f64) -> Result<CountInterval, StatsError> {
    check_confidence(confidence)?;
    let alpha = 1.0 - confidence;
    let k = count as f64;
    let chi2 = |freedom: f64, level: f64| {
        ChiSquared::new(freedom)
            .map(|dist| dist.inverse_cdf(level))
            .map_err(|_| StatsError::Numerical {
                what: "chi-square distribution",
            })
    };
    let lower = if count == 0 {
        0.0
    } else {
        0.5 * chi2(2.0 * k, 0.5 * alpha)?
    };
    let upper = 0.5 * chi2(2.0 * k + 2.0, 1.0 - 0.5 * alpha)?;
    Ok(CountInterval {
        count,
        lower,
        upper,
        confidence,
    })
}
