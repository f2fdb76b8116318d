//! The result of one cell of a run: the whole protocol at one noise scale (identification,
//! designs, thresholds, Table 1, Table 2 and, for the main cell, the explicit fault runs).

use serde::{Deserialize, Serialize};

use super::{IsolationResult, ModelFile, Table2};
use crate::design::PerDesign;
use crate::scenario::ThresholdChoice;

/// Wall time of one named stage, s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageTime {
    /// Stage name.
    pub stage: String,
    /// Wall time, s.
    pub secs: f64,
    /// Plant samples simulated in the stage.
    #[serde(default)]
    pub plant_samples: u64,
}

/// The sample layout of every test and calibration record of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Layout {
    /// First inspected sample T0: the end of the observer transient.
    pub t0_idx: usize,
    /// Onset sample of the Table-2 faults (`T0` + the pre-onset span).
    pub onset_idx: usize,
    /// Detection horizon, samples.
    pub horizon_samples: usize,
    /// Samples per record (`onset_idx + horizon_samples`).
    pub n_samples: usize,
}

/// One value per threshold rule (`monte_carlo`, `paper`, `sigma`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PerRule<T> {
    /// Monte Carlo calibration at the target P_fa (decision 7).
    pub monte_carlo: T,
    /// The paper's single-record (1 + κ) max rule.
    pub paper: T,
    /// k standard deviations.
    pub sigma: T,
}

impl<T> PerRule<T> {
    /// The rules in file order.
    pub const RULES: [ThresholdChoice; 3] = [
        ThresholdChoice::MonteCarlo,
        ThresholdChoice::Paper,
        ThresholdChoice::Sigma,
    ];

    /// The value of `f` for every rule.
    pub fn from_fn(mut f: impl FnMut(ThresholdChoice) -> T) -> Self {
        Self {
            monte_carlo: f(ThresholdChoice::MonteCarlo),
            paper: f(ThresholdChoice::Paper),
            sigma: f(ThresholdChoice::Sigma),
        }
    }

    /// The value of a fallible `f` for every rule, or the first error (in [`Self::RULES`] order).
    pub fn try_from_fn<E>(mut f: impl FnMut(ThresholdChoice) -> Result<T, E>) -> Result<Self, E> {
        Ok(Self {
            monte_carlo: f(ThresholdChoice::MonteCarlo)?,
            paper: f(ThresholdChoice::Paper)?,
            sigma: f(ThresholdChoice::Sigma)?,
        })
    }

    /// The value of `rule`.
    #[must_use]
    pub fn get(&self, rule: ThresholdChoice) -> &T {
        match rule {
            ThresholdChoice::MonteCarlo => &self.monte_carlo,
            ThresholdChoice::Paper => &self.paper,
            ThresholdChoice::Sigma => &self.sigma,
        }
    }

    /// `(rule, value)` pairs in file order.
    pub fn iter(&self) -> impl Iterator<Item = (ThresholdChoice, &T)> {
        Self::RULES
            .into_iter()
            .map(move |rule| (rule, self.get(rule)))
    }

    /// A new value per rule from this one.
    pub fn map<U>(&self, mut f: impl FnMut(ThresholdChoice, &T) -> U) -> PerRule<U> {
        PerRule {
            monte_carlo: f(ThresholdChoice::MonteCarlo, &self.monte_carlo),
            paper: f(ThresholdChoice::Paper, &self.paper),
            sigma: f(ThresholdChoice::Sigma, &self.sigma),
        }
    }
}

/// Measured false alarms of one design under one rule.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FalseAlarms {
    /// `alarmed_runs / runs`.
    pub fraction: f64,
    /// Fault-free runs with an alarm anywhere in the inspected window.
    pub alarmed_runs: usize,
    /// Fault-free runs.
    pub runs: usize,
    /// Alarm samples over inspected samples.
    pub alarm_sample_rate: f64,
}

/// Table 1 of one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table1 {
    /// Mean square per output (p_ic .. P_e), %² of the mean, over the validation record after T0.
    pub mse_pct2: PerDesign<Vec<f64>>,
    /// The same per region: `[region][output]` (`None` for a region without samples).
    pub mse_region_pct2: PerDesign<Vec<Vec<Option<f64>>>>,
    /// Validation samples per region (after T0).
    pub region_samples: Vec<usize>,
}

/// The one-step and simulation fit of one output on the validation record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputValidation {
    /// Output name.
    pub signal: String,
    /// One-step-ahead fit, NRMSE % (`None` for a constant output).
    pub one_step_fit_pct: Option<f64>,
    /// Simulation fit, NRMSE %.
    pub simulation_fit_pct: Option<f64>,
    /// Per region.
    pub regions: Vec<RegionFit>,
    /// Largest |autocorrelation| of the one-step errors over the tested lags.
    pub whiteness_max_abs_autocorrelation: f64,
    /// The ±band of a white sequence.
    pub whiteness_band: f64,
    /// Lags outside the band.
    pub whiteness_lags_outside: usize,
}

/// Fits of one output in one region.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RegionFit {
    /// Samples of the region.
    pub samples: usize,
    /// One-step fit, % (`None` for fewer than 2 samples or a constant output).
    pub one_step_fit_pct: Option<f64>,
    /// Simulation fit, %.
    pub simulation_fit_pct: Option<f64>,
}

/// Stage A (global PEM) of one output.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageA {
    /// Gauss-Newton iterations.
    pub iterations: usize,
    /// Why it stopped.
    pub stop_reason: String,
    /// Final cost V.
    pub cost: f64,
    /// Innovation variance λ.
    pub lambda: f64,
}

/// The clustering of the identification record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClusteringSummary {
    /// Final objective J.
    pub objective: f64,
    /// Iterations of the kept restart.
    pub iterations: usize,
    /// Whether it converged.
    pub converged: bool,
    /// Fraction of samples in each region (hard labels).
    pub region_fractions: Vec<f64>,
    /// Fraction of samples whose region matches the load dwell they belong to (simulated records;
    /// `None` for measured data, whose operating points are not known).
    pub agreement_with_load_dwells: Option<f64>,
    /// Adjusted Rand index of the labels against the load dwells (`None` for measured data).
    pub adjusted_rand_index_vs_loads: Option<f64>,
    /// Centres in raw units, one row per region (regions sorted by increasing P_e), columns in
    /// `centre_columns` order.
    pub centres_raw_units: Vec<Vec<f64>>,
    /// Column names of the centres (`[u; y]`).
    pub centre_columns: Vec<String>,
}

/// Identification diagnostics of a cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IdentificationSummary {
    /// Validation per output.
    pub validation: Vec<OutputValidation>,
    /// Stage A per output.
    pub stage_a: Vec<StageA>,
    /// The clustering.
    pub clustering: ClusteringSummary,
}

/// The three norms of one transfer matrix.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NormTriple {
    /// H2 norm.
    pub h2: f64,
    /// H-infinity norm.
    pub hinf: f64,
    /// Step-response (DC) norm.
    pub dc: f64,
}

/// One candidate of the E* selection (eq. 10).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EStarCandidate {
    /// `E_1` .. `E_M` or `E_mean`.
    pub candidate: String,
    /// Spectral radius of `A - E C`.
    pub spectral_radius: f64,
    /// `J = max_j ||G_d(i, j)|| / ||G_f(i)||` under each norm (`None` for an unstable candidate).
    pub j_max: Option<NormTriple>,
    /// The region-weighted `J`.
    pub j_weighted: Option<NormTriple>,
    /// `||G_d(i, j)||` per region j.
    pub disturbance_norm_per_region: Vec<NormTriple>,
    /// `||G_f(i)||`.
    pub fault_norm: Option<NormTriple>,
}

/// The E* selection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EStarSummary {
    /// The norm that chose.
    pub criterion: String,
    /// The chosen candidate.
    pub chosen: Option<String>,
    /// Candidates with `ρ(A - E C)` at or above this are scored but not chosen (their warm-up
    /// would outlast the records; fdd's `SelectConfig::max_spectral_radius`).
    pub max_spectral_radius: f64,
    /// Every candidate.
    pub candidates: Vec<EStarCandidate>,
}

/// One attempt at the direct (Chen-Patton) design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DirectAttempt {
    /// `chen_patton` or `innovations`.
    pub form: String,
    /// Whether a decoupling residual exists.
    pub feasible: bool,
    /// Rank of Ψ found.
    pub rank: Option<usize>,
    /// Largest rank that admits a residual (infeasible case).
    pub required_rank_at_most: Option<usize>,
    /// Residual rows (feasible case).
    pub residuals: Option<usize>,
    /// `||H A_c||_F` (feasible case).
    pub h_ac_norm: Option<f64>,
    /// `||H E_d||_F` (feasible case).
    pub h_ed_norm: Option<f64>,
    /// Why it is infeasible, or the numerical failure.
    pub reason: Option<String>,
}

/// The IGV facts behind the α notes: how far each test point sits from the mechanical stop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IgvFacts {
    /// Mean IGV position of each fault-free test trajectory (empty in closed loop), deg.
    pub positions_deg: Vec<f64>,
    /// The IGV's mechanical maximum, deg.
    pub stop_deg: f64,
    /// The IGV's mechanical minimum, deg.
    pub min_stop_deg: f64,
    /// Mean α over the identification record (the reference of % sizes), deg.
    pub alpha_mean_deg: f64,
}

/// The verdict of one run (method.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Verdict {
    /// Detected within the horizon with no earlier alarm, after `delay_samples`.
    Detected {
        /// Samples from the onset to the first alarm.
        delay_samples: usize,
    },
    /// An alarm before the onset.
    PreOnsetAlarm {
        /// Sample of that alarm.
        alarm_idx: usize,
    },
    /// No alarm within the horizon.
    Missed,
    /// The plant left its physical domain.
    Failed,
}

impl Verdict {
    /// Whether the run counts as detected.
    #[must_use]
    pub fn is_detected(self) -> bool {
        matches!(self, Verdict::Detected { .. })
    }
}

/// Outcomes of one design over the seeds of one fault run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RunStats {
    /// Seeds run.
    pub runs: usize,
    /// Detected within the horizon, no earlier alarm.
    pub detected: usize,
    /// Alarm before the onset.
    pub pre_onset_alarms: usize,
    /// No alarm within the horizon.
    pub missed: usize,
    /// The plant left its physical domain.
    pub failed: usize,
    /// Median detection delay of the detected seeds, s.
    pub median_delay_secs: Option<f64>,
}

/// One explicit fault (`[[faults]]`) at one size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FaultRunResult {
    /// `[[faults]]` name.
    pub name: String,
    /// Kind (`sensor_bias`, ..).
    pub kind: String,
    /// Signal name.
    pub signal: String,
    /// Test load, %.
    pub load_pct: f64,
    /// Onset, s from the start of the inspected span.
    pub onset_secs: f64,
    /// Size, % of the signal mean (or %/s, % gain; stuck-at offset).
    pub size_pct: f64,
    /// Size in SI units (per second for a drift).
    pub size_si: f64,
    /// Per design.
    pub per_design: PerDesign<RunStats>,
}

/// The signals of one measured record, one vector per channel (SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordSeries {
    /// Sample times, s from the record start.
    pub time_secs: Vec<f64>,
    /// Commanded inputs `[alpha, m_f]`.
    pub commanded_inputs: Vec<Vec<f64>>,
    /// Measured inputs.
    pub measured_inputs: Vec<Vec<f64>>,
    /// Actuator positions.
    pub actuator_positions: Vec<Vec<f64>>,
    /// True (noise-free) outputs `[p_ic, .., p_e]`.
    pub true_outputs: Vec<Vec<f64>>,
    /// Measured outputs.
    pub measured_outputs: Vec<Vec<f64>>,
    /// True stochastic unknown inputs of turbine-model.md §4.1 (`turbine::UNKNOWN_INPUT_NAMES`
    /// order, SI), empty when `[plant.process_noise]` is off for the record.
    pub unknown_inputs: Vec<Vec<f64>>,
    /// Whether any injected fault is active, per sample.
    pub fault_active: Vec<bool>,
}

/// The first seed of a logged fault run: its record, every design's residuals and verdicts, for
/// the recording and the figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoggedRunData {
    /// Recording id and file stem (scenario, fault and size).
    pub id: String,
    /// `[[faults]]` name.
    pub fault: String,
    /// Fault kind name.
    pub kind: String,
    /// Faulty signal name.
    pub signal: String,
    /// Size, % of the signal mean.
    pub size_pct: f64,
    /// Test load, %.
    pub load_pct: f64,
    /// Onset sample.
    pub onset_idx: usize,
    /// Write an `.rrd` recording.
    pub write_recording: bool,
    /// Draw Figures 2-3 from this run.
    pub figures: bool,
    /// The measured record.
    pub record: RecordSeries,
    /// Residuals per design: one vector per component (% of mean).
    pub residuals: PerDesign<Vec<Vec<f64>>>,
    /// Verdict per design.
    pub verdicts: PerDesign<Verdict>,
}

/// The Table-2 recording of one signal (`[outputs] rrd_table2`): per design, the faulty record
/// at that design's minimal detectable size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2Recording {
    /// Recording id and file stem (scenario and signal).
    pub id: String,
    /// Faulty signal name.
    pub signal: String,
    /// Fault kind name (`actuator_bias` or `sensor_bias`).
    pub kind: String,
    /// Per design, its record (`None` when the search has no load to show).
    pub per_design: PerDesign<Option<Table2DesignRun>>,
}

/// One design's record of a [`Table2Recording`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2DesignRun {
    /// Whether `run.size_pct` is the minimal detectable fault (`false`: the search's effective cap,
    /// nothing being detected up to it).
    pub at_mdf: bool,
    /// The record (first test seed) at that size and load, with every design's residuals.
    pub run: LoggedRunData,
}

/// Everything of one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellResult {
    /// Noise scale relative to `[noise]`.
    pub noise_scale: f64,
    /// Process-disturbance scale.
    pub process_scale: f64,
    /// Whether this is the main protocol (explicit faults, figures, recordings).
    pub main: bool,
    /// The record layout.
    pub layout: Layout,
    /// The identified model and designs (`models.json`).
    #[serde(deserialize_with = "super::model_file::deserialize")]
    pub model: ModelFile,
    /// Why `model` has no `isolation` (main cell: no `[isolation]` with the `glr` scheme, or too
    /// few fault-free calibration windows); `None` when it has one, and in the other cells (whose
    /// model is not written).
    #[serde(default)]
    pub model_isolation_note: Option<String>,
    /// Identification diagnostics.
    pub identification: IdentificationSummary,
    /// The E* selection.
    pub e_star: EStarSummary,
    /// The direct design attempts.
    pub direct: Vec<DirectAttempt>,
    /// The classical observer's poles.
    pub classical_poles: Vec<f64>,
    /// Table 1.
    pub table1: Table1,
    /// Measured false alarms per design and rule.
    pub false_alarms: PerDesign<PerRule<FalseAlarms>>,
    /// Table 2, when requested.
    pub table2: Option<Table2>,
    /// IGV position facts.
    pub igv: IgvFacts,
    /// Explicit fault runs (main cell only).
    pub faults: Vec<FaultRunResult>,
    /// Logged runs (main cell only).
    pub logged: Vec<LoggedRunData>,
    /// The `[detection]` study (main cell only), when requested.
    #[serde(default)]
    pub detection: Option<super::DetectionResults>,
    /// Table-2 recordings, one per `[mdf]` signal (main cell, `[outputs] rrd_table2` only).
    pub table2_recordings: Vec<Table2Recording>,
    /// The isolation study (main cell, with `[isolation]`).
    pub isolation: Option<IsolationResult>,
    /// Stage wall times, s.
    pub timings: Vec<StageTime>,
    /// Plant samples the cell simulated (what `scenario::limits::Work` estimates per cell).
    pub plant_samples: u64,
}
