//! Whole-programme simulation in two stages. Stage 1, [`simulate_trajectory`]: the open-loop
//! trajectory free of measurement noise (plant, actuators, sensor dynamics, actuator faults,
//! disturbances, including the stochastic process disturbances of §4.1, which pass through the
//! plant and are drawn from their own seed).
//! Stage 2, [`measure`]: cheap application of seeded measurement noise and sensor faults to a
//! trajectory, so that one plant trajectory serves many noise seeds. [`simulate`] does both in
//! one call, and handles closed-loop programmes, where the controllers see the measured outputs
//! and the noise is therefore drawn inside the loop (same seeded stream, same values).

use crate::disturbances::Disturbances;
use crate::error::{Result, TurbineError};
use crate::exponential::StepCache;
use crate::faults::{ActuatorFaults, FaultTarget, ResolvedFault, SensorFaults};
use crate::integrate::{IntegratorSettings, SAMPLE_TIME_SECS, SimState, Stepper};
use crate::noise::{NoiseSigmas, NoiseStream};
use crate::plant::{Exogenous, Plant};
use crate::process_noise::{ProcessNoiseStream, unknown_inputs};
use crate::programme::{ExcitationGenerator, Operation, Programme, Supervisor, SupervisorState};
use crate::record::{Record, Trajectory};
use crate::schedule::ScheduledInputs;
use crate::signal::{N_INPUTS, N_OUTPUTS, N_SIGNALS};

/// Stage 1: the noise-free trajectory of an open-loop programme with the given actuator faults.
///
/// The run starts from the trimmed steady state of the scheduled inputs at `L(0)` under the
/// disturbances at `t = 0` (the process disturbances at their stationary draw `x(0)`). The
/// trajectory logs the true unknown inputs of every sample.
///
/// # Errors
/// [`TurbineError::InvalidConfig`] for a closed-loop programme (use [`simulate`]), a sensor fault
/// in `actuator_faults` or an invalid programme/disturbance; trim errors; and
/// [`TurbineError::Unphysical`] if the plant leaves its physical domain.
pub fn simulate_trajectory(
    plant: &Plant,
    programme: &Programme,
    disturbances: &Disturbances,
    actuator_faults: &[ResolvedFault],
    integrator: &IntegratorSettings,
) -> Result<Trajectory> {
    if !matches!(programme.operation, Operation::OpenLoop) {
        return Err(TurbineError::InvalidConfig {
            name: "operation",
            value: 1.0,
            reason: "closed-loop programmes need the noise inside the loop: use simulate",
        });
    }
    if let Some(f) = actuator_faults
        .iter()
        .find(|f| matches!(f.fault.target, FaultTarget::Sensor(_)))
    {
        return Err(TurbineError::InvalidConfig {
            name: "actuator_faults",
            value: f.fault.onset_secs,
            reason: "sensor faults belong to measure",
        });
    }
    let mut run = Run::new(
        plant,
        programme,
        disturbances,
        actuator_faults,
        integrator,
        None,
    )?;
    for k in 0..programme.n_samples() {
        run.open_loop_sample(k)?;
    }
    Ok(run.trajectory)
}

/// Stage 2: measurement noise (seeded) and sensor faults applied to a trajectory.
///
/// Measured inputs are the commands plus noise (and input-measurement faults); measured outputs
/// are the true outputs with sensor faults plus noise. The record lists the trajectory's actuator
/// faults first, then `sensor_faults`, with one flag column each.
///
/// # Errors
/// [`TurbineError::InvalidConfig`] if `sensor_faults` contains an actuator fault.
pub fn measure(
    trajectory: &Trajectory,
    sensor_faults: &[ResolvedFault],
    noise: &NoiseSigmas,
    seed: u64,
) -> Result<Record> {
    measure_owned(trajectory.clone(), sensor_faults, noise, seed)
}

/// [`measure`] consuming the trajectory (no copy of its columns).
fn measure_owned(
    trajectory: Trajectory,
    sensor_faults: &[ResolvedFault],
    noise: &NoiseSigmas,
    seed: u64,
) -> Result<Record> {
    let [a, m, y1, y2, y3, y4, y5, y6] = measure_signals(&trajectory, sensor_faults, noise, seed)?;
    let measured = Measured {
        inputs: [a, m],
        outputs: [y1, y2, y3, y4, y5, y6],
    };
    let mut all_faults = trajectory.actuator_faults.clone();
    all_faults.extend_from_slice(sensor_faults);
    Ok(measured.into_record(trajectory, all_faults))
}

/// Stage 2 without copying the trajectory: only the eight measured columns, in
/// [`crate::Signal`] order (`[alpha, m_f, p_ic, p_oc, p_ot, t_oc, t_ot, p_e]`), exactly as in
/// [`measure`]. The cheap path for Monte Carlo over many noise seeds.
///
/// # Errors
/// As [`measure`].
pub fn measure_signals(
    trajectory: &Trajectory,
    sensor_faults: &[ResolvedFault],
    noise: &NoiseSigmas,
    seed: u64,
) -> Result<[Vec<f64>; N_SIGNALS]> {
    if let Some(f) = sensor_faults
        .iter()
        .find(|f| matches!(f.fault.target, FaultTarget::Actuator(_)))
    {
        return Err(TurbineError::InvalidConfig {
            name: "sensor_faults",
            value: f.fault.onset_secs,
            reason: "actuator faults must be simulated in the trajectory",
        });
    }
    let n = trajectory.len();
    let mut stream = NoiseStream::new(noise, seed);
    if sensor_faults.is_empty() {
        return noise_only(trajectory, &mut stream);
    }
    let mut faults = SensorFaults::new(sensor_faults);
    let mut columns: [Vec<f64>; N_SIGNALS] = std::array::from_fn(|_| Vec::with_capacity(n));
    for (k, t) in trajectory.time_secs.iter().copied().enumerate() {
        let Some(mut values) = trajectory.signals_at(k) else {
            return Err(TurbineError::InvalidConfig {
                name: "trajectory",
                value: k as f64,
                reason: "columns shorter than the time column",
            });
        };
        let draws = stream.next_sample();
        faults.measure(t, &mut values, &draws, 0..N_SIGNALS);
        for (col, v) in columns.iter_mut().zip(values) {
            col.push(v);
        }
    }
    Ok(columns)
}

/// [`measure_signals`] without sensor faults: the noise-free columns plus the noise, drawn in the
/// same order (eight per sample, signal order) and added the same way, so bit for bit the same.
fn noise_only(trajectory: &Trajectory, stream: &mut NoiseStream) -> Result<[Vec<f64>; N_SIGNALS]> {
    let n = trajectory.len();
    let sources = trajectory
        .commanded_inputs
        .iter()
        .chain(&trajectory.true_outputs);
    let mut columns: [Vec<f64>; N_SIGNALS] = std::array::from_fn(|_| Vec::new());
    for (col, source) in columns.iter_mut().zip(sources) {
        let Some(values) = source.get(..n) else {
            return Err(TurbineError::InvalidConfig {
                name: "trajectory",
                value: source.len() as f64,
                reason: "columns shorter than the time column",
            });
        };
        *col = values.to_vec();
    }
    for k in 0..n {
        let draws = stream.next_sample();
        for (col, draw) in columns.iter_mut().zip(draws) {
            if let Some(v) = col.get_mut(k) {
                *v += draw;
            }
        }
    }
    Ok(columns)
}

/// Simulates a whole programme (open or closed loop) with faults of every kind and measurement
/// noise from `seed`. Open loop it equals [`simulate_trajectory`] followed by [`measure`]; the
/// record lists `faults` in the given order.
///
/// # Errors
/// As [`simulate_trajectory`] (closed loop allowed).
pub fn simulate(
    plant: &Plant,
    programme: &Programme,
    disturbances: &Disturbances,
    faults: &[ResolvedFault],
    noise: &NoiseSigmas,
    seed: u64,
    integrator: &IntegratorSettings,
) -> Result<Record> {
    match programme.operation {
        Operation::OpenLoop => {
            let actuator: Vec<ResolvedFault> = faults
                .iter()
                .copied()
                .filter(|f| matches!(f.fault.target, FaultTarget::Actuator(_)))
                .collect();
            let sensor: Vec<ResolvedFault> = faults
                .iter()
                .copied()
                .filter(|f| matches!(f.fault.target, FaultTarget::Sensor(_)))
                .collect();
            let trajectory =
                simulate_trajectory(plant, programme, disturbances, &actuator, integrator)?;
            let mut record = measure_owned(trajectory, &sensor, noise, seed)?;
            record.fault_active = fault_flags(faults, &record.time_secs);
            record.faults = faults.to_vec();
            Ok(record)
        }
        Operation::ClosedLoop(supervisor) => {
            let mut run = Run::new(
                plant,
                programme,
                disturbances,
                faults,
                integrator,
                Some((&supervisor, noise, seed)),
            )?;
            let n = programme.n_samples();
            let mut measured = Measured::with_capacity(n);
            for k in 0..n {
                let values = run.closed_loop_sample(k, &supervisor)?;
                measured.push(&values);
            }
            Ok(measured.into_record(run.trajectory, faults.to_vec()))
        }
    }
}

/// One flag column per fault: active at each time.
#[must_use]
pub fn fault_flags(faults: &[ResolvedFault], time_secs: &[f64]) -> Vec<Vec<bool>> {
    faults
        .iter()
        .map(|f| time_secs.iter().map(|t| f.is_active(*t)).collect())
        .collect()
}

/// Measured columns being filled.
struct Measured {
    inputs: [Vec<f64>; N_INPUTS],
    outputs: [Vec<f64>; N_OUTPUTS],
}

impl Measured {
    fn with_capacity(n: usize) -> Self {
        let col = || Vec::with_capacity(n);
        Self {
            inputs: [col(), col()],
            outputs: [col(), col(), col(), col(), col(), col()],
        }
    }

    fn push(&mut self, values: &[f64; N_SIGNALS]) {
        for (col, v) in self.inputs.iter_mut().chain(&mut self.outputs).zip(values) {
            col.push(*v);
        }
    }

    fn into_record(self, trajectory: Trajectory, faults: Vec<ResolvedFault>) -> Record {
        let fault_active = fault_flags(&faults, &trajectory.time_secs);
        Record {
            time_secs: trajectory.time_secs,
            load_pu: trajectory.load_pu,
            commanded_inputs: trajectory.commanded_inputs,
            actuator_positions: trajectory.actuator_positions,
            measured_inputs: self.inputs,
            true_outputs: trajectory.true_outputs,
            measured_outputs: self.outputs,
            unknown_inputs: trajectory.unknown_inputs,
            faults,
            fault_active,
        }
    }
}

/// Simulation loop state shared by open and closed loop.
struct Run<'a> {
    plant: &'a Plant,
    programme: &'a Programme,
    disturbances: &'a Disturbances,
    stepper: Stepper<'a>,
    cache: StepCache,
    nominal: Exogenous,
    process: Option<ProcessNoiseStream>,
    state: SimState,
    igv_excitation: ExcitationGenerator,
    fuel_excitation: ExcitationGenerator,
    actuator_faults: ActuatorFaults,
    sensor_faults: SensorFaults,
    noise: Option<NoiseStream>,
    supervisor: Option<SupervisorState>,
    last_schedule: Option<(f64, ScheduledInputs)>,
    trajectory: Trajectory,
}

impl<'a> Run<'a> {
    fn new(
        plant: &'a Plant,
        programme: &'a Programme,
        disturbances: &'a Disturbances,
        faults: &[ResolvedFault],
        integrator: &IntegratorSettings,
        closed_loop: Option<(&Supervisor, &NoiseSigmas, u64)>,
    ) -> Result<Self> {
        programme.validate()?;
        disturbances.validate()?;
        let stepper = Stepper::new(plant, *integrator, programme.connection)?;
        let nominal = Exogenous::nominal(plant.spec());
        let process = ProcessNoiseStream::new(&disturbances.process)?;
        let exo0 = Run::exogenous_at(plant, programme, disturbances, &nominal, 0.0, &process);
        let load0 = programme.load.load_at(0.0);
        let scheduled = plant.schedule().inputs(load0);
        let (steady, supervisor, noise) = match closed_loop {
            None => (
                plant.trim(scheduled.igv_deg, scheduled.m_f_kg_s, &exo0)?,
                None,
                None,
            ),
            Some((sup, sigmas, seed)) => {
                let steady = plant.trim_load(load0, &exo0)?;
                let state =
                    SupervisorState::bumpless(sup, &scheduled, [steady.igv_deg, steady.m_f_kg_s]);
                (steady, Some(state), Some(NoiseStream::new(sigmas, seed)))
            }
        };
        // Two independent excitation streams from the programme's seed.
        let seed = programme.excitation_seed;
        let actuator_faults = ActuatorFaults::new(faults);
        let mut trajectory = Trajectory::with_capacity(programme.n_samples());
        trajectory.actuator_faults = actuator_faults.resolved();
        Ok(Self {
            plant,
            programme,
            disturbances,
            cache: stepper.cache(),
            stepper,
            nominal,
            process,
            state: SimState::new(steady.state),
            igv_excitation: ExcitationGenerator::new(programme.igv_excitation, seed),
            fuel_excitation: ExcitationGenerator::new(
                programme.fuel_excitation,
                seed ^ 0x9E37_79B9_7F4A_7C15,
            ),
            actuator_faults,
            sensor_faults: SensorFaults::new(faults),
            noise,
            supervisor,
            last_schedule: None,
            trajectory,
        })
    }

    /// The exogenous conditions of the sample at `t_secs`: profiles, then the current values of
    /// the process disturbances (if on), then the islanded load.
    fn exogenous_at(
        plant: &Plant,
        programme: &Programme,
        disturbances: &Disturbances,
        nominal: &Exogenous,
        t_secs: f64,
        process: &Option<ProcessNoiseStream>,
    ) -> Exogenous {
        // With every profile zero the profile sum is `nominal` bit for bit: skip it.
        let mut exo = if disturbances.profiles_are_zero() {
            *nominal
        } else {
            disturbances.exogenous(nominal, t_secs)
        };
        if let Some(stream) = process {
            exo = stream.apply(&exo);
        }
        exo.load_w = programme.load.load_at(t_secs) * plant.base_power_w();
        exo
    }

    /// Adds the excitation, clamps to the physical range, drives the actuators, steps.
    fn apply(
        &mut self,
        k: usize,
        t: f64,
        load: f64,
        base_command: [f64; 2],
        scheduled: [f64; 2],
    ) -> Result<()> {
        let actuators = &self.plant.model().actuators;
        let command = [
            actuators.clamp_igv(base_command[0] + self.igv_excitation.value(t, scheduled[0])),
            (base_command[1] + self.fuel_excitation.value(t, scheduled[1])).max(0.0),
        ];
        let exo = Run::exogenous_at(
            self.plant,
            self.programme,
            self.disturbances,
            &self.nominal,
            t,
            &self.process,
        );
        let positions = [self.state.plant.igv_deg, self.state.plant.z_v_kg_s];
        let targets = self
            .actuator_faults
            .targets(t, command, positions, actuators);
        debug_assert_eq!(self.state.sample_idx, k as u64);
        let sample = self
            .stepper
            .step_with(&mut self.state, &mut self.cache, &targets, &exo)?;
        if let Some(stream) = self.process.as_mut() {
            stream.advance();
        }
        self.trajectory.push(
            t,
            load,
            command,
            [sample.point.igv_deg, sample.point.w_f_kg_s],
            sample.readings,
            unknown_inputs(self.plant, &exo),
        );
        Ok(())
    }

    fn open_loop_sample(&mut self, k: usize) -> Result<()> {
        let t = k as f64 * SAMPLE_TIME_SECS;
        let load = self.programme.load.load_at(t);
        let s = self.scheduled(load);
        self.apply(k, t, load, [s.igv_deg, s.m_f_kg_s], [s.igv_deg, s.m_f_kg_s])
    }

    /// The scheduled inputs at `load_pu`, reused while the load set-point does not change (the
    /// dwells of a load programme).
    fn scheduled(&mut self, load_pu: f64) -> ScheduledInputs {
        match self.last_schedule {
            Some((load, inputs)) if load == load_pu => inputs,
            _ => {
                let inputs = self.plant.schedule().inputs(load_pu);
                self.last_schedule = Some((load_pu, inputs));
                inputs
            }
        }
    }

    /// Measures, controls, steps; returns the measured signals of sample `k`.
    fn closed_loop_sample(
        &mut self,
        k: usize,
        supervisor: &Supervisor,
    ) -> Result<[f64; N_SIGNALS]> {
        let t = k as f64 * SAMPLE_TIME_SECS;
        let load = self.programme.load.load_at(t);
        let s = self.scheduled(load);
        let draws = self
            .noise
            .as_mut()
            .map_or([0.0; N_SIGNALS], NoiseStream::next_sample);
        let mut values = [0.0; N_SIGNALS];
        values[N_INPUTS..].copy_from_slice(&self.state.plant.readings());
        self.sensor_faults
            .measure(t, &mut values, &draws, N_INPUTS..N_SIGNALS);
        let p_set = load * self.plant.base_power_w();
        let control = match self.supervisor.as_mut() {
            Some(state) => state.command(
                supervisor,
                &s,
                p_set,
                values[N_SIGNALS - 1],
                values[N_SIGNALS - 2],
                SAMPLE_TIME_SECS,
            ),
            None => [s.igv_deg, s.m_f_kg_s],
        };
        self.apply(k, t, load, control, [s.igv_deg, s.m_f_kg_s])?;
        let idx = self.trajectory.len() - 1;
        values[0] = self.trajectory.commanded_inputs[0][idx];
        values[1] = self.trajectory.commanded_inputs[1][idx];
        self.sensor_faults
            .measure(t, &mut values, &draws, 0..N_INPUTS);
        Ok(values)
    }
}
