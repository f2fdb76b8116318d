//! Step responses of §3.5, islanded operation, long excited operation and typed failures.

use crate::common::at_base_load;
use turbine::{
    ActuatorTargets, Connection, Disturbances, Exogenous, IntegratorSettings, LoadProgramme, Plant,
    PlantSpec, Programme, Stepper, TurbineError, Unphysical, simulate_trajectory,
};

/// Sensed outputs after holding `targets` from the base-load steady state, at the given times.
fn step_response(plant: &Plant, targets: ActuatorTargets, times_secs: &[f64]) -> Vec<[f64; 6]> {
    let exo = Exogenous::nominal(plant.spec());
    let (stepper, mut state, _) =
        at_base_load(plant, IntegratorSettings::spec_default(), Connection::Grid);
    let mut out = Vec::new();
    for t in times_secs {
        while state.time_secs() < t - 1e-9 {
            stepper.step(&mut state, &targets, &exo).unwrap();
        }
        out.push(state.plant.readings());
    }
    out
}

#[test]
fn fuel_step_raises_power_fast_and_exhaust_temperature_slowly() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let m_f0 = plant.calibration().m_f0_kg_s;
    let targets = ActuatorTargets {
        igv_deg: 84.0,
        fuel_kg_s: 1.05 * m_f0,
    };
    let y = step_response(&plant, targets, &[1.5, 2.0, 9.0, 59.0]);
    // P_e 41.89 -> 44.62 MW within about 1 s (valve, manifold, plenum and transducer lags).
    let p_e = y[0][5] / 1e6;
    assert!((p_e - 44.62).abs() < 0.05, "P_e after 1.5 s: {p_e}");
    let dp_oc = (y[3][1] - 12.2397e5) / 1e5;
    assert!((dp_oc - 0.16).abs() < 0.02, "p_oc rise {dp_oc} bar");
    // Sensed T_ot: 7 K in 2 s, 17 K in 9 s, 21 K in 59 s (shield and heat soak).
    let rise: Vec<f64> = [1, 2, 3].iter().map(|i| y[*i][4] - 819.15).collect();
    for (got, want) in rise.iter().zip([7.0, 17.0, 21.0]) {
        assert!((got / want - 1.0).abs() < 0.1, "T_ot rise {got} vs {want}");
    }
}

#[test]
fn igv_closure_raises_exhaust_temperature() {
    let plant = crate::common::nominal_plant();
    let targets = ActuatorTargets {
        igv_deg: 81.0,
        fuel_kg_s: plant.calibration().m_f0_kg_s,
    };
    let y = step_response(&plant, targets, &[1.0, 59.0]);
    let late = y[1];
    // §3.5: p_oc -0.27 bar, p_ic +0.57 mbar, T_ot +13 K, P_e +0.37 MW transient then +0.09 MW.
    let dp_oc = (late[1] - 12.2397e5) / 1e5;
    assert!((dp_oc + 0.27).abs() < 0.02, "p_oc {dp_oc} bar");
    let dp_ic = (late[0] - 1.00325e5) / 100.0;
    assert!((dp_ic - 0.57).abs() < 0.05, "p_ic {dp_ic} mbar");
    let dt_ot = late[4] - 819.15;
    assert!((dt_ot - 13.0).abs() < 1.5, "T_ot {dt_ot} K");
    let transient = (y[0][5] - 41.89e6) / 1e6;
    let settled = (late[5] - 41.89e6) / 1e6;
    assert!(
        transient > 0.2 && transient < 0.45,
        "P_e transient {transient} MW"
    );
    assert!((settled - 0.09).abs() < 0.03, "P_e settled {settled} MW");
}

#[test]
fn islanded_shaft_slows_down_under_extra_load() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let mut exo = Exogenous::nominal(plant.spec());
    let (stepper, mut state, base) =
        at_base_load(&plant, IntegratorSettings::fast(), Connection::Islanded);
    let targets = ActuatorTargets {
        igv_deg: 84.0,
        fuel_kg_s: base.m_f_kg_s,
    };
    exo.load_w = 41.89e6 + 1.0e6;
    let first = stepper.step(&mut state, &targets, &exo).unwrap();
    assert_eq!(first.point.p_e_sensed_w, exo.load_w);
    for _ in 0..9 {
        stepper.step(&mut state, &targets, &exo).unwrap();
    }
    // 1 MW deficit on 2 H S_b = 500 MJ: about -0.002 p.u./s, slightly damped by the turbine.
    let dn = state.plant.speed_pu - 1.0;
    assert!(dn < -0.0015 && dn > -0.0022, "{dn}");
}

#[test]
fn fuel_cut_is_a_typed_flame_out_and_state_is_kept() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let exo = Exogenous::nominal(plant.spec());
    let (stepper, mut state, _) =
        at_base_load(&plant, IntegratorSettings::fast(), Connection::Grid);
    let targets = ActuatorTargets {
        igv_deg: 84.0,
        fuel_kg_s: 0.0,
    };
    let err = (0..100)
        .find_map(|_| stepper.step(&mut state, &targets, &exo).err())
        .unwrap();
    assert!(matches!(
        err,
        TurbineError::Unphysical {
            what: Unphysical::FlameOut { .. },
            ..
        }
    ));
    assert!(state.plant.to_array().iter().all(|v| v.is_finite()));
}

#[test]
fn overfuelling_with_closed_igv_is_a_typed_surge() {
    let plant = crate::common::nominal_plant();
    let exo = Exogenous::nominal(plant.spec());
    let (stepper, mut state, base) =
        at_base_load(&plant, IntegratorSettings::fast(), Connection::Grid);
    // No steady state exists beyond about 1.5 x base fuel at 57 deg: the speed line tops out.
    let targets = ActuatorTargets {
        igv_deg: 57.0,
        fuel_kg_s: 2.0 * base.m_f_kg_s,
    };
    let err = (0..600)
        .find_map(|_| stepper.step(&mut state, &targets, &exo).err())
        .unwrap();
    assert!(
        matches!(
            err,
            TurbineError::Unphysical {
                what: Unphysical::Surge { margin },
                t_secs,
            } if margin <= 0.0 && t_secs > 0.0
        ),
        "{err:?}"
    );
}

#[test]
fn invalid_targets_and_exogenous_values_are_typed_errors() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let exo = Exogenous::nominal(plant.spec());
    let (stepper, mut state, _) =
        at_base_load(&plant, IntegratorSettings::fast(), Connection::Grid);
    let bad_targets = [
        (f64::NAN, 2.0),
        (90.0, 2.0),
        (20.0, 2.0),
        (84.0, -0.1),
        (84.0, f64::INFINITY),
    ];
    for (igv_deg, fuel_kg_s) in bad_targets {
        let targets = ActuatorTargets { igv_deg, fuel_kg_s };
        assert!(matches!(
            stepper.step(&mut state, &targets, &exo),
            Err(TurbineError::InvalidInput { .. })
        ));
    }
    let targets = ActuatorTargets {
        igv_deg: 84.0,
        fuel_kg_s: 2.7,
    };
    let mut bad_exo = exo;
    bad_exo.t_amb_k = f64::NAN;
    assert!(matches!(
        stepper.step(&mut state, &targets, &bad_exo),
        Err(TurbineError::InvalidInput { .. })
    ));
    assert_eq!(state.sample_idx, 0, "failed steps do not advance the state");
    assert!(Stepper::new(&plant, IntegratorSettings::rk4(0), Connection::Grid).is_err());
}

#[test]
fn twenty_four_hours_of_excited_operation_stay_physical() {
    let plant = Plant::new(PlantSpec::nominal()).unwrap();
    let loads = [1.0, 0.8, 0.6, 0.4, 0.2, 0.5, 0.9, 0.7, 0.3, 1.0];
    let one_cycle = LoadProgramme::staircase(&loads, 3600.0 * 2.4 - 60.0, 60.0).unwrap();
    let programme = Programme::identification(one_cycle, 24.0 * 3600.0, 5);
    let disturbances = Disturbances {
        t_amb_offset_k: turbine::Profile::Sine {
            amplitude: 2.0,
            period_secs: 6.0 * 3600.0,
            phase_rad: 0.0,
        },
        p_amb_offset_pa: turbine::Profile::Sine {
            amplitude: 50.0,
            period_secs: 4.0 * 3600.0,
            phase_rad: 1.0,
        },
        ..Disturbances::none()
    };
    let traj = simulate_trajectory(
        &plant,
        &programme,
        &disturbances,
        &[],
        &IntegratorSettings::fast(),
    )
    .unwrap();
    assert_eq!(traj.len(), 864_000);
    let ranges = [
        (0.98e5, 1.02e5),
        (6.0e5, 14.0e5),
        (1.01e5, 1.05e5),
        (500.0, 680.0),
        (600.0, 880.0),
        (0.0, 50.0e6),
    ];
    for (col, (lo, hi)) in traj.true_outputs.iter().zip(ranges) {
        assert!(
            col.iter().all(|v| v.is_finite() && *v > lo && *v < hi),
            "range {lo}..{hi}"
        );
    }
    assert!(
        traj.actuator_positions[0]
            .iter()
            .all(|a| (34.0..=86.0).contains(a))
    );
    assert!(
        traj.actuator_positions[1]
            .iter()
            .all(|f| *f > 0.5 && *f < 3.5)
    );
}
