//! The work a run actually does, counted as it goes: plant samples simulated (every call of
//! `turbine::simulate` or `turbine::simulate_trajectory`, which all go through
//! [`super::records`]) and residual samples computed (every run of a [`super::residuals::Residualiser`],
//! one sample through one generator each). The counter is carried by the pipeline's
//! [`super::Context`], so concurrent runs in one process never mix their counts; the tests hold the
//! estimate [`crate::scenario::limits::Work::of`] against it.

use std::sync::atomic::{AtomicU64, Ordering};

use crate::scenario::limits::Samples;

/// Plant and residual samples counted so far (shared between threads).
#[derive(Debug, Default)]
pub struct WorkCounter {
    plant: AtomicU64,
    residual: AtomicU64,
}

impl WorkCounter {
    /// A counter at zero.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Counts `n` plant samples.
    pub fn add_plant(&self, n: usize) {
        self.plant.fetch_add(n as u64, Ordering::Relaxed);
    }

    /// Counts `n` residual samples (one generator each).
    pub fn add_residual(&self, n: usize) {
        self.residual.fetch_add(n as u64, Ordering::Relaxed);
    }

    /// The counts so far.
    #[must_use]
    pub fn samples(&self) -> Samples {
        Samples {
            plant: u128::from(self.plant.load(Ordering::Relaxed)),
            residual: u128::from(self.residual.load(Ordering::Relaxed)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_add_up_across_threads() {
        let counter = WorkCounter::new();
        std::thread::scope(|scope| {
            for _ in 0..4 {
                scope.spawn(|| {
                    for _ in 0..1000 {
                        counter.add_plant(3);
                        counter.add_residual(2);
                    }
                });
            }
        });
        assert_eq!(
            counter.samples(),
            Samples {
                plant: 12_000,
                residual: 8_000
            }
        );
    }
}
