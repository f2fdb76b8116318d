//! Typed input-output data sets (method.md §1.1): `N x r` inputs and `N x m` outputs stored as
//! [`nalgebra::DMatrix`] with one column per channel, a sample time and channel names and units.
//!
//! Construction validates shapes and finiteness once, so the identification code can rely on a
//! rectangular, finite record. [`Normalisation`] holds the per-channel statistics of the
//! identification record and applies them to every other record (calibration, validation, test).

mod error;
mod normalise;

use std::ops::Range;

use nalgebra::DMatrix;

pub use self::error::{ChannelKind, DataError};
pub use self::normalise::{ChannelStats, Normalisation};

/// Name and physical unit of one channel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channel {
    /// Channel name, e.g. `"t_ot"`.
    pub name: String,
    /// Physical unit of the raw signal, e.g. `"K"`; `"-"` for normalised or dimensionless data.
    pub unit: String,
}

impl Channel {
    /// A channel with the given name and unit.
    #[must_use]
    pub fn new(name: &str, unit: &str) -> Self {
        Self {
            name: name.to_owned(),
            unit: unit.to_owned(),
        }
    }
}

/// An input-output record: `N` samples of `r` inputs and `m` outputs at a fixed sample time.
///
/// Invariants (checked by [`IoData::new`]): `N >= 1`, `m >= 1`, both matrices have `N` rows, every
/// value is finite, the sample time is finite and positive, one [`Channel`] per column.
#[derive(Debug, Clone, PartialEq)]
pub struct IoData {
    inputs: DMatrix<f64>,
    outputs: DMatrix<f64>,
    sample_time_secs: f64,
    input_channels: Vec<Channel>,
    output_channels: Vec<Channel>,
}

impl IoData {
    /// Builds a validated record from `inputs` (`N x r`), `outputs` (`N x m`), the sample time in
    /// seconds and one channel description per column.
    ///
    /// A non-finite value gives [`DataError::NonFinite`] naming the channel and the sample index.
    pub fn new(
        inputs: DMatrix<f64>,
        outputs: DMatrix<f64>,
        sample_time_secs: f64,
        input_channels: Vec<Channel>,
        output_channels: Vec<Channel>,
    ) -> Result<Self, DataError> {
        if inputs.nrows() != outputs.nrows() {
            return Err(DataError::RowMismatch {
                input_rows: inputs.nrows(),
                output_rows: outputs.nrows(),
            });
        }
        if outputs.nrows() == 0 {
            return Err(DataError::Empty);
        }
        if outputs.ncols() == 0 {
            return Err(DataError::NoOutput);
        }
        if !(sample_time_secs.is_finite() && sample_time_secs > 0.0) {
            return Err(DataError::SampleTime { sample_time_secs });
        }
        for (kind, matrix, channels) in [
            (ChannelKind::Input, &inputs, &input_channels),
            (ChannelKind::Output, &outputs, &output_channels),
        ] {
            if matrix.ncols() != channels.len() {
                return Err(DataError::ChannelCount {
                    kind,
                    columns: matrix.ncols(),
                    channels: channels.len(),
                });
            }
            check_finite(kind, matrix, channels)?;
        }
        Ok(Self {
            inputs,
            outputs,
            sample_time_secs,
            input_channels,
            output_channels,
        })
    }

    /// Builds a validated record with generated channel names `u1..ur`, `y1..ym` and unit `"-"`.
    pub fn unnamed(
        inputs: DMatrix<f64>,
        outputs: DMatrix<f64>,
        sample_time_secs: f64,
    ) -> Result<Self, DataError> {
        let input_channels = (1..=inputs.ncols())
            .map(|l| Channel::new(&format!("u{l}"), "-"))
            .collect();
        let output_channels = (1..=outputs.ncols())
            .map(|k| Channel::new(&format!("y{k}"), "-"))
            .collect();
        Self::new(
            inputs,
            outputs,
            sample_time_secs,
            input_channels,
            output_channels,
        )
    }

    /// Number of samples `N`.
    #[must_use]
    pub fn n_samples(&self) -> usize {
        self.outputs.nrows()
    }

    /// Number of inputs `r`.
    #[must_use]
    pub fn n_inputs(&self) -> usize {
        self.inputs.ncols()
    }

    /// Number of outputs `m`.
    #[must_use]
    pub fn n_outputs(&self) -> usize {
        self.outputs.ncols()
    }

    /// Sample time in seconds.
    #[must_use]
    pub fn sample_time_secs(&self) -> f64 {
        self.sample_time_secs
    }

    /// The `N x r` input matrix.
    #[must_use]
    pub fn inputs(&self) -> &DMatrix<f64> {
        &self.inputs
    }

    /// The `N x m` output matrix.
    #[must_use]
    pub fn outputs(&self) -> &DMatrix<f64> {
        &self.outputs
    }

    /// Input channel descriptions.
    #[must_use]
    pub fn input_channels(&self) -> &[Channel] {
        &self.input_channels
    }

    /// Output channel descriptions.
    #[must_use]
    pub fn output_channels(&self) -> &[Channel] {
        &self.output_channels
    }

    /// Samples of input `input_idx` (0-based), or `None` out of range.
    #[must_use]
    pub fn input(&self, input_idx: usize) -> Option<&[f64]> {
        column(&self.inputs, input_idx)
    }

    /// Samples of output `output_idx` (0-based), or `None` out of range.
    #[must_use]
    pub fn output(&self, output_idx: usize) -> Option<&[f64]> {
        column(&self.outputs, output_idx)
    }

    /// The samples `range` (0-based, end exclusive) as a new record with the same channels.
    pub fn slice(&self, range: Range<usize>) -> Result<Self, DataError> {
        let n_samples = self.n_samples();
        if !(range.start < range.end && range.end <= n_samples) {
            return Err(DataError::Range {
                start: range.start,
                end: range.end,
                n_samples,
            });
        }
        let len = range.end - range.start;
        Ok(Self {
            inputs: self.inputs.rows(range.start, len).into_owned(),
            outputs: self.outputs.rows(range.start, len).into_owned(),
            sample_time_secs: self.sample_time_secs,
            input_channels: self.input_channels.clone(),
            output_channels: self.output_channels.clone(),
        })
    }

    /// Splits the record into samples `0..sample_idx` and `sample_idx..N`; both parts must be non-empty.
    pub fn split_at(&self, sample_idx: usize) -> Result<(Self, Self), DataError> {
        Ok((
            self.slice(0..sample_idx)?,
            self.slice(sample_idx..self.n_samples())?,
        ))
    }

    /// A record with the same channels and sample time and new matrices (validated as in [`IoData::new`]).
    pub(crate) fn with_matrices(
        &self,
        inputs: DMatrix<f64>,
        outputs: DMatrix<f64>,
    ) -> Result<Self, DataError> {
        Self::new(
            inputs,
            outputs,
            self.sample_time_secs,
            self.input_channels.clone(),
            self.output_channels.clone(),
        )
    }
}

/// Column `idx` of a column-major matrix as a contiguous slice.
pub(crate) fn column(matrix: &DMatrix<f64>, idx: usize) -> Option<&[f64]> {
    let n_rows = matrix.nrows();
    if idx < matrix.ncols() {
        matrix.as_slice().get(idx * n_rows..(idx + 1) * n_rows)
    } else {
        None
    }
}

fn check_finite(
    kind: ChannelKind,
    matrix: &DMatrix<f64>,
    channels: &[Channel],
) -> Result<(), DataError> {
    for (channel_idx, (col, channel)) in matrix.column_iter().zip(channels).enumerate() {
        if let Some(sample_idx) = col.iter().position(|v| !v.is_finite()) {
            return Err(DataError::NonFinite {
                kind,
                channel_idx,
                name: channel.name.clone(),
                sample_idx,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record() -> IoData {
        let inputs = DMatrix::from_fn(10, 2, |t, l| (t * (l + 1)) as f64);
        let outputs = DMatrix::from_fn(10, 3, |t, k| (t + k) as f64);
        IoData::unnamed(inputs, outputs, 0.5).unwrap()
    }

    #[test]
    fn nan_names_channel_and_sample() {
        let mut outputs = DMatrix::zeros(8, 2);
        outputs[(5, 1)] = f64::NAN;
        let channels = vec![Channel::new("p_oc", "Pa"), Channel::new("t_ot", "K")];
        let err = IoData::new(
            DMatrix::zeros(8, 1),
            outputs,
            1.0,
            vec![Channel::new("u", "-")],
            channels,
        )
        .unwrap_err();
        assert_eq!(
            err,
            DataError::NonFinite {
                kind: ChannelKind::Output,
                channel_idx: 1,
                name: "t_ot".to_owned(),
                sample_idx: 5
            }
        );
        assert_eq!(
            err.to_string(),
            "output channel 1 (t_ot) has a non-finite value at sample 5"
        );
    }

    #[test]
    fn shapes_are_checked() {
        let err = IoData::unnamed(DMatrix::zeros(4, 1), DMatrix::zeros(5, 1), 1.0).unwrap_err();
        assert_eq!(
            err,
            DataError::RowMismatch {
                input_rows: 4,
                output_rows: 5
            }
        );
        let err = IoData::new(
            DMatrix::zeros(4, 2),
            DMatrix::zeros(4, 1),
            1.0,
            vec![],
            vec![Channel::new("y", "-")],
        )
        .unwrap_err();
        assert_eq!(
            err,
            DataError::ChannelCount {
                kind: ChannelKind::Input,
                columns: 2,
                channels: 0
            }
        );
        assert_eq!(
            IoData::unnamed(DMatrix::zeros(0, 1), DMatrix::zeros(0, 1), 1.0),
            Err(DataError::Empty)
        );
        assert_eq!(
            IoData::unnamed(DMatrix::zeros(3, 1), DMatrix::zeros(3, 0), 1.0),
            Err(DataError::NoOutput)
        );
        assert!(matches!(
            IoData::unnamed(DMatrix::zeros(3, 1), DMatrix::zeros(3, 1), 0.0),
            Err(DataError::SampleTime { .. })
        ));
    }

    #[test]
    fn slicing_and_splitting_keep_samples() {
        let data = record();
        let part = data.slice(3..7).unwrap();
        assert_eq!(part.n_samples(), 4);
        assert_eq!(part.input(1).unwrap(), &[6.0, 8.0, 10.0, 12.0]);
        assert_eq!(part.output(2).unwrap(), &[5.0, 6.0, 7.0, 8.0]);
        assert_eq!(part.output_channels()[2].name, "y3");
        let (head, tail) = data.split_at(4).unwrap();
        assert_eq!((head.n_samples(), tail.n_samples()), (4, 6));
        assert_eq!(tail.output(0).unwrap()[0], 4.0);
        assert_eq!(
            data.slice(5..5),
            Err(DataError::Range {
                start: 5,
                end: 5,
                n_samples: 10
            })
        );
        assert!(data.slice(8..11).is_err());
        assert!(data.split_at(0).is_err());
        assert!(data.output(3).is_none());
    }
}
