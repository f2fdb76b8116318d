//! The Wilson score interval for a binomial proportion (Wilson 1927; Agresti & Coull 1998), the
//! interval of the correct classification rates. With `x` successes in `n` trials,
//! `p̂ = x / n` and `z = Φ^{-1}((1 + c) / 2)` (the normal quantile of `statrs`):
//!
//! `centre = (p̂ + z² / (2n)) / (1 + z² / n)`,
//! `half = z / (1 + z² / n) · sqrt(p̂ (1 - p̂) / n + z² / (4 n²))`,
//! `[centre - half, centre + half]`.
//!
//! Unlike the Wald interval `p̂ ± z sqrt(p̂ (1 - p̂) / n)`, it is never degenerate: for `x = 0`
//! it is `[0, z² / (n + z²)]` and for `x = n` it is `[n / (n + z²), 1]`.

use statrs::distribution::{ContinuousCDF, Normal};

use crate::stats::StatsError;
use crate::stats::error::check_confidence;

/// A proportion `x / n` with its Wilson score interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Proportion {
    /// Successes `x`.
    pub successes: u64,
    /// Trials `n`.
    pub trials: u64,
    /// `x / n`.
    pub estimate: f64,
    /// Lower end of the interval.
    pub lower: f64,
    /// Upper end of the interval.
    pub upper: f64,
    /// Confidence level `c`.
    pub confidence: f64,
}

/// The Wilson score interval of `successes` out of `trials` at confidence `c` (e.g. 0.95).
///
/// # Errors
/// [`StatsError::NoTrials`] for `n = 0`, [`StatsError::Count`] for `x > n`,
/// [`StatsError::Parameter`] for `c` outside `(0, 1)`.
pub fn wilson_interval(
    successes: u64,
    trials: u64,
    confidence: f64,
) -> Result<Proportion, StatsError> {
    if trials == 0 {
        return Err(StatsError::NoTrials);
    }
    if successes > trials {
        return Err(StatsError::Count { successes, trials });
    }
    check_confidence(confidence)?;
    let z = normal_quantile(0.5 + 0.5 * confidence)?;
    let n = trials as f64;
    let p_hat = successes as f64 / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p_hat + z2 / (2.0 * n)) / denom;
    let half = z / denom * (p_hat * (1.0 - p_hat) / n + z2 / (4.0 * n * n)).sqrt();
    Ok(Proportion {
        successes,
        trials,
        estimate: p_hat,
        // Exact ends at the boundary counts (the formula gives them up to rounding).
        lower: if successes == 0 {
            0.0
        } else {
            (centre - half).max(0.0)
        },
        upper: if successes == trials {
            1.0
        } else {
            (centre + half).min(1.0)
        },
        confidence,
    })
}

/// `Φ^{-1}(level)` of the standard normal distribution, `0 < level < 1`.
pub(crate) fn normal_quantile(level: f64) -> Result<f64, StatsError> {
    let normal = Normal::new(0.0, 1.0).map_err(|_| StatsError::Numerical {
        what: "standard normal distribution",
    })?;
    Ok(normal.inverse_cdf(level))
}
