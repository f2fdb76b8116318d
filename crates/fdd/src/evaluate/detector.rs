//! The uniform interface over the four detectors (issue 15): [`DetectorKind`] names them (for
//! files and tables), [`DetectorConfig`] holds their documented defaults, and [`AnyDetector`] is
//! one calibrated (or calibrating) detector of any kind, itself a [`Detect`].
//!
//! Calibration protocol (decision 7), for records that a caller may produce in parallel:
//! 1. per fault-free calibration record, its [`RecordSummary`] over the inspected window, kept in
//!    record order;
//! 2. [`AnyDetector::from_summaries`]: the band (`threshold`) is calibrated at once by its
//!    [`ThresholdRule`]; the statistical detectors get their [`Reference`] (`μ`, `Σ`) and wait
//!    for a threshold;
//! 3. for those ([`AnyDetector::is_calibrated`] false): per record, [`Detect::max_statistic`] over
//!    the same window (a second pass, parallel if wished), kept in record order;
//! 4. [`AnyDetector::calibrate`] with a [`MonteCarloRule`]: `h = (1 + κ) ×` the quantile of the
//!    maxima at level `1 - P_fa`.
//!
//! Every batch method of [`AnyDetector`] dispatches once to the concrete detector; the band keeps
//! its own code for alarms, first alarms and verdicts, so its results are those of [`Detector`].

use nalgebra::DMatrix;

use super::chi2::Chi2State;
use super::cusum::CusumState;
use super::glr::GlrState;
use super::threshold::ThresholdState;
use super::{
    AlarmSeries, Chi2Config, Chi2Detector, CusumConfig, CusumDetector, Detect, Detector, EvalError,
    GlrConfig, GlrDetector, MonteCarloRule, Outcome, RecordSummary, Reference, RunReduction,
    RunWindow, ScalarThreshold, ThresholdCalibration, ThresholdRule, Window,
};

/// The detectors, in report order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DetectorKind {
    /// The per-component band of the paper and decision 7 (`threshold.rs`).
    Threshold,
    /// The squared Mahalanobis norm (`chi2.rs`).
    Chi2,
    /// The CUSUM (`cusum.rs`).
    Cusum,
    /// The window-limited GLR (`glr.rs`).
    Glr,
}

/// Settings of the band detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThresholdConfig {
    /// How the band is set (default: Monte Carlo, `P_fa = 0.01`, `κ = 0.1`, 300 records).
    pub rule: ThresholdRule,
    /// Persistence `n_p ≥ 1` (default 1).
    pub persistence: usize,
}

/// Settings of one detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DetectorConfig {
    /// The band.
    Threshold(ThresholdConfig),
    /// Chi-square.
    Chi2(Chi2Config),
    /// CUSUM.
    Cusum(CusumConfig),
    /// GLR.
    Glr(GlrConfig),
}

/// A detector of any kind.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyDetector {
    /// The band.
    Threshold(Detector),
    /// Chi-square.
    Chi2(Chi2Detector),
    /// CUSUM.
    Cusum(CusumDetector),
    /// GLR.
    Glr(GlrDetector),
}

/// State of an [`AnyDetector`] recursion (a state of another detector gives a NaN statistic).
#[derive(Debug, Clone, PartialEq)]
pub struct AnyState(StateKind);

#[derive(Debug, Clone, PartialEq)]
enum StateKind {
    Threshold(ThresholdState),
    Chi2(Chi2State),
    Cusum(CusumState),
    Glr(GlrState),
}

impl DetectorKind {
    /// Every kind, in report order.
    pub const ALL: [Self; 4] = [Self::Threshold, Self::Chi2, Self::Cusum, Self::Glr];

    /// `threshold`, `chi2`, `cusum`, `glr`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Threshold => "threshold",
            Self::Chi2 => "chi2",
            Self::Cusum => "cusum",
            Self::Glr => "glr",
        }
    }

    /// The kind of a name given by [`DetectorKind::name`].
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl ThresholdConfig {
    /// Decision 7: Monte Carlo thresholds, `n_p = 1`.
    #[must_use]
    pub fn standard() -> Self {
        Self {
            rule: ThresholdRule::monte_carlo(),
            persistence: 1,
        }
    }
}

impl DetectorConfig {
    /// The documented defaults: [`ThresholdConfig::standard`], [`Chi2Config::standard`] (`w = 1`),
    /// [`CusumConfig::standard`] (per component, `ν = 0.5`), [`GlrConfig::standard`] (`M = 200`,
    /// `r = 1.2`).
    #[must_use]
    pub fn standard(kind: DetectorKind) -> Self {
        match kind {
            DetectorKind::Threshold => Self::Threshold(ThresholdConfig::standard()),
            DetectorKind::Chi2 => Self::Chi2(Chi2Config::standard()),
            DetectorKind::Cusum => Self::Cusum(CusumConfig::standard()),
            DetectorKind::Glr => Self::Glr(GlrConfig::standard()),
        }
    }

    /// The kind.
    #[must_use]
    pub fn kind(&self) -> DetectorKind {
        match self {
            Self::Threshold(_) => DetectorKind::Threshold,
            Self::Chi2(_) => DetectorKind::Chi2,
            Self::Cusum(_) => DetectorKind::Cusum,
            Self::Glr(_) => DetectorKind::Glr,
        }
    }

    /// The detector's name (`cusum_chi2` for the CUSUM on the chi-square statistic).
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Cusum(c) => c.name(),
            other => other.kind().name(),
        }
    }
}

/// Calls `$body` with `$d` bound to the concrete detector.
macro_rules! dispatch {
    ($self:expr, $d:ident => $body:expr) => {
        match $self {
            AnyDetector::Threshold($d) => $body,
            AnyDetector::Chi2($d) => $body,
            AnyDetector::Cusum($d) => $body,
            AnyDetector::Glr($d) => $body,
        }
    };
}

impl AnyDetector {
    /// Step 2 of the protocol (module docs): the band calibrated by its rule over `summaries`;
    /// a statistical detector with the reference pooled from `summaries`, not yet calibrated.
    /// Errors as [`ThresholdCalibration::thresholds`], [`Reference::pooled`] or the detector's
    /// constructor.
    pub fn from_summaries(
        config: &DetectorConfig,
        summaries: &[RecordSummary],
    ) -> Result<Self, EvalError> {
        match config {
            DetectorConfig::Threshold(c) => {
                let mut calibration = ThresholdCalibration::new();
                for s in summaries {
                    calibration.add_summary(s.clone())?;
                }
                let thresholds = calibration.thresholds(&c.rule)?;
                Ok(Self::Threshold(Detector::new(thresholds, c.persistence)?))
            }
            other => Self::from_reference(other, &Reference::pooled(summaries)?),
        }
    }

    /// A statistical detector with a given reference, not yet calibrated. Errors for the band
    /// (whose thresholds come from its rule: use [`AnyDetector::from_summaries`] or
    /// [`Detector::new`]) and as the detector's constructor.
    pub fn from_reference(
        config: &DetectorConfig,
        reference: &Reference,
    ) -> Result<Self, EvalError> {
        match config {
            DetectorConfig::Threshold(_) => Err(EvalError::Parameter {
                name: "detector",
                value: f64::NAN,
                valid: "chi2, cusum or glr (the band is set by its threshold rule)",
            }),
            DetectorConfig::Chi2(c) => Ok(Self::Chi2(Chi2Detector::new(reference, c)?)),
            DetectorConfig::Cusum(c) => Ok(Self::Cusum(CusumDetector::new(reference, c)?)),
            DetectorConfig::Glr(c) => Ok(Self::Glr(GlrDetector::new(reference, c)?)),
        }
    }

    /// The kind.
    #[must_use]
    pub fn kind(&self) -> DetectorKind {
        match self {
            Self::Threshold(_) => DetectorKind::Threshold,
            Self::Chi2(_) => DetectorKind::Chi2,
            Self::Cusum(_) => DetectorKind::Cusum,
            Self::Glr(_) => DetectorKind::Glr,
        }
    }

    /// Whether the detector has a threshold (the band always has).
    #[must_use]
    pub fn is_calibrated(&self) -> bool {
        self.threshold().is_some()
    }

    /// The scalar threshold and how it was set (`None` for the band and before calibration).
    #[must_use]
    pub fn scalar_threshold(&self) -> Option<&ScalarThreshold> {
        match self {
            Self::Threshold(_) => None,
            Self::Chi2(d) => d.scalar_threshold(),
            Self::Cusum(d) => d.scalar_threshold(),
            Self::Glr(d) => d.scalar_threshold(),
        }
    }

    /// The detector with threshold `h`. Errors for the band (its thresholds are per component).
    pub fn with_threshold(self, threshold: ScalarThreshold) -> Result<Self, EvalError> {
        match self {
            Self::Threshold(_) => Err(EvalError::Parameter {
                name: "detector",
                value: threshold.value(),
                valid: "chi2, cusum or glr (the band has per-component thresholds)",
            }),
            Self::Chi2(d) => Ok(Self::Chi2(d.with_threshold(threshold))),
            Self::Cusum(d) => Ok(Self::Cusum(d.with_threshold(threshold))),
            Self::Glr(d) => Ok(Self::Glr(d.with_threshold(threshold))),
        }
    }

    /// Step 4 of the protocol: the threshold from the per-record maxima of
    /// [`Detect::max_statistic`] (record order, though the result does not depend on it). Errors
    /// as [`MonteCarloRule::threshold`] and [`AnyDetector::with_threshold`].
    pub fn calibrate(self, maxima: &[f64], rule: &MonteCarloRule) -> Result<Self, EvalError> {
        let threshold = rule.threshold(maxima)?;
        self.with_threshold(threshold)
    }
}

impl Detect for AnyDetector {
    type State = AnyState;

    fn name(&self) -> &'static str {
        dispatch!(self, d => d.name())
    }

    fn n_components(&self) -> usize {
        dispatch!(self, d => d.n_components())
    }

    fn threshold(&self) -> Option<f64> {
        dispatch!(self, d => Detect::threshold(d))
    }

    fn start(&self) -> AnyState {
        AnyState(match self {
            Self::Threshold(d) => StateKind::Threshold(d.start()),
            Self::Chi2(d) => StateKind::Chi2(d.start()),
            Self::Cusum(d) => StateKind::Cusum(d.start()),
            Self::Glr(d) => StateKind::Glr(d.start()),
        })
    }

    #[inline]
    fn update(&self, state: &mut AnyState, sample: &[f64]) -> f64 {
        match (self, &mut state.0) {
            (Self::Threshold(d), StateKind::Threshold(s)) => d.update(s, sample),
            (Self::Chi2(d), StateKind::Chi2(s)) => d.update(s, sample),
            (Self::Cusum(d), StateKind::Cusum(s)) => d.update(s, sample),
            (Self::Glr(d), StateKind::Glr(s)) => d.update(s, sample),
            _ => f64::NAN,
        }
    }

    fn statistics(&self, residuals: &DMatrix<f64>, window: Window) -> Result<Vec<f64>, EvalError> {
        dispatch!(self, d => d.statistics(residuals, window))
    }

    fn max_statistic(&self, residuals: &DMatrix<f64>, window: Window) -> Result<f64, EvalError> {
        dispatch!(self, d => d.max_statistic(residuals, window))
    }

    fn alarms(&self, residuals: &DMatrix<f64>, window: Window) -> Result<AlarmSeries, EvalError> {
        dispatch!(self, d => d.alarms(residuals, window))
    }

    fn renewal_alarms(
        &self,
        residuals: &DMatrix<f64>,
        window: Window,
    ) -> Result<Vec<usize>, EvalError> {
        dispatch!(self, d => d.renewal_alarms(residuals, window))
    }

    fn first_alarm(
        &self,
        residuals: &DMatrix<f64>,
        window: Window,
    ) -> Result<Option<usize>, EvalError> {
        dispatch!(self, d => d.first_alarm(residuals, window))
    }

    fn verdict(&self, residuals: &DMatrix<f64>, run: &RunWindow) -> Result<Outcome, EvalError> {
        dispatch!(self, d => d.verdict(residuals, run))
    }

    fn reduce_run(
        &self,
        residuals: &DMatrix<f64>,
        run: &RunWindow,
    ) -> Result<RunReduction, EvalError> {
        dispatch!(self, d => d.reduce_run(residuals, run))
    }

    fn verdict_superposed(
        &self,
        fault_free: &DMatrix<f64>,
        unit_response: &DMatrix<f64>,
        size: f64,
        run: &RunWindow,
    ) -> Result<Outcome, EvalError> {
        dispatch!(self, d => d.verdict_superposed(fault_free, unit_response, size, run))
    }

    fn reduce_run_superposed(
        &self,
        fault_free: &DMatrix<f64>,
        unit_response: &DMatrix<f64>,
        size: f64,
        run: &RunWindow,
    ) -> Result<RunReduction, EvalError> {
        dispatch!(self, d => d.reduce_run_superposed(fault_free, unit_response, size, run))
    }
}

impl From<Detector> for AnyDetector {
    fn from(d: Detector) -> Self {
        Self::Threshold(d)
    }
}

impl From<Chi2Detector> for AnyDetector {
    fn from(d: Chi2Detector) -> Self {
        Self::Chi2(d)
    }
}

impl From<CusumDetector> for AnyDetector {
    fn from(d: CusumDetector) -> Self {
        Self::Cusum(d)
    }
}

impl From<GlrDetector> for AnyDetector {
    fn from(d: GlrDetector) -> Self {
        Self::Glr(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_have_file_names_and_round_trip() {
        let names: Vec<&str> = DetectorKind::ALL.iter().map(|k| k.name()).collect();
        assert_eq!(names, ["threshold", "chi2", "cusum", "glr"]);
        for kind in DetectorKind::ALL {
            assert_eq!(DetectorKind::from_name(kind.name()), Some(kind));
            assert_eq!(DetectorConfig::standard(kind).kind(), kind);
        }
        assert_eq!(DetectorKind::from_name("cusum_chi2"), None);
    }
}
