//! Accuracy probe: for each integrator setting, the largest relative deviation of every recorded
//! column from RK4 at h = 0.002 s over the 60 s transient of the integration test
//! `integrate::fast_setting_matches_fine_reference` (load ramp 100 -> 70 %, PRBS +-2 deg / 1 s on
//! the IGV and +-5 % / 0.5 s on the fuel), with the sample where it occurs.
//! `cargo run --release -p turbine --example accuracy [-- <param>=<value> ...]` overrides plant
//! parameters (e.g. `v_in_m3=30`).

use turbine::{
    Amplitude, Disturbances, IntegratorSettings, LoadPoint, LoadProgramme, Method, Plant,
    PlantSpec, Programme, Trajectory, TurbineError, simulate_trajectory,
};

fn transient(plant: &Plant, integrator: &IntegratorSettings) -> Result<Trajectory, TurbineError> {
    let point = |time_secs, load_pu| LoadPoint { time_secs, load_pu };
    let load = LoadProgramme::new(vec![point(0.0, 1.0), point(5.0, 1.0), point(25.0, 0.7)])?;
    let mut programme = Programme::identification(load, 60.0, 11);
    if let Some(e) = programme.igv_excitation.as_mut() {
        e.clock_secs = 1.0;
        e.amplitude = Amplitude::Absolute(2.0);
    }
    if let Some(e) = programme.fuel_excitation.as_mut() {
        e.clock_secs = 0.5;
        e.amplitude = Amplitude::RelativeToSchedule(0.05);
    }
    simulate_trajectory(plant, &programme, &Disturbances::none(), &[], integrator)
}

fn main() -> Result<(), TurbineError> {
    let mut spec = PlantSpec::nominal();
    for arg in std::env::args().skip(1) {
        if let Some((name, value)) = arg.split_once('=') {
            spec.set(name, value.parse().unwrap_or(f64::NAN))?;
        }
    }
    let plant = Plant::new(spec)?;
    println!("fast_for: {:?}", IntegratorSettings::fast_for(&plant));
    let fine = transient(&plant, &IntegratorSettings::rk4(50))?;
    let names = ["p_ic", "p_oc", "p_ot", "t_oc", "t_ot", "p_e", "igv", "w_f"];
    for method in [
        Method::Rk4ExactActuators,
        Method::Exponential,
        Method::ExponentialSettled,
    ] {
        for sub_steps in [1, 2, 3, 4, 6, 10] {
            let settings = IntegratorSettings { method, sub_steps };
            let traj = match transient(&plant, &settings) {
                Ok(traj) => traj,
                Err(err) => {
                    println!("{method:?} n={sub_steps}: {err}");
                    continue;
                }
            };
            let cols = traj.true_outputs.iter().chain(&traj.actuator_positions);
            let fine_cols = fine.true_outputs.iter().chain(&fine.actuator_positions);
            let mut worst = 0.0_f64;
            let cells: Vec<String> = cols
                .zip(fine_cols)
                .zip(names)
                .map(|((col, reference), name)| {
                    let (err, k) = col
                        .iter()
                        .zip(reference)
                        .map(|(a, b)| (a - b).abs() / b.abs())
                        .enumerate()
                        .fold(
                            (0.0, 0),
                            |best, (k, e)| if e > best.0 { (e, k) } else { best },
                        );
                    worst = worst.max(err);
                    format!("{name} {err:.1e}@{k}")
                })
                .collect();
            println!(
                "{method:?} n={sub_steps}: max {worst:.2e} | {}",
                cells.join("  ")
            );
        }
    }
    Ok(())
}
