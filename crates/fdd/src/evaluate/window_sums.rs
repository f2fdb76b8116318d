//! Moving-window sums of whitened residuals, shared by the windowed chi-square and the GLR: the
//! cumulative sum `C(n) = Σ_{k ≤ n} e(k)` over the samples seen so far and a ring of its last
//! `M + 1` values, so that the sum of the last `L ≤ min(M, n)` samples is `C(n) - C(n - L)`, one
//! subtraction per component, with no rescan. `C(0) = 0`.
//!
//! Rounding: the absolute error of `C(n) - C(n - L)` grows like `L ε max|C|`; over a day of
//! samples at unit variance (`|C| ~ 10^3`) that is `~10^-13 L`, far below the noise.

use super::EvalError;

/// Longest window accepted by the windowed detectors (memory: `(M + 1) p` values per state).
pub(crate) const MAX_WINDOW_LEN: usize = 1 << 20;

/// Cumulative sums of `p`-vectors and their last `M + 1` values.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct WindowSums {
    n_components: usize,
    max_lag: usize,
    /// `M + 1` slots of `p` values; slot `head` holds `C(n)`.
    ring: Vec<f64>,
    head: usize,
    n_seen: usize,
}

impl WindowSums {
    /// Sums of `p`-vectors with lags up to `max_lag` (checked by [`check_window_len`]).
    pub(crate) fn new(n_components: usize, max_lag: usize) -> Self {
        Self {
            n_components,
            max_lag,
            ring: vec![0.0; (max_lag + 1) * n_components],
            head: 0,
            n_seen: 0,
        }
    }

    /// Appends `e(n + 1)`: `C(n + 1) = C(n) + e(n + 1)`.
    #[inline]
    pub(crate) fn push(&mut self, e: &[f64]) {
        let p = self.n_components;
        let next = if self.head == self.max_lag {
            0
        } else {
            self.head + 1
        };
        let (from, to) = (self.head * p, next * p);
        for (k, v) in e.iter().enumerate().take(p) {
            let c = self.ring.get(from + k).copied().unwrap_or(0.0) + v;
            if let Some(slot) = self.ring.get_mut(to + k) {
                *slot = c;
            }
        }
        self.head = next;
        self.n_seen = self.n_seen.saturating_add(1);
    }

    /// The longest lag available now, `min(M, n)`.
    #[inline]
    pub(crate) fn available(&self) -> usize {
        self.max_lag.min(self.n_seen)
    }

    /// `||C(n) - C(n - lag)||²` for `1 ≤ lag ≤ available()` (the caller checks the range).
    #[inline]
    pub(crate) fn norm2(&self, lag: usize) -> f64 {
        let (now, then) = self.pair(lag);
        squared_distance(now, then)
    }

    /// `max_{L ∈ lags, L ≤ available()} ||C(n) - C(n - L)||² · w_L` over increasing `lags` with
    /// weights `w_L` (0 if none applies): the GLR maximisation, with the slot of `C(n)` read once.
    /// Each term is computed exactly as [`WindowSums::norm2`] times its weight.
    #[inline]
    pub(crate) fn max_weighted_norm2(&self, lags: &[usize], weights: &[f64]) -> f64 {
        match self.n_components {
            1 => self.max_weighted_fixed::<1>(lags, weights),
            2 => self.max_weighted_fixed::<2>(lags, weights),
            3 => self.max_weighted_fixed::<3>(lags, weights),
            4 => self.max_weighted_fixed::<4>(lags, weights),
            5 => self.max_weighted_fixed::<5>(lags, weights),
            6 => self.max_weighted_fixed::<6>(lags, weights),
            7 => self.max_weighted_fixed::<7>(lags, weights),
            8 => self.max_weighted_fixed::<8>(lags, weights),
            _ => {
                let available = self.available();
                let mut s = 0.0_f64;
                for (lag, w) in lags.iter().zip(weights) {
                    if *lag > available {
                        break;
                    }
                    s = s.max(self.norm2(*lag) * w);
                }
                s
            }
        }
    }

    /// [`WindowSums::max_weighted_norm2`] for `p = P` known at compile time (unrolled). Four
    /// running maxima over interleaved lags shorten the dependency chain; the maximum of
    /// non-negative numbers does not depend on how they are grouped.
    #[inline]
    fn max_weighted_fixed<const P: usize>(&self, lags: &[usize], weights: &[f64]) -> f64 {
        let ring_len = self.max_lag + 1;
        let n_valid = lags.partition_point(|lag| *lag <= self.available());
        let slot =
            |k: usize| -> Option<&[f64; P]> { self.ring.get(k * P..(k + 1) * P)?.try_into().ok() };
        let Some(now) = slot(self.head) else {
            return 0.0;
        };
        let term = |lag: usize, w: f64| -> f64 {
            let mut k = self.head + ring_len - lag;
            if k >= ring_len {
                k -= ring_len;
            }
            slot(k).map_or(0.0, |then| squared_distance(now, then) * w)
        };
        let (lags, weights) = (&lags[..n_valid], &weights[..n_valid.min(weights.len())]);
        let mut max = [0.0_f64; 4];
        let mut lag_chunks = lags.chunks_exact(4);
        let mut weight_chunks = weights.chunks_exact(4);
        for (l, w) in (&mut lag_chunks).zip(&mut weight_chunks) {
            for j in 0..4 {
                max[j] = max[j].max(term(l[j], w[j]));
            }
        }
        for (l, w) in lag_chunks.remainder().iter().zip(weight_chunks.remainder()) {
            max[0] = max[0].max(term(*l, *w));
        }
        max[0].max(max[1]).max(max[2].max(max[3]))
    }

    /// `C(n) - C(n - lag)` into `out`.
    pub(crate) fn sum_into(&self, lag: usize, out: &mut [f64]) {
        let (now, then) = self.pair(lag);
        for ((o, a), b) in out.iter_mut().zip(now).zip(then) {
            *o = a - b;
        }
    }

    /// The slots of `C(n)` and `C(n - lag)`.
    #[inline]
    fn pair(&self, lag: usize) -> (&[f64], &[f64]) {
        let p = self.n_components;
        let lag = lag.min(self.max_lag);
        let then = if self.head >= lag {
            self.head - lag
        } else {
            self.head + self.max_lag + 1 - lag
        };
        let slot = |k: usize| self.ring.get(k * p..(k + 1) * p).unwrap_or(&[]);
        (slot(self.head), slot(then))
    }
}

/// `Σ_i (a_i - b_i)²`: even and odd components summed apart, in order, then added (the one
/// summation order of every window norm).
#[inline]
fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0_f64; 2];
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        let d = x - y;
        acc[k % 2] += d * d;
    }
    acc[0] + acc[1]
}

/// Errors unless `1 ≤ window_len ≤ MAX_WINDOW_LEN`.
pub(crate) fn check_window_len(window_len: usize) -> Result<(), EvalError> {
    if (1..=MAX_WINDOW_LEN).contains(&window_len) {
        Ok(())
    } else {
        Err(EvalError::Parameter {
            name: "window_len",
            value: window_len as f64,
            valid: "1 to 2^20 samples",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_sums_are_the_sums_of_the_last_samples() {
        let mut sums = WindowSums::new(2, 3);
        let samples: Vec<[f64; 2]> = (0..10).map(|k| [k as f64, 1.0 - 2.0 * k as f64]).collect();
        for (n, e) in samples.iter().enumerate() {
            sums.push(e);
            assert_eq!(sums.available(), (n + 1).min(3));
            for lag in 1..=sums.available() {
                let mut out = [0.0; 2];
                sums.sum_into(lag, &mut out);
                let direct: Vec<f64> = (0..2)
                    .map(|i| samples[n + 1 - lag..=n].iter().map(|s| s[i]).sum())
                    .collect();
                assert_eq!(out.to_vec(), direct, "n = {n}, lag = {lag}");
                let norm2 = direct.iter().map(|v| v * v).sum::<f64>();
                assert_eq!(sums.norm2(lag), norm2);
            }
        }
    }
}
