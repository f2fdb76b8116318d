//! Integrator accuracy: RK4 at h = 0.01 s and the fast setting against RK4 at h = 0.002 s over a
//! 60 s transient with excitation on both inputs and a load ramp.

use turbine::{
    Disturbances, IntegratorSettings, LoadPoint, LoadProgramme, Method, Plant, PlantSpec,
    Programme, Trajectory, simulate_trajectory,
};

fn transient(plant: &Plant, integrator: &IntegratorSettings) -> Trajectory {
    let load = LoadProgramme::new(vec![
        LoadPoint {
            time_secs: 0.0,
            load_pu: 1.0,
        },
        LoadPoint {
            time_secs: 5.0,
            load_pu: 1.0,
        },
        LoadPoint {
            time_secs: 25.0,
            load_pu: 0.7,
        },
    ])
    .unwrap();
    let mut programme = Programme::identification(load, 60.0, 11);
    // Faster, larger excitation than the §3.4 default, to stress the fast modes.
    if let Some(e) = programme.igv_excitation.as_mut() {
        e.clock_secs = 1.0;
        e.amplitude = turbine::Amplitude::Absolute(2.0);
    }
    if let Some(e) = programme.fuel_excitation.as_mut() {
        e.clock_secs = 0.5;
        e.amplitude = turbine::Amplitude::RelativeToSchedule(0.05);
    }
    simulate_trajectory(plant, &programme, &Disturbances::none(), &[], integrator).unwrap()
}

/// Largest relative deviation `|a - b| / |b|` over all samples of every output and actuator column.
fn max_relative_error(a: &Trajectory, b: &Trajectory) -> f64 {
    let cols_a = a.true_outputs.iter().chain(&a.actuator_positions);
    let cols_b = b.true_outputs.iter().chain(&b.actuator_positions);
    cols_a
        .zip(cols_b)
        .flat_map(|(ca, cb)| ca.iter().zip(cb).map(|(x, y)| (x - y).abs() / y.abs()))
        .fold(0.0, f64::max)
}

#[test]
fn rk4_h_001_matches_h_0002_to_1e5() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let fine = transient(&plant, &IntegratorSettings::rk4(50));
    let default = transient(&plant, &IntegratorSettings::spec_default());
    let err = max_relative_error(&default, &fine);
    eprintln!("rk4 h=0.01 vs h=0.002: {err:e}");
    assert!(err < 1e-5, "{err}");
    // The transient is a real one: P_e moves by more than 20 %.
    let p_e = &fine.true_outputs[5];
    let (lo, hi) = p_e
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
    assert!((hi - lo) / hi > 0.2);
}

#[test]
fn fast_setting_matches_fine_reference() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let fine = transient(&plant, &IntegratorSettings::rk4(50));
    for sub_steps in [1, 2, 3, 4, 5, 10] {
        let s = IntegratorSettings {
            method: Method::Rk4ExactActuators,
            sub_steps,
        };
        let err = max_relative_error(&transient(&plant, &s), &fine);
        eprintln!("exact actuators, {sub_steps} sub-steps: {err:e}");
    }
    let err = max_relative_error(&transient(&plant, &IntegratorSettings::fast()), &fine);
    assert!(err < 1e-5, "{err}");
}
