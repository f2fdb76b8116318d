//! Non-linear single-shaft industrial gas turbine simulator (a ~42 MW "Frame 6B"-class unit),
//! implementing `turbine-model.md`: component maps joined by inter-component volumes, heat soak,
//! actuator and sensor dynamics, base-load calibration, steady-state trim and load schedule,
//! fixed-step integration at 0.1 s samples, measurement noise, fault catalogue, unknown-input
//! disturbances, and open- and closed-loop operating programmes.
//!
//! Pure library: no I/O, deterministic given the seeds.

#![warn(missing_docs)]

pub mod actuators;
pub mod calibration;
pub mod combustor;
pub mod compressor;
pub mod error;
pub mod exhaust;
pub mod expander;
pub mod heat_soak;
pub mod inlet;
pub mod params;
pub mod plant;
pub mod schedule;
pub mod sensors;
pub mod shaft;
pub mod steady_state;
pub mod thermo;

pub use calibration::Calibration;
pub use error::{TurbineError, Unphysical};
pub use params::{Constraint, ParamInfo, PlantSpec};
pub use plant::{Algebraic, Exogenous, N_STATES, Plant, PlantState};
pub use schedule::{LoadSchedule, ScheduledInputs};
pub use shaft::Connection;
pub use steady_state::{SteadyState, TrimGuess, TrimProblem};
