//! Weighted least squares on lagged signals, the building block of the ARX fit, the Hannan-Rissanen
//! and Durbin initialisations (method.md §1.3, §1.4) and the residual covariances.
//!
//! A regression is described by a target signal and columns `sign * s(t - lag)`; the filters and
//! lags always run over the whole record and only the rows (samples with positive weight from a
//! start index on) enter the cost, so non-contiguous regions are never concatenated (§7).

use nalgebra::DMatrix;

use super::qr::QrAccumulator;

/// The rows of a weighted cost: sample indices with positive weight and their square-root weights.
#[derive(Debug, Clone)]
pub(crate) struct RowSet {
    idx: Vec<usize>,
    sqrt_w: Vec<f64>,
    weight_sum: f64,
}

impl RowSet {
    /// Samples `t >= start` of a record of `n_samples`, weighted by `weights` (all ones if `None`).
    /// Samples with zero weight are left out.
    pub(crate) fn new(n_samples: usize, start: usize, weights: Option<&[f64]>) -> Self {
        let mut idx = Vec::with_capacity(n_samples.saturating_sub(start));
        let mut sqrt_w = Vec::with_capacity(idx.capacity());
        let mut weight_sum = 0.0;
        for t in start..n_samples {
            let w = weights.map_or(1.0, |w| w.get(t).copied().unwrap_or(0.0));
            if w > 0.0 {
                idx.push(t);
                sqrt_w.push(w.sqrt());
                weight_sum += w;
            }
        }
        Self {
            idx,
            sqrt_w,
            weight_sum,
        }
    }

    /// The same rows restricted to `t >= start`.
    pub(crate) fn starting_at(&self, start: usize) -> Self {
        let first = self.idx.partition_point(|&t| t < start);
        let idx = self.idx[first..].to_vec();
        let sqrt_w = self.sqrt_w[first..].to_vec();
        let weight_sum = sqrt_w.iter().map(|s| s * s).sum();
        Self {
            idx,
            sqrt_w,
            weight_sum,
        }
    }

    /// Every `s`-th row with `s = ceil(len / max_rows)`, so at most `max_rows` rows spread over the
    /// whole record (the lagged regressors are unaffected: they come from the full signals).
    pub(crate) fn thinned(&self, max_rows: usize) -> Self {
        if self.idx.len() <= max_rows || max_rows == 0 {
            return self.clone();
        }
        let stride = self.idx.len().div_ceil(max_rows);
        let idx: Vec<usize> = self.idx.iter().step_by(stride).copied().collect();
        let sqrt_w: Vec<f64> = self.sqrt_w.iter().step_by(stride).copied().collect();
        let weight_sum = sqrt_w.iter().map(|s| s * s).sum();
        Self {
            idx,
            sqrt_w,
            weight_sum,
        }
    }

    /// Number of rows.
    pub(crate) fn len(&self) -> usize {
        self.idx.len()
    }

    /// Sum of the weights.
    pub(crate) fn weight_sum(&self) -> f64 {
        self.weight_sum
    }

    /// Sample indices.
    pub(crate) fn indices(&self) -> &[usize] {
        &self.idx
    }

    /// Square-root weights, one per row.
    pub(crate) fn sqrt_weights(&self) -> &[f64] {
        &self.sqrt_w
    }

    /// `Σ w(t) e(t)^2` over the rows.
    pub(crate) fn weighted_sum_sq(&self, e: &[f64]) -> f64 {
        self.idx
            .iter()
            .zip(&self.sqrt_w)
            .map(|(&t, s)| (s * e[t]).powi(2))
            .sum()
    }

    /// Weighted second-moment matrix `Σ w e e^T / Σ w` of several signals over the rows.
    pub(crate) fn second_moment(&self, signals: &[&[f64]]) -> DMatrix<f64> {
        let m = signals.len();
        let mut res = DMatrix::zeros(m, m);
        if self.weight_sum > 0.0 {
            for i in 0..m {
                for j in 0..=i {
                    let s: f64 = self
                        .idx
                        .iter()
                        .zip(&self.sqrt_w)
                        .map(|(&t, w)| w * w * signals[i][t] * signals[j][t])
                        .sum();
                    res[(i, j)] = s / self.weight_sum;
                    res[(j, i)] = res[(i, j)];
                }
            }
        }
        res
    }
}

/// One regressor column: `sign * signal(t - lag)`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LagColumn<'a> {
    pub(crate) signal: &'a [f64],
    pub(crate) lag: usize,
    pub(crate) sign: f64,
}

/// The columns `sign * s(t - 1) .. sign * s(t - n_lags)` of one signal, appended to `columns`.
pub(crate) fn push_lags<'a>(
    columns: &mut Vec<LagColumn<'a>>,
    signal: &'a [f64],
    n_lags: usize,
    sign: f64,
) {
    columns.extend((1..=n_lags).map(|lag| LagColumn { signal, lag, sign }));
}

/// Folds the weighted rows `sqrt(w) [columns(t), target(t)]` into a fresh factor in `acc`.
///
/// Every row index must be at least the largest lag.
pub(crate) fn accumulate(
    target: &[f64],
    columns: &[LagColumn<'_>],
    rows: &RowSet,
    acc: &mut QrAccumulator,
) {
    debug_assert_eq!(acc.n_params(), columns.len());
    acc.reset();
    let cap = acc.capacity();
    for (idx, sw) in rows.idx.chunks(cap).zip(rows.sqrt_w.chunks(cap)) {
        for (j, column) in columns.iter().enumerate() {
            let out = acc.column_mut(j);
            for ((o, &t), &s) in out.iter_mut().zip(idx).zip(sw) {
                *o = column.sign * s * column.signal[t - column.lag];
            }
        }
        let out = acc.column_mut(columns.len());
        for ((o, &t), &s) in out.iter_mut().zip(idx).zip(sw) {
            *o = s * target[t];
        }
        acc.fold(idx.len());
    }
}

/// `target(t) - Σ_j θ_j columns_j(t)` for every `t`, with signals zero before the first sample.
pub(crate) fn residual(target: &[f64], columns: &[LagColumn<'_>], theta: &[f64]) -> Vec<f64> {
    let mut res = target.to_vec();
    for (column, &coef) in columns.iter().zip(theta) {
        if column.lag >= res.len() {
            continue;
        }
        let scale = column.sign * coef;
        let n_used = res.len().saturating_sub(column.lag);
        for (r, s) in res[column.lag..].iter_mut().zip(&column.signal[..n_used]) {
            *r -= scale * s;
        }
    }
    res
}

/// [`residual`] at the samples `at` only (zero elsewhere): the initialisation needs the innovation
/// estimates only at the lags of its second-stage rows.
pub(crate) fn residual_at(
    target: &[f64],
    columns: &[LagColumn<'_>],
    theta: &[f64],
    at: impl IntoIterator<Item = usize>,
) -> Vec<f64> {
    let mut res = vec![0.0; target.len()];
    for t in at {
        let Some(&y) = target.get(t) else { continue };
        let mut r = y;
        for (column, &coef) in columns.iter().zip(theta) {
            if let Some(&x) = t.checked_sub(column.lag).and_then(|i| column.signal.get(i)) {
                r -= column.sign * coef * x;
            }
        }
        res[t] = r;
    }
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_skip_zero_weights_and_start() {
        let w = [1.0, 0.0, 4.0, 0.25, 0.0, 1.0];
        let rows = RowSet::new(6, 2, Some(&w));
        assert_eq!(rows.indices(), &[2, 3, 5]);
        assert_eq!(rows.sqrt_weights(), &[2.0, 0.5, 1.0]);
        assert!((rows.weight_sum() - 5.25).abs() < 1e-15);
        assert_eq!(rows.starting_at(4).indices(), &[5]);
        let e = [9.0, 9.0, 1.0, 2.0, 9.0, 3.0];
        assert!((rows.weighted_sum_sq(&e) - (4.0 + 1.0 + 9.0)).abs() < 1e-12);
    }

    #[test]
    fn lagged_fit_recovers_an_exact_ar_model() {
        // s(t) = 1.5 s(t-1) - 0.7 s(t-2) + x(t), x known: fit s on -s lags and x.
        let n = 200;
        let x: Vec<f64> = (0..n).map(|t| ((t * 7919) % 13) as f64 - 6.0).collect();
        let mut s = vec![0.0; n];
        for t in 0..n {
            let s1 = if t >= 1 { s[t - 1] } else { 0.0 };
            let s2 = if t >= 2 { s[t - 2] } else { 0.0 };
            s[t] = 1.5 * s1 - 0.7 * s2 + x[t];
        }
        let mut columns = Vec::new();
        push_lags(&mut columns, &s, 2, -1.0);
        columns.push(LagColumn {
            signal: &x,
            lag: 0,
            sign: 1.0,
        });
        let mut acc = QrAccumulator::new(3);
        accumulate(&s, &columns, &RowSet::new(n, 2, None), &mut acc);
        let theta = acc.solve().unwrap();
        assert!(
            (theta[0] + 1.5).abs() < 1e-10
                && (theta[1] - 0.7).abs() < 1e-10
                && (theta[2] - 1.0).abs() < 1e-10
        );
        let e = residual(&s, &columns, &theta);
        assert!(e[2..].iter().all(|v| v.abs() < 1e-8));
        let sparse = residual_at(&s, &columns, &theta, [5, 9]);
        assert_eq!(sparse[5], e[5]);
        assert_eq!(sparse[9], e[9]);
        assert_eq!(sparse[6], 0.0);
    }
}
