//! Streaming summaries of fault-free calibration records (method.md §5, decision 7): per record
//! the count, mean, co-moment matrix, maximum and minimum of each residual component over a
//! window, and their pooling over records in a fixed order.
//!
//! A record enters calibration only through its [`RecordSummary`], so the caller may summarise
//! records in parallel, keep the summaries in record order and drop the residuals. Pooling
//! (Chan, Golub and LeVeque 1979) gives the mean and co-moment of the concatenated windows:
//! `μ = Σ_c n_c μ_c / N` and `M = Σ_c (M_c + n_c (μ_c - μ)(μ_c - μ)^T)`, summed in record order,
//! so that the result does not depend on how the summaries were computed.

use nalgebra::DMatrix;

use super::{EvalError, Window, check_finite, check_shape};

/// Per-component statistics of one residual record over a window.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordSummary {
    n_samples: usize,
    mean: Vec<f64>,
    comoment: DMatrix<f64>,
    max: Vec<f64>,
    min: Vec<f64>,
}

/// Pooled mean and co-moment of several summaries.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Pooled {
    /// Samples over all windows `N`.
    pub(crate) n_samples: usize,
    /// Pooled mean `μ`.
    pub(crate) mean: Vec<f64>,
    /// Pooled co-moment `M` (`p x p`, symmetric); the covariance is `M / (N - 1)`.
    pub(crate) comoment: DMatrix<f64>,
}

impl RecordSummary {
    /// Summarises `residuals` (`N x p`) over `window`. Errors on an empty record, a window out of
    /// range, or a non-finite value inside the window (naming component and sample).
    ///
    /// The co-moment is `M_ij = Σ_t (r_i(t) - μ_i)(r_j(t) - μ_j)` over the window, `O(N p²)`.
    pub fn new(residuals: &DMatrix<f64>, window: Window) -> Result<Self, EvalError> {
        check_shape(residuals, None)?;
        window.check(residuals.nrows())?;
        check_finite(residuals, window)?;
        let (n_rows, n_components) = residuals.shape();
        let data = residuals.as_slice();
        // Column-major storage: component `i` over the window (in range: the window was checked).
        let column = |i: usize| &data[i * n_rows + window.start_idx..i * n_rows + window.end_idx()];
        let mut mean = vec![0.0; n_components];
        let (mut max, mut min) = (
            vec![f64::NEG_INFINITY; n_components],
            vec![f64::INFINITY; n_components],
        );
        for i in 0..n_components {
            let values = column(i);
            mean[i] = values.iter().sum::<f64>() / window.len as f64;
            for v in values {
                max[i] = max[i].max(*v);
                min[i] = min[i].min(*v);
            }
        }
        let mut comoment = DMatrix::zeros(n_components, n_components);
        for i in 0..n_components {
            for j in 0..=i {
                let (mu_i, mu_j) = (mean[i], mean[j]);
                let c: f64 = column(i)
                    .iter()
                    .zip(column(j))
                    .map(|(a, b)| (a - mu_i) * (b - mu_j))
                    .sum();
                comoment[(i, j)] = c;
                comoment[(j, i)] = c;
            }
        }
        Ok(Self {
            n_samples: window.len,
            mean,
            comoment,
            max,
            min,
        })
    }

    /// Samples summarised.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// Number of residual components.
    #[must_use]
    pub fn n_components(&self) -> usize {
        self.mean.len()
    }

    /// Per-component mean over the window.
    #[must_use]
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Co-moment matrix `M_ij = Σ_t (r_i - μ_i)(r_j - μ_j)` over the window (`p x p`).
    #[must_use]
    pub fn comoment(&self) -> &DMatrix<f64> {
        &self.comoment
    }

    /// Per-component maximum over the window.
    #[must_use]
    pub fn max(&self) -> &[f64] {
        &self.max
    }

    /// Per-component minimum over the window.
    #[must_use]
    pub fn min(&self) -> &[f64] {
        &self.min
    }

    /// `max_t |r_i(t) - mu|` over the window, from the stored extremes.
    #[must_use]
    pub fn max_abs_deviation(&self, component_idx: usize, mu: f64) -> f64 {
        (self.max[component_idx] - mu).max(mu - self.min[component_idx])
    }
}

/// Pools summaries in slice order. Errors when there are none or their widths differ.
pub(crate) fn pool(summaries: &[RecordSummary]) -> Result<Pooled, EvalError> {
    let first = summaries.first().ok_or(EvalError::TooFewRecords {
        found: 0,
        minimum: 1,
    })?;
    let n_components = first.n_components();
    if let Some(s) = summaries.iter().find(|s| s.n_components() != n_components) {
        return Err(EvalError::WidthMismatch {
            expected: n_components,
            found: s.n_components(),
        });
    }
    let n_samples: usize = summaries.iter().map(|s| s.n_samples).sum();
    let mut mean = vec![0.0; n_components];
    for s in summaries {
        for (m, mu) in mean.iter_mut().zip(&s.mean) {
            *m += mu * s.n_samples as f64;
        }
    }
    mean.iter_mut().for_each(|m| *m /= n_samples as f64);
    let mut comoment = DMatrix::zeros(n_components, n_components);
    for s in summaries {
        let n = s.n_samples as f64;
        for i in 0..n_components {
            for j in 0..n_components {
                let (delta_i, delta_j) = (s.mean[i] - mean[i], s.mean[j] - mean[j]);
                comoment[(i, j)] += s.comoment[(i, j)] + n * delta_i * delta_j;
            }
        }
    }
    Ok(Pooled {
        n_samples,
        mean,
        comoment,
    })
}

impl Pooled {
    /// The divisor `N - 1` of the sample covariance (at least 1).
    pub(crate) fn dof(&self) -> f64 {
        self.n_samples.saturating_sub(1).max(1) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooled_moments_are_those_of_the_concatenated_windows() {
        let a = DMatrix::from_row_slice(4, 2, &[1.0, 0.5, 2.0, -1.0, 3.0, 2.0, 10.0, 0.0]);
        let b = DMatrix::from_row_slice(3, 2, &[-1.0, 4.0, 0.5, 1.0, 4.0, -2.0]);
        let all = DMatrix::from_row_slice(
            7,
            2,
            &[
                1.0, 0.5, 2.0, -1.0, 3.0, 2.0, 10.0, 0.0, -1.0, 4.0, 0.5, 1.0, 4.0, -2.0,
            ],
        );
        let parts = [
            RecordSummary::new(&a, Window::whole(4)).unwrap(),
            RecordSummary::new(&b, Window::whole(3)).unwrap(),
        ];
        let whole = RecordSummary::new(&all, Window::whole(7)).unwrap();
        let pooled = pool(&parts).unwrap();
        assert_eq!(pooled.n_samples, 7);
        for i in 0..2 {
            assert!((pooled.mean[i] - whole.mean()[i]).abs() < 1e-14);
            for j in 0..2 {
                assert!((pooled.comoment[(i, j)] - whole.comoment()[(i, j)]).abs() < 1e-12);
            }
        }
        assert_eq!(whole.comoment()[(0, 1)], whole.comoment()[(1, 0)]);
        assert_eq!(whole.max(), &[10.0, 4.0]);
        assert_eq!(whole.min(), &[-1.0, -2.0]);
    }
}
