//! Statistics for scoring fault isolation the way engine-health benchmarks score diagnostics
//! (NASA ProDiMES, Simon et al. 2008): the confusion matrix with a "no fault" class and an
//! "unknown" column, correct classification rates with Wilson 95 % score intervals (proper on a
//! zero count too), Cohen's kappa, sample quantiles (median, 90th percentile) of delays and size
//! errors, and the exact Poisson interval of a count (false alarms per hour). Distribution
//! quantiles come from `statrs`.

mod confusion;
mod error;
mod kappa;
mod poisson;
mod quantile;
mod wilson;

pub use confusion::{Class, ConfusionMatrix, Decided};
pub use error::StatsError;
pub use kappa::cohen_kappa;
pub use poisson::{CountInterval, RateInterval, poisson_interval};
pub use quantile::{QuantileSummary, quantile};
pub use wilson::{Proportion, wilson_interval};
