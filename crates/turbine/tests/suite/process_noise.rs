//! The stochastic process disturbances of §4.1: their stationary law and correlation, the
//! independence of their streams, that they are off bit for bit at scale 0, that the record logs
//! them, and that each reaches the outputs with the sign the physics gives.
//!
//! Statistical checks run across `M` independent seeds at fixed sample indices, so every sample
//! is an exact draw of the stationary law (no correlation-time correction is needed). Each check
//! is two-sided at `ALPHA = 1e-6`; the 45 checks of the first two tests fail together with
//! probability at most 4.5e-5 when the processes are right (Bonferroni).

use statrs::distribution::{ChiSquared, ContinuousCDF, Normal};
use turbine::{
    Disturbances, IntegratorSettings, LoadProgramme, N_UNKNOWN_INPUTS, NoiseSpec, OuProcess, Plant,
    ProcessNoise, ProcessNoiseStream, Programme, SAMPLE_TIME_SECS, Signal, SignalMeans, Trajectory,
    UnknownInput, simulate, simulate_trajectory,
};

const ALPHA: f64 = 1e-6;
const N_SEEDS: usize = 4000;
/// The later sample index at which the law is checked again (60 s in).
const LATER_IDX: usize = 600;
const SCALE: f64 = 2.0;

fn z_quantile() -> f64 {
    Normal::standard().inverse_cdf(1.0 - ALPHA / 2.0)
}

/// `x(k)` of every input for `k = 0, LATER_IDX, LATER_IDX + 1`, one row per seed.
fn draws() -> Vec<[[f64; N_UNKNOWN_INPUTS]; 3]> {
    (0..N_SEEDS as u64)
        .map(|seed| {
            let noise = ProcessNoise::section_4_1(seed).scaled(SCALE);
            let mut stream = ProcessNoiseStream::new(&noise).unwrap().unwrap();
            let first = stream.values();
            for _ in 0..LATER_IDX {
                stream.advance();
            }
            let later = stream.values();
            stream.advance();
            [first, later, stream.values()]
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// Sample correlation of the pairs `(a_i, b_i)`.
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, mb) = (mean(a), mean(b));
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma) * (x - ma)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb) * (y - mb)).sum();
    cov / (va * vb).sqrt()
}

/// Fisher's z: `atanh(r)` is normal with mean `atanh(rho)` and variance `1 / (M - 3)`.
fn assert_correlation(r: f64, rho: f64, what: &str) {
    let band = z_quantile() / ((N_SEEDS - 3) as f64).sqrt();
    let z = r.atanh() - rho.atanh();
    assert!(
        z.abs() < band,
        "{what}: r = {r}, expected {rho} (z {z:e}, band {band:e})"
    );
}

fn column(rows: &[[[f64; N_UNKNOWN_INPUTS]; 3]], at: usize, input: usize) -> Vec<f64> {
    rows.iter().map(|r| r[at][input]).collect()
}

#[test]
fn stationary_mean_variance_and_lag_one_autocorrelation() {
    let rows = draws();
    let m = N_SEEDS as f64;
    let z = z_quantile();
    let chi2 = ChiSquared::new(m - 1.0).unwrap();
    let (chi_lo, chi_hi) = (
        chi2.inverse_cdf(ALPHA / 2.0),
        chi2.inverse_cdf(1.0 - ALPHA / 2.0),
    );
    for input in UnknownInput::ALL {
        let p = ProcessNoise::section_4_1(0).process(input);
        let sigma = SCALE * p.sigma;
        for at in [0, 1] {
            let x = column(&rows, at, input.index());
            let mu = mean(&x);
            assert!(
                mu.abs() < z * sigma / m.sqrt(),
                "{input:?} mean {mu} at {at}"
            );
            // (M - 1) s^2 / sigma^2 is chi-square with M - 1 degrees of freedom.
            let ss: f64 = x.iter().map(|v| (v - mu) * (v - mu)).sum();
            let stat = ss / (sigma * sigma);
            assert!(
                stat > chi_lo && stat < chi_hi,
                "{input:?} variance {} at {at}",
                ss / (m - 1.0)
            );
        }
        let a = (-SAMPLE_TIME_SECS / p.tau_secs).exp();
        let (later, next) = (
            column(&rows, 1, input.index()),
            column(&rows, 2, input.index()),
        );
        assert_correlation(correlation(&later, &next), a, &format!("{input:?} lag 1"));
        // And over the 600 samples in between: a^600 = exp(-60 s / tau).
        let first = column(&rows, 0, input.index());
        let rho = a.powi(LATER_IDX as i32);
        assert_correlation(
            correlation(&first, &later),
            rho,
            &format!("{input:?} lag 600"),
        );
    }
}

#[test]
fn streams_are_independent_across_inputs_and_seeds() {
    let rows = draws();
    for i in 0..N_UNKNOWN_INPUTS {
        for j in i + 1..N_UNKNOWN_INPUTS {
            let r = correlation(&column(&rows, 1, i), &column(&rows, 1, j));
            assert_correlation(r, 0.0, &format!("inputs {i} and {j}"));
        }
        // Seed s against seed s + 1 (pairs of neighbouring seeds).
        let x = column(&rows, 1, i);
        let r = correlation(&x[..N_SEEDS - 1], &x[1..]);
        assert_correlation(r, 0.0, &format!("input {i}, neighbouring seeds"));
    }
    // Different seeds give different values, the same seed the same.
    let stream = |seed| {
        ProcessNoiseStream::new(&ProcessNoise::section_4_1(seed))
            .unwrap()
            .unwrap()
            .values()
    };
    assert_eq!(stream(11), stream(11));
    assert!(stream(11).iter().zip(stream(12)).all(|(a, b)| *a != b));
}

fn plant() -> Plant {
    crate::common::nominal_plant()
}

fn programme(duration_secs: f64) -> Programme {
    let load = LoadProgramme::staircase(&[1.0, 0.8], 40.0, 10.0).unwrap();
    Programme::identification(load, duration_secs, 3)
}

#[test]
fn scale_zero_is_bit_identical_to_no_disturbances() {
    let plant = plant();
    let programme = programme(90.0);
    let sigmas = NoiseSpec::section_3_4()
        .resolve(&SignalMeans::base_load(&plant))
        .unwrap();
    let run = |disturbances: &Disturbances| {
        simulate(
            &plant,
            &programme,
            disturbances,
            &[],
            &sigmas,
            5,
            &IntegratorSettings::fast(),
        )
        .unwrap()
    };
    let off = run(&Disturbances::none());
    let scale_zero = Disturbances {
        process: ProcessNoise::section_4_1(99).scaled(0.0),
        ..Disturbances::none()
    };
    assert_eq!(run(&scale_zero), off);
    let mut zero_sigmas = ProcessNoise::section_4_1(99);
    for p in &mut zero_sigmas.processes {
        p.sigma = 0.0;
    }
    let zero_sigmas = Disturbances {
        process: zero_sigmas,
        ..Disturbances::none()
    };
    assert_eq!(run(&zero_sigmas), off);
    // The logged unknown inputs are the nominal ones.
    let spec = plant.spec();
    let nominal = [
        spec.t_amb_k,
        spec.p_amb_pa,
        spec.lhv_j_kg,
        50.0,
        spec.eta_burner,
    ];
    for (col, want) in off.unknown_inputs.iter().zip(nominal) {
        assert!(col.iter().all(|v| *v == want));
    }
    // And on, the outputs move.
    let on = Disturbances {
        process: ProcessNoise::section_4_1(99),
        ..Disturbances::none()
    };
    assert_ne!(run(&on).true_outputs, off.true_outputs);
}

/// One process on (at scale `scale`), the others off.
fn only(input: UnknownInput, seed: u64, scale: f64) -> Disturbances {
    let mut process = ProcessNoise::section_4_1(seed).scaled(scale);
    for other in UnknownInput::ALL {
        if other != input {
            process = process.with_process(
                other,
                OuProcess {
                    tau_secs: 1.0,
                    sigma: 0.0,
                },
            );
        }
    }
    Disturbances {
        process,
        ..Disturbances::none()
    }
}

fn trajectory(plant: &Plant, programme: &Programme, disturbances: &Disturbances) -> Trajectory {
    simulate_trajectory(
        plant,
        programme,
        disturbances,
        &[],
        &IntegratorSettings::fast(),
    )
    .unwrap()
}

#[test]
fn the_record_logs_the_process_values() {
    let plant = plant();
    let programme = programme(30.0);
    let disturbances = Disturbances {
        process: ProcessNoise::section_4_1(21).scaled(3.0),
        ..Disturbances::none()
    };
    let traj = trajectory(&plant, &programme, &disturbances);
    let mut stream = ProcessNoiseStream::new(&disturbances.process)
        .unwrap()
        .unwrap();
    let spec = plant.spec();
    for k in 0..traj.len() {
        let [t_amb, p_amb, lhv, grid, eta_b] = stream.values();
        let logged: Vec<f64> = traj.unknown_inputs.iter().map(|c| c[k]).collect();
        assert_eq!(logged[0], spec.t_amb_k + t_amb, "{k}");
        assert_eq!(logged[1], spec.p_amb_pa + p_amb, "{k}");
        assert!((logged[2] / spec.lhv_j_kg - 1.0 - lhv).abs() < 1e-15, "{k}");
        assert!((logged[3] / 50.0 - 1.0 - grid).abs() < 1e-15, "{k}");
        assert!(
            (logged[4] - (spec.eta_burner * (1.0 + eta_b)).min(1.0)).abs() < 1e-15,
            "{k}"
        );
        stream.advance();
    }
}

#[test]
fn each_disturbance_reaches_the_outputs_with_the_expected_sign() {
    let plant = plant();
    let load = LoadProgramme::constant(0.9).unwrap();
    let programme = Programme::open_loop(load, 600.0);
    let clean = trajectory(&plant, &programme, &Disturbances::none());
    // (input, output, sign): a hot day costs power; ambient pressure raises the inlet pressure;
    // a richer gas and a better flame heat the exhaust and raise the power; a faster grid spins
    // the compressor faster and raises its delivery pressure.
    let cases = [
        (UnknownInput::AmbientTemperature, Signal::PE, -1.0),
        (UnknownInput::AmbientPressure, Signal::PIc, 1.0),
        (UnknownInput::FuelLhv, Signal::TOt, 1.0),
        (UnknownInput::GridFrequency, Signal::POc, 1.0),
        (UnknownInput::CombustionEfficiency, Signal::PE, 1.0),
    ];
    for (input, output, sign) in cases {
        let traj = trajectory(&plant, &programme, &only(input, 8, 3.0));
        let o = output.output_idx().unwrap();
        let deviation: Vec<f64> = traj.true_outputs[o]
            .iter()
            .zip(&clean.true_outputs[o])
            .map(|(a, b)| a - b)
            .collect();
        let x = &traj.unknown_inputs[input.index()];
        let r = correlation(x, &deviation);
        eprintln!("{input:?} -> {}: correlation {r}", output.name());
        assert!(
            sign * r > 0.8,
            "{input:?} -> {}: correlation {r}",
            output.name()
        );
    }
}
