//! Whole-programme simulation: determinism, the two-stage API, noise statistics, closed loop,
//! disturbances and invalid configurations.

use crate::common::fault_free;
use turbine::{
    Disturbances, IntegratorSettings, LoadProgramme, NoiseLevel, NoiseSpec, Operation, Plant,
    PlantSpec, Profile, Programme, Record, Signal, SignalMeans, Supervisor, TurbineError, measure,
    simulate, simulate_trajectory,
};

fn plant() -> Plant {
    crate::common::nominal_plant()
}

fn open_loop(duration_secs: f64) -> Programme {
    let load = LoadProgramme::staircase(&[1.0, 0.7], 30.0, 10.0).unwrap();
    Programme::identification(load, duration_secs, 3)
}

fn run(plant: &Plant, programme: &Programme, seed: u64) -> Record {
    let sigmas = NoiseSpec::section_3_4()
        .resolve(&SignalMeans::base_load(plant))
        .unwrap();
    simulate(
        plant,
        programme,
        &Disturbances::none(),
        &[],
        &sigmas,
        seed,
        &IntegratorSettings::fast(),
    )
    .unwrap()
}

#[test]
fn same_seed_is_bit_identical_and_other_seed_changes_only_the_noise() {
    let plant = plant();
    let programme = open_loop(60.0);
    let a = run(&plant, &programme, 42);
    let b = run(&plant, &programme, 42);
    assert_eq!(a, b);
    let c = run(&plant, &programme, 43);
    assert_eq!(a.true_outputs, c.true_outputs);
    assert_eq!(a.commanded_inputs, c.commanded_inputs);
    for i in 0..6 {
        assert!(
            a.measured_outputs[i]
                .iter()
                .zip(&c.measured_outputs[i])
                .all(|(x, y)| x != y)
        );
    }
    assert_ne!(a.measured_inputs, c.measured_inputs);
}

#[test]
fn one_trajectory_serves_many_seeds() {
    let plant = plant();
    let programme = open_loop(60.0);
    let sigmas = NoiseSpec::section_3_4()
        .resolve(&SignalMeans::base_load(&plant))
        .unwrap();
    let traj = fault_free(&plant, &programme);
    assert_eq!(traj.len(), 600);
    let staged = measure(&traj, &[], &sigmas, 42).unwrap();
    assert_eq!(staged, run(&plant, &programme, 42));
    let columns = turbine::measure_signals(&traj, &[], &sigmas, 42).unwrap();
    for s in Signal::ALL {
        assert_eq!(columns[s.index()], staged.measured(s));
    }
}

#[test]
fn noise_has_the_section_3_4_standard_deviations_and_scales() {
    let plant = plant();
    let programme = open_loop(600.0);
    let traj = fault_free(&plant, &programme);
    let means = SignalMeans::from_trajectory(&traj);
    let expected = [0.05, 0.005, 5.0, 1000.0, 10.0, 0.5, 0.5, 0.05e6];
    for scale in [0.1, 3.0] {
        let sigmas = NoiseSpec::section_3_4()
            .scaled(scale)
            .resolve(&means)
            .unwrap();
        let record = measure(&traj, &[], &sigmas, 9).unwrap();
        for s in Signal::ALL {
            let (m, t) = (record.measured(s), record.noise_free(s));
            let var = m.iter().zip(t).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / m.len() as f64;
            let ratio = var.sqrt() / (scale * expected[s.index()]);
            assert!(
                (ratio - 1.0).abs() < 0.1,
                "{} at scale {scale}: {ratio}",
                s.name()
            );
        }
    }
    // Percent of the run mean.
    let mut spec = NoiseSpec::none().scaled(1.0);
    spec.levels[Signal::PE.index()] = NoiseLevel::PercentOfReference(1.0);
    let sigmas = spec.resolve(&means).unwrap();
    assert!((sigmas.sigma[Signal::PE.index()] - 0.01 * means.get(Signal::PE)).abs() < 1e-6);
    let record = measure(&traj, &[], &sigmas, 9).unwrap();
    assert_eq!(record.measured(Signal::POc), record.noise_free(Signal::POc));
}

#[test]
fn closed_loop_tracks_power_and_holds_the_isotherm() {
    let plant = plant();
    let load = LoadProgramme::staircase(&[0.9, 0.8], 120.0, 30.0).unwrap();
    let programme = Programme {
        operation: Operation::ClosedLoop(Supervisor::section_4b(&plant)),
        igv_excitation: None,
        fuel_excitation: None,
        ..Programme::open_loop(load, 600.0)
    };
    let record = run(&plant, &programme, 1);
    let n = record.len();
    let tail = n - 1000..n;
    let mean = |col: &[f64]| col[tail.clone()].iter().sum::<f64>() / tail.len() as f64;
    let p_e = mean(&record.true_outputs[5]);
    assert!((p_e / (0.8 * 41.89e6) - 1.0).abs() < 2e-3, "{p_e}");
    let t_ot = mean(&record.true_outputs[4]);
    assert!((t_ot - plant.isotherm_k()).abs() < 1.0, "{t_ot}");
    // The controller acted: the commanded IGV moved with the load.
    assert!(record.commanded_inputs[0][0] - record.commanded_inputs[0][n - 1] > 3.0);
    // Noise inside the loop is deterministic too.
    assert_eq!(record, run(&plant, &programme, 1));
    assert_ne!(record.true_outputs, run(&plant, &programme, 2).true_outputs);
    // Stage 1 alone refuses a closed loop.
    assert!(matches!(
        simulate_trajectory(
            &plant,
            &programme,
            &Disturbances::none(),
            &[],
            &IntegratorSettings::fast()
        ),
        Err(TurbineError::InvalidConfig { .. })
    ));
}

#[test]
fn disturbances_move_the_plant() {
    let plant = plant();
    let programme = Programme::open_loop(LoadProgramme::constant(1.0).unwrap(), 300.0);
    let settings = IntegratorSettings::fast();
    let clean =
        simulate_trajectory(&plant, &programme, &Disturbances::none(), &[], &settings).unwrap();
    let fouled = Disturbances {
        fouling_flow_offset: Profile::Step {
            at_secs: 10.0,
            value: -0.01,
        },
        fouling_eta_offset: Profile::Step {
            at_secs: 10.0,
            value: -0.01,
        },
        ..Disturbances::none()
    };
    let dirty = simulate_trajectory(&plant, &programme, &fouled, &[], &settings).unwrap();
    let last = clean.len() - 1;
    assert_eq!(clean.true_outputs[5][99], dirty.true_outputs[5][99]);
    assert!(
        dirty.true_outputs[5][last] < clean.true_outputs[5][last],
        "fouling costs power"
    );
    assert!(
        dirty.true_outputs[4][last] > clean.true_outputs[4][last],
        "and heats the exhaust"
    );
    let hot = Disturbances {
        t_amb_offset_k: Profile::Constant(2.0),
        grid_speed_offset_pu: Profile::Constant(0.001),
        p_amb_offset_pa: Profile::Constant(-50.0),
        ..Disturbances::none()
    };
    let warm = simulate_trajectory(&plant, &programme, &hot, &[], &settings).unwrap();
    assert!(
        warm.true_outputs[5][last] < clean.true_outputs[5][last],
        "hot day costs power"
    );
    assert!(warm.true_outputs[0][0] < clean.true_outputs[0][0]);
}

#[test]
fn invalid_configurations_are_typed_errors() {
    let plant = plant();
    let sigmas = NoiseSpec::section_3_4()
        .resolve(&SignalMeans::base_load(&plant))
        .unwrap();
    let mut programme = open_loop(f64::NAN);
    let err = simulate(
        &plant,
        &programme,
        &Disturbances::none(),
        &[],
        &sigmas,
        1,
        &IntegratorSettings::fast(),
    );
    assert!(matches!(err, Err(TurbineError::InvalidConfig { .. })));
    programme.duration_secs = 10.0;
    let bad = Disturbances {
        t_amb_offset_k: Profile::Sine {
            amplitude: 1.0,
            period_secs: 0.0,
            phase_rad: 0.0,
        },
        ..Disturbances::none()
    };
    let err = simulate(
        &plant,
        &programme,
        &bad,
        &[],
        &sigmas,
        1,
        &IntegratorSettings::fast(),
    );
    assert!(matches!(err, Err(TurbineError::InvalidConfig { .. })));
    let mut spec = PlantSpec::nominal();
    spec.v_in_m3 = -150.0;
    assert!(matches!(
        Plant::new(spec),
        Err(TurbineError::InvalidParameter { .. })
    ));
    let mut spec = PlantSpec::nominal();
    spec.base_eta_c = 1.1;
    assert!(matches!(
        Plant::new(spec),
        Err(TurbineError::InvalidParameter { .. })
    ));
    let mut spec = PlantSpec::nominal();
    spec.lhv_j_kg = f64::NAN;
    assert!(matches!(
        Plant::new(spec),
        Err(TurbineError::InvalidParameter { .. })
    ));
}

#[test]
fn fast_setting_scales_with_the_plant() {
    let plant = plant();
    assert_eq!(
        IntegratorSettings::fast_for(&plant),
        IntegratorSettings::fast()
    );
    let rate = plant.fastest_rate_per_secs();
    assert!(
        rate > 45.0 && rate < 70.0,
        "inlet plenum about 57 1/s: {rate}"
    );
    // A five times smaller exhaust plenum has a five times faster mode (-31 -> -157 1/s).
    let mut spec = PlantSpec::nominal();
    spec.v_ex_m3 = 60.0;
    let small = Plant::new(spec).unwrap();
    assert!(IntegratorSettings::fast_for(&small).sub_steps >= 9);
}
