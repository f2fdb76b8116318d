//! Errors of the clustering module (method.md §6): bad feature matrices, bad parameters and
//! degenerate clusters. Non-convergence is not an error: it is a flag of the result.

use thiserror::Error;

/// Invalid input or a numerical breakdown of fuzzy clustering.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum ClusterError {
    /// The feature matrix has no samples or no features.
    #[error("feature matrix is empty ({n_samples} samples x {n_features} features)")]
    Empty {
        /// Rows found.
        n_samples: usize,
        /// Columns found.
        n_features: usize,
    },
    /// Too few samples to standardise (a standard deviation needs at least 2).
    #[error(
        "{n_samples} samples are too few to standardise the features (at least {minimum} needed)"
    )]
    TooFewSamples {
        /// Rows found.
        n_samples: usize,
        /// Rows needed.
        minimum: usize,
    },
    /// The number of clusters is outside `1..=N`.
    #[error(
        "number of clusters {n_clusters} must be between 1 and the number of samples {n_samples}"
    )]
    ClusterCount {
        /// Requested number of clusters `M`.
        n_clusters: usize,
        /// Number of samples `N`.
        n_samples: usize,
    },
    /// A feature value is NaN or infinite.
    #[error("feature column {feature_idx} is not finite at sample {sample_idx}")]
    NonFinite {
        /// Column (feature) index, 0-based.
        feature_idx: usize,
        /// Row (sample) index, 0-based.
        sample_idx: usize,
    },
    /// A feature has zero standard deviation and cannot be standardised.
    #[error("feature column {feature_idx} is constant (std {std}) and cannot be standardised")]
    ConstantFeature {
        /// Column (feature) index, 0-based.
        feature_idx: usize,
        /// The standard deviation found.
        std: f64,
    },
    /// New data has another number of features than the fitted model.
    #[error("data has {found} features, the clustering was fitted on {expected}")]
    FeatureCount {
        /// Features of the fitted model.
        expected: usize,
        /// Features of the data given.
        found: usize,
    },
    /// Two label vectors or a membership matrix and a setting do not match in length.
    #[error("lengths differ: {left} against {right}")]
    LengthMismatch {
        /// Length of the first argument.
        left: usize,
        /// Length of the second argument.
        right: usize,
    },
    /// A parameter is out of its valid range.
    #[error("parameter {name} = {value} is out of range ({valid})")]
    Parameter {
        /// Parameter name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// Valid range in words.
        valid: &'static str,
    },
    /// A cluster lost all its weight or its covariance became non-finite.
    #[error(
        "cluster {cluster_idx} degenerated at iteration {iteration} (empty or non-finite covariance)"
    )]
    Degenerate {
        /// Cluster index, 0-based.
        cluster_idx: usize,
        /// Iteration at which it happened.
        iteration: usize,
    },
}
