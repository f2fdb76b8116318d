//! Integration tests of the turbine crate, one module per topic (mirroring `src/`).

#[path = "suite/steady_state.rs"]
mod steady_state;
