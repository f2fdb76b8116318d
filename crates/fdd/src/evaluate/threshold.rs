//! The baseline detector (method.md §5, decision 7): the per-component band. `a(t) = 1` if some
//! component `i` has `|r_i(s) - μ_i| > τ_i` for the `n_p` consecutive samples
//! `s = t - n_p + 1 .. t` (default `n_p = 1`). The run counters start at the first sample of the
//! inspected window, so samples before it never contribute.
//!
//! As a [`Detect`] recursion its statistic is the band exceedance in units of the thresholds,
//! `s(t) = max_i min_{k < n_p} u_i(t - k)` with `u_i = |r_i - μ_i| / τ_i` (`s = 0` until `n_p`
//! samples were seen; `u_i = ∞` if `τ_i = 0 < |r_i - μ_i|`, `0` if both vanish), and its threshold
//! is `h = 1`. The alarm `s > 1` is exactly the band's alarm: for finite `x` and `τ > 0`,
//! `x > τ` implies `x ≥ succ(τ)`, and `succ(τ) / τ = 1 + 2^-52 / m` with `m ∈ [1, 2)` the
//! significand of `τ` rounds to `1 + 2^-52 > 1`, while `x ≤ τ` gives `x / τ ≤ 1` (IEEE division
//! is monotone). Scaling the band by `λ` is then the threshold `h = λ` on `s` (ROC curves).

use nalgebra::DMatrix;

use super::{AlarmSeries, Detect, EvalError, Thresholds, Window, check_shape};

/// Thresholds plus the persistence rule: everything needed to turn residuals into alarms.
#[derive(Debug, Clone, PartialEq)]
pub struct Detector {
    thresholds: Thresholds,
    persistence: usize,
}

/// State of the band recursion: the last `n_p` normalised deviations of every component.
#[derive(Debug, Clone, PartialEq)]
pub struct ThresholdState {
    /// Ring of `n_p` samples of `u_i`, `p` values each.
    recent: Vec<f64>,
    /// Next slot of the ring.
    head: usize,
    /// Samples seen (saturating at `n_p`).
    n_seen: usize,
}

impl Detector {
    /// `u_i = |r_i - μ_i| / τ_i` (see the module docs for `τ_i = 0`).
    #[inline]
    fn normalised(&self, component_idx: usize, value: f64) -> f64 {
        let mean = self
            .thresholds
            .mean()
            .get(component_idx)
            .copied()
            .unwrap_or(0.0);
        let tau = self
            .thresholds
            .tau()
            .get(component_idx)
            .copied()
            .unwrap_or(0.0);
        let x = (value - mean).abs();
        if tau > 0.0 {
            x / tau
        } else if x > 0.0 {
            f64::INFINITY
        } else {
            0.0
        }
    }
}

impl Detect for Detector {
    type State = ThresholdState;

    fn name(&self) -> &'static str {
        "threshold"
    }

    fn n_components(&self) -> usize {
        self.thresholds.n_components()
    }

    fn threshold(&self) -> Option<f64> {
        Some(1.0)
    }

    fn start(&self) -> ThresholdState {
        let len = if self.persistence > 1 {
            self.persistence * self.n_components()
        } else {
            0
        };
        ThresholdState {
            recent: vec![0.0; len],
            head: 0,
            n_seen: 0,
        }
    }

    fn update(&self, state: &mut ThresholdState, sample: &[f64]) -> f64 {
        if self.persistence == 1 {
            return sample
                .iter()
                .enumerate()
                .fold(0.0, |s, (i, v)| s.max(self.normalised(i, *v)));
        }
        let p = sample.len();
        let slot = state.head * p;
        if let Some(row) = state.recent.get_mut(slot..slot + p) {
            for (i, (u, v)) in row.iter_mut().zip(sample).enumerate() {
                *u = self.normalised(i, *v);
            }
        }
        state.head = (state.head + 1) % self.persistence;
        state.n_seen = (state.n_seen + 1).min(self.persistence);
        if state.n_seen < self.persistence {
            return 0.0;
        }
        (0..p).fold(0.0, |s, i| {
            let run_min = state
                .recent
                .iter()
                .skip(i)
                .step_by(p)
                .fold(f64::INFINITY, |m, u| m.min(*u));
            s.max(run_min)
        })
    }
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
        Ok(AlarmSeries::new(window.start_idx, alarms))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::{AlarmEvent, FalseAlarmTally};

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

    #[test]
    fn the_normalised_statistic_alarms_exactly_where_the_band_does() {
        use rand::{RngExt, SeedableRng};
        use rand_chacha::ChaCha8Rng;
        // Values on and next to the band edges, where `x > τ` and `x / τ > 1` could disagree.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for trial in 0..200 {
            let mean = vec![rng.random_range(-3.0..3.0), 0.0, 1.0];
            let mut tau = vec![
                rng.random_range(1e-3..10.0),
                rng.random_range(0.1..1.0),
                0.0,
            ];
            if trial % 3 == 0 {
                tau[1] = 2f64.powi(rng.random_range(-20..20));
            }
            let thresholds = Thresholds::fixed(mean.clone(), tau.clone()).unwrap();
            let n = 64;
            let r = DMatrix::from_fn(n, 3, |t, i| {
                let edge = mean[i] + if t % 2 == 0 { tau[i] } else { -tau[i] };
                match t % 5 {
                    0 => edge,
                    1 => f64::from_bits(edge.to_bits() + 1),
                    2 => f64::from_bits(edge.to_bits().saturating_sub(1)),
                    3 => mean[i],
                    _ => mean[i] + rng.random_range(-2.0..2.0) * tau[i].max(1e-3),
                }
            });
            for persistence in [1, 2, 3] {
                let d = Detector::new(thresholds.clone(), persistence).unwrap();
                let band = d.alarms(&r, Window::new(3, n - 3)).unwrap();
                let generic = Detect::alarms(&d, &r, Window::new(3, n - 3)).unwrap();
                assert_eq!(band, generic, "trial {trial}, n_p = {persistence}");
            }
        }
    }
}
