//! Table 2 results: the minimal detectable fault of every signal and design, per test load and
//! fault sign, with the effective cap of every search and its cause.

use serde::{Deserialize, Serialize};

use crate::design::PerDesign;
use crate::signal::Signal;

/// Table 2 of one cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table2 {
    /// The searched signals, in `[mdf].signals` order.
    #[serde(with = "crate::signal::list_by_name")]
    pub signals: Vec<Signal>,
    /// The test loads, %.
    pub loads_pct: Vec<f64>,
    /// Per design, one cell per signal of `signals`.
    pub cells: PerDesign<Vec<MdfCell>>,
}

impl Table2 {
    /// The cell of `signal` for `design`, if that signal was searched.
    #[must_use]
    pub fn cell(&self, design: crate::design::Design, signal: Signal) -> Option<&MdfCell> {
        let col = self.signals.iter().position(|s| *s == signal)?;
        self.cells[design].get(col)
    }
}

/// One Table-2 cell: the worst load's answer, and every load's searches.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MdfCell {
    /// The minimal detectable fault at the worst load, % of the mean (signed); `None` when some
    /// load detects nothing up to its effective cap.
    pub mdf_pct: Option<f64>,
    /// Median detection delay at that size and load, s.
    pub median_delay_secs: Option<f64>,
    /// Per test load.
    pub per_load: Vec<LoadMdf>,
}

/// The searches of one signal, design and load: a positive fault, and for an actuator also a
/// negative one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadMdf {
    /// Test load, %.
    pub load_pct: f64,
    /// The search over positive sizes.
    pub positive: SignedSearch,
    /// The search over negative sizes (actuator faults), if run.
    pub negative: Option<SignedSearch>,
}

impl LoadMdf {
    /// The answer of this load: the detected sign of smaller magnitude, or, when neither sign is
    /// detected, the search with the larger effective cap (the stronger "not detected up to").
    #[must_use]
    pub fn best(&self) -> &SignedSearch {
        let Some(negative) = &self.negative else {
            return &self.positive;
        };
        match (self.positive.answer.size_pct(), negative.answer.size_pct()) {
            (Some(pos), Some(neg)) if neg.abs() < pos.abs() => negative,
            (Some(_), _) => &self.positive,
            (None, Some(_)) => negative,
            (None, None) if negative.cap.size_pct > self.positive.cap.size_pct => negative,
            (None, None) => &self.positive,
        }
    }
}

/// One search (one sign) at one load.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SignedSearch {
    /// `+1` or `-1`.
    pub sign: i8,
    /// The answer.
    pub answer: MdfAnswer,
    /// The largest size the search could try, and why it stops there.
    pub cap: SearchCap,
    /// Runs (size, seed experiments) evaluated.
    pub runs: usize,
}

/// The answer of one search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "answer", rename_all = "snake_case")]
pub enum MdfAnswer {
    /// Detected in the required fraction of seeds from `size_pct` (signed) on.
    Detected {
        /// The minimal detectable fault, % of the mean (signed).
        size_pct: f64,
        /// The largest size found undetected below it (signed), if any.
        undetected_below_pct: Option<f64>,
        /// Median detection delay at that size, s.
        median_delay_secs: Option<f64>,
    },
    /// Not detected up to the effective cap.
    NotDetected,
}

impl MdfAnswer {
    /// The detected size (signed), if any.
    #[must_use]
    pub fn size_pct(&self) -> Option<f64> {
        match self {
            MdfAnswer::Detected { size_pct, .. } => Some(*size_pct),
            MdfAnswer::NotDetected => None,
        }
    }
}

/// The effective cap of a search: the largest magnitude it tried.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SearchCap {
    /// The cap, % of the mean (magnitude).
    pub size_pct: f64,
    /// Why the search stops there.
    pub cause: CapCause,
}

/// Why a search stops at its cap.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "cause", rename_all = "snake_case")]
pub enum CapCause {
    /// The scenario's `[mdf].max_pct`.
    SearchLimit,
    /// The actuator reaches its mechanical stop: a larger bias acts as this one.
    Saturation {
        /// Distance from the mean position to the stop, in the actuator's unit.
        headroom: f64,
    },
    /// A larger fault drives the plant out of its physical domain; the boundary lies between the
    /// cap (survived) and `failed_pct`.
    Unphysical {
        /// What fails (`surge`, `flame-out`, ...).
        what: String,
        /// The smallest size found to fail, % (magnitude).
        failed_pct: f64,
    },
}
