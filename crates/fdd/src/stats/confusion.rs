//! The confusion matrix of an isolation study (the ProDiMES diagnostic scoring of Simon et al.
//! 2008): rows are the true classes (each fault, then "no fault"), columns the decided classes
//! (each fault, "no fault", then "unknown"), entries are run counts. The correct classification
//! rate (CCR) of a class is its diagonal count over its row total, with a Wilson interval
//! ([`wilson_interval`]); the overall CCR is the diagonal over all runs.

use crate::stats::{Proportion, StatsError, wilson_interval};

/// A true class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Class {
    /// Fault `j` (`0 <= j < n_faults`).
    Fault(usize),
    /// No fault.
    NoFault,
}

/// A decided class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Decided {
    /// Fault `j` named.
    Fault(usize),
    /// No fault (no alarm).
    NoFault,
    /// An alarm, but no fault named.
    Unknown,
}

impl From<Class> for Decided {
    fn from(class: Class) -> Self {
        match class {
            Class::Fault(j) => Self::Fault(j),
            Class::NoFault => Self::NoFault,
        }
    }
}

/// Run counts, `(n_faults + 1) x (n_faults + 2)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfusionMatrix {
    n_faults: usize,
    /// Row-major.
    counts: Vec<u64>,
}

impl ConfusionMatrix {
    /// An empty matrix for `n_faults` fault classes.
    #[must_use]
    pub fn new(n_faults: usize) -> Self {
        Self {
            n_faults,
            counts: vec![0; (n_faults + 1) * (n_faults + 2)],
        }
    }

    /// Number of fault classes.
    #[must_use]
    pub fn n_faults(&self) -> usize {
        self.n_faults
    }

    /// The true classes in row order: `Fault(0) .. Fault(n - 1), NoFault`.
    #[must_use]
    pub fn classes(&self) -> Vec<Class> {
        (0..self.n_faults)
            .map(Class::Fault)
            .chain(std::iter::once(Class::NoFault))
            .collect()
    }

    /// The decided classes in column order: `Fault(0) .. Fault(n - 1), NoFault, Unknown`.
    #[must_use]
    pub fn decisions(&self) -> Vec<Decided> {
        (0..self.n_faults)
            .map(Decided::Fault)
            .chain([Decided::NoFault, Decided::Unknown])
            .collect()
    }

    /// Adds one run.
    ///
    /// # Errors
    /// [`StatsError::Class`] for a fault index out of range.
    pub fn add(&mut self, truth: Class, decided: Decided) -> Result<(), StatsError> {
        self.add_count(truth, decided, 1)
    }

    /// Adds `count` runs.
    ///
    /// # Errors
    /// [`StatsError::Class`] for a fault index out of range.
    pub fn add_count(
        &mut self,
        truth: Class,
        decided: Decided,
        count: u64,
    ) -> Result<(), StatsError> {
        let idx = self.index(truth, decided)?;
        if let Some(slot) = self.counts.get_mut(idx) {
            *slot += count;
        }
        Ok(())
    }

    /// Adds every count of `other`.
    ///
    /// # Errors
    /// [`StatsError::Class`] if `other` has another number of fault classes.
    pub fn merge(&mut self, other: &Self) -> Result<(), StatsError> {
        if other.n_faults != self.n_faults {
            return Err(StatsError::Class {
                index: other.n_faults,
                n_faults: self.n_faults,
            });
        }
        for (a, b) in self.counts.iter_mut().zip(&other.counts) {
            *a += b;
        }
        Ok(())
    }

    /// The count of `(truth, decided)`, 0 out of range.
    #[must_use]
    pub fn count(&self, truth: Class, decided: Decided) -> u64 {
        self.index(truth, decided)
            .ok()
            .and_then(|idx| self.counts.get(idx).copied())
            .unwrap_or(0)
    }

    /// All runs.
    #[must_use]
    pub fn n_runs(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// Runs of true class `truth`.
    #[must_use]
    pub fn row_total(&self, truth: Class) -> u64 {
        self.decisions()
            .into_iter()
            .map(|d| self.count(truth, d))
            .sum()
    }

    /// Runs decided as `decided`.
    #[must_use]
    pub fn column_total(&self, decided: Decided) -> u64 {
        self.classes()
            .into_iter()
            .map(|c| self.count(c, decided))
            .sum()
    }

    /// Correctly classified runs (the diagonal).
    #[must_use]
    pub fn n_correct(&self) -> u64 {
        self.classes()
            .into_iter()
            .map(|c| self.count(c, c.into()))
            .sum()
    }

    /// The correct classification rate of class `truth` with its Wilson interval.
    ///
    /// # Errors
    /// [`StatsError::Class`] out of range, [`StatsError::NoTrials`] for an empty row,
    /// [`StatsError::Parameter`] for a bad confidence.
    pub fn correct_rate(&self, truth: Class, confidence: f64) -> Result<Proportion, StatsError> {
        self.index(truth, truth.into())?;
        wilson_interval(
            self.count(truth, truth.into()),
            self.row_total(truth),
            confidence,
        )
    }

    /// The overall correct classification rate (all runs, "no fault" included).
    ///
    /// # Errors
    /// [`StatsError::NoTrials`] for an empty matrix, [`StatsError::Parameter`] for a bad
    /// confidence.
    pub fn overall_correct_rate(&self, confidence: f64) -> Result<Proportion, StatsError> {
        wilson_interval(self.n_correct(), self.n_runs(), confidence)
    }

    /// The correct classification rate over the faulty runs only.
    ///
    /// # Errors
    /// As [`Self::overall_correct_rate`].
    pub fn fault_correct_rate(&self, confidence: f64) -> Result<Proportion, StatsError> {
        let correct = (0..self.n_faults)
            .map(|j| self.count(Class::Fault(j), Decided::Fault(j)))
            .sum();
        let trials = (0..self.n_faults)
            .map(|j| self.row_total(Class::Fault(j)))
            .sum();
        wilson_interval(correct, trials, confidence)
    }

    fn index(&self, truth: Class, decided: Decided) -> Result<usize, StatsError> {
        let n = self.n_faults;
        let check = |j: usize| {
            if j < n {
                Ok(j)
            } else {
                Err(StatsError::Class {
                    index: j,
                    n_faults: n,
                })
            }
        };
        let row = match truth {
            Class::Fault(j) => check(j)?,
            Class::NoFault => n,
        };
        let col = match decided {
            Decided::Fault(j) => check(j)?,
            Decided::NoFault => n,
            Decided::Unknown => n + 1,
        };
        Ok(row * (n + 2) + col)
    }
}
