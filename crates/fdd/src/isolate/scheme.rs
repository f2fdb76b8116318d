//! One entry point for the isolation schemes, so that a caller can select `signature` or `glr`
//! by name (a scenario key) and run either over a record or online, sample by sample.

use nalgebra::DMatrix;

use crate::isolate::estimate::copy_row;
use crate::isolate::{
    Decision, Glr, GlrMonitor, IsolateError, SignatureIsolator, SignatureMonitor,
};

/// An isolation scheme.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Isolator {
    /// Structured residuals and pattern matching.
    Signature(Box<SignatureIsolator>),
    /// Directional generalised likelihood ratio.
    Glr(Box<Glr>),
}

/// The online form of an [`Isolator`] on one record.
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum Monitor<'a> {
    /// Of a [`SignatureIsolator`].
    Signature(SignatureMonitor<'a>),
    /// Of a [`Glr`].
    Glr(GlrMonitor<'a>),
}

impl Isolator {
    /// The scheme's name in files: `signature` or `glr`.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::Signature(_) => "signature",
            Self::Glr(_) => "glr",
        }
    }

    /// The decision for a record of design residuals with an alarm at `alarm_idx`.
    ///
    /// # Errors
    /// As [`SignatureIsolator::isolate`] and [`Glr::isolate`].
    pub fn isolate(
        &self,
        residuals: &DMatrix<f64>,
        alarm_idx: usize,
    ) -> Result<Decision, IsolateError> {
        match self {
            Self::Signature(iso) => iso.isolate(residuals, alarm_idx),
            Self::Glr(glr) => glr.isolate(residuals, alarm_idx),
        }
    }

    /// An online monitor for one record, fed from its first sample.
    #[must_use]
    pub fn monitor(&self) -> Monitor<'_> {
        match self {
            Self::Signature(iso) => Monitor::Signature(iso.monitor()),
            Self::Glr(glr) => Monitor::Glr(glr.monitor()),
        }
    }
}

impl Monitor<'_> {
    /// Takes the next residual sample; `alarm` marks the alarm sample. Returns the decision
    /// once, at the sample where it is taken.
    ///
    /// # Errors
    /// As [`SignatureMonitor::push`] and [`GlrMonitor::push`].
    pub fn push(&mut self, r_t: &[f64], alarm: bool) -> Result<Option<Decision>, IsolateError> {
        match self {
            Self::Signature(monitor) => monitor.push(r_t, alarm),
            Self::Glr(monitor) => monitor.push(r_t, alarm),
        }
    }

    /// Ends the record: the decision of a window still open.
    pub fn finish(&mut self) -> Option<Decision> {
        match self {
            Self::Signature(monitor) => monitor.finish(),
            Self::Glr(monitor) => monitor.finish(),
        }
    }
}

/// The online interface shared by the monitors, for the batch driver.
pub(crate) trait Online {
    /// As [`Monitor::push`].
    fn push_sample(&mut self, r_t: &[f64], alarm: bool) -> Result<Option<Decision>, IsolateError>;
    /// As [`Monitor::finish`].
    fn finish_record(&mut self) -> Option<Decision>;
}

impl Online for GlrMonitor<'_> {
    fn push_sample(&mut self, r_t: &[f64], alarm: bool) -> Result<Option<Decision>, IsolateError> {
        self.push(r_t, alarm)
    }

    fn finish_record(&mut self) -> Option<Decision> {
        self.finish()
    }
}

impl Online for SignatureMonitor<'_> {
    fn push_sample(&mut self, r_t: &[f64], alarm: bool) -> Result<Option<Decision>, IsolateError> {
        self.push(r_t, alarm)
    }

    fn finish_record(&mut self) -> Option<Decision> {
        self.finish()
    }
}

/// The batch form of a monitor: pushes rows `start..end` of `residuals` (the alarm flag at
/// `alarm_idx`) and returns the first decision, or the end-of-record one. The caller has checked
/// the width of `residuals` and `start <= alarm_idx < end <= N`.
pub(crate) fn run_batch(
    monitor: &mut impl Online,
    residuals: &DMatrix<f64>,
    start: usize,
    end: usize,
    alarm_idx: usize,
) -> Result<Decision, IsolateError> {
    let mut row = vec![0.0; residuals.ncols()];
    for t in start..end {
        copy_row(residuals, t, &mut row);
        if let Some(decision) = monitor.push_sample(&row, t == alarm_idx)? {
            return Ok(decision);
        }
    }
    monitor.finish_record().ok_or(IsolateError::Numerical {
        what: "isolation window",
    })
}
