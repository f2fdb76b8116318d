//! Feature standardisation for clustering (method.md §6: "every column standardised").
//!
//! Columns are shifted by their mean and divided by their sample standard deviation (divisor
//! `N - 1`); the pair is stored so that new data (and centres) can be mapped both ways. The
//! standardised features are kept in one flat `Vec`, feature by feature (`z[k * N + t]`, the
//! layout of `DMatrix`): the clustering loops run over blocks of consecutive samples of one
//! feature at a time, which the compiler turns into SIMD code.

use nalgebra::DMatrix;

use super::ClusterError;

/// Per-feature mean and standard deviation of the fitting data.
#[derive(Debug, Clone, PartialEq)]
pub struct Standardisation {
    mean: Vec<f64>,
    std: Vec<f64>,
}

/// Standardised features, feature-major (`values[k * n_samples + t]`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct FeatureColumns {
    pub(crate) values: Vec<f64>,
    pub(crate) n_samples: usize,
    pub(crate) n_features: usize,
}

impl Standardisation {
    /// Computes the column means and standard deviations of an `N x p` feature matrix.
    ///
    /// Errors: an empty matrix, `N < 2`, a non-finite entry (naming its column and row), or a
    /// constant column (zero standard deviation, or one below `1e-12` times its mean magnitude).
    pub fn fit(features: &DMatrix<f64>) -> Result<Self, ClusterError> {
        check_finite(features)?;
        let (n_samples, n_features) = features.shape();
        if n_samples < 2 {
            return Err(ClusterError::TooFewSamples {
                n_samples,
                minimum: 2,
            });
        }
        let mut mean = Vec::with_capacity(n_features);
        let mut std = Vec::with_capacity(n_features);
        for (feature_idx, column) in features.column_iter().enumerate() {
            let mu = column.iter().sum::<f64>() / n_samples as f64;
            let ss: f64 = column.iter().map(|v| (v - mu) * (v - mu)).sum();
            let sigma = (ss / (n_samples - 1) as f64).sqrt();
            if sigma <= 1e-12 * mu.abs() || sigma.is_nan() {
                return Err(ClusterError::ConstantFeature {
                    feature_idx,
                    std: sigma,
                });
            }
            mean.push(mu);
            std.push(sigma);
        }
        Ok(Self { mean, std })
    }

    /// A standardisation from stored statistics (e.g. of a saved model): `mean` and `std` per
    /// feature, in feature units.
    ///
    /// Errors: empty or mismatched lists ([`ClusterError::FeatureCount`]), a non-finite mean
    /// ([`ClusterError::NonFinite`] at sample 0) or a standard deviation that is not finite and
    /// positive ([`ClusterError::ConstantFeature`]).
    pub fn new(mean: Vec<f64>, std: Vec<f64>) -> Result<Self, ClusterError> {
        if mean.is_empty() || std.len() != mean.len() {
            return Err(ClusterError::FeatureCount {
                expected: mean.len().max(1),
                found: std.len(),
            });
        }
        for (feature_idx, (mu, sigma)) in mean.iter().zip(&std).enumerate() {
            if !mu.is_finite() {
                return Err(ClusterError::NonFinite {
                    feature_idx,
                    sample_idx: 0,
                });
            }
            if !(sigma.is_finite() && *sigma > 0.0) {
                return Err(ClusterError::ConstantFeature {
                    feature_idx,
                    std: *sigma,
                });
            }
        }
        Ok(Self { mean, std })
    }

    /// Column means, in the units of the features.
    #[must_use]
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// Column standard deviations (divisor `N - 1`), in the units of the features.
    #[must_use]
    pub fn std(&self) -> &[f64] {
        &self.std
    }

    /// Number of features `p`.
    #[must_use]
    pub fn n_features(&self) -> usize {
        self.mean.len()
    }

    /// Standardises a feature matrix with the stored mean and std: `(x - mean) / std`.
    pub fn apply(&self, features: &DMatrix<f64>) -> Result<DMatrix<f64>, ClusterError> {
        let columns = self.columns(features)?;
        Ok(DMatrix::from_vec(
            columns.n_samples,
            columns.n_features,
            columns.values,
        ))
    }

    /// Maps standardised rows (e.g. cluster centres) back to feature units: `z * std + mean`.
    pub fn invert(&self, standardised: &DMatrix<f64>) -> Result<DMatrix<f64>, ClusterError> {
        if standardised.ncols() != self.n_features() {
            return Err(ClusterError::FeatureCount {
                expected: self.n_features(),
                found: standardised.ncols(),
            });
        }
        let mut out = standardised.clone();
        for (k, mut column) in out.column_iter_mut().enumerate() {
            column
                .iter_mut()
                .for_each(|v| *v = *v * self.std[k] + self.mean[k]);
        }
        Ok(out)
    }

    /// Standardised features in the flat feature-major layout of the clustering loops.
    pub(crate) fn columns(&self, features: &DMatrix<f64>) -> Result<FeatureColumns, ClusterError> {
        let (n_samples, n_features) = features.shape();
        if n_features != self.n_features() {
            return Err(ClusterError::FeatureCount {
                expected: self.n_features(),
                found: n_features,
            });
        }
        check_finite(features)?;
        let mut values = Vec::with_capacity(n_samples * n_features);
        for (k, column) in features.column_iter().enumerate() {
            let (mu, sigma) = (self.mean[k], self.std[k]);
            values.extend(column.iter().map(|v| (v - mu) / sigma));
        }
        Ok(FeatureColumns {
            values,
            n_samples,
            n_features,
        })
    }
}

/// Rejects an empty matrix and names the first non-finite entry (scanning sample by sample).
fn check_finite(features: &DMatrix<f64>) -> Result<(), ClusterError> {
    let (n_samples, n_features) = features.shape();
    if n_samples == 0 || n_features == 0 {
        return Err(ClusterError::Empty {
            n_samples,
            n_features,
        });
    }
    for sample_idx in 0..n_samples {
        for feature_idx in 0..n_features {
            if !features[(sample_idx, feature_idx)].is_finite() {
                return Err(ClusterError::NonFinite {
                    feature_idx,
                    sample_idx,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standardised_columns_have_zero_mean_unit_std_and_invert_back() {
        let x = DMatrix::from_row_slice(4, 2, &[1.0, 10.0, 2.0, 20.0, 3.0, 10.0, 4.0, 40.0]);
        let s = Standardisation::fit(&x).unwrap();
        let z = s.apply(&x).unwrap();
        for column in z.column_iter() {
            assert!(column.mean().abs() < 1e-15);
            assert!((column.variance() * 4.0 / 3.0 - 1.0).abs() < 1e-14);
        }
        let back = s.invert(&z).unwrap();
        assert!((back - x).amax() < 1e-12);
    }

    #[test]
    fn stored_statistics_rebuild_the_standardisation() {
        let x = DMatrix::from_row_slice(3, 2, &[1.0, 10.0, 2.0, 30.0, 3.0, 20.0]);
        let fitted = Standardisation::fit(&x).unwrap();
        let rebuilt = Standardisation::new(fitted.mean().to_vec(), fitted.std().to_vec()).unwrap();
        assert_eq!(rebuilt, fitted);
        assert!(matches!(
            Standardisation::new(vec![1.0], vec![0.0]),
            Err(ClusterError::ConstantFeature { feature_idx: 0, .. })
        ));
        assert!(matches!(
            Standardisation::new(vec![1.0, f64::NAN], vec![1.0, 1.0]),
            Err(ClusterError::NonFinite { feature_idx: 1, .. })
        ));
        assert!(Standardisation::new(vec![1.0, 2.0], vec![1.0]).is_err());
        assert!(Standardisation::new(vec![], vec![]).is_err());
    }

    #[test]
    fn nan_and_constant_features_are_named() {
        let mut x = DMatrix::from_row_slice(3, 2, &[1.0, 5.0, 2.0, 5.0, 3.0, 5.0]);
        assert_eq!(
            Standardisation::fit(&x),
            Err(ClusterError::ConstantFeature {
                feature_idx: 1,
                std: 0.0
            })
        );
        x[(2, 1)] = f64::NAN;
        assert_eq!(
            Standardisation::fit(&x),
            Err(ClusterError::NonFinite {
                feature_idx: 1,
                sample_idx: 2
            })
        );
    }
}
