//! Small order statistics of the reports (medians of delays and ratios).

/// Median of sorted values, `None` if there are none.
#[must_use]
pub fn median(sorted: &[f64]) -> Option<f64> {
    let n = sorted.len();
    match n {
        0 => None,
        n if n % 2 == 1 => sorted.get(n / 2).copied(),
        n => Some(0.5 * (sorted.get(n / 2 - 1)? + sorted.get(n / 2)?)),
    }
}
