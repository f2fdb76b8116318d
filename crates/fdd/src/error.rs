//! The crate-level error: one variant per area, each wrapping the typed error of its module.

use thiserror::Error;

/// Any error of the fault-detection core.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum FddError {
    /// Invalid or non-finite input-output data.
    #[error(transparent)]
    Data(#[from] crate::data::DataError),
    /// Invalid polynomial model.
    #[error(transparent)]
    Model(#[from] crate::model::ModelError),
    /// Clustering failure.
    #[error(transparent)]
    Cluster(#[from] crate::cluster::ClusterError),
    /// Identification failure.
    #[error(transparent)]
    Ident(#[from] crate::ident::IdentError),
    /// Realisation failure (invalid state-space matrices or covariances).
    #[error(transparent)]
    Realise(#[from] crate::realise::RealiseError),
    /// Observer design failure (including structural infeasibility).
    #[error(transparent)]
    Design(#[from] crate::observer::DesignError),
    /// Norm computation failure.
    #[error(transparent)]
    Norm(#[from] crate::norms::NormError),
    /// Residual evaluation failure.
    #[error(transparent)]
    Eval(#[from] crate::evaluate::EvalError),
    /// Fault isolation failure.
    #[error(transparent)]
    Isolate(#[from] crate::isolate::IsolateError),
    /// Invalid input to a classification statistic.
    #[error(transparent)]
    Stats(#[from] crate::stats::StatsError),
}
