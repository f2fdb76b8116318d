//! Results of the `[detection]` study (issue 15): the calibrated detectors, the minimal
//! detectable faults per fault shape and detector, the size sweeps (P_d with Wilson bands, delays,
//! ROC curves) and the false alarms per hour over long fault-free runs.

use serde::{Deserialize, Serialize};

use super::table2::MdfCell;
use crate::design::PerDesign;
use crate::signal::Signal;

/// The study of the main cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectionResults {
    /// Detector names, in report order (`paper`, `threshold`, `chi2`, `cusum`, `cusum_chi2`,
    /// `glr`, as the scenario lists them).
    pub detectors: Vec<String>,
    /// The searched signals, in `[mdf].signals` order.
    #[serde(with = "crate::signal::list_by_name")]
    pub signals: Vec<Signal>,
    /// The test loads, %.
    pub loads_pct: Vec<f64>,
    /// The per-window false-alarm target `P_fa` every Monte Carlo detector is calibrated to.
    pub p_fa_target: f64,
    /// Margin `κ` of the calibration.
    pub kappa: f64,
    /// Calibration records `C L` (seeds times loads).
    pub calibration_records: usize,
    /// Whether the runs were closed loop.
    pub closed_loop: bool,
    /// Per detector (in `detectors` order): the calibrated threshold of every design.
    pub thresholds: Vec<DetectorThreshold>,
    /// Per fault shape: the minimal detectable faults.
    pub mdf: Vec<ShapeMdf>,
    /// Size multiples of the sweeps (of the reference MDF).
    pub multiples: Vec<f64>,
    /// Per design and signal: the size sweep at multiples of the reference (`threshold`) MDF.
    pub sweeps: Vec<SignalSweep>,
    /// Per test load: the false alarms per hour of every design and detector.
    pub far: Vec<LoadFar>,
    /// The ProDiMES-style summary: per design and detector.
    pub summary: Vec<SummaryRow>,
}

/// One row of the summary table (per design and detector, pooled over the signals, loads and
/// seeds of the sweeps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    /// Design name.
    pub design: String,
    /// Detector name.
    pub detector: String,
    /// True positive rate at 1x the reference MDF.
    pub tpr_1x: f64,
    /// Runs at 1x.
    pub runs_1x: u64,
    /// Median latency of the detected runs at 1x, s.
    pub median_latency_1x_secs: Option<f64>,
    /// True positive rate at 2x.
    pub tpr_2x: f64,
    /// Runs at 2x.
    pub runs_2x: u64,
    /// Median latency at 2x, s.
    pub median_latency_2x_secs: Option<f64>,
    /// False positive rate: fraction of fault-free test-window pieces of the long runs with an
    /// alarm (every load pooled).
    pub fpr: f64,
    /// Wilson 95 % interval of `fpr`.
    pub fpr_low: f64,
    /// Upper end.
    pub fpr_high: f64,
    /// Fault-free pieces behind `fpr`.
    pub fpr_windows: u64,
}

/// The thresholds of one detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectorThreshold {
    /// Detector name.
    pub detector: String,
    /// `h` per design (1 for the bands, whose statistic is in units of their thresholds).
    pub h: PerDesign<f64>,
}

/// The minimal detectable faults of one shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShapeMdf {
    /// `abrupt`, `drift` or `intermittent`.
    pub shape: String,
    /// The unit of the sizes (`% of mean`, `% of mean per minute`).
    pub unit: String,
    /// Per detector (in `detectors` order): per design, one cell per signal.
    pub rows: Vec<PerDesign<Vec<MdfCell>>>,
}

/// The size sweep of one design and signal (abrupt faults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignalSweep {
    /// Design name.
    pub design: String,
    /// Signal name.
    pub signal: String,
    /// The reference MDF (the `threshold` detector's, worst load, signed), % of mean.
    pub reference_mdf_pct: f64,
    /// Per detector (in `detectors` order).
    pub detectors: Vec<DetectorSweep>,
}

/// One detector's outcomes over the sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DetectorSweep {
    /// Detector name.
    pub detector: String,
    /// One point per multiple.
    pub points: Vec<SweepPoint>,
    /// The ROC curve at 1x the reference MDF, from `(0, 0)` to `(1, 1)`.
    pub roc: Vec<[f64; 2]>,
    /// Area under `roc` (trapezoids).
    pub auc: f64,
}

/// The outcomes of the `L S` runs at one size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPoint {
    /// Multiple of the reference MDF.
    pub multiple: f64,
    /// Fault size, % of mean (signed).
    pub size_pct: f64,
    /// Runs (loads times seeds; failed plant runs excluded).
    pub runs: u64,
    /// Runs detected at the calibrated threshold.
    pub detected: u64,
    /// Runs with an alarm before the onset.
    pub pre_onset: u64,
    /// `detected / runs`.
    pub p_d: f64,
    /// Wilson 95 % interval of `p_d`.
    pub p_d_low: f64,
    /// Upper end.
    pub p_d_high: f64,
    /// Delays of the detected runs, if any.
    pub delay: Option<DelayStats>,
}

/// A delay distribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DelayStats {
    /// Median, s.
    pub median_secs: f64,
    /// 90th percentile, s.
    pub p90_secs: f64,
    /// Maximum, s.
    pub max_secs: f64,
}

/// The false alarms of one test load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadFar {
    /// Test load, %.
    pub load_pct: f64,
    /// Hours of fault-free operation inspected (after the observer transient).
    pub hours: f64,
    /// Per design (in `Design::ALL` order) and detector (in `detectors` order).
    pub entries: Vec<FarEntry>,
}

/// False alarms of one design and detector over a long fault-free run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FarEntry {
    /// Design name.
    pub design: String,
    /// Detector name.
    pub detector: String,
    /// Alarms, the detector restarted after each (renewal count).
    pub alarms: u64,
    /// Alarms per hour.
    pub per_hour: f64,
    /// Exact Poisson 95 % interval of the rate, per hour.
    pub per_hour_low: f64,
    /// Upper end.
    pub per_hour_high: f64,
    /// Consecutive test-window-long pieces of the run (each inspected from a restart).
    pub windows: u64,
    /// Pieces with at least one alarm.
    pub alarmed_windows: u64,
    /// Wilson 95 % interval of `alarmed_windows / windows` (the per-window P_fa).
    pub window_p_fa_low: f64,
    /// Upper end.
    pub window_p_fa_high: f64,
}

impl DetectionResults {
    /// The index of a detector by name.
    #[must_use]
    pub fn detector_idx(&self, name: &str) -> Option<usize> {
        self.detectors.iter().position(|d| d == name)
    }
}
