//! The gtfdd scenario runner: scenario files, the paper protocol pipeline, output files and the
//! Rerun recordings. The `gtfdd` binary is a thin CLI over this library.

#![warn(missing_docs)]

pub mod app;
pub mod faults;
pub mod figures;
pub mod locate;
pub mod output;
pub mod pipeline;
pub mod plant;
pub mod recording;
pub mod report;
pub mod scenario;
pub mod seeds;
pub mod signal;
pub mod spec;
