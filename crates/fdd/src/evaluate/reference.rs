//! The fault-free reference of the statistical detectors: the mean `μ` and covariance `Σ` of the
//! residual estimated on the calibration records (pooled from their [`RecordSummary`]s in record
//! order), the Cholesky factor `Σ = L L^T` and the whitening map `e = L^{-1} (r - μ)`, under which
//! a fault-free white Gaussian residual becomes `N(0, I)` (Basseville and Nikiforov 1993, §7.2).
//!
//! The factorisation is the textbook outer-product Cholesky (Golub and Van Loan 2013, Alg. 4.2.1)
//! so that a singular covariance can be reported with the component at which it fails: component
//! `i` is rejected when its variance given components `0..i`, `L_ii²`, is below `10^-12 Σ_ii`
//! (whitening would amplify rounding by more than `10^6`).

use nalgebra::DMatrix;

use super::summary::pool;
use super::{EvalError, RecordSummary};

/// Smallest accepted ratio `L_ii² / Σ_ii` (conditional over marginal variance).
const MIN_CONDITIONAL_VARIANCE_RATIO: f64 = 1e-12;

/// Mean, covariance and whitening of the fault-free residual.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    mean: Vec<f64>,
    covariance: DMatrix<f64>,
    /// `L`, lower triangle packed by rows: `(i, j)`, `j ≤ i`, at `i (i + 1) / 2 + j`.
    factor: Vec<f64>,
    /// `L^{-1}`, packed like `factor`.
    whitener: Vec<f64>,
    /// `1 / σ_i`, `σ_i = sqrt(Σ_ii)`.
    inv_std: Vec<f64>,
    n_samples: usize,
}

impl Reference {
    /// A reference with a known mean (`p` values) and covariance (`p x p`, symmetric positive
    /// definite; only its lower triangle is read). Errors on mismatched sizes, non-finite values
    /// or a singular covariance.
    pub fn new(mean: Vec<f64>, covariance: &DMatrix<f64>) -> Result<Self, EvalError> {
        let n_components = mean.len();
        if n_components == 0 {
            return Err(EvalError::EmptyResiduals {
                n_samples: 0,
                n_components,
            });
        }
        if covariance.shape() != (n_components, n_components) {
            return Err(EvalError::WidthMismatch {
                expected: n_components,
                found: covariance.nrows().max(covariance.ncols()),
            });
        }
        if let Some(component_idx) = mean.iter().position(|m| !m.is_finite()) {
            return Err(EvalError::NonFinite {
                component_idx,
                sample_idx: 0,
            });
        }
        if let Some(k) = covariance.iter().position(|c| !c.is_finite()) {
            return Err(EvalError::NonFinite {
                component_idx: k / n_components,
                sample_idx: k % n_components,
            });
        }
        let covariance = DMatrix::from_fn(n_components, n_components, |i, j| {
            covariance[(i.max(j), i.min(j))]
        });
        let factor = cholesky(&covariance)?;
        let whitener = invert_lower(&factor, n_components);
        let inv_std = (0..n_components)
            .map(|i| 1.0 / covariance[(i, i)].sqrt())
            .collect();
        Ok(Self {
            mean,
            covariance,
            factor,
            whitener,
            inv_std,
            n_samples: 0,
        })
    }

    /// The reference estimated on calibration records: the pooled mean and the sample covariance
    /// `M / (N - 1)` of their windows (summed in slice order). Errors: no summaries, widths that
    /// differ, or a singular covariance.
    pub fn pooled(summaries: &[RecordSummary]) -> Result<Self, EvalError> {
        let pooled = pool(summaries)?;
        let covariance = &pooled.comoment / pooled.dof();
        let mut reference = Self::new(pooled.mean, &covariance)?;
        reference.n_samples = pooled.n_samples;
        Ok(reference)
    }

    /// Number of residual components `p`.
    #[must_use]
    pub fn n_components(&self) -> usize {
        self.mean.len()
    }

    /// Mean `μ`.
    #[must_use]
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Covariance `Σ` (`p x p`).
    #[must_use]
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.covariance
    }

    /// Standard deviations `σ_i = sqrt(Σ_ii)`.
    #[must_use]
    pub fn std(&self) -> Vec<f64> {
        self.inv_std.iter().map(|s| 1.0 / s).collect()
    }

    /// Samples behind the estimate (0 for a reference given by [`Reference::new`]).
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.n_samples
    }

    /// `e = L^{-1} (r - μ)`. Errors when `sample` does not have `p` values.
    pub fn whiten(&self, sample: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.check_len(sample.len())?;
        let mut out = vec![0.0; sample.len()];
        self.whiten_into(sample, &mut out);
        Ok(out)
    }

    /// `L e`: a whitened vector back in residual units (a step estimated in the whitened residual,
    /// for instance). Errors when `white` does not have `p` values.
    pub fn colour(&self, white: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.check_len(white.len())?;
        Ok((0..white.len())
            .map(|i| {
                let row = packed_row(&self.factor, i);
                row.iter().zip(white).map(|(l, e)| l * e).sum()
            })
            .collect())
    }

    /// `e = L^{-1} (r - μ)` into `out` (both of length `p`, checked by the caller): `p (p + 3) / 2`
    /// multiply-adds, in place from the last component down, each row summed in component order
    /// (unrolled for `p ≤ 8`, the same arithmetic).
    #[inline]
    pub(crate) fn whiten_into(&self, sample: &[f64], out: &mut [f64]) {
        match out.len() {
            1 => self.whiten_fixed::<1>(sample, out),
            2 => self.whiten_fixed::<2>(sample, out),
            3 => self.whiten_fixed::<3>(sample, out),
            4 => self.whiten_fixed::<4>(sample, out),
            5 => self.whiten_fixed::<5>(sample, out),
            6 => self.whiten_fixed::<6>(sample, out),
            7 => self.whiten_fixed::<7>(sample, out),
            8 => self.whiten_fixed::<8>(sample, out),
            _ => {
                for ((o, r), m) in out.iter_mut().zip(sample).zip(&self.mean) {
                    *o = r - m;
                }
                for i in (0..out.len()).rev() {
                    let row = packed_row(&self.whitener, i);
                    let e = row
                        .iter()
                        .zip(out.iter())
                        .fold(0.0, |acc, (w, d)| acc + w * d);
                    if let Some(o) = out.get_mut(i) {
                        *o = e;
                    }
                }
            }
        }
    }

    /// [`Reference::whiten_into`] for `p = P` known at compile time.
    #[inline]
    fn whiten_fixed<const P: usize>(&self, sample: &[f64], out: &mut [f64]) {
        let (Some(sample), Some(mean), Some(w), Some(out)) = (
            sample.first_chunk::<P>(),
            self.mean.first_chunk::<P>(),
            self.whitener.get(..P * (P + 1) / 2),
            out.first_chunk_mut::<P>(),
        ) else {
            return;
        };
        let mut d = [0.0; P];
        for ((d, r), m) in d.iter_mut().zip(sample).zip(mean) {
            *d = r - m;
        }
        for (i, o) in out.iter_mut().enumerate() {
            let start = i * (i + 1) / 2;
            let mut acc = 0.0;
            for (w, d) in w[start..=start + i].iter().zip(&d) {
                acc += w * d;
            }
            *o = acc;
        }
    }

    /// `z_i = (r_i - μ_i) / σ_i` into `out` (both of length `p`, checked by the caller).
    #[inline]
    pub(crate) fn standardise_into(&self, sample: &[f64], out: &mut [f64]) {
        for (((o, r), m), s) in out
            .iter_mut()
            .zip(sample)
            .zip(&self.mean)
            .zip(&self.inv_std)
        {
            *o = (r - m) * s;
        }
    }

    fn check_len(&self, found: usize) -> Result<(), EvalError> {
        if found == self.n_components() {
            Ok(())
        } else {
            Err(EvalError::WidthMismatch {
                expected: self.n_components(),
                found,
            })
        }
    }
}

/// Row `i` of a packed lower triangle (`i + 1` values; empty if out of range).
#[inline]
fn packed_row(packed: &[f64], i: usize) -> &[f64] {
    let start = i * (i + 1) / 2;
    packed.get(start..start + i + 1).unwrap_or(&[])
}

/// The Cholesky factor `L` of a symmetric matrix, packed by rows, or the first component whose
/// conditional variance is not positive enough.
fn cholesky(a: &DMatrix<f64>) -> Result<Vec<f64>, EvalError> {
    let n = a.nrows();
    let mut l = vec![0.0; n * (n + 1) / 2];
    for i in 0..n {
        for j in 0..=i {
            let (row_i, row_j) = (i * (i + 1) / 2, j * (j + 1) / 2);
            let dot: f64 = (0..j).map(|k| l[row_i + k] * l[row_j + k]).sum();
            let v = a[(i, j)] - dot;
            if j == i {
                let ratio = if a[(i, i)] > 0.0 { v / a[(i, i)] } else { 0.0 };
                // Also rejects a NaN ratio.
                if ratio.is_nan() || ratio < MIN_CONDITIONAL_VARIANCE_RATIO {
                    return Err(EvalError::SingularCovariance {
                        component_idx: i,
                        conditional_variance_ratio: ratio.max(0.0),
                    });
                }
                l[row_i + i] = v.sqrt();
            } else {
                l[row_i + j] = v / l[row_j + j];
            }
        }
    }
    Ok(l)
}

/// `L^{-1}` of a packed lower-triangular `L` with a positive diagonal, packed by rows (forward
/// substitution, one column of the identity at a time).
fn invert_lower(l: &[f64], n: usize) -> Vec<f64> {
    let mut inv = vec![0.0; l.len()];
    for col in 0..n {
        for i in col..n {
            let row_i = i * (i + 1) / 2;
            let rhs = if i == col { 1.0 } else { 0.0 };
            let dot: f64 = (col..i)
                .map(|k| l[row_i + k] * inv[k * (k + 1) / 2 + col])
                .sum();
            inv[row_i + col] = (rhs - dot) / l[row_i + i];
        }
    }
    inv
}

#[cfg(test)]
mod tests {
    use nalgebra::DVector;

    use super::*;

    #[test]
    fn whitening_inverts_the_covariance_and_colouring_undoes_it() {
        let a = DMatrix::from_row_slice(3, 3, &[2.0, 0.0, 0.0, 0.6, 1.0, 0.0, -0.4, 0.3, 0.5]);
        let sigma = &a * a.transpose();
        let mean = vec![1.0, -2.0, 0.5];
        let reference = Reference::new(mean.clone(), &sigma).unwrap();
        let r = [2.5, -1.0, 0.0];
        let e = reference.whiten(&r).unwrap();
        // e^T e = (r - μ)^T Σ^{-1} (r - μ).
        let d = DVector::from_iterator(3, r.iter().zip(&mean).map(|(r, m)| r - m));
        let maha = (d.transpose() * sigma.clone().try_inverse().unwrap() * &d)[(0, 0)];
        let ee: f64 = e.iter().map(|v| v * v).sum();
        assert!((ee - maha).abs() < 1e-12 * maha);
        let back = reference.colour(&e).unwrap();
        for (b, d) in back.iter().zip(d.iter()) {
            assert!((b - d).abs() < 1e-12);
        }
        let std = reference.std();
        assert!((std[0] - 2.0).abs() < 1e-15);
        assert!(reference.whiten(&[1.0]).is_err());
    }

    #[test]
    fn a_singular_covariance_names_the_dependent_component() {
        // Component 2 = component 0 + component 1.
        let sigma = DMatrix::from_row_slice(3, 3, &[1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 1.0, 2.0]);
        match Reference::new(vec![0.0; 3], &sigma) {
            Err(EvalError::SingularCovariance { component_idx, .. }) => {
                assert_eq!(component_idx, 2);
            }
            other => panic!("expected a singular covariance, got {other:?}"),
        }
        assert!(Reference::new(vec![0.0; 2], &DMatrix::identity(3, 3)).is_err());
    }
}
