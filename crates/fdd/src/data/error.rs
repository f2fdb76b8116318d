//! Errors of the input-output data layer: shapes, non-finite samples, ranges and normalisation.

use std::fmt;

use thiserror::Error;

/// Whether a channel is an input `u` or an output `y`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelKind {
    /// An input (manipulated or measured disturbance) channel, a column of `u`.
    Input,
    /// An output (measured response) channel, a column of `y`.
    Output,
}

impl fmt::Display for ChannelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Input => f.write_str("input"),
            Self::Output => f.write_str("output"),
        }
    }
}

/// Invalid or non-finite input-output data.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum DataError {
    /// A sample is NaN or infinite.
    #[error("{kind} channel {channel_idx} ({name}) has a non-finite value at sample {sample_idx}")]
    NonFinite {
        /// Input or output.
        kind: ChannelKind,
        /// Column index of the channel (0-based).
        channel_idx: usize,
        /// Channel name.
        name: String,
        /// Row index of the sample (0-based).
        sample_idx: usize,
    },
    /// Inputs and outputs have different numbers of samples.
    #[error("inputs have {input_rows} samples but outputs have {output_rows}")]
    RowMismatch {
        /// Rows of the input matrix.
        input_rows: usize,
        /// Rows of the output matrix.
        output_rows: usize,
    },
    /// The number of channel descriptions differs from the number of columns.
    #[error("{kind} matrix has {columns} columns but {channels} channel descriptions")]
    ChannelCount {
        /// Input or output.
        kind: ChannelKind,
        /// Columns of the matrix.
        columns: usize,
        /// Channel descriptions given.
        channels: usize,
    },
    /// The data set has no output channel.
    #[error("a data set needs at least one output channel")]
    NoOutput,
    /// The data set has no sample.
    #[error("a data set needs at least one sample")]
    Empty,
    /// The sample time is not a finite positive number.
    #[error("sample time must be finite and positive, got {sample_time_secs} s")]
    SampleTime {
        /// The offending sample time in seconds.
        sample_time_secs: f64,
    },
    /// A requested sample range is empty or reaches past the end of the record.
    #[error("sample range {start}..{end} is empty or outside 0..{n_samples}")]
    Range {
        /// First sample of the range.
        start: usize,
        /// One past the last sample of the range.
        end: usize,
        /// Samples in the record.
        n_samples: usize,
    },
    /// A channel index is out of range.
    #[error("{kind} channel {channel_idx} does not exist (the data set has {n_channels})")]
    ChannelIndex {
        /// Input or output.
        kind: ChannelKind,
        /// The requested channel.
        channel_idx: usize,
        /// Channels of that kind.
        n_channels: usize,
    },
    /// Statistics need at least two samples.
    #[error("normalisation needs at least 2 samples, got {n_samples}")]
    TooFewSamples {
        /// Samples in the record.
        n_samples: usize,
    },
    /// A channel is constant, so it cannot be scaled to unit standard deviation.
    #[error(
        "{kind} channel {channel_idx} ({name}) is constant (std {std}), it cannot be normalised"
    )]
    ZeroSpread {
        /// Input or output.
        kind: ChannelKind,
        /// Column index of the channel.
        channel_idx: usize,
        /// Channel name.
        name: String,
        /// The standard deviation found.
        std: f64,
    },
    /// The raw mean of an output is zero, so a percentage of the mean is undefined.
    #[error("output channel {channel_idx} has raw mean {mean}, a percentage of it is undefined")]
    ZeroMean {
        /// Column index of the output.
        channel_idx: usize,
        /// The raw mean.
        mean: f64,
    },
    /// Stored channel statistics that cannot normalise: a non-finite mean, or a standard
    /// deviation that is not finite and positive.
    #[error(
        "{kind} channel {channel_idx} has mean {mean} and std {std}: the mean must be finite and the std finite and positive"
    )]
    InvalidStatistics {
        /// Input or output.
        kind: ChannelKind,
        /// Channel index, 0-based.
        channel_idx: usize,
        /// Mean given.
        mean: f64,
        /// Standard deviation given.
        std: f64,
    },
    /// A normalisation was applied to data with other channel counts than those it was fitted on.
    #[error(
        "normalisation has {expected_inputs} inputs and {expected_outputs} outputs, the data has {inputs} and {outputs}"
    )]
    NormalisationShape {
        /// Inputs of the normalisation.
        expected_inputs: usize,
        /// Outputs of the normalisation.
        expected_outputs: usize,
        /// Inputs of the data.
        inputs: usize,
        /// Outputs of the data.
        outputs: usize,
    },
    /// A residual matrix has another number of columns than there are outputs.
    #[error("residual matrix has {columns} columns, expected {expected} (one per output)")]
    ResidualShape {
        /// Columns of the residual matrix.
        columns: usize,
        /// Outputs of the normalisation.
        expected: usize,
    },
}
