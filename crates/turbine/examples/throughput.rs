//! Throughput probe: simulates the identification programme with noise and prints samples per
//! second of wall time. Run under `perf stat -e task-clock` to get CPU time on a loaded machine:
//! `cargo run --release -p turbine --example throughput -- <sub_steps> <method> <seconds>` with
//! method 0 = RK4, 1 = RK4 with exact actuators, 2 = exponential, 3 = exponential with one
//! step over settled samples (the default: the fast setting with 2 sub-steps), and
//! an optional fourth argument, the scale of the process disturbances of §4.1 (default 0: off).

use std::time::Instant;

use turbine::{
    Disturbances, IntegratorSettings, LoadProgramme, Method, NoiseSpec, Plant, PlantSpec,
    ProcessNoise, Programme, SignalMeans, simulate,
};

fn main() -> Result<(), turbine::TurbineError> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |i: usize, default: f64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(default);
    let sub_steps = arg(1, 2.0) as usize;
    let method = match arg(2, 3.0) as u32 {
        0 => Method::Rk4,
        1 => Method::Rk4ExactActuators,
        3 => Method::ExponentialSettled,
        _ => Method::Exponential,
    };
    let duration_secs = arg(3, 6000.0);
    let process_scale = arg(4, 0.0);
    let plant = Plant::new(PlantSpec::nominal())?;
    let load = LoadProgramme::staircase(&[1.0, 0.8, 0.6], 600.0, 10.0)?;
    let programme = Programme::identification(load, duration_secs, 1);
    let sigmas = NoiseSpec::section_3_4().resolve(&SignalMeans::base_load(&plant))?;
    let integrator = IntegratorSettings { method, sub_steps };
    let disturbances = Disturbances {
        process: ProcessNoise::section_4_1(11).scaled(process_scale),
        ..Disturbances::none()
    };
    let start = Instant::now();
    let record = simulate(
        &plant,
        &programme,
        &disturbances,
        &[],
        &sigmas,
        7,
        &integrator,
    )?;
    let secs = start.elapsed().as_secs_f64();
    println!(
        "{} samples in {secs:.3} s wall: {:.0} samples/s ({:.2} us/sample)",
        record.len(),
        record.len() as f64 / secs,
        1e6 * secs / record.len() as f64
    );
    Ok(())
}
