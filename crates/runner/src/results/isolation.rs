//! Isolation results (issue 14): for every design, the fault sizes each class was run at (or why
//! it could not be), the signature matrices and isolability per test load, and for every scheme
//! the confusion matrix with its scores, over all sizes and per size multiple.
//!
//! Classes are the eight signals in `Signal::ALL` order (`alpha`, `m_f`, `p_ic` .. `p_e`: an
//! actuator bias on each input, a sensor bias on each output) followed by `no_fault`; the decided
//! classes are the same plus `unknown` (an alarm, but no fault named). Every count is a number of
//! runs (one design, one scheme, one test record).

use serde::{Deserialize, Serialize};

use super::CapCause;
use crate::design::{Design, PerDesign};

/// The isolation study of the main cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IsolationResult {
    /// The settings and records behind every number.
    pub protocol: IsolationProtocol,
    /// True classes, row order: the eight signal names, then `no_fault`.
    pub classes: Vec<String>,
    /// Decided classes, column order: the eight signal names, `no_fault`, `unknown`.
    pub decided: Vec<String>,
    /// Per design.
    pub designs: PerDesign<DesignIsolation>,
    /// The decisions on the logged `[[faults]]` runs (the Rerun recordings' first seed), in
    /// `CellResult::logged` order.
    pub logged: Vec<LoggedIsolation>,
}

/// The isolation decisions on one logged run (`LoggedRunData` with the same `id`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoggedIsolation {
    /// The logged run's id (`LoggedRunData::id`).
    pub id: String,
    /// Per design, one decision per scheme in `protocol.schemes` order.
    pub decisions: PerDesign<Vec<RunIsolation>>,
}

/// The decision of one scheme on one record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunIsolation {
    /// `signature` or `glr`.
    pub scheme: String,
    /// The detector's first alarm in `[T0, onset + horizon]` (`None`: decided `no_fault`).
    pub alarm_idx: Option<usize>,
    /// The sample of the decision (`None` without an alarm).
    pub decided_idx: Option<usize>,
    /// The decided class: a signal name, `no_fault` or `unknown`.
    pub decided: String,
    /// The best-ranked hypothesis (the decided one unless `unknown`).
    pub best: Option<String>,
    /// The runner-up hypothesis.
    pub runner_up: Option<String>,
    /// The best hypothesis's estimated size, % of its signal mean, with its interval.
    pub size_pct: Option<f64>,
    /// Lower end of the size interval, % of the mean.
    pub size_lower_pct: Option<f64>,
    /// Upper end of the size interval, % of the mean.
    pub size_upper_pct: Option<f64>,
}

/// The protocol of the isolation study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IsolationProtocol {
    /// Schemes run (`signature`, `glr`).
    pub schemes: Vec<String>,
    /// Fault sizes as multiples of each signal's Table-2 MDF at its design and load.
    pub size_multiples: Vec<f64>,
    /// Test loads, %.
    pub loads_pct: Vec<f64>,
    /// Test seeds per load and size (S).
    pub test_seeds: usize,
    /// Fault-free calibration seeds per load (noise model, margin, firing thresholds).
    pub calibration_seeds: usize,
    /// First inspected sample T0 of every record.
    pub first_inspected_sample: usize,
    /// Fault onset sample.
    pub onset_sample: usize,
    /// Detection horizon, samples: an alarm up to `onset + horizon` counts.
    pub horizon_samples: usize,
    /// Samples per record.
    pub record_samples: usize,
    /// Isolation window `L` after the alarm, samples.
    pub window_samples: usize,
    /// Largest onset lag `D` of the size fit, samples.
    pub max_onset_lag_samples: usize,
    /// Confidence level of the size intervals.
    pub confidence: f64,
    /// Size of the actuator bias whose measured plant response is the actuator signature, % of
    /// the mean (sign: towards the actuator's larger headroom).
    pub reference_pct: f64,
    /// The detector's threshold rule (`[thresholds].rule`), also the firing rule of the
    /// `signature` bank.
    pub threshold_rule: String,
    /// `glr`: target fraction of fault-free windows with a named fault.
    pub margin_alpha: f64,
    /// `glr`: margin safety factor.
    pub margin_kappa: f64,
    /// `glr`: samples from the alarm before a fault can be named.
    pub min_samples: usize,
    /// `signature`: samples a unique exact match must hold.
    pub settle_samples: usize,
    /// `signature`: consecutive samples beyond the firing threshold to fire.
    pub persistence: usize,
    /// `signature`: structural-zero fraction `ε_0` of a column's largest peak gain.
    pub zero_fraction: f64,
    /// `signature`: strong-entry fraction (the incidence threshold).
    pub strong_fraction: f64,
    /// Whether the fast (superposition) path produced the runs (open loop).
    pub open_loop: bool,
}

/// The isolation study of one design.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DesignIsolation {
    /// Per signal (`Signal::ALL` order) and test load: the sizes run or why none.
    pub sizes: Vec<Vec<ClassSizes>>,
    /// Per test load: signatures, incidence and isolability.
    pub signatures: Vec<LoadSignatures>,
    /// Firing thresholds of the `signature` bank outputs (`None` without that scheme).
    pub firing: Option<FiringThresholds>,
    /// Per scheme, in `protocol.schemes` order.
    pub schemes: Vec<SchemeResult>,
}

/// The sizes of one signal at one design and load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassSizes {
    /// Test load, %.
    pub load_pct: f64,
    /// The signed Table-2 MDF at this load (the sign the search detected), % of the mean.
    pub mdf_pct: Option<f64>,
    /// One size per multiple, % of the mean (empty when not evaluable).
    pub sizes_pct: Vec<f64>,
    /// Why the signal is not evaluable at this load, if it is not.
    pub not_evaluable: Option<NotEvaluable>,
}

/// Why a signal has no isolation runs at a design and load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum NotEvaluable {
    /// The signal is not in `[mdf].signals`.
    NotSearched,
    /// Its MDF search detected nothing up to its effective cap.
    NotDetected {
        /// The cap, % of the mean.
        cap_pct: f64,
        /// Why the search stopped there.
        cause: CapCause,
    },
}

/// Where a signature column comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SignatureSource {
    /// The identified model (fault directions `R1`, `R2`; exact for sensor biases in open loop).
    Model,
    /// The plant's noise-free response to a reference fault, minus the fault-free run, per unit
    /// size.
    Measured,
    /// The model, because the reference run left the plant's physical domain.
    ModelFallback,
}

/// One entry of the three-valued signature matrix of the `signature` scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SignatureEntry {
    /// Structurally insensitive (peak gain at most `ε_0` times the column's largest).
    Zero,
    /// Sensitive, below the strong threshold ("don't care").
    Weak,
    /// At least `strong_fraction` of the column's largest: expected to fire.
    Strong,
}

/// Why a hypothesis is not isolable (`fdd::isolate::NotIsolable`, with class names).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum IsolabilityReason {
    /// No bank output responds (structural).
    ZeroColumn,
    /// Its incidence column equals another's (structural).
    SameIncidence {
        /// The other class.
        other: String,
    },
    /// Its dynamic signature on the design residuals is zero (directional).
    ZeroResponse,
    /// Its whitened dynamic signature is parallel to another's (directional).
    ParallelDynamic {
        /// The other class.
        other: String,
        /// `|cos|` of the two signatures.
        cosine: f64,
    },
    /// A reason this build does not name (`fdd::isolate::NotIsolable` is non-exhaustive).
    Other {
        /// Its debug text.
        description: String,
    },
}

/// The isolability of one hypothesis at one design and load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HypothesisIsolability {
    /// Class name.
    pub class: String,
    /// Where its signature comes from.
    pub source: SignatureSource,
    /// Isolable by the incidence matrix of the bank (the `signature` scheme).
    pub structurally_isolable: bool,
    /// Isolable by the directions of the whitened dynamic signatures (the `glr` scheme).
    pub directionally_isolable: bool,
    /// Every reason found.
    pub reasons: Vec<IsolabilityReason>,
    /// The hypothesis whose whitened dynamic signature is closest in direction.
    pub nearest: Option<String>,
    /// `|cos|` with it (1: parallel).
    pub nearest_cosine: Option<f64>,
    /// `|cos|` of the whitened static signatures with the same hypothesis.
    pub nearest_static_cosine: Option<f64>,
}

/// Signatures of one design at one test load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadSignatures {
    /// Test load, %.
    pub load_pct: f64,
    /// Rows of the bank matrices: the six design residuals, then the parity residual
    /// insensitive to each input (`parity_alpha`, `parity_m_f`).
    pub components: Vec<String>,
    /// Static gain of the design residuals, `[residual][class]`, % of the output mean per 1 % of
    /// the faulty signal's mean.
    pub residual_dc_gain: Vec<Vec<f64>>,
    /// Peak of the step response of the bank outputs over `L + D` lags, `[component][class]`,
    /// same units.
    pub bank_peak_gain: Vec<Vec<f64>>,
    /// The signature matrix of the bank, `[component][class]` (strong = 1 of the incidence).
    pub entries: Vec<Vec<SignatureEntry>>,
    /// Per class.
    pub isolability: Vec<HypothesisIsolability>,
    /// The calibrated `glr` margin `h` (`None` without that scheme).
    pub glr_margin: Option<f64>,
    /// The sign of the actuator reference faults, per input (`+1` or `-1`).
    pub actuator_reference_sign: Vec<i8>,
}

/// The firing thresholds `|s_i - μ_i| > τ_i` of the bank outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FiringThresholds {
    /// `μ_i`, % of the mean.
    pub mean: Vec<f64>,
    /// `τ_i`, % of the mean.
    pub tau: Vec<f64>,
}

/// A proportion with its Wilson 95 % interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rate {
    /// Correct runs.
    pub successes: u64,
    /// Runs.
    pub trials: u64,
    /// `successes / trials`.
    pub estimate: f64,
    /// Lower end of the interval.
    pub lower: f64,
    /// Upper end of the interval.
    pub upper: f64,
}

/// The median and 90th percentile (type 7) of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    /// Values.
    pub n: usize,
    /// Median.
    pub median: f64,
    /// 90th percentile.
    pub p90: f64,
}

/// The scores of one true class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ClassScore {
    /// Class name.
    pub class: String,
    /// Runs in the confusion matrix (the row total).
    pub runs: u64,
    /// Correct classification rate (`None` without runs).
    pub ccr: Option<Rate>,
    /// Runs with an alarm before the onset (for `no_fault`: with any alarm), classified as
    /// the isolator decided and counted in the matrix.
    pub false_alarms: u64,
    /// Runs whose plant left its physical domain (not in the matrix).
    pub failed: u64,
    /// Isolation delay (decision sample minus onset) of the correctly classified runs without
    /// a false alarm, s.
    pub delay_secs: Option<Quantiles>,
    /// `|f̂ - f|` of the same runs, % of the mean.
    pub size_error_pct: Option<Quantiles>,
    /// Median of the signed error `f̂ - f` of the same runs, % of the mean.
    pub size_bias_pct: Option<f64>,
}

/// A confusion matrix `[true][decided]` with its scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    /// The size multiple (`None`: every size, the `no_fault` runs once).
    pub size_multiple: Option<f64>,
    /// Run counts, `[true class][decided class]`.
    pub confusion: Vec<Vec<u64>>,
    /// Per true class, row order.
    pub classes: Vec<ClassScore>,
    /// Correct classification rate over every run, `no_fault` included.
    pub overall: Option<Rate>,
    /// Correct classification rate over the faulty runs.
    pub faults: Option<Rate>,
    /// Cohen's kappa (`None` where undefined).
    pub kappa: Option<f64>,
    /// Isolation delay over every correctly classified faulty run, s.
    pub delay_secs: Option<Quantiles>,
    /// `|f̂ - f|` over the same runs, % of the mean.
    pub size_error_pct: Option<Quantiles>,
    /// The confusion matrix of each test load, same layout.
    pub per_load: Vec<Vec<Vec<u64>>>,
}

/// One scheme at one design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SchemeResult {
    /// `signature` or `glr`.
    pub scheme: String,
    /// Every size together.
    pub all_sizes: Scores,
    /// Per size multiple, in `protocol.size_multiples` order.
    pub by_size: Vec<Scores>,
}

impl IsolationResult {
    /// The scheme `scheme` of `design`, if run.
    #[must_use]
    pub fn scheme(&self, design: Design, scheme: &str) -> Option<&SchemeResult> {
        self.designs[design]
            .schemes
            .iter()
            .find(|s| s.scheme == scheme)
    }
}
