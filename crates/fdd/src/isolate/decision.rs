//! The verdict of an isolation scheme after an alarm, common to every scheme: the hypothesis
//! (or `unknown`), its score and the runner-up's, the size estimate with its interval, and the
//! sample at which the verdict was taken.

use crate::isolate::SizeEstimate;

/// Which fault the scheme names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Hypothesis `j` (an index into the scheme's hypotheses).
    Fault(usize),
    /// No hypothesis is distinguished from the others with the required confidence.
    Unknown,
}

/// The score of a hypothesis in the scheme that ranked it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Score {
    /// `glr`: the log-likelihood ratio `ℓ_j = N_j² / E_j` against "no fault" (higher is better).
    Llr(f64),
    /// `signature`: the mismatch between the fired pattern and the hypothesis's column
    /// (fewer violations first, then fewer missing; lower is better).
    Pattern {
        /// Residuals that fired although they are insensitive to the hypothesis.
        violations: usize,
        /// Residuals expected to fire strongly that did not.
        missing: usize,
    },
}

/// A ranked hypothesis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Index of the hypothesis.
    pub hypothesis_idx: usize,
    /// Its score.
    pub score: Score,
}

/// One isolation decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// The hypothesis named, or `Unknown`.
    pub verdict: Verdict,
    /// The best-ranked hypothesis (the one named, when the verdict is a fault).
    pub best: Candidate,
    /// The second-ranked hypothesis (`None` with a single hypothesis).
    pub runner_up: Option<Candidate>,
    /// The size of the best-ranked hypothesis, estimated from the samples up to the decision.
    pub size: SizeEstimate,
    /// The alarm sample that opened the isolation window.
    pub alarm_idx: usize,
    /// The sample at which the verdict was taken.
    pub decided_idx: usize,
}

impl Decision {
    /// The hypothesis named, `None` for `Unknown`.
    #[must_use]
    pub fn hypothesis(&self) -> Option<usize> {
        match self.verdict {
            Verdict::Fault(j) => Some(j),
            Verdict::Unknown => None,
        }
    }

    /// The isolation time in samples from the fault onset `onset_idx` (`decided_idx - onset_idx`),
    /// `None` if the decision came before the onset.
    #[must_use]
    pub fn isolation_delay(&self, onset_idx: usize) -> Option<usize> {
        self.decided_idx.checked_sub(onset_idx)
    }

    /// Samples from the alarm to the decision, both included.
    #[must_use]
    pub fn samples_since_alarm(&self) -> usize {
        self.decided_idx.saturating_sub(self.alarm_idx) + 1
    }
}
