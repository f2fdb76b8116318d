//! Non-linear single-shaft industrial gas turbine simulator (a ~42 MW "Frame 6B"-class unit),
//! implementing `turbine-model.md`: component maps joined by inter-component volumes, heat soak,
//! actuator and sensor dynamics, base-load calibration, steady-state trim and load schedule,
//! fixed-step integration at 0.1 s samples, measurement noise, fault catalogue, unknown-input
//! disturbances, and open- and closed-loop operating programmes. Pure library: no I/O,
//! deterministic given the seeds.
//!
//! # Code map
//! - Parameters and calibration: [`params`] ([`PlantSpec`], keyed by name with units),
//!   [`calibration`] ([`PlantCalibration`], the §3.2 derived constants).
//! - Components (§2), one per file: [`inlet`], [`compressor`], [`combustor`], [`expander`] (the
//!   turbine), [`heat_soak`], [`exhaust`], [`shaft`] (generator, losses, islanded speed),
//!   [`actuators`], [`sensors`]; gas properties in [`thermo`].
//! - Assembly: [`plant`] ([`Plant`], [`PlantState`], [`Exogenous`], the right-hand side).
//! - Steady state: [`steady_state`] (Newton trim, [`Plant::trim_load`] with the isotherm logic),
//!   [`schedule`] (the open-loop `a*(L)`, `M_f*(L)` of table 3.3).
//! - Time stepping: [`integrate`] ([`Stepper::step`], [`IntegratorSettings`] at 0.1 s samples)
//!   with the schemes in `rk4.rs` (RK4, the §5 reference) and `exponential.rs` (exponential RK4,
//!   the fast setting), the diagonal Jacobian it uses in `linearise.rs`.
//! - Experiments: [`programme`] (load programme, PRBS/multilevel excitation, supervisory PI
//!   control), [`disturbances`] (deterministic profiles) and [`process_noise`] (the stochastic
//!   unknown inputs of §4.1), [`faults`], [`noise`], [`signal`] (the measured signals and their
//!   means), [`record`] and [`mod@simulate`] (stage 1 [`simulate_trajectory`], stage 2
//!   [`measure`], one call [`simulate()`]).
//!
//! # Example
//! ```
//! use turbine::{
//!     Disturbances, Fault, FaultKind, FaultSize, FaultTarget, IntegratorSettings, LoadProgramme,
//!     NoiseSpec, Plant, PlantSpec, Programme, Signal, SignalMeans, measure, simulate_trajectory,
//! };
//!
//! let mut spec = PlantSpec::nominal();
//! spec.set("v_b_m3", 10.0)?;
//! let plant = Plant::new(spec)?;
//! let load = LoadProgramme::staircase(&[1.0, 0.8], 5.0, 2.0)?;
//! let programme = Programme::identification(load, 20.0, 1);
//! let settings = IntegratorSettings::fast();
//! // Stage 1: one noise-free trajectory ...
//! let trajectory = simulate_trajectory(&plant, &programme, &Disturbances::none(), &[], &settings)?;
//! let means = SignalMeans::from_trajectory(&trajectory);
//! let bias = Fault {
//!     target: FaultTarget::Sensor(Signal::POt),
//!     kind: FaultKind::Bias,
//!     onset_secs: 10.0,
//!     end_secs: None,
//!     size: FaultSize::PercentOfMean(1.0),
//! }
//! .resolve(&means)?;
//! // ... stage 2: many noise seeds and sensor faults.
//! let sigmas = NoiseSpec::section_3_4().scaled(0.3).resolve(&means)?;
//! for seed in 0..3 {
//!     let record = measure(&trajectory, &[bias], &sigmas, seed)?;
//!     assert_eq!(record.len(), 200);
//!     assert!(record.fault_active[0][100] && !record.fault_active[0][99]);
//! }
//! # Ok::<(), turbine::TurbineError>(())
//! ```

#![warn(missing_docs)]
// Library code never panics on bad input: no unwrap, expect or panic outside tests.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]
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
mod exponential;
pub mod faults;
pub mod heat_soak;
pub mod inlet;
pub mod integrate;
mod linearise;
pub mod noise;
pub mod params;
pub mod plant;
pub mod process_noise;
pub mod programme;
pub mod record;
mod rk4;
pub mod schedule;
pub mod sensors;
pub mod shaft;
pub mod signal;
pub mod simulate;
pub mod steady_state;
pub mod thermo;

pub use actuators::{ActuatorTargets, Actuators};
pub use calibration::PlantCalibration;
pub use disturbances::{Disturbances, Profile};
pub use error::{TurbineError, Unphysical};
pub use faults::{
    Actuator, Fault, FaultKind, FaultSize, FaultTarget, ResolvedFault, resolve_faults,
};
pub use integrate::{IntegratorSettings, Method, SAMPLE_TIME_SECS, Sample, SimState, Stepper};
pub use noise::{NoiseLevel, NoiseSigmas, NoiseSpec, NoiseStream};
pub use params::{Constraint, ParamInfo, PlantSpec};
pub use plant::{Algebraic, Exogenous, N_STATES, Plant, PlantState};
pub use process_noise::{
    N_UNKNOWN_INPUTS, NOMINAL_GRID_FREQUENCY_HZ, OuProcess, ProcessNoise, ProcessNoiseStream,
    UNKNOWN_INPUT_NAMES, UNKNOWN_INPUT_UNITS, UnknownInput, unknown_inputs,
};
pub use programme::{
    Amplitude, Excitation, ExcitationKind, LoadPoint, LoadProgramme, Operation, PiGains, Programme,
    Supervisor,
};
pub use record::{Record, Trajectory};
pub use schedule::{LoadSchedule, ScheduledInputs};
pub use shaft::Connection;
pub use signal::{
    INPUT_NAMES, INPUT_UNITS, N_INPUTS, N_OUTPUTS, N_SIGNALS, OUTPUT_NAMES, OUTPUT_UNITS, Signal,
    SignalMeans,
};
pub use simulate::{fault_flags, measure, measure_signals, simulate, simulate_trajectory};
pub use steady_state::{SteadyState, TrimGuess, TrimProblem};
