//! A memo table shared by threads, in which every key is computed once: the first thread to ask
//! for a key computes its value while the others asking for the same key wait for it (other keys
//! go on in parallel). So the work done, and the plant samples counted
//! (`summary.json` `timing.plant_samples.simulated`), do not depend on how the threads are
//! scheduled, as the values already did not.
//!
//! The computations must not wait on the table for their own key, and must not run rayon jobs
//! (a worker waiting here could otherwise steal a job that waits on the key it is computing);
//! the plant simulations and residual generators memoised here are sequential.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, OnceLock};

/// The outcome of one key: its value, or the error message of its computation (every caller
/// asking for the key gets it).
type Slot<V> = Arc<OnceLock<Result<Arc<V>, String>>>;

/// Values by key, each computed once.
#[derive(Debug)]
pub struct Memo<K, V> {
    slots: Mutex<BTreeMap<K, Slot<V>>>,
}

impl<K: Ord, V> Default for Memo<K, V> {
    fn default() -> Self {
        Self {
            slots: Mutex::new(BTreeMap::new()),
        }
    }
}

impl<K: Ord, V> Memo<K, V> {
    /// The value of `key`: computed by `compute` on the first call for it, shared afterwards.
    ///
    /// # Errors
    /// The error of the computation (its message, to every caller asking for the key), or a
    /// poisoned table (a computation panicked while holding its lock).
    pub fn get_or_compute(
        &self,
        key: K,
        compute: impl FnOnce() -> anyhow::Result<V>,
    ) -> anyhow::Result<Arc<V>> {
        let slot = {
            let mut slots = self
                .slots
                .lock()
                .map_err(|_| anyhow::anyhow!("memo table lock poisoned"))?;
            Arc::clone(slots.entry(key).or_default())
        };
        slot.get_or_init(|| compute().map(Arc::new).map_err(|err| format!("{err:#}")))
            .clone()
            .map_err(|message| anyhow::anyhow!(message))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn every_key_is_computed_once_whatever_the_threads() {
        let memo = Memo::<u32, u64>::default();
        let computed = AtomicUsize::new(0);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        let values: Vec<u64> = pool.install(|| {
            (0..4_000_u32)
                .into_par_iter()
                .map(|i| {
                    let key = i % 7;
                    *memo
                        .get_or_compute(key, || {
                            computed.fetch_add(1, Ordering::Relaxed);
                            // Long enough for the other threads to ask for the key meanwhile.
                            std::thread::sleep(std::time::Duration::from_millis(5));
                            Ok(u64::from(key) * 10)
                        })
                        .unwrap()
                })
                .collect()
        });
        assert_eq!(computed.load(Ordering::Relaxed), 7);
        assert!(
            values
                .iter()
                .enumerate()
                .all(|(i, &v)| v == (i as u64 % 7) * 10)
        );
    }

    #[test]
    fn an_error_is_given_to_every_caller_and_computed_once() {
        let memo = Memo::<u8, f64>::default();
        let mut calls = 0;
        for _ in 0..3 {
            let err = memo
                .get_or_compute(1, || {
                    calls += 1;
                    Err(anyhow::anyhow!("the plant left its domain").context("trajectory"))
                })
                .unwrap_err();
            assert_eq!(err.to_string(), "trajectory: the plant left its domain");
        }
        assert_eq!(calls, 1);
        assert_eq!(*memo.get_or_compute(2, || Ok(2.5)).unwrap(), 2.5);
    }
}
