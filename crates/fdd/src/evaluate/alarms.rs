//! Alarms from thresholded residuals (method.md §5): `a(t) = 1` if some component `i` has
//! `|r_i(s) - μ_i| > τ_i` for the `n_p` consecutive samples `s = t - n_p + 1 .. t` (default
//! `n_p = 1`). The run counters start at the first sample of the inspected window, so samples
//! before it never contribute. Also alarm events (maximal runs of `a = 1`), the false-alarm rate
//! `#{t: a(t) = 1} / |window|`, and the fraction of fault-free records that alarm anywhere in
//! their window (the measured false-alarm probability).

use nalgebra::DMatrix;

use super::{EvalError, Thresholds, Window, check_shape};

/// Thresholds plus the persistence rule: everything needed to turn residuals into alarms.
#[derive(Debug, Clone, PartialEq)]
pub struct Detector {
    thresholds: Thresholds,
    persistence: usize,
}

/// `a(t)` over a window of a record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AlarmSeries {
    start_idx: usize,
    alarms: Vec<bool>,
}

/// A maximal run of consecutive alarm samples, `[start_idx, end_idx)` in record indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AlarmEvent {
    /// First alarm sample.
    pub start_idx: usize,
    /// One past the last alarm sample.
    pub end_idx: usize,
}

/// Running count of false alarms over fault-free records.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FalseAlarmTally {
    n_records: usize,
    n_alarmed_records: usize,
    n_samples: usize,
    n_alarm_samples: usize,
    n_events: usize,
}

impl Detector {
    /// A detector with persistence `n_p ≥ 1` samples.
    pub fn new(thresholds: Thresholds, persistence: usize) -> Result<Self, EvalError> {
        if persistence == 0 {
            return Err(EvalError::Parameter {
                name: "persistence",
                value: 0.0,
                valid: "at least 1",
            });
        }
        Ok(Self {
            thresholds,
            persistence,
        })
    }

    /// The thresholds.
    #[must_use]
    pub fn thresholds(&self) -> &Thresholds {
        &self.thresholds
    }

    /// The persistence `n_p`.
    #[must_use]
    pub fn persistence(&self) -> usize {
        self.persistence
    }

    /// Alarm series of `residuals` (`N x m`) over `window`.
    pub fn alarms(
        &self,
        residuals: &DMatrix<f64>,
        window: Window,
    ) -> Result<AlarmSeries, EvalError> {
        self.check(residuals, window)?;
        let mut alarms = Vec::with_capacity(window.len);
        self.scan(
            window,
            |t, i| residuals[(t, i)],
            |_, alarm| {
                alarms.push(alarm);
                true
            },
        )?;
        Ok(AlarmSeries {
            start_idx: window.start_idx,
            alarms,
        })
    }

    /// The first alarm sample of `residuals` in `window`, if any (stops there).
    pub fn first_alarm(
        &self,
        residuals: &DMatrix<f64>,
        window: Window,
    ) -> Result<Option<usize>, EvalError> {
        self.check(residuals, window)?;
        self.first_alarm_of(window, |t, i| residuals[(t, i)])
    }

    /// Shape checks of a record against the thresholds and the window.
    pub(crate) fn check(&self, residuals: &DMatrix<f64>, window: Window) -> Result<(), EvalError> {
        check_shape(residuals, Some(self.thresholds.n_components()))?;
        window.check(residuals.nrows())
    }

    /// First alarm of the values `value(t, i)` in `window` (the caller checked the shapes).
    pub(crate) fn first_alarm_of(
        &self,
        window: Window,
        value: impl Fn(usize, usize) -> f64,
    ) -> Result<Option<usize>, EvalError> {
        let mut first = None;
        self.scan(window, value, |t, alarm| {
            if alarm {
                first = Some(t);
            }
            !alarm
        })?;
        Ok(first)
    }

    /// Walks `window`, calling `visit(t, a(t))` until it returns `false`. Errors on a non-finite
    /// value (naming component and sample).
    fn scan(
        &self,
        window: Window,
        value: impl Fn(usize, usize) -> f64,
        mut visit: impl FnMut(usize, bool) -> bool,
    ) -> Result<(), EvalError> {
        let n_components = self.thresholds.n_components();
        let mut runs = vec![0_usize; n_components];
        for t in window.start_idx..window.end_idx() {
            let mut alarm = false;
            for (i, run) in runs.iter_mut().enumerate() {
                let r = value(t, i);
                if !r.is_finite() {
                    return Err(EvalError::NonFinite {
                        component_idx: i,
                        sample_idx: t,
                    });
                }
                *run = if self.thresholds.exceeds(i, r) {
                    *run + 1
                } else {
                    0
                };
                alarm |= *run >= self.persistence;
            }
            if !visit(t, alarm) {
                break;
            }
        }
        Ok(())
    }
}

impl AlarmSeries {
    /// Record index of the first sample of the series.
    #[must_use]
    pub fn start_idx(&self) -> usize {
        self.start_idx
    }

    /// `a(t)` for `t = start_idx ..`.
    #[must_use]
    pub fn alarms(&self) -> &[bool] {
        &self.alarms
    }

    /// Number of samples.
    #[must_use]
    pub fn len(&self) -> usize {
        self.alarms.len()
    }

    /// Whether the series has no samples.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.alarms.is_empty()
    }

    /// Number of alarm samples.
    #[must_use]
    pub fn n_alarm_samples(&self) -> usize {
        self.alarms.iter().filter(|a| **a).count()
    }

    /// False-alarm rate of a fault-free record: alarm samples over samples.
    #[must_use]
    pub fn false_alarm_rate(&self) -> f64 {
        if self.alarms.is_empty() {
            0.0
        } else {
            self.n_alarm_samples() as f64 / self.alarms.len() as f64
        }
    }

    /// Record index of the first alarm at or after `from_idx`.
    #[must_use]
    pub fn first_alarm_from(&self, from_idx: usize) -> Option<usize> {
        let skip = from_idx.saturating_sub(self.start_idx);
        self.alarms
            .iter()
            .skip(skip)
            .position(|a| *a)
            .map(|k| self.start_idx + skip + k)
    }

    /// The maximal runs of alarm samples.
    #[must_use]
    pub fn events(&self) -> Vec<AlarmEvent> {
        let mut events = Vec::new();
        let mut open: Option<usize> = None;
        for (k, a) in self.alarms.iter().enumerate() {
            match (open, *a) {
                (None, true) => open = Some(self.start_idx + k),
                (Some(start_idx), false) => {
                    events.push(AlarmEvent {
                        start_idx,
                        end_idx: self.start_idx + k,
                    });
                    open = None;
                }
                _ => {}
            }
        }
        if let Some(start_idx) = open {
            events.push(AlarmEvent {
                start_idx,
                end_idx: self.start_idx + self.alarms.len(),
            });
        }
        events
    }
}

impl FalseAlarmTally {
    /// An empty tally.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the alarm series of one fault-free record.
    pub fn add(&mut self, series: &AlarmSeries) {
        let n_alarm = series.n_alarm_samples();
        self.n_records += 1;
        self.n_alarmed_records += usize::from(n_alarm > 0);
        self.n_samples += series.len();
        self.n_alarm_samples += n_alarm;
        self.n_events += series.events().len();
    }

    /// Records added.
    #[must_use]
    pub fn n_records(&self) -> usize {
        self.n_records
    }

    /// Records with at least one alarm.
    #[must_use]
    pub fn n_alarmed_records(&self) -> usize {
        self.n_alarmed_records
    }

    /// Alarm events over all records.
    #[must_use]
    pub fn n_events(&self) -> usize {
        self.n_events
    }

    /// Measured false-alarm probability: the fraction of records that alarm anywhere.
    #[must_use]
    pub fn probability(&self) -> f64 {
        if self.n_records == 0 {
            0.0
        } else {
            self.n_alarmed_records as f64 / self.n_records as f64
        }
    }

    /// False-alarm rate over all samples of all records.
    #[must_use]
    pub fn rate(&self) -> f64 {
        if self.n_samples == 0 {
            0.0
        } else {
            self.n_alarm_samples as f64 / self.n_samples as f64
        }
    }

    /// Binomial standard error `sqrt(p (1 - p) / n)` of the measured probability if its true value
    /// were `target`.
    #[must_use]
    pub fn binomial_sigma(&self, target: f64) -> f64 {
        (target * (1.0 - target) / self.n_records.max(1) as f64).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn detector(persistence: usize) -> Detector {
        Detector::new(
            Thresholds::fixed(vec![0.0, 1.0], vec![1.0, 1.0]).unwrap(),
            persistence,
        )
        .unwrap()
    }

    #[test]
    fn alarms_need_persistence_on_one_component() {
        // Component 0 exceeds at 2, 3, 4; component 1 (μ = 1) exceeds at 4 and 5 only.
        let r = DMatrix::from_row_slice(
            7,
            2,
            &[
                0.0, 1.0, 0.5, 1.0, 2.0, 1.0, -2.0, 1.0, 1.5, 3.0, 0.0, -1.5, 0.0, 1.0,
            ],
        );
        let a1 = detector(1).alarms(&r, Window::whole(7)).unwrap();
        assert_eq!(a1.alarms(), &[false, false, true, true, true, true, false]);
        assert_eq!(
            a1.events(),
            vec![AlarmEvent {
                start_idx: 2,
                end_idx: 6
            }]
        );
        let a3 = detector(3).alarms(&r, Window::whole(7)).unwrap();
        assert_eq!(
            a3.alarms(),
            &[false, false, false, false, true, false, false]
        );
        // Counters start at the window: from sample 3 on, three exceedances end at sample 5 at the earliest.
        let a3w = detector(3).alarms(&r, Window::new(3, 4)).unwrap();
        assert_eq!(a3w.alarms(), &[false, false, false, false]);
        assert_eq!(a1.first_alarm_from(5), Some(5));
        assert!((a1.false_alarm_rate() - 4.0 / 7.0).abs() < 1e-15);
        let mut tally = FalseAlarmTally::new();
        tally.add(&a1);
        tally.add(&a3w);
        assert_eq!(
            (
                tally.n_records(),
                tally.n_alarmed_records(),
                tally.n_events()
            ),
            (2, 1, 1)
        );
        assert!((tally.probability() - 0.5).abs() < 1e-15);
    }
}
