//! The typed results of a run: what the pipeline computes and the reports render, nothing more.
//!
//! These are plain data (runner types, `serde`), built by the pipeline from the `fdd` and `turbine`
//! values once a stage is done. The report layer reads only these types, so a result can be
//! rendered wherever it was computed (one process, or several shards merged later), and
//! `summary.json` / `models.json` are these types serialised: their schema is the type
//! definitions below.

mod cell;
mod detection;
mod isolation;
pub mod model_file;
mod part;
mod table2;

pub use cell::{
    CellResult, ClusteringSummary, DirectAttempt, EStarCandidate, EStarSummary, FalseAlarms,
    FaultRunResult, IdentificationSummary, IgvFacts, Layout, LoggedRunData, NormTriple,
    OutputValidation, PerRule, RecordSeries, RegionFit, RunStats, StageA, StageTime, Table1,
    Table2DesignRun, Table2Recording, Verdict,
};
pub use detection::{
    DelayStats, DetectionResults, DetectorSweep, DetectorThreshold, FarEntry, LoadFar, ShapeMdf,
    SignalSweep, SummaryRow, SweepPoint,
};
pub use isolation::{
    ClassScore, ClassSizes, DesignIsolation, FiringThresholds, HypothesisIsolability,
    IsolabilityReason, IsolationProtocol, IsolationResult, LoadSignatures, LoggedIsolation,
    NotEvaluable, Quantiles, Rate, RunIsolation, SchemeResult, Scores, SignatureEntry,
    SignatureSource,
};
pub use model_file::{
    CALIBRATION_METHODS, CalibrationInfo, ChannelStatistics, ColumnNames, DataSource, DesignModel,
    DetectionSettings, GLR_SCHEME, GlrDesign, HypothesisEntry, IsolationModel, MAX_MODEL_BYTES,
    MODEL_SCHEMA_VERSION, MODEL_SCHEMA_VERSION_NO_ISOLATION, Matrix, ModelFile, ModelKeyError,
    NormalisationEntry, Polynomial, RegionModel, ThresholdSet, standard_hypotheses,
};
pub use part::{PART_EXTENSION, PART_FORMAT, PartFile};
pub use table2::{CapCause, LoadMdf, MdfAnswer, MdfCell, SearchCap, SignedSearch, Table2};

use serde::{Deserialize, Serialize};

/// Everything a run computed, in the order the report needs it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResults {
    /// Scenario name.
    pub scenario: String,
    /// The means that "% of the signal mean" refers to (identification record, noise-free), SI
    /// units, in the order of `signals`.
    pub signal_means: Vec<f64>,
    /// The measurement-noise standard deviations at noise scale 1 (SI), same order.
    pub noise_sigmas_si: Vec<f64>,
    /// The signal names of the two lists above.
    pub signals: Vec<String>,
    /// Every cell of the run (the main protocol and the regime study), in plan order.
    pub cells: Vec<CellResult>,
    /// Index in `cells` of the main protocol (noise scale 1).
    pub main_cell: usize,
    /// Indices in `cells` of the regime study along the noise axis (at the main protocol's
    /// process scale), in the scenario's order of noise scales.
    pub regime_cells: Vec<usize>,
    /// The regime map: `[process scale][noise scale]` cell indices, in the scenario's orders.
    pub regime_grid: Vec<Vec<usize>>,
    /// Wall time of the stages outside the cells, s.
    pub timings: Vec<StageTime>,
    /// Plant samples of the whole run: the shared stage (the signal means) once, and every cell.
    pub plant_samples: u64,
}

impl RunResults {
    /// The main protocol's cell.
    #[must_use]
    pub fn main(&self) -> Option<&CellResult> {
        self.cells.get(self.main_cell)
    }

    /// The regime study's cells, in the scenario's order.
    pub fn regimes(&self) -> impl Iterator<Item = &CellResult> {
        self.regime_cells
            .iter()
            .filter_map(|&idx| self.cells.get(idx))
    }

    /// The mean of `signal` (SI), NaN if unknown.
    #[must_use]
    pub fn mean_of(&self, signal: crate::signal::Signal) -> f64 {
        self.signal_means
            .get(signal.index())
            .copied()
            .unwrap_or(f64::NAN)
    }
}
