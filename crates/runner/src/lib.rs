//! The gtfdd scenario runner: scenario files, the paper protocol pipeline, output files and the
//! Rerun recordings. The `gtfdd` binary is a thin CLI over this library.

#![warn(missing_docs)]
// Library code never panics on bad input: no unwrap, expect or panic outside tests.
#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub mod app;
pub mod design;
pub mod faults;
pub mod figures;
pub mod locate;
pub mod measured;
pub mod output;
pub mod pipeline;
pub mod plant;
pub mod provenance;
pub mod recording;
pub mod report;
pub mod results;
pub mod scenario;
pub mod seeds;
pub mod signal;
mod spec;
pub mod stats;
