//! Sample quantiles for delays and size errors: the linear interpolation of the order statistics
//! (Hyndman & Fan 1996, type 7, the default of R and NumPy). With the values sorted,
//! `x_(1) <= .. <= x_(n)`, the `p` quantile is `x_(⌊h⌋+1) + (h - ⌊h⌋) (x_(⌊h⌋+2) - x_(⌊h⌋+1))`
//! with `h = (n - 1) p`: the median of `[1, 2, 3, 4]` is 2.5 and its 90th percentile is 3.7.

use crate::stats::StatsError;

/// The median and the 90th percentile of a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuantileSummary {
    /// Number of values.
    pub n: usize,
    /// The 0.5 quantile.
    pub median: f64,
    /// The 0.9 quantile.
    pub p90: f64,
}

impl QuantileSummary {
    /// The summary of `values`.
    ///
    /// # Errors
    /// As [`quantile`].
    pub fn new(values: &[f64]) -> Result<Self, StatsError> {
        let sorted = sorted(values)?;
        Ok(Self {
            n: values.len(),
            median: sorted_quantile(&sorted, 0.5),
            p90: sorted_quantile(&sorted, 0.9),
        })
    }
}

/// The `level` quantile (type 7) of `values`.
///
/// # Errors
/// [`StatsError::Empty`] for no values, [`StatsError::NonFinite`] for a NaN or infinite value,
/// [`StatsError::Parameter`] for `level` outside `[0, 1]`.
pub fn quantile(values: &[f64], level: f64) -> Result<f64, StatsError> {
    if !(0.0..=1.0).contains(&level) {
        return Err(StatsError::Parameter {
            name: "level",
            value: level,
            valid: "0 <= level <= 1",
        });
    }
    Ok(sorted_quantile(&sorted(values)?, level))
}

fn sorted(values: &[f64]) -> Result<Vec<f64>, StatsError> {
    if values.is_empty() {
        return Err(StatsError::Empty);
    }
    if let Some(index) = values.iter().position(|v| !v.is_finite()) {
        return Err(StatsError::NonFinite { index });
    }
    let mut res = values.to_vec();
    res.sort_by(f64::total_cmp);
    Ok(res)
}

/// Type 7 on sorted, non-empty, finite values.
fn sorted_quantile(sorted: &[f64], level: f64) -> f64 {
    let h = (sorted.len().saturating_sub(1)) as f64 * level;
    let lo = h.floor() as usize;
    let x_lo = sorted.get(lo).copied().unwrap_or(f64::NAN);
    match sorted.get(lo + 1) {
        Some(&x_hi) => x_lo + (h - lo as f64) * (x_hi - x_lo),
        None => x_lo,
    }
}
