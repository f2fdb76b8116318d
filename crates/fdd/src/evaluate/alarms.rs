//! Alarm series of any detector (method.md §5): `a(t)` over a window, alarm events (maximal runs
//! of `a = 1`), the false-alarm rate `#{t: a(t) = 1} / |window|`, and the fraction of fault-free
//! records that alarm anywhere in their window (the measured false-alarm probability).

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

impl AlarmSeries {
    /// The series `a(t)`, `t = start_idx ..`.
    pub(crate) fn new(start_idx: usize, alarms: Vec<bool>) -> Self {
        Self { start_idx, alarms }
    }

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
