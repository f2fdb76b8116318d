//! Integration tests of the turbine crate, one module per topic (mirroring `src/`).

#[path = "suite/common.rs"]
mod common;
#[path = "suite/dynamics.rs"]
mod dynamics;
#[path = "suite/faults.rs"]
mod faults;
#[path = "suite/integrate.rs"]
mod integrate;
#[path = "suite/process_noise.rs"]
mod process_noise;
#[path = "suite/simulate.rs"]
mod simulate;
#[path = "suite/steady_state.rs"]
mod steady_state;
