//! From a validated scenario to the plant crate's types: the plant with its parameter overrides, the
//! integrator settings, the disturbances, the noise levels and the operating programmes of every
//! record.

use std::sync::atomic::{AtomicU64, Ordering};

use anyhow::Context;
use turbine::{
    Amplitude, Connection, Disturbances, Excitation, ExcitationKind as PlantExcitation,
    IntegratorSettings, LoadProgramme as PlantLoad, NoiseLevel, NoiseSigmas, NoiseSpec, Operation,
    Plant, PlantSpec, Profile, Programme, SignalMeans, Supervisor,
};

use crate::scenario::{
    Control, DisturbanceConfig, ExcitationShape, LoadStaircase, NoiseConfig, PlantMode, Scenario,
};

/// The plant, its integrator and the scenario's programme settings.
#[derive(Debug, Clone)]
pub struct PlantSetup {
    /// The calibrated plant.
    pub plant: Plant,
    /// Integrator settings.
    pub settings: IntegratorSettings,
    /// Deterministic disturbances (the process disturbances are off here: see
    /// [`PlantSetup::disturbances_with`]).
    pub disturbances: Disturbances,
    /// The stochastic process disturbances at scale 1 (§4.1 with the scenario's overrides).
    pub process_noise: turbine::ProcessNoise,
    /// Grid or islanded.
    pub connection: Connection,
    /// Open or closed loop.
    pub operation: Operation,
    igv_excitation: Option<Excitation>,
    fuel_excitation: Option<Excitation>,
    simulated: SampleCounter,
}

/// Plant samples simulated through one [`PlantSetup`] (atomic, so that parallel simulations add
/// up; a clone starts from the count of the original).
#[derive(Debug, Default)]
struct SampleCounter(AtomicU64);

impl Clone for SampleCounter {
    fn clone(&self) -> Self {
        Self(AtomicU64::new(self.0.load(Ordering::Relaxed)))
    }
}

impl PlantSetup {
    /// Builds the plant of `scenario` (parameter overrides, integrator, disturbances, control).
    pub fn new(scenario: &Scenario) -> anyhow::Result<Self> {
        let mut spec = PlantSpec::nominal();
        for (name, value) in &scenario.plant.params {
            spec.set(name, *value)
                .with_context(|| format!("plant.params.{name}"))?;
        }
        let plant = Plant::new(spec).context("building the plant")?;
        let settings = match scenario.plant.step_secs {
            Some(step) => IntegratorSettings::for_step_secs(step).context("plant.step_secs")?,
            None => IntegratorSettings::fast_for(&plant),
        };
        let connection = match scenario.plant.mode {
            PlantMode::Grid => Connection::Grid,
            PlantMode::Islanded => Connection::Islanded,
        };
        let operation = match scenario.programme.control {
            Control::OpenLoop => Operation::OpenLoop,
            Control::ClosedLoop => Operation::ClosedLoop(Supervisor::section_4b(&plant)),
        };
        let programme = &scenario.programme;
        let shape = |register_bits| match programme.excitation {
            ExcitationShape::Multilevel => Some(PlantExcitation::Multilevel { levels: 5 }),
            ExcitationShape::Prbs => Some(PlantExcitation::Prbs { register_bits }),
            ExcitationShape::None => None,
        };
        let igv_excitation = shape(10).map(|kind| Excitation {
            kind,
            amplitude: Amplitude::Absolute(programme.alpha_amplitude_deg),
            clock_secs: programme.alpha_clock_secs,
        });
        let fuel_excitation = shape(11).map(|kind| Excitation {
            kind,
            amplitude: Amplitude::RelativeToSchedule(programme.m_f_amplitude_pct / 100.0),
            clock_secs: programme.m_f_clock_secs,
        });
        let process_noise = turbine::ProcessNoise {
            processes: scenario.plant.process_noise.processes,
            scale: 1.0,
            seed: 0,
        };
        process_noise.validate().context("plant.process_noise")?;
        Ok(Self {
            disturbances: disturbances(&scenario.plant.disturbances),
            process_noise,
            plant,
            settings,
            connection,
            operation,
            igv_excitation,
            fuel_excitation,
            simulated: SampleCounter::default(),
        })
    }

    /// The plant samples simulated through this setup so far: every record, trajectory and
    /// fault run the pipeline asked for, at its full requested length (what
    /// `scenario::limits::Work` estimates).
    #[must_use]
    pub fn simulated_samples(&self) -> u64 {
        self.simulated.0.load(Ordering::Relaxed)
    }

    /// Counts `n_samples` simulated plant samples.
    pub(crate) fn count_simulated(&self, n_samples: usize) {
        self.simulated
            .0
            .fetch_add(n_samples as u64, Ordering::Relaxed);
    }

    /// The disturbances of one record: the deterministic ones, and the process disturbances at
    /// `process_scale` drawn from `seed` (off at scale 0).
    #[must_use]
    pub fn disturbances_with(&self, process_scale: f64, seed: u64) -> Disturbances {
        let mut disturbances = self.disturbances;
        if process_scale > 0.0 {
            disturbances.process = self.process_noise.scaled(process_scale).with_seed(seed);
        }
        disturbances
    }

    /// The programme of a load-programme record.
    pub fn programme(
        &self,
        record: &LoadStaircase,
        excitation_seed: u64,
    ) -> anyhow::Result<Programme> {
        let loads: Vec<f64> = record.loads_pct.iter().map(|pct| pct / 100.0).collect();
        let load = PlantLoad::staircase(&loads, record.dwell_secs, record.ramp_secs)
            .context("building the load programme")?;
        Ok(self.with_load(load, record.duration_secs(), excitation_seed))
    }

    /// The programme of a steady test record at `load_pct` lasting `duration_secs`.
    pub fn steady_programme(
        &self,
        load_pct: f64,
        duration_secs: f64,
        excitation_seed: u64,
    ) -> anyhow::Result<Programme> {
        let load = PlantLoad::constant(load_pct / 100.0).context("building the test programme")?;
        Ok(self.with_load(load, duration_secs, excitation_seed))
    }

    fn with_load(&self, load: PlantLoad, duration_secs: f64, excitation_seed: u64) -> Programme {
        Programme {
            load,
            igv_excitation: self.igv_excitation,
            fuel_excitation: self.fuel_excitation,
            excitation_seed,
            operation: self.operation,
            connection: self.connection,
            duration_secs,
        }
    }

    /// The noise standard deviations at `scale` times the scenario's levels. Percent levels refer to
    /// the base-load values of the signals (turbine-model.md §3.4).
    pub fn noise(&self, noise: &NoiseConfig, scale: f64) -> anyhow::Result<NoiseSigmas> {
        let mut spec = NoiseSpec::section_3_4();
        for (signal, sigma) in &noise.sigma {
            spec.levels[signal.index()] = NoiseLevel::Absolute(*sigma);
        }
        for (signal, pct) in &noise.sigma_pct {
            spec.levels[signal.index()] = NoiseLevel::PercentOfReference(*pct);
        }
        spec.scaled(noise.scale * scale)
            .resolve(&SignalMeans::base_load(&self.plant))
            .context("resolving the noise levels")
    }
}

fn disturbances(config: &DisturbanceConfig) -> Disturbances {
    let sine = |amplitude: f64| {
        if amplitude == 0.0 {
            Profile::Zero
        } else {
            Profile::Sine {
                amplitude,
                period_secs: config.drift_period_secs,
                phase_rad: 0.0,
            }
        }
    };
    let constant = |value: f64| {
        if value == 0.0 {
            Profile::Zero
        } else {
            Profile::Constant(value)
        }
    };
    Disturbances {
        t_amb_offset_k: sine(config.t_amb_drift_k),
        p_amb_offset_pa: sine(config.p_amb_drift_pa),
        grid_speed_offset_pu: sine(config.grid_frequency_pct / 100.0),
        fouling_flow_offset: constant(config.fouling_flow_pct / 100.0),
        fouling_eta_offset: constant(config.fouling_efficiency_pct / 100.0),
        ..Disturbances::none()
    }
}
