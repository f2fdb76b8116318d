//! Per-channel normalisation (method.md §1.1 preprocessing, decision 6): subtract the mean and
//! divide by the standard deviation of the identification record, store both, and apply the same
//! statistics to every later record. Residuals of a model identified on normalised data are turned
//! back into percent of the raw mean of their output, the unit the tables report.

use nalgebra::DMatrix;

use super::{Channel, ChannelKind, DataError, IoData};

/// Mean and standard deviation of one raw channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelStats {
    /// Sample mean, in the channel's raw unit.
    pub mean: f64,
    /// Sample standard deviation (divisor `N - 1`), in the channel's raw unit; always positive.
    pub std: f64,
}

impl ChannelStats {
    /// `(raw - mean) / std`.
    #[must_use]
    pub fn normalise(&self, raw: f64) -> f64 {
        (raw - self.mean) / self.std
    }

    /// `normalised * std + mean`, the inverse of [`ChannelStats::normalise`].
    #[must_use]
    pub fn denormalise(&self, normalised: f64) -> f64 {
        normalised * self.std + self.mean
    }
}

/// Stored statistics of every input and output channel of an identification record.
#[derive(Debug, Clone, PartialEq)]
pub struct Normalisation {
    inputs: Vec<ChannelStats>,
    outputs: Vec<ChannelStats>,
}

impl Normalisation {
    /// Computes the mean and standard deviation of every channel of `data`.
    ///
    /// A constant channel (standard deviation 0 or below `1e-12` of its magnitude) gives
    /// [`DataError::ZeroSpread`]; fewer than 2 samples give [`DataError::TooFewSamples`].
    pub fn fit(data: &IoData) -> Result<Self, DataError> {
        let n_samples = data.n_samples();
        if n_samples < 2 {
            return Err(DataError::TooFewSamples { n_samples });
        }
        let inputs = channel_stats(ChannelKind::Input, data.inputs(), data.input_channels())?;
        let outputs = channel_stats(ChannelKind::Output, data.outputs(), data.output_channels())?;
        Ok(Self { inputs, outputs })
    }

    /// A normalisation from stored statistics (e.g. of a saved model), one entry per input and
    /// per output channel. At least one output is needed.
    ///
    /// Errors: no output ([`DataError::NoOutput`]); a mean that is not finite, or a standard
    /// deviation that is not finite and positive ([`DataError::InvalidStatistics`]).
    pub fn from_stats(
        inputs: Vec<ChannelStats>,
        outputs: Vec<ChannelStats>,
    ) -> Result<Self, DataError> {
        if outputs.is_empty() {
            return Err(DataError::NoOutput);
        }
        for (kind, stats) in [
            (ChannelKind::Input, &inputs),
            (ChannelKind::Output, &outputs),
        ] {
            for (channel_idx, s) in stats.iter().enumerate() {
                if !(s.mean.is_finite() && s.std.is_finite() && s.std > 0.0) {
                    return Err(DataError::InvalidStatistics {
                        kind,
                        channel_idx,
                        mean: s.mean,
                        std: s.std,
                    });
                }
            }
        }
        Ok(Self { inputs, outputs })
    }

    /// Statistics of the inputs, one per channel.
    #[must_use]
    pub fn inputs(&self) -> &[ChannelStats] {
        &self.inputs
    }

    /// Statistics of the outputs, one per channel.
    #[must_use]
    pub fn outputs(&self) -> &[ChannelStats] {
        &self.outputs
    }

    /// Normalises `data` with the stored statistics (not those of `data` itself).
    pub fn apply(&self, data: &IoData) -> Result<IoData, DataError> {
        self.map(data, ChannelStats::normalise)
    }

    /// Maps normalised `data` back to raw units, the inverse of [`Normalisation::apply`].
    pub fn invert(&self, data: &IoData) -> Result<IoData, DataError> {
        self.map(data, ChannelStats::denormalise)
    }

    /// Factor that turns a residual of output `output_idx` in normalised units into percent of
    /// the raw mean of that output: `100 std_k / |mean_k|`.
    ///
    /// A raw mean of zero (below `1e-12 std_k`) gives [`DataError::ZeroMean`].
    pub fn output_pct_per_unit(&self, output_idx: usize) -> Result<f64, DataError> {
        let stats = self
            .outputs
            .get(output_idx)
            .ok_or(DataError::ChannelIndex {
                kind: ChannelKind::Output,
                channel_idx: output_idx,
                n_channels: self.outputs.len(),
            })?;
        if stats.mean.abs() <= 1e-12 * stats.std {
            return Err(DataError::ZeroMean {
                channel_idx: output_idx,
                mean: stats.mean,
            });
        }
        Ok(100.0 * stats.std / stats.mean.abs())
    }

    /// A residual of output `output_idx` in normalised units, expressed in percent of the raw mean.
    pub fn residual_pct_of_mean(&self, output_idx: usize, residual: f64) -> Result<f64, DataError> {
        Ok(residual * self.output_pct_per_unit(output_idx)?)
    }

    /// A residual matrix (`N x m`, normalised units, one column per output) in percent of the raw
    /// means, column by column.
    pub fn residuals_pct_of_mean(
        &self,
        residuals: &DMatrix<f64>,
    ) -> Result<DMatrix<f64>, DataError> {
        if residuals.ncols() != self.outputs.len() {
            return Err(DataError::ResidualShape {
                columns: residuals.ncols(),
                expected: self.outputs.len(),
            });
        }
        let mut res = residuals.clone();
        for (k, mut col) in res.column_iter_mut().enumerate() {
            col *= self.output_pct_per_unit(k)?;
        }
        Ok(res)
    }

    fn map(&self, data: &IoData, f: fn(&ChannelStats, f64) -> f64) -> Result<IoData, DataError> {
        if data.n_inputs() != self.inputs.len() || data.n_outputs() != self.outputs.len() {
            return Err(DataError::NormalisationShape {
                expected_inputs: self.inputs.len(),
                expected_outputs: self.outputs.len(),
                inputs: data.n_inputs(),
                outputs: data.n_outputs(),
            });
        }
        let map_matrix = |matrix: &DMatrix<f64>, stats: &[ChannelStats]| {
            let mut res = matrix.clone();
            for (mut col, s) in res.column_iter_mut().zip(stats) {
                col.apply(|v| *v = f(s, *v));
            }
            res
        };
        data.with_matrices(
            map_matrix(data.inputs(), &self.inputs),
            map_matrix(data.outputs(), &self.outputs),
        )
    }
}

fn channel_stats(
    kind: ChannelKind,
    matrix: &DMatrix<f64>,
    channels: &[Channel],
) -> Result<Vec<ChannelStats>, DataError> {
    let n = matrix.nrows() as f64;
    matrix
        .column_iter()
        .zip(channels)
        .enumerate()
        .map(|(channel_idx, (col, channel))| {
            let mean = col.iter().sum::<f64>() / n;
            let std = (col.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            if std <= 1e-12 * mean.abs() {
                return Err(DataError::ZeroSpread {
                    kind,
                    channel_idx,
                    name: channel.name.clone(),
                    std,
                });
            }
            Ok(ChannelStats { mean, std })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw() -> IoData {
        let inputs = DMatrix::from_fn(50, 2, |t, l| 3.0 + (t as f64 * 0.3 + l as f64).sin());
        let outputs = DMatrix::from_fn(50, 2, |t, k| {
            800.0 * (k as f64 + 1.0) + 5.0 * (t as f64 * 0.1).cos()
        });
        IoData::unnamed(inputs, outputs, 0.1).unwrap()
    }

    #[test]
    fn normalised_record_has_zero_mean_unit_std_and_inverts() {
        let data = raw();
        let norm = Normalisation::fit(&data).unwrap();
        let normalised = norm.apply(&data).unwrap();
        let again = Normalisation::fit(&normalised).unwrap();
        for s in again.inputs().iter().chain(again.outputs()) {
            assert!(s.mean.abs() < 1e-12, "mean {}", s.mean);
            assert!((s.std - 1.0).abs() < 1e-12, "std {}", s.std);
        }
        let back = norm.invert(&normalised).unwrap();
        assert!((back.outputs() - data.outputs()).abs().max() < 1e-9);
        assert!((back.inputs() - data.inputs()).abs().max() < 1e-12);
    }

    #[test]
    fn a_normalisation_rebuilt_from_its_statistics_is_the_same() {
        let data = raw();
        let norm = Normalisation::fit(&data).unwrap();
        let rebuilt =
            Normalisation::from_stats(norm.inputs().to_vec(), norm.outputs().to_vec()).unwrap();
        assert_eq!(rebuilt, norm);
        let bad = ChannelStats {
            mean: 1.0,
            std: 0.0,
        };
        assert_eq!(
            Normalisation::from_stats(vec![bad], norm.outputs().to_vec()),
            Err(DataError::InvalidStatistics {
                kind: ChannelKind::Input,
                channel_idx: 0,
                mean: 1.0,
                std: 0.0
            })
        );
        assert_eq!(
            Normalisation::from_stats(vec![], vec![]),
            Err(DataError::NoOutput)
        );
    }

    #[test]
    fn stored_statistics_are_applied_to_new_records() {
        let data = raw();
        let norm = Normalisation::fit(&data).unwrap();
        let other = data.slice(10..30).unwrap();
        let applied = norm.apply(&other).unwrap();
        let s = norm.outputs()[1];
        let expected = (other.output(1).unwrap()[4] - s.mean) / s.std;
        assert!((applied.output(1).unwrap()[4] - expected).abs() < 1e-15);
        let wrong = IoData::unnamed(DMatrix::zeros(5, 1), DMatrix::zeros(5, 2), 0.1).unwrap();
        assert!(matches!(
            norm.apply(&wrong),
            Err(DataError::NormalisationShape { .. })
        ));
    }

    #[test]
    fn residual_percent_of_raw_mean() {
        let data = raw();
        let norm = Normalisation::fit(&data).unwrap();
        let s = norm.outputs()[1];
        // A residual of 0.5 normalised units is 0.5 std in raw units.
        let pct = norm.residual_pct_of_mean(1, 0.5).unwrap();
        assert!((pct - 100.0 * 0.5 * s.std / s.mean).abs() < 1e-12);
        let residuals = DMatrix::from_element(3, 2, 0.5);
        let pct_matrix = norm.residuals_pct_of_mean(&residuals).unwrap();
        assert!((pct_matrix[(2, 1)] - pct).abs() < 1e-12);
        assert!(norm.residual_pct_of_mean(2, 1.0).is_err());
    }

    #[test]
    fn constant_channel_and_zero_mean_are_errors() {
        let inputs = DMatrix::from_element(20, 1, 2.0);
        let outputs = DMatrix::from_fn(20, 1, |t, _| t as f64 - 9.5);
        let data = IoData::unnamed(inputs, outputs.clone(), 1.0).unwrap();
        let err = Normalisation::fit(&data).unwrap_err();
        assert!(
            matches!(
                err,
                DataError::ZeroSpread {
                    kind: ChannelKind::Input,
                    channel_idx: 0,
                    ..
                }
            ),
            "{err}"
        );
        let data = IoData::unnamed(DMatrix::from_fn(20, 1, |t, _| t as f64), outputs, 1.0).unwrap();
        let norm = Normalisation::fit(&data).unwrap();
        assert!(matches!(
            norm.residual_pct_of_mean(0, 1.0),
            Err(DataError::ZeroMean { channel_idx: 0, .. })
        ));
    }
}
