//! Fault catalogue (turbine-model.md §2.8): on any measured signal (the six output sensors and
//! the two input measurements) a bias (abrupt step), drift (ramp), gain change or stuck-at; on the
//! IGV and fuel actuators the same kinds acting on the actuator target, so that the plant sees the
//! faulty actuator while the logged input stays the command. Each fault has an onset, an optional
//! end and a size, absolute or in % of the signal's mean (resolved against [`SignalMeans`]).
//!
//! Size semantics, with `s` the absolute size (of either sign): bias adds `s`; drift adds
//! `s (t - onset)` (so `s` is a rate per second); gain multiplies by `1 + s / mean` (the change
//! equals `s` at the mean); stuck-at holds the value at the onset sample plus `s` (`s = 0`: frozen);
//! an intermittent fault is a bias `s` that is on in bursts, for the fraction `duty` of every
//! `period` after the onset. A stuck sensor reads without noise; a stuck actuator holds its
//! position at the onset (plus `s`).

use crate::actuators::{ActuatorTargets, Actuators};
use crate::error::{Result, TurbineError};
use crate::signal::{N_SIGNALS, Signal, SignalMeans};

/// An actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Actuator {
    /// IGV positioner (u1).
    Igv,
    /// Fuel valve (u2).
    Fuel,
}

impl Actuator {
    /// The signal this actuator realises (its command's mean resolves % sizes).
    #[must_use]
    pub fn signal(self) -> Signal {
        match self {
            Actuator::Igv => Signal::Alpha,
            Actuator::Fuel => Signal::MFuel,
        }
    }
}

/// What a fault acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FaultTarget {
    /// The measurement of a signal (one of the 6 output sensors or the 2 input measurements).
    Sensor(Signal),
    /// An actuator (the plant sees the fault, the logged command does not).
    Actuator(Actuator),
}

impl FaultTarget {
    /// The signal whose mean resolves % sizes.
    #[must_use]
    pub fn signal(self) -> Signal {
        match self {
            FaultTarget::Sensor(s) => s,
            FaultTarget::Actuator(a) => a.signal(),
        }
    }
}

/// Fault kinds (see the module docs for the size semantics).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultKind {
    /// Abrupt step of size `s`.
    Bias,
    /// Ramp of rate `s` per second from the onset.
    Drift,
    /// Gain change: factor `1 + s / mean`.
    Gain,
    /// Stuck at the onset value plus `s`.
    StuckAt,
    /// A step of size `s` in bursts: on during `[onset + j P, onset + (j + duty) P)` for
    /// `j = 0, 1, ...` (and before the end, if any), off in between, `P = period_secs`.
    /// `duty = 1` is a [`FaultKind::Bias`].
    Intermittent {
        /// Burst period `P` (s), > 0.
        period_secs: f64,
        /// Fraction of each period the bias is on, in `(0, 1]`.
        duty: f64,
    },
}

/// Tolerance on the burst phase (fraction of a period), so that sample times computed as
/// `k Ts` on a burst boundary fall on the side the boundary belongs to.
const PHASE_TOLERANCE: f64 = 1e-9;

/// Fault size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FaultSize {
    /// In the signal's SI unit (per second for a drift).
    Absolute(f64),
    /// In percent of the signal's reference mean (per second for a drift).
    PercentOfMean(f64),
}

/// A fault as specified (sizes possibly in %).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fault {
    /// Where it acts.
    pub target: FaultTarget,
    /// What it does.
    pub kind: FaultKind,
    /// Onset time (s): active at samples with `t_k >= onset`.
    pub onset_secs: f64,
    /// End time (s), if any: inactive again at samples with `t_k >= end`.
    pub end_secs: Option<f64>,
    /// Size.
    pub size: FaultSize,
}

/// A fault with its size in absolute units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResolvedFault {
    /// The specification.
    pub fault: Fault,
    /// Absolute size (signal unit, per second for a drift).
    pub size_abs: f64,
    /// Reference mean of the signal used for % sizes and for the gain factor.
    pub reference_mean: f64,
}

impl Fault {
    /// Resolves the size against the reference `means` (e.g. of the fault-free run).
    ///
    /// # Errors
    /// [`TurbineError::InvalidConfig`] for non-finite times or sizes, an end before the onset, or
    /// a zero/non-finite reference mean where one is needed.
    pub fn resolve(&self, means: &SignalMeans) -> Result<ResolvedFault> {
        let bad = |name, value, reason| {
            Err(TurbineError::InvalidConfig {
                name,
                value,
                reason,
            })
        };
        if !self.onset_secs.is_finite() {
            return bad("fault_onset_secs", self.onset_secs, "must be finite");
        }
        if let Some(end) = self.end_secs
            && !(end.is_finite() && end > self.onset_secs)
        {
            return bad("fault_end_secs", end, "must be finite and after the onset");
        }
        let mean = means.get(self.target.signal());
        let needs_mean =
            matches!(self.size, FaultSize::PercentOfMean(_)) || self.kind == FaultKind::Gain;
        if needs_mean && !(mean.is_finite() && mean.abs() > 0.0) {
            return bad("fault_reference_mean", mean, "must be finite and non-zero");
        }
        let size_abs = match self.size {
            FaultSize::Absolute(s) => s,
            FaultSize::PercentOfMean(p) => p / 100.0 * mean.abs(),
        };
        if !size_abs.is_finite() {
            return bad("fault_size", size_abs, "must be finite");
        }
        if let FaultKind::Intermittent { period_secs, duty } = self.kind {
            if !(period_secs.is_finite() && period_secs > 0.0) {
                return bad("fault_period_secs", period_secs, "must be finite and > 0");
            }
            if !(duty > 0.0 && duty <= 1.0) {
                return bad("fault_duty", duty, "must lie in (0, 1]");
            }
        }
        Ok(ResolvedFault {
            fault: *self,
            size_abs,
            reference_mean: mean,
        })
    }
}

impl ResolvedFault {
    /// Whether the fault is active at time `t_secs`: from the onset to the end, and for an
    /// intermittent fault only inside its bursts.
    #[must_use]
    pub fn is_active(&self, t_secs: f64) -> bool {
        let started = t_secs >= self.fault.onset_secs;
        let ended = self.fault.end_secs.is_some_and(|end| t_secs >= end);
        match self.fault.kind {
            _ if !started || ended => false,
            FaultKind::Intermittent { period_secs, duty } => {
                let cycles = (t_secs - self.fault.onset_secs) / period_secs;
                let phase = cycles - (cycles + PHASE_TOLERANCE).floor();
                phase < duty - PHASE_TOLERANCE
            }
            FaultKind::Bias | FaultKind::Drift | FaultKind::Gain | FaultKind::StuckAt => true,
        }
    }

    /// The faulty value of a healthy `value` at `t_secs`; `onset_value` is the healthy value at the
    /// onset sample (used by stuck-at).
    #[must_use]
    pub fn apply(&self, t_secs: f64, value: f64, onset_value: f64) -> f64 {
        match self.fault.kind {
            FaultKind::Bias | FaultKind::Intermittent { .. } => value + self.size_abs,
            FaultKind::Drift => value + self.size_abs * (t_secs - self.fault.onset_secs),
            FaultKind::Gain => value * (1.0 + self.size_abs / self.reference_mean),
            FaultKind::StuckAt => onset_value + self.size_abs,
        }
    }
}

/// Resolves every fault of `faults` against `means`.
///
/// # Errors
/// As [`Fault::resolve`].
pub fn resolve_faults(faults: &[Fault], means: &SignalMeans) -> Result<Vec<ResolvedFault>> {
    faults.iter().map(|f| f.resolve(means)).collect()
}

/// Per-run state of the sensor faults: applies them to the eight measured signals at each sample.
#[derive(Debug, Clone)]
pub(crate) struct SensorFaults {
    faults: Vec<(ResolvedFault, usize, Option<f64>)>,
}

impl SensorFaults {
    /// The sensor faults of `faults` (actuator faults are skipped).
    pub(crate) fn new(faults: &[ResolvedFault]) -> Self {
        Self {
            faults: faults
                .iter()
                .filter_map(|f| match f.fault.target {
                    FaultTarget::Sensor(s) => Some((*f, s.index(), None)),
                    FaultTarget::Actuator(_) => None,
                })
                .collect(),
        }
    }

    /// Applies the active faults to the healthy `values` (signal order) and adds `noise` to every
    /// signal that is not stuck. Only the signals in `range` are touched.
    pub(crate) fn measure(
        &mut self,
        t_secs: f64,
        values: &mut [f64; N_SIGNALS],
        noise: &[f64; N_SIGNALS],
        range: std::ops::Range<usize>,
    ) {
        let mut stuck = [false; N_SIGNALS];
        let healthy = *values;
        for (fault, signal_idx, onset_value) in &mut self.faults {
            let i = *signal_idx;
            if !range.contains(&i) || !fault.is_active(t_secs) {
                continue;
            }
            let captured = *onset_value.get_or_insert(healthy[i]);
            values[i] = fault.apply(t_secs, values[i], captured);
            stuck[i] |= fault.fault.kind == FaultKind::StuckAt;
        }
        for i in range {
            if !stuck[i] {
                values[i] += noise[i];
            }
        }
    }
}

/// Per-run state of the actuator faults: turns commands into actuator targets.
#[derive(Debug, Clone)]
pub(crate) struct ActuatorFaults {
    faults: Vec<(ResolvedFault, Actuator, Option<f64>)>,
}

impl ActuatorFaults {
    /// The actuator faults of `faults` (sensor faults are skipped).
    pub(crate) fn new(faults: &[ResolvedFault]) -> Self {
        Self {
            faults: faults
                .iter()
                .filter_map(|f| match f.fault.target {
                    FaultTarget::Actuator(a) => Some((*f, a, None)),
                    FaultTarget::Sensor(_) => None,
                })
                .collect(),
        }
    }

    /// The actuator faults in this run.
    pub(crate) fn resolved(&self) -> Vec<ResolvedFault> {
        self.faults.iter().map(|(f, _, _)| *f).collect()
    }

    /// Targets for the commands `[a_cmd, M_f,cmd]` at `t_secs`, given the actual actuator
    /// positions `[a, z_v]` (stuck-at holds the position at the onset); clamped to the physical
    /// range (IGV mechanical stops, fuel >= 0).
    pub(crate) fn targets(
        &mut self,
        t_secs: f64,
        command: [f64; 2],
        positions: [f64; 2],
        actuators: &Actuators,
    ) -> ActuatorTargets {
        let mut target = command;
        for (fault, actuator, onset_value) in &mut self.faults {
            if !fault.is_active(t_secs) {
                continue;
            }
            let i = match actuator {
                Actuator::Igv => 0,
                Actuator::Fuel => 1,
            };
            let captured = *onset_value.get_or_insert(positions[i]);
            target[i] = fault.apply(t_secs, target[i], captured);
        }
        ActuatorTargets {
            igv_deg: actuators.clamp_igv(target[0]),
            fuel_kg_s: target[1].max(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn means() -> SignalMeans {
        SignalMeans {
            values: [80.0, 2.5, 1.0e5, 1.2e6, 1.03e5, 600.0, 800.0, 40.0e6],
        }
    }

    #[test]
    fn sizes_resolve_and_kinds_apply() {
        let fault = Fault {
            target: FaultTarget::Sensor(Signal::POt),
            kind: FaultKind::Bias,
            onset_secs: 10.0,
            end_secs: Some(20.0),
            size: FaultSize::PercentOfMean(1.0),
        };
        let r = fault.resolve(&means()).unwrap();
        assert!((r.size_abs - 1030.0).abs() < 1e-9);
        assert!(!r.is_active(9.99) && r.is_active(10.0) && r.is_active(19.9) && !r.is_active(20.0));
        assert!((r.apply(12.0, 1.0e5, 0.0) - 101_030.0).abs() < 1e-9);
        let drift = Fault {
            kind: FaultKind::Drift,
            ..fault
        }
        .resolve(&means())
        .unwrap();
        assert!((drift.apply(12.0, 1.0e5, 0.0) - (1.0e5 + 2060.0)).abs() < 1e-9);
        let gain = Fault {
            kind: FaultKind::Gain,
            ..fault
        }
        .resolve(&means())
        .unwrap();
        assert!((gain.apply(12.0, 1.03e5, 0.0) - 1.03e5 * 1.01).abs() < 1e-6);
        let stuck = Fault {
            kind: FaultKind::StuckAt,
            size: FaultSize::Absolute(0.0),
            ..fault
        }
        .resolve(&means())
        .unwrap();
        assert_eq!(stuck.apply(12.0, 5.0, 7.0), 7.0);
    }

    #[test]
    fn intermittent_fault_is_on_exactly_in_its_bursts() {
        let fault = Fault {
            target: FaultTarget::Sensor(Signal::TOt),
            kind: FaultKind::Intermittent {
                period_secs: 2.0,
                duty: 0.25,
            },
            onset_secs: 20.0,
            end_secs: Some(30.0),
            size: FaultSize::Absolute(-3.0),
        };
        let r = fault.resolve(&means()).unwrap();
        // Sample times k Ts as the simulator computes them: bursts of 5 samples every 20.
        for k in 0..400_u32 {
            let t = f64::from(k) * 0.1;
            let in_burst = (200..300).contains(&k) && (k - 200) % 20 < 5;
            assert_eq!(r.is_active(t), in_burst, "k {k}");
        }
        assert_eq!(r.apply(21.0, 800.0, 0.0), 797.0);
        let bad = |kind| Fault { kind, ..fault }.resolve(&means()).is_err();
        assert!(bad(FaultKind::Intermittent {
            period_secs: 0.0,
            duty: 0.5
        }));
        assert!(bad(FaultKind::Intermittent {
            period_secs: 1.0,
            duty: 0.0
        }));
        assert!(bad(FaultKind::Intermittent {
            period_secs: 1.0,
            duty: f64::NAN
        }));
        // Duty 1 is a plain bias.
        let with_kind = |kind| Fault { kind, ..fault }.resolve(&means()).unwrap();
        let full = with_kind(FaultKind::Intermittent {
            period_secs: 0.7,
            duty: 1.0,
        });
        let plain = with_kind(FaultKind::Bias);
        for k in 0..400_u32 {
            let t = f64::from(k) * 0.1;
            assert_eq!(full.is_active(t), plain.is_active(t), "k {k}");
        }
    }

    #[test]
    fn negative_bias_and_drift_sizes_are_accepted() {
        for size in [FaultSize::Absolute(-0.1), FaultSize::PercentOfMean(-2.0)] {
            let bias = Fault {
                target: FaultTarget::Actuator(Actuator::Fuel),
                kind: FaultKind::Bias,
                onset_secs: 1.0,
                end_secs: None,
                size,
            }
            .resolve(&means())
            .unwrap();
            assert!(bias.size_abs < 0.0);
            assert_eq!(bias.apply(2.0, 10.0, 0.0), 10.0 + bias.size_abs);
            let drift = Fault {
                kind: FaultKind::Drift,
                ..bias.fault
            }
            .resolve(&means())
            .unwrap();
            assert_eq!(drift.size_abs, bias.size_abs);
            assert_eq!(drift.apply(3.0, 10.0, 0.0), 10.0 + 2.0 * bias.size_abs);
        }
    }

    #[test]
    fn invalid_faults_are_rejected() {
        let fault = Fault {
            target: FaultTarget::Actuator(Actuator::Igv),
            kind: FaultKind::Bias,
            onset_secs: 10.0,
            end_secs: Some(5.0),
            size: FaultSize::Absolute(1.0),
        };
        assert!(fault.resolve(&means()).is_err());
        let fault = Fault {
            end_secs: None,
            size: FaultSize::Absolute(f64::NAN),
            ..fault
        };
        assert!(fault.resolve(&means()).is_err());
    }
}
