//! Scenario files: a TOML file becomes a [`Scenario`] of typed, range-checked values with every
//! default resolved, or a [`ScenarioError`] naming the file, line, column and key to edit.
//!
//! One concern per file: `types` (the validated scenario, re-exported here), `load` (file, text
//! and TOML), `diagnose` (TOML and serde errors located and explained), `validate` (one file per
//! group of sections, the cross-section rules, the plant's and fdd's own validation) and
//! [`limits`] (the work bounds and the work estimate). Every rule that depends only on the
//! scenario is checked at load time: a scenario that `gtfdd check` accepts does not fail later on
//! its configuration.

mod detection;
mod diagnose;
mod error;
pub mod limits;
mod load;
mod types;
mod validate;

pub(crate) use diagnose::toml_error;
pub mod plan;

pub use detection::{DetectionStudy, DetectorChoice, FaultShape};
pub use error::ScenarioError;
pub(crate) use error::{Doc, grouped, quoted};
pub use load::{load, parse};
pub use types::{
    CalibrationConfig, ClusterMethod, ClusteringConfig, Control, DisturbanceConfig, EStarNorm,
    ExcitationShape, FaultRun, FaultSizes, GlrSettings, IdentificationConfig, IsolationConfig,
    IsolationScheme, LoadStaircase, MdfSearch, NoiseConfig, ObserverConfig, OutputConfig,
    PlantConfig, PlantMode, ProcessNoiseConfig, ProgrammeConfig, Regimes, SAMPLE_SECS, Scenario,
    SignalFaultKind, SignatureSettings, TestConfig, ThresholdChoice, ThresholdConfig, WeightKind,
};
pub(crate) use validate::{
    detection as validate_detection, isolation as validate_isolation, model as validate_model,
};
