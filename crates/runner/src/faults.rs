//! Scenario faults to plant faults: kinds, targets and sizes (% of the signal mean over the
//! identification record, or SI units).

use anyhow::Context;
use turbine::{
    Actuator, Fault, FaultKind as PlantKind, FaultSize as PlantSize, FaultTarget, ResolvedFault,
    SignalMeans,
};

use crate::scenario::{FaultRun, FaultSizes, SignalFaultKind};
use crate::signal::Signal;

/// A fault size: % of the mean or SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Size {
    /// % of the signal mean.
    Pct(f64),
    /// SI units of the signal.
    Absolute(f64),
}

impl Default for Size {
    fn default() -> Self {
        Size::Pct(0.0)
    }
}

impl Size {
    /// For tables: the size in % of `mean`.
    #[must_use]
    pub fn pct_of(self, mean: f64) -> f64 {
        match self {
            Size::Pct(pct) => pct,
            Size::Absolute(abs) => 100.0 * abs / mean.abs(),
        }
    }
}

/// Every size an explicit fault runs at.
#[must_use]
pub fn sizes(run: &FaultRun) -> Vec<Size> {
    match &run.size {
        FaultSizes::Pct(list) => list.iter().map(|&pct| Size::Pct(pct)).collect(),
        FaultSizes::Absolute(abs) => vec![Size::Absolute(*abs)],
    }
}

/// The plant fault of `run` at `size` with its onset and end at plant times `onset_secs`,
/// `end_secs`, resolved against `means`.
pub fn resolve(
    run: &FaultRun,
    size: Size,
    onset_secs: f64,
    end_secs: Option<f64>,
    means: &SignalMeans,
) -> anyhow::Result<ResolvedFault> {
    plant_fault(run.kind, run.signal, onset_secs, end_secs, size)
        .resolve(means)
        .with_context(|| format!("fault `{}`", run.name))
}

/// A plant fault from its parts (an actuator kind needs an input signal, a sensor kind an output).
#[must_use]
pub fn plant_fault(
    kind: SignalFaultKind,
    signal: Signal,
    onset_secs: f64,
    end_secs: Option<f64>,
    size: Size,
) -> Fault {
    let target = match (kind.is_actuator(), signal) {
        (true, Signal::Alpha) => FaultTarget::Actuator(Actuator::Igv),
        (true, _) => FaultTarget::Actuator(Actuator::Fuel),
        (false, sig) => FaultTarget::Sensor(sig),
    };
    let kind = match kind {
        SignalFaultKind::SensorBias | SignalFaultKind::ActuatorBias => PlantKind::Bias,
        SignalFaultKind::SensorDrift => PlantKind::Drift,
        SignalFaultKind::SensorGain => PlantKind::Gain,
        SignalFaultKind::SensorStuck | SignalFaultKind::ActuatorStuck => PlantKind::StuckAt,
    };
    let size = match size {
        Size::Pct(pct) => PlantSize::PercentOfMean(pct),
        Size::Absolute(abs) => PlantSize::Absolute(abs),
    };
    Fault {
        target,
        kind,
        onset_secs,
        end_secs,
        size,
    }
}
