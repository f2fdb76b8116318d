//! Each fault kind changes exactly the signal it names, from its onset on.

use crate::common::{ALL_KINDS, fault_free};
use turbine::{
    Actuator, Disturbances, Fault, FaultKind, FaultSize, FaultTarget, IntegratorSettings,
    LoadProgramme, NoiseSpec, Plant, Programme, Record, ResolvedFault, Signal, SignalMeans,
    measure, simulate, simulate_trajectory,
};

const ONSET_SECS: f64 = 20.0;
const ONSET_IDX: usize = 200;

fn setup() -> (Plant, Programme) {
    let plant = crate::common::nominal_plant();
    let load = LoadProgramme::constant(0.8).unwrap();
    (plant, Programme::identification(load, 40.0, 2))
}

fn record(plant: &Plant, programme: &Programme, faults: &[ResolvedFault]) -> Record {
    let sigmas = NoiseSpec::section_3_4()
        .resolve(&SignalMeans::base_load(plant))
        .unwrap();
    simulate(
        plant,
        programme,
        &Disturbances::none(),
        faults,
        &sigmas,
        5,
        &IntegratorSettings::fast(),
    )
    .unwrap()
}

fn fault(target: FaultTarget, kind: FaultKind, size: FaultSize) -> Fault {
    Fault {
        target,
        kind,
        onset_secs: ONSET_SECS,
        end_secs: None,
        size,
    }
}

#[test]
fn sensor_faults_change_only_their_signal_from_the_onset() {
    let (plant, programme) = setup();
    let healthy = record(&plant, &programme, &[]);
    let traj = fault_free(&plant, &programme);
    let means = SignalMeans::from_trajectory(&traj);
    for signal in Signal::ALL {
        for kind in ALL_KINDS {
            let size = if kind == FaultKind::StuckAt {
                FaultSize::Absolute(0.0)
            } else {
                FaultSize::PercentOfMean(1.0)
            };
            let f = fault(FaultTarget::Sensor(signal), kind, size)
                .resolve(&means)
                .unwrap();
            let faulty = record(&plant, &programme, &[f]);
            assert_eq!(faulty.true_outputs, healthy.true_outputs);
            assert_eq!(faulty.commanded_inputs, healthy.commanded_inputs);
            for other in Signal::ALL {
                let (a, b) = (faulty.measured(other), healthy.measured(other));
                if other == signal {
                    assert_eq!(
                        a[..ONSET_IDX],
                        b[..ONSET_IDX],
                        "{kind:?} on {}",
                        signal.name()
                    );
                    assert!(
                        a[ONSET_IDX + 1..]
                            .iter()
                            .zip(&b[ONSET_IDX + 1..])
                            .all(|(x, y)| x != y)
                    );
                } else {
                    assert_eq!(
                        a,
                        b,
                        "{kind:?} on {} leaked into {}",
                        signal.name(),
                        other.name()
                    );
                }
            }
            assert_eq!(
                faulty.fault_active[0].iter().position(|x| *x),
                Some(ONSET_IDX)
            );
            if kind == FaultKind::StuckAt {
                let m = faulty.measured(signal);
                assert!(m[ONSET_IDX..].iter().all(|v| *v == m[ONSET_IDX]));
                assert_eq!(m[ONSET_IDX], faulty.noise_free(signal)[ONSET_IDX]);
            }
            if kind == FaultKind::Bias {
                let k = ONSET_IDX + 50;
                let shift = faulty.measured(signal)[k] - healthy.measured(signal)[k];
                assert!(
                    (shift - 0.01 * means.get(signal).abs()).abs() < 1e-6 * means.get(signal).abs()
                );
            }
        }
    }
}

#[test]
fn actuator_faults_change_the_plant_but_not_the_logged_input() {
    let (plant, programme) = setup();
    let healthy = record(&plant, &programme, &[]);
    let means = SignalMeans::base_load(&plant);
    for actuator in [Actuator::Igv, Actuator::Fuel] {
        for kind in ALL_KINDS {
            let size = if kind == FaultKind::StuckAt {
                FaultSize::Absolute(0.0)
            } else {
                FaultSize::PercentOfMean(2.0)
            };
            let f = fault(FaultTarget::Actuator(actuator), kind, size)
                .resolve(&means)
                .unwrap();
            let faulty = record(&plant, &programme, &[f]);
            let name = format!("{kind:?} on {actuator:?}");
            assert_eq!(faulty.commanded_inputs, healthy.commanded_inputs, "{name}");
            assert_eq!(faulty.measured_inputs, healthy.measured_inputs, "{name}");
            let col = match actuator {
                Actuator::Igv => 0,
                Actuator::Fuel => 1,
            };
            let (a, b) = (
                &faulty.actuator_positions[col],
                &healthy.actuator_positions[col],
            );
            assert_eq!(a[..=ONSET_IDX], b[..=ONSET_IDX], "{name}");
            assert!(
                a[ONSET_IDX + 1..]
                    .iter()
                    .zip(&b[ONSET_IDX + 1..])
                    .any(|(x, y)| x != y),
                "{name}"
            );
            assert_eq!(
                faulty.actuator_positions[1 - col],
                healthy.actuator_positions[1 - col],
                "{name}"
            );
            for i in 0..6 {
                assert_eq!(
                    faulty.true_outputs[i][..=ONSET_IDX],
                    healthy.true_outputs[i][..=ONSET_IDX]
                );
            }
            assert_ne!(
                faulty.true_outputs[5], healthy.true_outputs[5],
                "{name} moves P_e"
            );
        }
    }
}

#[test]
fn faults_end_and_actuator_faults_stay_out_of_measure() {
    let (plant, programme) = setup();
    let means = SignalMeans::base_load(&plant);
    let bias = Fault {
        end_secs: Some(30.0),
        ..fault(
            FaultTarget::Sensor(Signal::POt),
            FaultKind::Bias,
            FaultSize::Absolute(100.0),
        )
    }
    .resolve(&means)
    .unwrap();
    let healthy = record(&plant, &programme, &[]);
    let faulty = record(&plant, &programme, &[bias]);
    let (a, b) = (faulty.measured(Signal::POt), healthy.measured(Signal::POt));
    assert!((a[250] - b[250] - 100.0).abs() < 1e-9);
    assert_eq!(a[300..], b[300..]);
    let igv = fault(
        FaultTarget::Actuator(Actuator::Igv),
        FaultKind::Bias,
        FaultSize::Absolute(1.0),
    )
    .resolve(&means)
    .unwrap();
    let traj = fault_free(&plant, &programme);
    let sigmas = NoiseSpec::none().resolve(&means).unwrap();
    assert!(measure(&traj, &[igv], &sigmas, 1).is_err());
    assert!(
        simulate_trajectory(
            &plant,
            &programme,
            &Disturbances::none(),
            &[bias],
            &IntegratorSettings::fast()
        )
        .is_err()
    );
}

/// Sample indices in the bursts of a fault with onset `ONSET_IDX`, period and on-time in samples.
fn in_burst(k: usize, period: usize, on: usize) -> bool {
    k >= ONSET_IDX && (k - ONSET_IDX) % period < on
}

#[test]
fn intermittent_faults_act_exactly_in_their_bursts() {
    let (plant, programme) = setup();
    let healthy = record(&plant, &programme, &[]);
    let means = SignalMeans::base_load(&plant);
    // Period 3 s (30 samples), duty 0.2 (6 samples on).
    let kind = FaultKind::Intermittent {
        period_secs: 3.0,
        duty: 0.2,
    };
    let sensor = fault(
        FaultTarget::Sensor(Signal::POt),
        kind,
        FaultSize::Absolute(-150.0),
    )
    .resolve(&means)
    .unwrap();
    let faulty = record(&plant, &programme, &[sensor]);
    let (a, b) = (faulty.measured(Signal::POt), healthy.measured(Signal::POt));
    for k in 0..faulty.len() {
        let on = in_burst(k, 30, 6);
        assert_eq!(faulty.fault_active[0][k], on, "flag at {k}");
        let shift = a[k] - b[k];
        if on {
            assert!((shift + 150.0).abs() < 1e-9, "{k}: {shift}");
        } else {
            assert_eq!(shift, 0.0, "{k}");
        }
    }
    assert_eq!(faulty.true_outputs, healthy.true_outputs);
    // On an actuator, the plant follows the bursts: the fuel target is biased only while on.
    let actuator = fault(
        FaultTarget::Actuator(Actuator::Fuel),
        kind,
        FaultSize::PercentOfMean(3.0),
    )
    .resolve(&means)
    .unwrap();
    let faulty = record(&plant, &programme, &[actuator]);
    assert_eq!(faulty.commanded_inputs, healthy.commanded_inputs);
    let (a, b) = (
        &faulty.actuator_positions[1],
        &healthy.actuator_positions[1],
    );
    assert_eq!(a[..=ONSET_IDX], b[..=ONSET_IDX]);
    for k in ONSET_IDX..faulty.len() - 1 {
        assert_eq!(faulty.fault_active[0][k], in_burst(k, 30, 6), "flag at {k}");
        // The fuel flow rises during a burst and falls back towards the healthy flow after it.
        let (rise, next_rise) = (a[k] - b[k], a[k + 1] - b[k + 1]);
        if in_burst(k, 30, 6) {
            assert!(next_rise > rise, "{k}: {rise} -> {next_rise}");
        } else if rise > 1e-9 {
            assert!(next_rise < rise, "{k}: {rise} -> {next_rise}");
        }
    }
}

#[test]
fn negative_bias_and_drift_sizes_shift_and_ramp_down() {
    let (plant, programme) = setup();
    let healthy = record(&plant, &programme, &[]);
    let means = SignalMeans::base_load(&plant);
    let size = FaultSize::PercentOfMean(-1.0);
    let bias = fault(FaultTarget::Sensor(Signal::TOt), FaultKind::Bias, size)
        .resolve(&means)
        .unwrap();
    let drift = fault(FaultTarget::Sensor(Signal::POc), FaultKind::Drift, size)
        .resolve(&means)
        .unwrap();
    let faulty = record(&plant, &programme, &[bias, drift]);
    let k = ONSET_IDX + 50;
    let t_ot_shift = faulty.measured(Signal::TOt)[k] - healthy.measured(Signal::TOt)[k];
    let want = -0.01 * means.get(Signal::TOt);
    assert!((t_ot_shift - want).abs() < 1e-9, "{t_ot_shift} vs {want}");
    let p_oc_shift = faulty.measured(Signal::POc)[k] - healthy.measured(Signal::POc)[k];
    let want = -0.01 * means.get(Signal::POc) * 5.0;
    assert!(
        (p_oc_shift - want).abs() < 1e-6 * want.abs(),
        "{p_oc_shift} vs {want}"
    );
    // On the IGV actuator a negative bias closes the vanes.
    let igv = fault(FaultTarget::Actuator(Actuator::Igv), FaultKind::Bias, size)
        .resolve(&means)
        .unwrap();
    let faulty = record(&plant, &programme, &[igv]);
    let closing = faulty.actuator_positions[0][k] - healthy.actuator_positions[0][k];
    assert!((closing + 0.84).abs() < 1e-3, "{closing}");
}
