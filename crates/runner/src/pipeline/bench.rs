//! The test bench of one cell: a source of residuals for every run of the protocol (calibration,
//! false alarms, Table 2, explicit faults), by the fast path in open loop and by simulation per
//! seed in closed loop.
//!
//! Open loop, the measurement noise lies outside the plant: a residual is `r(clean) + r(noise)`
//! (+ `size · unit response` for a sensor bias), exact because the residual generators are linear
//! (see `residuals.rs`). Without process disturbances one noise-free plant trajectory per operating
//! point (and per actuator-fault size) serves every noise seed; with them each seed has its own
//! plant realisation (its own trajectory, per fault size too), and only the measurement noise is
//! superposed. Closed loop, the noise is inside the loop and every seed is a separate simulation of
//! the measured record (the explicit path).

use std::sync::Arc;

use anyhow::Context as _;
use nalgebra::DMatrix;
use rayon::prelude::*;
use turbine::{NoiseSigmas, Operation, ResolvedFault, Trajectory};

use super::Context;
use super::memo::Memo;
use super::model::Identified;
use super::records::{self, PlantRun, ProcessDraw, Realisation};
use super::residuals::NoiseMatrices;
use crate::design::{Design, PerDesign};
use crate::faults::{Size, plant_fault};
use crate::results::Layout;
use crate::scenario::{SAMPLE_SECS, SignalFaultKind};
use crate::seeds::{Stream, derive};
use crate::signal::{self, Signal};

/// The fault-free plant trajectories of the test and calibration records (open loop).
#[derive(Debug, Clone)]
struct Trajectories {
    /// Per test load.
    test: Vec<Trajectory>,
    /// Per test load and excitation realisation.
    calibration: Vec<Vec<Trajectory>>,
}

/// Memoised noise-free trajectories of actuator faults by (signal, load, size bits, seed of the
/// process realisation or `usize::MAX` without process disturbances).
type ActuatorCache = Memo<(usize, usize, u64, usize), PlantRun<Trajectory>>;

/// A source of residuals for the protocol's runs.
pub struct Bench<'a> {
    ctx: &'a Context<'a>,
    ident: &'a Identified,
    sigmas: NoiseSigmas,
    layout: Layout,
    /// Process-disturbance scale of the cell (0: off).
    process_scale: f64,
    /// Fault-free trajectories (open loop only).
    trajectories: Option<Trajectories>,
    /// `r(clean test trajectory)` per design and load (open loop only).
    clean_test: PerDesign<Vec<DMatrix<f64>>>,
    /// Noise-free faulty trajectories of actuator faults.
    actuator_cache: ActuatorCache,
}

impl<'a> Bench<'a> {
    /// Simulates the fault-free trajectories (open loop) of the test and calibration records.
    pub fn new(
        ctx: &'a Context<'a>,
        ident: &'a Identified,
        sigmas: NoiseSigmas,
        layout: Layout,
        process_scale: f64,
    ) -> anyhow::Result<Self> {
        let mut bench = Self {
            ctx,
            ident,
            sigmas,
            layout,
            process_scale,
            trajectories: None,
            clean_test: PerDesign::default(),
            actuator_cache: Memo::default(),
        };
        if matches!(ctx.setup.operation, Operation::OpenLoop) && process_scale == 0.0 {
            let trajectories = bench.fault_free_trajectories()?;
            bench.clean_test = PerDesign::try_from_fn(|d| {
                trajectories
                    .test
                    .iter()
                    .map(|tr| ident.design(d).run_clean(tr))
                    .collect::<anyhow::Result<Vec<_>>>()
            })?;
            bench.trajectories = Some(trajectories);
        }
        Ok(bench)
    }

    fn fault_free_trajectories(&self) -> anyhow::Result<Trajectories> {
        let scn = self.ctx.scn;
        let n_loads = scn.test.loads_pct.len();
        let n_realisations = scn.calibration.excitation_realisations;
        let jobs: Vec<(usize, Realisation)> = (0..n_loads)
            .flat_map(|l| {
                std::iter::once((l, Realisation::Test))
                    .chain((0..n_realisations).map(move |q| (l, Realisation::Calibration(q))))
            })
            .collect();
        let simulated: Vec<Trajectory> = jobs
            .par_iter()
            .map(|&(l, realisation)| {
                match self.trajectory(l, realisation, ProcessDraw::OFF, &[])? {
                    PlantRun::Simulated(trajectory) => Ok(trajectory),
                    PlantRun::Unphysical { t_secs, what } => anyhow::bail!(
                        "the fault-free plant left its physical domain at {} % load ({what} at {t_secs} s)",
                        scn.test.loads_pct[l]
                    ),
                }
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let mut test = Vec::with_capacity(n_loads);
        let mut calibration = vec![Vec::with_capacity(n_realisations); n_loads];
        for (&(l, realisation), trajectory) in jobs.iter().zip(simulated) {
            match realisation {
                Realisation::Test => test.push(trajectory),
                Realisation::Calibration(_) => calibration[l].push(trajectory),
            }
        }
        Ok(Trajectories { test, calibration })
    }

    /// The shared context (scenario, plant, means).
    #[must_use]
    pub fn context(&self) -> &Context<'a> {
        self.ctx
    }

    /// The measurement-noise standard deviations of the cell.
    #[must_use]
    pub fn sigmas(&self) -> &NoiseSigmas {
        &self.sigmas
    }

    /// The record layout.
    #[must_use]
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// The model and designs.
    #[must_use]
    pub fn ident(&self) -> &Identified {
        self.ident
    }

    /// The mean of `sig` that "% of the mean" refers to, SI units.
    #[must_use]
    pub fn mean(&self, sig: Signal) -> f64 {
        self.ctx.means.get(sig)
    }

    /// The plant's parameters (actuator stops, ...).
    #[must_use]
    pub fn plant_spec(&self) -> &turbine::PlantSpec {
        self.ctx.setup.plant.spec()
    }

    /// The means that "% of the mean" refers to.
    #[must_use]
    pub fn means(&self) -> &turbine::SignalMeans {
        &self.ctx.means
    }

    /// Whether the measurement noise lies outside the plant (open loop), so that residuals
    /// superpose a trajectory's and the noise's.
    #[must_use]
    pub fn is_open_loop(&self) -> bool {
        matches!(self.ctx.setup.operation, Operation::OpenLoop)
    }

    /// The process realisation of the seed of noise stream `noise` at `indices`.
    fn process<'i>(&self, noise: Stream, indices: &'i [u64]) -> ProcessDraw<'i> {
        ProcessDraw {
            scale: self.process_scale,
            stream: noise.process_of(),
            indices,
        }
    }

    /// `r(clean test trajectory)` of `design` at `load_idx` (open loop only).
    #[must_use]
    pub fn clean_test(&self, design: Design, load_idx: usize) -> Option<&DMatrix<f64>> {
        self.clean_test[design].get(load_idx)
    }

    /// Mean IGV actuator position of each fault-free test trajectory (empty in closed loop).
    #[must_use]
    pub fn igv_positions_deg(&self) -> Vec<f64> {
        self.trajectories.as_ref().map_or_else(Vec::new, |tr| {
            tr.test
                .iter()
                .map(|t| {
                    let igv = &t.actuator_positions[0];
                    igv.iter().sum::<f64>() / igv.len().max(1) as f64
                })
                .collect()
        })
    }

    /// A noise-free open-loop trajectory at test load `load_idx` with actuator faults.
    fn trajectory(
        &self,
        load_idx: usize,
        realisation: Realisation,
        process: ProcessDraw<'_>,
        actuator_faults: &[ResolvedFault],
    ) -> anyhow::Result<PlantRun<Trajectory>> {
        records::steady_trajectory(
            self.ctx.scn,
            &self.ctx.setup,
            self.layout.n_samples,
            load_idx,
            (realisation, process),
            actuator_faults,
        )
    }

    /// Residuals of every design for a fault-free run on the realisation `realisation` of load
    /// `load_idx`, noise stream `noise` at `indices`.
    pub fn fault_free(
        &self,
        load_idx: usize,
        realisation: Realisation,
        noise: Stream,
        indices: &[u64],
    ) -> anyhow::Result<PerDesign<DMatrix<f64>>> {
        let seed = derive(self.ctx.scn.seed, noise, indices);
        if let Some(trajectories) = &self.trajectories {
            let noise = self.noise_residuals(noise, indices)?;
            return PerDesign::try_from_fn(|d| {
                let clean = match realisation {
                    Realisation::Calibration(q) => self
                        .ident
                        .design(d)
                        .run_clean(&trajectories.calibration[load_idx][q])?,
                    Realisation::Test => self.clean_test[d][load_idx].clone(),
                };
                Ok(clean + &noise[d])
            });
        }
        let process = self.process(noise, indices);
        let unphysical = |t_secs: f64, what: turbine::Unphysical| {
            anyhow::anyhow!(
                "the fault-free plant left its physical domain at {} % load ({what} at {t_secs} s)",
                self.ctx.scn.test.loads_pct[load_idx]
            )
        };
        if self.is_open_loop() {
            // Process disturbances: this seed's own plant realisation, its noise superposed.
            let trajectory = match self.trajectory(load_idx, realisation, process, &[])? {
                PlantRun::Simulated(trajectory) => trajectory,
                PlantRun::Unphysical { t_secs, what } => return Err(unphysical(t_secs, what)),
            };
            let noise = self.noise_residuals(noise, indices)?;
            return PerDesign::try_from_fn(|d| {
                Ok(self.ident.design(d).run_clean(&trajectory)? + &noise[d])
            });
        }
        match self.closed_loop_record(load_idx, (realisation, process), &[], seed)? {
            PlantRun::Simulated(record) => {
                PerDesign::try_from_fn(|d| self.ident.design(d).run_record(&record))
            }
            PlantRun::Unphysical { t_secs, what } => Err(unphysical(t_secs, what)),
        }
    }

    /// Residuals of every design for the measurement noise of stream `noise` at `indices`.
    pub fn noise_residuals(
        &self,
        noise: Stream,
        indices: &[u64],
    ) -> anyhow::Result<PerDesign<DMatrix<f64>>> {
        let seed = derive(self.ctx.scn.seed, noise, indices);
        let noise = NoiseMatrices::draw(&self.sigmas, seed, self.layout.n_samples);
        PerDesign::try_from_fn(|d| self.ident.design(d).run_noise(&noise))
    }

    /// A measured closed-loop record.
    pub fn closed_loop_record(
        &self,
        load_idx: usize,
        draw: (Realisation, ProcessDraw<'_>),
        faults: &[ResolvedFault],
        noise_seed: u64,
    ) -> anyhow::Result<PlantRun<turbine::Record>> {
        records::steady_record(
            self.ctx.scn,
            &self.ctx.setup,
            &self.sigmas,
            self.layout.n_samples,
            load_idx,
            draw,
            faults,
            noise_seed,
        )
    }

    /// The noise-free faulty trajectory of an actuator bias of `size_pct` on `sig` at the
    /// Table-2 onset (memoised), on the plant realisation of test seed `seed_idx` when the cell has
    /// process disturbances (one realisation serves every seed otherwise).
    pub fn actuator_trajectory(
        &self,
        sig: Signal,
        load_idx: usize,
        size_pct: f64,
        seed_idx: usize,
    ) -> anyhow::Result<Arc<PlantRun<Trajectory>>> {
        let seed_key = if self.process_scale > 0.0 {
            seed_idx
        } else {
            usize::MAX
        };
        let key = (sig.index(), load_idx, size_pct.to_bits(), seed_key);
        self.actuator_cache.get_or_compute(key, || {
            let fault = self.table2_fault(sig, size_pct)?;
            let indices = [load_idx as u64, seed_idx as u64];
            let process = self.process(Stream::TestNoise, &indices);
            self.trajectory(load_idx, Realisation::Test, process, &[fault])
        })
    }

    /// The process-disturbance scale of the cell (0: off).
    #[must_use]
    pub fn process_scale(&self) -> f64 {
        self.process_scale
    }

    /// The noise-free fault-free open-loop test trajectory at `load_idx`, on the plant
    /// realisation of test seed `seed_idx` when the cell has process disturbances (the shared one
    /// otherwise).
    pub fn test_trajectory(
        &self,
        load_idx: usize,
        seed_idx: usize,
    ) -> anyhow::Result<PlantRun<Trajectory>> {
        let indices = [load_idx as u64, seed_idx as u64];
        let process = self.process(Stream::TestNoise, &indices);
        self.trajectory(load_idx, Realisation::Test, process, &[])
    }

    /// Whether the cell has process disturbances (every seed its own plant realisation).
    #[must_use]
    pub fn has_process_noise(&self) -> bool {
        self.process_scale > 0.0
    }

    /// The Table-2 fault on `sig`: an abrupt bias of `size_pct` % of the mean at the Table-2 onset,
    /// on the actuator for an input, on the sensor for an output.
    pub fn table2_fault(&self, sig: Signal, size_pct: f64) -> anyhow::Result<ResolvedFault> {
        let kind = if signal::is_input(sig) {
            SignalFaultKind::ActuatorBias
        } else {
            SignalFaultKind::SensorBias
        };
        let onset_secs = self.layout.onset_idx as f64 * SAMPLE_SECS;
        plant_fault(kind, sig, onset_secs, None, Size::Pct(size_pct))
            .resolve(&self.ctx.means)
            .with_context(|| format!("resolving a {size_pct} % fault on {}", sig.name()))
    }

    /// The measured record of a fault run (any fault kind) at `load_idx`, test noise seed index
    /// `seed_idx`.
    pub fn fault_record(
        &self,
        load_idx: usize,
        faults: &[ResolvedFault],
        seed_idx: usize,
    ) -> anyhow::Result<PlantRun<turbine::Record>> {
        let indices = [load_idx as u64, seed_idx as u64];
        let seed = derive(self.ctx.scn.seed, Stream::TestNoise, &indices);
        let process = self.process(Stream::TestNoise, &indices);
        if !self.is_open_loop() {
            return self.closed_loop_record(load_idx, (Realisation::Test, process), faults, seed);
        }
        let (actuator, sensor): (Vec<ResolvedFault>, Vec<ResolvedFault>) = faults
            .iter()
            .partition(|f| matches!(f.fault.target, turbine::FaultTarget::Actuator(_)));
        match self.trajectory(load_idx, Realisation::Test, process, &actuator)? {
            PlantRun::Simulated(trajectory) => Ok(PlantRun::Simulated(
                turbine::measure(&trajectory, &sensor, &self.sigmas, seed)
                    .context("measuring a test record")?,
            )),
            PlantRun::Unphysical { t_secs, what } => Ok(PlantRun::Unphysical { t_secs, what }),
        }
    }
}
