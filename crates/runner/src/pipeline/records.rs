//! The recipes of every record the protocol simulates: which programme, which excitation and noise
//! streams, which faults. The pipeline and `gtfdd simulate` both build their records here, so an
//! exported record is the one a table was computed from: [`SteadyId`] names a calibration, test
//! or false-alarm record (load, excitation realisation, noise stream and seed), and
//! [`explicit_fault`] places a `[[faults]]` entry in the test layout.

use anyhow::Context;
use turbine::{
    NoiseSigmas, Record, ResolvedFault, SignalMeans, Trajectory, TurbineError, Unphysical,
};

use crate::faults::{self, Size};
use crate::plant::PlantSetup;
use crate::results::Layout;
use crate::scenario::{FaultRun, LoadStaircase, SAMPLE_SECS, Scenario};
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

/// A steady test-load record of the protocol: the load, the excitation realisation and the noise
/// stream and seed index. Calibration, false-alarm and test records are all of this kind; the
/// constructors are the protocol's rules, used by the pipeline and by `gtfdd simulate`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SteadyId {
    /// Index into `records.test.loads_pct`.
    pub load_idx: usize,
    /// Excitation realisation of the trajectory.
    pub realisation: Realisation,
    /// Noise stream.
    pub noise: Stream,
    /// Seed index within the stream.
    pub seed_idx: usize,
}

impl SteadyId {
    /// Calibration seed `seed_idx` at load `load_idx`: trajectory `seed_idx mod R` of the
    /// load's `R = records.calibration.excitation_realisations`, noise `CalNoise [l, c]`.
    #[must_use]
    pub fn calibration(scn: &Scenario, load_idx: usize, seed_idx: usize) -> Self {
        let n_realisations = scn.calibration.excitation_realisations.max(1);
        Self {
            load_idx,
            realisation: Realisation::Calibration(seed_idx % n_realisations),
            noise: Stream::CalNoise,
            seed_idx,
        }
    }

    /// False-alarm seed `seed_idx` at load `load_idx`: the test trajectory, noise
    /// `FalseAlarmNoise [l, f]`.
    #[must_use]
    pub fn false_alarm(load_idx: usize, seed_idx: usize) -> Self {
        Self {
            load_idx,
            realisation: Realisation::Test,
            noise: Stream::FalseAlarmNoise,
            seed_idx,
        }
    }

    /// Test seed `seed_idx` at load `load_idx` (fault runs and Table 2): the test trajectory,
    /// noise `TestNoise [l, s]`.
    #[must_use]
    pub fn test(load_idx: usize, seed_idx: usize) -> Self {
        Self {
            load_idx,
            realisation: Realisation::Test,
            noise: Stream::TestNoise,
            seed_idx,
        }
    }

    /// The indices of the noise stream, `[load, seed]`.
    #[must_use]
    pub fn noise_indices(&self) -> [u64; 2] {
        [self.load_idx as u64, self.seed_idx as u64]
    }

    /// The noise seed under the scenario's master seed.
    #[must_use]
    pub fn noise_seed(&self, master: u64) -> u64 {
        derive(master, self.noise, &self.noise_indices())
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
    let record = turbine::simulate(
        &setup.plant,
        &programme,
        &process.disturbances(scn, setup),
        &[],
        &sigmas,
        derive(scn.seed, noise, &[]),
        &setup.settings,
    )?;
    setup.count_simulated(record.len());
    Ok(record)
}

/// The plant fault of an explicit `[[faults]]` run at `size` in the test layout: its onset at
/// `T0 + onset_secs` (returned as a sample index) and its end, if any, at `T0 + end_secs`.
pub fn explicit_fault(
    run: &FaultRun,
    size: Size,
    layout: &Layout,
    means: &SignalMeans,
) -> anyhow::Result<(usize, ResolvedFault)> {
    let onset_idx = explicit_onset_idx(run, layout);
    let t0_secs = layout.t0_idx as f64 * SAMPLE_SECS;
    let end_secs = run.end_secs.map(|end| t0_secs + end);
    let fault = faults::resolve(run, size, onset_idx as f64 * SAMPLE_SECS, end_secs, means)?;
    Ok((onset_idx, fault))
}

/// The onset sample of an explicit `[[faults]]` run in the test layout: `T0 + onset_secs`.
#[must_use]
pub fn explicit_onset_idx(run: &FaultRun, layout: &Layout) -> usize {
    layout.t0_idx + (run.onset_secs / SAMPLE_SECS).round() as usize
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
    setup.count_simulated(n_samples);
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
    setup.count_simulated(n_samples);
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
pub fn reference_means(scn: &Scenario, setup: &PlantSetup) -> anyhow::Result<SignalMeans> {
    let programme = setup.programme(
        &scn.identification_record,
        derive(scn.seed, Stream::IdentExcitation, &[]),
    )?;
    let record = turbine::simulate(
        &setup.plant,
        &programme,
        &setup.disturbances,
        &[],
        &turbine::NoiseSpec::none().resolve(&SignalMeans::base_load(&setup.plant))?,
        0,
        &setup.settings,
    )
    .context("simulating the identification record for the signal means")?;
    setup.count_simulated(record.len());
    let mut values = [0.0; turbine::N_SIGNALS];
    let columns = record.commanded_inputs.iter().chain(&record.true_outputs);
    for (value, column) in values.iter_mut().zip(columns) {
        *value = column.iter().sum::<f64>() / column.len().max(1) as f64;
    }
    Ok(SignalMeans { values })
}
