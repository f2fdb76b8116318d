//! Integration tests of the turbine crate, one module per topic (mirroring `src/`).

#[path = "suite/dynamics.rs"]
mod dynamics;
#[path = "suite/integrate.rs"]
mod integrate;
#[path = "suite/steady_state.rs"]
mod steady_state;
#[path = "suite/faults.rs"]
mod faults;
#[path = "suite/simulate.rs"]
mod simulate;
