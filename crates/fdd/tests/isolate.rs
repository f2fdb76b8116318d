//! Integration tests of fault isolation (issue 14): signatures from the model, isolability, the
//! `signature` and `glr` schemes on a simulated linear plant with known fault directions.
//!
//! The plant is the model itself in the innovations form of method.md §2 (`x(t+1) = A x + B u +
//! E d`, `y = C x + d`), so the fault directions `R1 = B e_l` (actuator), `R2 = e_k` (sensor) are
//! exact and every deviation of a decision comes from the noise or the scheme.

use fdd::evaluate::{Detector, ThresholdCalibration, ThresholdRule, Thresholds, Window};
use fdd::isolate::{
    BankConfig, Decision, EstimatorConfig, FaultResponse, GainKind, Glr, GlrCalibration,
    IncidenceMatrix, IncidenceRule, Isolability, IsolabilityConfig, Isolator, MarginRule,
    NoiseCalibration, NotIsolable, SignatureConfig, SignatureIsolator, SizeEstimator,
    StructuredBank, Verdict,
};
use fdd::model::MimoArmax;
use fdd::observer::{
    FaultDirections, FaultSignal, InputFaultKind, ResidualGenerator, classical, dead_beat,
    decoupled_for_region, default_poles,
};
use fdd::realise::{StateSpace, realise};
use fdd::stats::{Class, ConfusionMatrix, Decided};
use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

const M: usize = 3;
const R: usize = 2;
/// Record length, first inspected sample, fault onset.
const N: usize = 700;
const T0: usize = 100;
const ONSET: usize = 400;
/// Isolation window and onset lags.
const WINDOW: usize = 200;
const LAG: usize = 10;

/// `[q_k1, q_k2]` (stable) and `[p_kl,1, p_kl,2]` of a plant with distinct input directions.
const Q_COEFFS: [[f64; 2]; M] = [[-1.2, 0.5], [-1.0, 0.4], [-0.8, 0.3]];
const P_COEFFS: [[[f64; 2]; R]; M] = [
    [[0.8, 0.3], [-0.5, 0.4]],
    [[0.3, 0.2], [0.6, -0.2]],
    [[-0.4, 0.5], [0.5, 0.3]],
];

/// Diagonal `Q`, white innovations (`D = I`), `Λ = I`; `parallel_inputs` makes input 2 act as
/// half of input 1 (`P e_2 = 0.5 P e_1`), so their signatures are parallel.
fn model(parallel_inputs: bool) -> MimoArmax {
    let diag =
        |f: &dyn Fn(usize) -> f64| DMatrix::from_fn(M, M, |r, c| if r == c { f(r) } else { 0.0 });
    let q = (0..2).map(|j| diag(&|k| Q_COEFFS[k][j])).collect();
    let p = (0..2)
        .map(|j| {
            DMatrix::from_fn(M, R, |k, l| {
                if parallel_inputs && l == 1 {
                    0.5 * P_COEFFS[k][0][j]
                } else {
                    P_COEFFS[k][l][j]
                }
            })
        })
        .collect();
    let d = vec![vec![DMatrix::zeros(M, M), DMatrix::zeros(M, M)]];
    MimoArmax::new(q, p, d, vec![DMatrix::identity(M, M)]).unwrap()
}

/// A step fault of `size` on `signal` from `ONSET` on.
#[derive(Clone, Copy)]
struct Fault {
    signal: FaultSignal,
    size: f64,
}

/// Residuals of `generator` on a record of the plant `sys` (PRBS inputs, white innovations of
/// std `noise_std`, seed `seed`), with an optional fault.
fn residuals(
    sys: &StateSpace,
    generator: &ResidualGenerator,
    noise_std: f64,
    seed: u64,
    fault: Option<Fault>,
) -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let u = DMatrix::from_fn(N, R, |_, _| if rng.random::<bool>() { 1.0 } else { -1.0 });
    let d = DMatrix::from_fn(N, M, |_, _| {
        noise_std * rng.sample::<f64, _>(StandardNormal)
    });
    let e = sys.e(0).unwrap();
    let mut x = DVector::zeros(sys.n_states());
    let mut y = DMatrix::zeros(N, M);
    for t in 0..N {
        let mut u_plant = u.row(t).transpose();
        let d_t = d.row(t).transpose();
        let mut y_t = sys.c() * &x + &d_t;
        if let Some(f) = fault
            && t >= ONSET
        {
            match f.signal {
                FaultSignal::Sensor(k) => y_t[k] += f.size,
                FaultSignal::Actuator(l) => u_plant[l] += f.size,
                _ => unreachable!("only sensor and actuator faults are simulated"),
            }
        }
        y.row_mut(t).copy_from(&y_t.transpose());
        x = sys.a() * &x + sys.b() * u_plant + e * d_t;
    }
    generator.run(&u, &y).unwrap()
}

/// The `glr` scheme of `response`: noise model from `noise_records`, margin and variance
/// inflation from `margin_records` (pseudo-alarm at `ONSET`), `D = max_lag` onset lags.
fn calibrated_glr(
    response: &FaultResponse,
    noise_records: &[DMatrix<f64>],
    margin_records: &[DMatrix<f64>],
    max_lag: usize,
    rule: MarginRule,
) -> Glr {
    let mut noise_cal = NoiseCalibration::new(M).unwrap();
    for r in noise_records {
        noise_cal.add_record(r, Window::new(T0, N - T0)).unwrap();
    }
    let config = EstimatorConfig {
        window_samples: WINDOW,
        max_onset_lag: max_lag,
        confidence: 0.95,
    };
    let estimator =
        SizeEstimator::new(response, noise_cal.noise_model().unwrap(), &config).unwrap();
    let mut cal = GlrCalibration::new(&estimator, 1).unwrap();
    for r in margin_records {
        cal.add_record(&estimator, r, ONSET).unwrap();
    }
    cal.glr(estimator, &rule).unwrap()
}

/// Everything calibrated for one plant and design.
struct Setup {
    sys: StateSpace,
    generator: ResidualGenerator,
    response: FaultResponse,
    glr: Glr,
    signature: SignatureIsolator,
    detector: Detector,
    noise_std: f64,
}

fn setup(parallel_inputs: bool, noise_std: f64, n_cal: u64) -> Setup {
    let sys = realise(&model(parallel_inputs)).unwrap();
    let generator = classical(&sys, &default_poles(sys.n_states())).unwrap();
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let response = FaultResponse::from_generator(&generator, &faults, WINDOW + LAG).unwrap();
    let cal: Vec<DMatrix<f64>> = (0..n_cal)
        .map(|seed| residuals(&sys, &generator, noise_std, 1000 + seed, None))
        .collect();
    let window = Window::new(T0, N - T0);
    let rule = MarginRule {
        alpha: 0.1,
        kappa: 0.0,
    };
    let glr = calibrated_glr(&response, &cal, &cal, LAG, rule);
    let bank = StructuredBank::new(&sys, &generator, &BankConfig::standard()).unwrap();
    let mut firing_cal = ThresholdCalibration::new();
    for r in &cal {
        firing_cal
            .add_record(&bank.run(r).unwrap(), window)
            .unwrap();
    }
    let firing = firing_cal
        .thresholds(&ThresholdRule::KSigma { k: 5.0 })
        .unwrap();
    let detector = Detector::new(
        Thresholds::fixed(firing.mean()[..M].to_vec(), firing.tau()[..M].to_vec()).unwrap(),
        1,
    )
    .unwrap();
    let config = SignatureConfig {
        window_samples: WINDOW,
        ..SignatureConfig::standard()
    };
    let signature =
        SignatureIsolator::new(bank, &response, firing, glr.estimator().clone(), config).unwrap();
    Setup {
        sys,
        generator,
        response,
        glr,
        signature,
        detector,
        noise_std,
    }
}

impl Setup {
    fn run(&self, seed: u64, fault: Option<Fault>) -> DMatrix<f64> {
        residuals(&self.sys, &self.generator, self.noise_std, seed, fault)
    }

    fn alarm(&self, r: &DMatrix<f64>) -> Option<usize> {
        self.detector
            .first_alarm(r, Window::new(T0, N - T0))
            .unwrap()
    }
}

/// The five hypotheses in the order of `FaultDirections::all`.
fn signals() -> Vec<FaultSignal> {
    (0..M)
        .map(FaultSignal::Sensor)
        .chain((0..R).map(FaultSignal::Actuator))
        .collect()
}

#[test]
fn both_schemes_isolate_every_single_fault_at_high_snr_and_glr_sizes_within_one_percent() {
    let setup = setup(false, 1e-4, 30);
    let mut confusion = ConfusionMatrix::new(M + R);
    let mut n_runs = 0;
    for seed in 0..4 {
        for (j, &signal) in signals().iter().enumerate() {
            let size = if seed % 2 == 0 { 0.5 } else { -0.3 };
            let r = setup.run(seed, Some(Fault { signal, size }));
            let alarm = setup
                .alarm(&r)
                .expect("a fault of 3000 noise std is detected");
            assert!((ONSET..=ONSET + 2).contains(&alarm), "alarm at {alarm}");
            let glr = setup.glr.isolate(&r, alarm).unwrap();
            assert_eq!(
                glr.verdict,
                Verdict::Fault(j),
                "glr, fault {j}, seed {seed}"
            );
            let rel = (glr.size.value - size).abs() / size.abs();
            assert!(
                rel < 0.01,
                "glr size {} for {size} (fault {j})",
                glr.size.value
            );
            assert!(glr.size.std_error > 0.0 && glr.size.std_error < 0.01 * size.abs());
            assert_eq!(glr.size.onset_idx, ONSET, "fitted onset, fault {j}");
            let sig = setup.signature.isolate(&r, alarm).unwrap();
            assert_eq!(
                sig.verdict,
                Verdict::Fault(j),
                "signature, fault {j}, seed {seed}"
            );
            assert!((sig.size.value - size).abs() < 0.01 * size.abs());
            for decision in [glr, sig] {
                let decided = decision
                    .hypothesis()
                    .map_or(Decided::Unknown, Decided::Fault);
                confusion.add(Class::Fault(j), decided).unwrap();
                n_runs += 1;
            }
        }
    }
    // Fault-free runs: no alarm means "no fault".
    for seed in 100..104 {
        let r = setup.run(seed, None);
        let decided = match setup.alarm(&r) {
            None => Decided::NoFault,
            Some(alarm) => setup
                .glr
                .isolate(&r, alarm)
                .unwrap()
                .hypothesis()
                .map_or(Decided::Unknown, Decided::Fault),
        };
        confusion.add(Class::NoFault, decided).unwrap();
        n_runs += 1;
    }
    assert_eq!(confusion.n_runs(), n_runs);
    let row_sum: u64 = confusion
        .classes()
        .into_iter()
        .map(|c| confusion.row_total(c))
        .sum();
    assert_eq!(row_sum, n_runs);
    for j in 0..M + R {
        assert_eq!(confusion.count(Class::Fault(j), Decided::Fault(j)), 8);
    }
}

#[test]
fn diagonal_q_gives_an_identity_signature_for_the_sensor_faults() {
    let sys = realise(&model(false)).unwrap();
    let sensors: Vec<FaultSignal> = (0..M).map(FaultSignal::Sensor).collect();
    let faults = FaultDirections::new(&sys, &sensors).unwrap();
    let designs = [
        classical(&sys, &default_poles(sys.n_states())).unwrap(),
        dead_beat(&sys).unwrap(),
        decoupled_for_region(&sys, 0).unwrap(),
    ];
    for generator in &designs {
        let response = FaultResponse::from_generator(generator, &faults, 50).unwrap();
        for kind in [GainKind::Static, GainKind::Peak] {
            let incidence =
                IncidenceMatrix::new(&response, kind, &IncidenceRule::standard()).unwrap();
            for i in 0..M {
                for j in 0..M {
                    assert_eq!(incidence.fires(i, j), i == j, "entry ({i}, {j})");
                    if i != j {
                        assert!(incidence.gains()[(i, j)] < 1e-12);
                    }
                }
            }
        }
        // The static gain of sensor k on residual k is Q_kk(1) / D_K,kk(1).
        let dc = response.dc_gain();
        assert!(dc.iter().all(|v| v.is_finite()));
        let isolability = Isolability::new(
            &IncidenceMatrix::new(&response, GainKind::Static, &IncidenceRule::standard()).unwrap(),
            &response,
            None,
            &IsolabilityConfig::standard(),
        )
        .unwrap();
        for h in isolability.hypotheses() {
            assert!(h.structurally_isolable && h.directionally_isolable, "{h:?}");
        }
    }
    // Dead-beat: r = Q(z) y - P(z) u, so the sensor-k step response on residual k is the step
    // response of Q_kk: 1, 1 + q_k1, 1 + q_k1 + q_k2, ...
    let response = FaultResponse::from_generator(&designs[1], &faults, 5).unwrap();
    for k in 0..M {
        let g = response.step_response(k).unwrap();
        let [q1, q2] = Q_COEFFS[k];
        let expected = [1.0, 1.0 + q1, 1.0 + q1 + q2, 1.0 + q1 + q2, 1.0 + q1 + q2];
        for (tau, e) in expected.iter().enumerate() {
            assert!(
                (g[(tau, k)] - e).abs() < 1e-12,
                "lag {tau}: {} vs {e}",
                g[(tau, k)]
            );
        }
        assert!((response.dc_gain()[(k, k)] - (1.0 + q1 + q2)).abs() < 1e-12);
    }
}

#[test]
fn the_model_response_equals_the_simulated_fault_minus_fault_free() {
    let setup = setup(false, 1e-4, 12);
    for (j, &signal) in signals().iter().enumerate() {
        let fault_free = setup.run(7, None);
        let faulty = setup.run(7, Some(Fault { signal, size: 1.0 }));
        let g = setup.response.step_response(j).unwrap();
        for tau in 0..WINDOW + LAG {
            for i in 0..M {
                let simulated = faulty[(ONSET + tau, i)] - fault_free[(ONSET + tau, i)];
                assert!(
                    (simulated - g[(tau, i)]).abs() < 1e-9,
                    "fault {j}, lag {tau}"
                );
            }
        }
    }
}

#[test]
fn the_parity_residuals_are_exactly_insensitive_to_their_input() {
    let setup = setup(false, 1e-4, 12);
    let structured = setup.signature.structured_response();
    assert_eq!(structured.n_components(), M + R);
    for l in 0..R {
        let g = structured.step_response(M + l).unwrap();
        let peak = (0..M + R).map(|i| g.column(i).amax()).fold(0.0, f64::max);
        assert!(
            g.column(M + l).amax() < 1e-12 * peak,
            "rho_{l} under input {l}"
        );
        // ... and sensitive to the other input.
        let other = structured.step_response(M + 1 - l).unwrap();
        assert!(other.column(M + l).amax() > 1e-3);
    }
    let weights = setup.signature.bank().weights();
    let b = setup.sys.b();
    for l in 0..R {
        for j in 0..2 {
            let p_col = b.view((j * M, l), (M, 1));
            assert!((weights.row(l) * p_col)[(0, 0)].abs() < 1e-12);
        }
        assert!((weights.row(l).norm() - 1.0).abs() < 1e-12);
    }
    // The bank's static gain agrees with the settled step responses.
    let dc = structured.dc_gain();
    let long = FaultResponse::from_generator(
        &setup.generator,
        &FaultDirections::all(&setup.sys, InputFaultKind::Actuator),
        400,
    )
    .unwrap();
    let settled = setup.signature.bank().response(&long).unwrap();
    for j in 0..M + R {
        let g = settled.step_response(j).unwrap();
        for i in 0..M + R {
            assert!((g[(399, i)] - dc[(i, j)]).abs() < 1e-9, "({i}, {j})");
        }
    }
}

#[test]
fn parallel_signatures_are_not_isolable_and_glr_never_names_a_third() {
    let setup = setup(true, 0.02, 40);
    let isolability = Isolability::new(
        &IncidenceMatrix::new(
            setup.signature.structured_response(),
            GainKind::Peak,
            &IncidenceRule::standard(),
        )
        .unwrap(),
        &setup.response,
        Some(setup.glr.estimator().noise()),
        &IsolabilityConfig::standard(),
    )
    .unwrap();
    let (a1, a2) = (M, M + 1);
    let pair = isolability.pair(a1, a2).unwrap();
    assert!(pair.parallel && pair.dynamic_cosine > 1.0 - 1e-12);
    assert!(pair.same_incidence);
    for j in [a1, a2] {
        let h = isolability.hypothesis(j).unwrap();
        assert!(!h.directionally_isolable && !h.structurally_isolable);
        let other = if j == a1 { a2 } else { a1 };
        assert!(h.reasons.contains(&NotIsolable::SameIncidence { other }));
        assert!(
            h.reasons
                .iter()
                .any(|r| matches!(r, NotIsolable::ParallelDynamic { other: o, .. } if *o == other))
        );
    }
    for k in 0..M {
        let h = isolability.hypothesis(k).unwrap();
        assert!(h.reasons.is_empty(), "sensor {k}: {:?}", h.reasons);
    }
    let mut n_alarmed = 0;
    for seed in 0..12 {
        for (l, size) in [(0, 0.4), (1, 0.8)] {
            let signal = FaultSignal::Actuator(l);
            let r = setup.run(seed, Some(Fault { signal, size }));
            let Some(alarm) = setup.alarm(&r) else {
                continue;
            };
            n_alarmed += 1;
            for decision in [
                setup.glr.isolate(&r, alarm).unwrap(),
                setup.signature.isolate(&r, alarm).unwrap(),
            ] {
                assert!(
                    matches!(
                        decision.verdict,
                        Verdict::Unknown | Verdict::Fault(3) | Verdict::Fault(4)
                    ),
                    "seed {seed}: {:?}",
                    decision.verdict
                );
                assert!(matches!(decision.best.hypothesis_idx, 3 | 4));
            }
        }
    }
    assert!(n_alarmed >= 20, "{n_alarmed} of 24 runs alarmed");
}

#[test]
fn online_and_batch_give_the_same_decisions_and_runs_repeat_bit_for_bit() {
    let setup = setup(false, 0.01, 20);
    let again = self::setup(false, 0.01, 20);
    assert_eq!(setup.glr, again.glr);
    assert_eq!(setup.signature, again.signature);
    let schemes = [
        Isolator::Glr(Box::new(setup.glr.clone())),
        Isolator::Signature(Box::new(setup.signature.clone())),
    ];
    for (j, &signal) in signals().iter().enumerate() {
        let r = setup.run(50 + j as u64, Some(Fault { signal, size: 0.5 }));
        let alarm = setup.alarm(&r).unwrap();
        for scheme in &schemes {
            let batch = scheme.isolate(&r, alarm).unwrap();
            assert_eq!(batch, scheme.isolate(&r, alarm).unwrap());
            let mut monitor = scheme.monitor();
            let mut online: Option<Decision> = None;
            for t in 0..N {
                let row: Vec<f64> = r.row(t).iter().copied().collect();
                if let Some(decision) = monitor.push(&row, t == alarm).unwrap() {
                    assert!(online.is_none(), "one decision per record");
                    online = Some(decision);
                }
            }
            assert_eq!(
                online.or_else(|| monitor.finish()),
                Some(batch),
                "{}",
                scheme.name()
            );
        }
    }
}

#[test]
fn the_calibrated_margin_bounds_the_fault_free_naming_rate() {
    // Calibrate at alpha = 0.25 on C = 200 fault-free windows, then inspect 200 fresh windows.
    // The exceedance probability of the type-1 quantile has mean ~alpha and standard deviation
    // sqrt(alpha (1 - alpha) / C) = 0.031; the binomial count of the test adds another 0.031,
    // so the naming fraction lies in 0.25 +- 4 x 0.043 except with probability ~6e-5.
    let sys = realise(&model(false)).unwrap();
    let generator = classical(&sys, &default_poles(sys.n_states())).unwrap();
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let response = FaultResponse::from_generator(&generator, &faults, WINDOW + LAG).unwrap();
    let record = |seed| residuals(&sys, &generator, 0.05, seed, None);
    let noise_records: Vec<_> = (0..20).map(record).collect();
    let margin_records: Vec<_> = (0..200).map(|seed| record(10_000 + seed)).collect();
    let rule = MarginRule {
        alpha: 0.25,
        kappa: 0.0,
    };
    let glr = calibrated_glr(&response, &noise_records, &margin_records, LAG, rule);
    assert!(glr.margin() > 0.0);
    let named = (0..200)
        .filter(|seed| {
            let r = record(20_000 + seed);
            glr.isolate(&r, ONSET).unwrap().verdict != Verdict::Unknown
        })
        .count();
    let fraction = named as f64 / 200.0;
    assert!((0.25 - fraction).abs() < 4.0 * 0.043, "fraction {fraction}");
}

#[test]
fn the_size_interval_covers_the_true_size_in_coloured_residual_noise() {
    // The classical observer low-pass filters white innovations, so its residuals are coloured
    // and the white-noise standard error would be too small. With the calibrated inflation the
    // 95 % interval covers the true size in 95 % of seeds: over 200 seeds the fraction lies in
    // 0.95 +- 4 x 0.0154 except with probability ~6e-5 (only its lower side can fail).
    let sys = realise(&model(false)).unwrap();
    let generator = classical(&sys, &default_poles(sys.n_states())).unwrap();
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let response = FaultResponse::from_generator(&generator, &faults, WINDOW).unwrap();
    let record = |seed, fault| residuals(&sys, &generator, 0.05, seed, fault);
    let noise_records: Vec<_> = (0..20).map(|seed| record(seed, None)).collect();
    let margin_records: Vec<_> = (0..300).map(|seed| record(30_000 + seed, None)).collect();
    let glr = calibrated_glr(
        &response,
        &noise_records,
        &margin_records,
        0,
        MarginRule::standard(),
    );
    let estimator = glr.estimator();
    let inflation = estimator.inflation(0, WINDOW).unwrap();
    assert!(inflation > 1.5, "coloured residuals: inflation {inflation}");
    let size = 0.02;
    let (mut covered, mut covered_white, mut z2_sum) = (0, 0, 0.0);
    for seed in 0..200 {
        let fault = Fault {
            signal: FaultSignal::Sensor(0),
            size,
        };
        let r = record(40_000 + seed, Some(fault));
        let estimate = estimator.estimate(&r, ONSET, 0, WINDOW).unwrap();
        if estimate.lower <= size && size <= estimate.upper {
            covered += 1;
        }
        z2_sum += ((estimate.value - size) / estimate.std_error).powi(2);
        let white_half = (estimate.upper - estimate.value) / inflation.sqrt();
        if (estimate.value - size).abs() <= white_half {
            covered_white += 1;
        }
    }
    let fraction = covered as f64 / 200.0;
    assert!(
        (fraction - 0.95).abs() < 4.0 * 0.0154,
        "coverage {fraction}"
    );
    // The standardised squared error has mean 1 (a chi-square with one degree of freedom); its
    // sample mean over 200 seeds has standard deviation 0.1, the inflation estimate from 300
    // windows another 0.08: |mean - 1| < 4 x 0.13 except with probability ~6e-5.
    let z2_mean = z2_sum / 200.0;
    assert!(
        (z2_mean - 1.0).abs() < 0.52,
        "mean standardised squared error {z2_mean}"
    );
    assert!(
        covered_white < covered,
        "the white-noise interval covers less"
    );
}
