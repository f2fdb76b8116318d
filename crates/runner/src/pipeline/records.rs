//! The recipes of every record the protocol simulates: which programme, which excitation and noise
//! streams, which faults. The pipeline and `gtfdd simulate` both build their records here, so an
//! exported record is the one a table was computed from.

use anyhow::Context;
use turbine::{NoiseSigmas, Record, ResolvedFault, Trajectory, TurbineError, Unphysical};

use crate::plant::PlantSetup;
use crate::scenario::{LoadStaircase, SAMPLE_SECS, Scenario};
use crate::seeds::{Stream, derive};

/// A plant simulation that may leave the plant's physical domain (surge, flame-out, ...): the
/// protocol records such a run as failed rather than stopping.
#[derive(Debug, Clone)]
pub enum PlantRun<T> {
    /// The plant stayed in its domain.
    Simulated(T),
    /// The plant left its domain.
    Unphysical {
        /// Simulation time of the failure, s.
        t_secs: f64,
        /// What failed.
        what: Unphysical,
    },
}

impl<T> PlantRun<T> {
    /// Sorts a simulation result: an unphysical run is an outcome, any other error an error.
    pub fn from_result(result: Result<T, TurbineError>) -> Result<Self, TurbineError> {
        match result {
            Ok(value) => Ok(PlantRun::Simulated(value)),
            Err(TurbineError::Unphysical { t_secs, what }) => {
                Ok(PlantRun::Unphysical { t_secs, what })
            }
            Err(err) => Err(err),
        }
    }

    /// The simulated value, if the plant stayed in its domain.
    pub fn simulated(self) -> Option<T> {
        match self {
            PlantRun::Simulated(value) => Some(value),
            PlantRun::Unphysical { .. } => None,
        }
    }

    /// The simulated value, by reference.
    pub fn as_simulated(&self) -> Option<&T> {
        match self {
            PlantRun::Simulated(value) => Some(value),
            PlantRun::Unphysical { .. } => None,
        }
    }
}

/// A short name of a physical failure for tables and notes (`surge`, `flame-out`, ...).
#[must_use]
pub fn failure_name(what: &Unphysical) -> String {
    match what {
        Unphysical::Surge { .. } => "surge".to_owned(),
        Unphysical::FlameOut { .. } => "flame-out".to_owned(),
        other => other.to_string(),
    }
}

/// The excitation realisation of a steady test-load record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Realisation {
    /// The test trajectory of a load (shared by the test, false-alarm and fault runs).
    Test,
    /// Calibration trajectory `q` of a load (calibration seed `k` runs on `k mod R`).
    Calibration(usize),
}

impl Realisation {
    /// The excitation stream and its indices at test load `load_idx`.
    fn stream(self, load_idx: usize) -> (Stream, Vec<u64>) {
        match self {
            Realisation::Test => (Stream::TestExcitation, vec![load_idx as u64]),
            Realisation::Calibration(q) => (Stream::CalExcitation, vec![load_idx as u64, q as u64]),
        }
    }
}

/// The scales of a cell: measurement noise and process disturbances.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scales {
    /// Measurement-noise scale relative to `[noise]`.
    pub noise: f64,
    /// Process-disturbance scale (0: off).
    pub process: f64,
}

/// The process disturbances of one record: the cell's scale, drawn from `stream` at `indices`
/// (the indices of the record's noise seed, so that a seed's plant and its noise go together).
#[derive(Debug, Clone, Copy)]
pub struct ProcessDraw<'a> {
    /// Process-disturbance scale.
    pub scale: f64,
    /// The stream.
    pub stream: Stream,
    /// Its indices.
    pub indices: &'a [u64],
}

impl ProcessDraw<'_> {
    /// No process disturbances.
    pub const OFF: ProcessDraw<'static> = ProcessDraw {
        scale: 0.0,
        stream: Stream::TestProcess,
        indices: &[],
    };

    fn disturbances(&self, scn: &Scenario, setup: &PlantSetup) -> turbine::Disturbances {
        setup.disturbances_with(self.scale, derive(scn.seed, self.stream, self.indices))
    }
}

/// The identification record at the cell's scales (step 1).
pub fn identification(
    scn: &Scenario,
    setup: &PlantSetup,
    scales: Scales,
) -> anyhow::Result<Record> {
    programme_record(
        scn,
        setup,
        scales,
        &scn.identification_record,
        (Stream::IdentExcitation, Stream::IdentNoise),
    )
    .context("simulating the identification record")
}

/// The validation record at the cell's scales (Table 1).
pub fn validation(scn: &Scenario, setup: &PlantSetup, scales: Scales) -> anyhow::Result<Record> {
    programme_record(
        scn,
        setup,
        scales,
        &scn.validation_record,
        (Stream::ValExcitation, Stream::ValNoise),
    )
    .context("simulating the validation record")
}

fn programme_record(
    scn: &Scenario,
    setup: &PlantSetup,
    scales: Scales,
    programme: &LoadStaircase,
    (excitation, noise): (Stream, Stream),
) -> anyhow::Result<Record> {
    let sigmas = setup.noise(&scn.noise, scales.noise)?;
    let programme = setup.programme(programme, derive(scn.seed, excitation, &[]))?;
    let process = ProcessDraw {
        scale: scales.process,
        stream: noise.process_of(),
        indices: &[],
    };
    Ok(turbine::simulate(
        &setup.plant,
        &programme,
        &process.disturbances(scn, setup),
        &[],
        &sigmas,
        derive(scn.seed, noise, &[]),
        &setup.settings,
    )?)
}

/// The noise-free trajectory of a steady record of `n_samples` samples at test load `load_idx`,
/// with actuator faults.
pub fn steady_trajectory(
    scn: &Scenario,
    setup: &PlantSetup,
    n_samples: usize,
    load_idx: usize,
    (realisation, process): (Realisation, ProcessDraw<'_>),
    actuator_faults: &[ResolvedFault],
) -> anyhow::Result<PlantRun<Trajectory>> {
    let load = test_load(scn, load_idx)?;
    let (stream, indices) = realisation.stream(load_idx);
    let programme = setup.steady_programme(
        load,
        n_samples as f64 * SAMPLE_SECS,
        derive(scn.seed, stream, &indices),
    )?;
    let result = turbine::simulate_trajectory(
        &setup.plant,
        &programme,
        &process.disturbances(scn, setup),
        actuator_faults,
        &setup.settings,
    );
    PlantRun::from_result(result)
        .with_context(|| format!("simulating a test trajectory at {load} % load"))
}

/// A measured steady record (sensor and actuator faults, noise seed `noise_seed`), simulated
/// whole: the explicit path, and the only path in closed loop.
#[allow(clippy::too_many_arguments)]
pub fn steady_record(
    scn: &Scenario,
    setup: &PlantSetup,
    sigmas: &NoiseSigmas,
    n_samples: usize,
    load_idx: usize,
    (realisation, process): (Realisation, ProcessDraw<'_>),
    faults: &[ResolvedFault],
    noise_seed: u64,
) -> anyhow::Result<PlantRun<Record>> {
    let load = test_load(scn, load_idx)?;
    let (stream, indices) = realisation.stream(load_idx);
    let programme = setup.steady_programme(
        load,
        n_samples as f64 * SAMPLE_SECS,
        derive(scn.seed, stream, &indices),
    )?;
    let result = turbine::simulate(
        &setup.plant,
        &programme,
        &process.disturbances(scn, setup),
        faults,
        sigmas,
        noise_seed,
        &setup.settings,
    );
    PlantRun::from_result(result)
        .with_context(|| format!("simulating a test record at {load} % load"))
}

fn test_load(scn: &Scenario, load_idx: usize) -> anyhow::Result<f64> {
    scn.test
        .loads_pct
        .get(load_idx)
        .copied()
        .with_context(|| format!("test load {load_idx} does not exist"))
}

/// The means that "% of the signal mean" refers to: the fault-free, noise-free identification
/// record (commanded inputs and true outputs).
pub fn reference_means(scn: &Scenario, setup: &PlantSetup) -> anyhow::Result<turbine::SignalMeans> {
    let programme = setup.programme(
        &scn.identification_record,
        derive(scn.seed, Stream::IdentExcitation, &[]),
    )?;
    let record = turbine::simulate(
        &setup.plant,
        &programme,
        &setup.disturbances,
        &[],
        &turbine::NoiseSpec::none().resolve(&turbine::SignalMeans::base_load(&setup.plant))?,
        0,
        &setup.settings,
    )
    .context("simulating the identification record for the signal means")?;
    let mut values = [0.0; turbine::N_SIGNALS];
    let columns = record.commanded_inputs.iter().chain(&record.true_outputs);
    for (value, column) in values.iter_mut().zip(columns) {
        *value = column.iter().sum::<f64>() / column.len().max(1) as f64;
    }
    Ok(turbine::SignalMeans { values })
}
