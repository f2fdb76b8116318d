//! Fault-detection core of gtfdd: operating-point clustering, MIMO ARMAX identification by the
//! prediction error method, state-space realisation, observer-based residual generators with
//! disturbance decoupling, residual evaluation (threshold, chi-square, CUSUM and GLR detectors,
//! alarms, minimal detectable faults), fault isolation (structured residuals, directional GLR) and
//! the statistics that score them.
//!
//! The crate works on plain input-output data from any plant, measured data included; it does not
//! know the gas turbine. The equations are those of `method.md` (section numbers in the docs).

#![warn(missing_docs)]
// Library code never panics on bad input: no unwrap, expect or panic outside tests.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub mod cluster;
pub mod data;
pub mod evaluate;
pub mod ident;
pub mod isolate;
mod linalg;
pub mod model;
pub mod norms;
pub mod observer;
pub mod realise;
pub mod stats;

mod error;

pub use cluster::{ClusterConfig, ClusterError, Clustering, cluster};
pub use data::{Channel, IoData, Normalisation};
pub use error::FddError;
pub use evaluate::{
    AnyDetector, Detect, Detector, DetectorConfig, DetectorKind, EvalError, MdfConfig, MdfReport,
    MonteCarloRule, Outcome, Reference, RunWindow, ThresholdCalibration, ThresholdRule, Thresholds,
    minimal_detectable_fault,
};
pub use ident::{
    ArmaxFit, HardWeightRule, IdentError, PemConfig, RegionWeights, RegionalConfig, RegionalFit,
    ValidationConfig, ValidationReport, armax, arx, regional_armax, validate,
};
pub use isolate::{Decision, FaultResponse, Glr, IsolateError, Isolator, SignatureIsolator};
pub use norms::{NormError, NormKind, Selection, TransferMatrix, select_optimal_e};
pub use observer::{
    DesignError, FaultDirections, GeneratorState, ResidualGenerator, classical, dead_beat,
    decoupled, direct,
};
pub use realise::{RealiseError, StateSpace, realise};
pub use stats::{ConfusionMatrix, StatsError};
