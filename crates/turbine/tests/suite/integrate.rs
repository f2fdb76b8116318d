//! Integrator accuracy: RK4 at h = 0.01 s and the fast setting (exponential, h = 0.05 s) against
//! RK4 at h = 0.002 s over a 60 s transient with excitation on both inputs and a load ramp, for
//! the nominal plant and, with the sub-steps of `fast_for`, for plants with faster modes.

use turbine::{
    ActuatorTargets, Connection, Disturbances, Exogenous, IntegratorSettings, LoadPoint,
    LoadProgramme, Method, Plant, PlantSpec, Programme, SAMPLE_TIME_SECS, SimState, Stepper,
    Trajectory, simulate_trajectory,
};

fn transient(plant: &Plant, integrator: &IntegratorSettings) -> Trajectory {
    simulate_transient(plant, integrator).unwrap()
}

fn simulate_transient(
    plant: &Plant,
    integrator: &IntegratorSettings,
) -> Result<Trajectory, turbine::TurbineError> {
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
    simulate_trajectory(plant, &programme, &Disturbances::none(), &[], integrator)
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
    for method in [
        Method::Rk4ExactActuators,
        Method::Exponential,
        Method::ExponentialSettled,
    ] {
        for sub_steps in [1, 2, 3, 4] {
            let s = IntegratorSettings { method, sub_steps };
            match simulate_transient(&plant, &s) {
                Ok(traj) => eprintln!(
                    "{method:?}, {sub_steps} sub-steps: {:e}",
                    max_relative_error(&traj, &fine)
                ),
                Err(err) => eprintln!("{method:?}, {sub_steps} sub-steps: {err}"),
            }
        }
    }
    let fast = IntegratorSettings::fast();
    assert_eq!(
        (fast.method, fast.sub_steps),
        (Method::ExponentialSettled, 2)
    );
    let err = max_relative_error(&transient(&plant, &fast), &fine);
    assert!(err < 1e-5, "{err}");
    // The benchmark programme (identification excitation of §3.4 over a load staircase), where
    // most samples take the single step.
    let load = LoadProgramme::staircase(&[1.0, 0.8, 0.6], 180.0, 10.0).unwrap();
    let bench = Programme::identification(load, 600.0, 1);
    let run = |s: &IntegratorSettings| {
        simulate_trajectory(&plant, &bench, &Disturbances::none(), &[], s).unwrap()
    };
    let fine_bench = run(&IntegratorSettings::rk4(50));
    let err = max_relative_error(&run(&fast), &fine_bench);
    eprintln!("fast setting on the benchmark programme: {err:e}");
    assert!(err < 1e-5, "{err}");
    // The fourth-order convergence of the exponential method: halving h divides the error by
    // about 16 (at least 8 allows for the stiff modes).
    let at = |sub_steps| {
        let s = IntegratorSettings {
            method: Method::Exponential,
            sub_steps,
        };
        max_relative_error(&transient(&plant, &s), &fine)
    };
    let (coarse, finer) = (at(2), at(4));
    assert!(coarse / finer > 8.0, "{coarse:e} -> {finer:e}");
}

#[test]
fn fast_for_keeps_the_accuracy_for_other_plants() {
    // Faster plenum, combustor and sensor modes than the nominal plant's: fast_for adds
    // sub-steps where the mode needs them (the inlet plenum is integrated exactly and needs none).
    let cases = [
        ("v_in_m3", 30.0, 2),
        ("v_ex_m3", 60.0, 9),
        ("v_b_m3", 3.0, 5),
        ("tau_p_secs", 0.005, 19),
    ];
    // Modes beyond the nominal single-step values also give up the single step.
    for (name, value, min_sub_steps) in cases {
        let mut spec = PlantSpec::nominal();
        spec.set(name, value).unwrap();
        let plant = Plant::new(spec).unwrap();
        let settings = IntegratorSettings::fast_for(&plant);
        assert!(settings.sub_steps >= min_sub_steps, "{name}: {settings:?}");
        assert_eq!(settings.method, Method::Exponential, "{name}");
        let fine = transient(&plant, &IntegratorSettings::rk4(50));
        let err = max_relative_error(&transient(&plant, &settings), &fine);
        eprintln!("{name} = {value}: {settings:?}, {err:e}");
        assert!(err < 1e-5, "{name} = {value}: {err:e}");
    }
}

#[test]
fn carrying_the_step_cache_changes_a_run_far_less_than_the_method_error() {
    // A load staircase without excitation, once through simulate_trajectory (which carries the
    // series references and exponential weights from sample to sample) and once through
    // Stepper::step (which starts afresh at every sample) with the same targets.
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let load = LoadProgramme::staircase(&[1.0, 0.75, 0.9], 15.0, 5.0).unwrap();
    let programme = Programme::open_loop(load.clone(), 60.0);
    let settings = IntegratorSettings::fast();
    let carried =
        simulate_trajectory(&plant, &programme, &Disturbances::none(), &[], &settings).unwrap();
    let mut exo = Exogenous::nominal(plant.spec());
    let first = plant.schedule().inputs(load.load_at(0.0));
    let steady = plant.trim(first.igv_deg, first.m_f_kg_s, &exo).unwrap();
    let stepper = Stepper::new(&plant, settings, Connection::Grid).unwrap();
    let mut state = SimState::new(steady.state);
    let mut worst = 0.0_f64;
    for k in 0..carried.len() {
        let t = k as f64 * SAMPLE_TIME_SECS;
        let s = plant.schedule().inputs(load.load_at(t));
        exo.load_w = load.load_at(t) * plant.base_power_w();
        let targets = ActuatorTargets {
            igv_deg: s.igv_deg,
            fuel_kg_s: s.m_f_kg_s,
        };
        let sample = stepper.step(&mut state, &targets, &exo).unwrap();
        for (i, reading) in sample.readings.iter().enumerate() {
            let logged = carried.true_outputs[i][k];
            worst = worst.max((reading - logged).abs() / logged.abs());
        }
    }
    eprintln!("carried vs fresh: {worst:e}");
    // The fast setting's error bound is 1e-5; the cache must stay an order below it.
    assert!(worst < 1e-6, "{worst:e}");
}
