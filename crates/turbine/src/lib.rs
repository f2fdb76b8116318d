//! Non-linear single-shaft industrial gas turbine simulator (a ~42 MW "Frame 6B"-class unit),
//! implementing `turbine-model.md`: component maps joined by inter-component volumes, heat soak,
//! actuator and sensor dynamics, base-load calibration, steady-state trim and load schedule,
//! fixed-step integration at 0.1 s samples, measurement noise, fault catalogue, unknown-input
//! disturbances, and open- and closed-loop operating programmes.
//!
//! Pure library: no I/O, deterministic given the seeds.

#![warn(missing_docs)]
// `!(a < b)` comparisons are deliberate: they reject NaN along with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod actuators;
pub mod calibration;
pub mod combustor;
pub mod compressor;
pub mod disturbances;
pub mod error;
pub mod exhaust;
pub mod expander;
pub mod faults;
pub mod heat_soak;
pub mod inlet;
pub mod integrate;
pub mod noise;
pub mod params;
pub mod plant;
pub mod programme;
pub mod record;
pub mod schedule;
pub mod sensors;
pub mod shaft;
pub mod simulate;
pub mod steady_state;
pub mod thermo;

pub use actuators::{ActuatorTargets, Actuators};
pub use calibration::Calibration;
pub use disturbances::{Disturbances, Profile};
pub use error::{TurbineError, Unphysical};
pub use faults::{
    Actuator, Fault, FaultKind, FaultSize, FaultTarget, ResolvedFault, resolve_faults,
};
pub use integrate::{IntegratorSettings, Method, SAMPLE_TIME_SECS, Sample, SimState, Stepper};
pub use noise::{NoiseLevel, NoiseSigmas, NoiseSpec, NoiseStream};
pub use params::{Constraint, ParamInfo, PlantSpec};
pub use plant::{Algebraic, Exogenous, N_STATES, Plant, PlantState};
pub use programme::{
    Amplitude, Excitation, ExcitationKind, LoadPoint, LoadProgramme, Operation, PiGains, Programme,
    Supervisor,
};
pub use record::{
    INPUT_NAMES, INPUT_UNITS, N_INPUTS, N_OUTPUTS, N_SIGNALS, OUTPUT_NAMES, OUTPUT_UNITS, Record,
    Signal, SignalMeans, Trajectory,
};
pub use schedule::{LoadSchedule, ScheduledInputs};
pub use shaft::Connection;
pub use simulate::{fault_flags, measure, simulate, simulate_trajectory};
pub use steady_state::{SteadyState, TrimGuess, TrimProblem};
