//! Integration tests of identification (method.md §7 T2, T3): known MISO and MIMO ARMAX systems
//! simulated by the small seeded simulators below, recovered by the prediction error method.

use fdd::data::IoData;
use fdd::ident::{self, PemConfig};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use statrs::distribution::{Binomial, DiscreteCDF};

/// One output of a diagonal ARMAX system: `a` (n), `b` (r x n), `c` (n), innovation variance.
struct MisoSystem {
    a: Vec<f64>,
    b: Vec<Vec<f64>>,
    c: Vec<f64>,
    lambda: f64,
}

/// The system of method.md §1.3.
fn system_1_3() -> MisoSystem {
    MisoSystem {
        a: vec![-1.2, 0.5],
        b: vec![vec![0.8, 0.3], vec![-0.5, 0.4]],
        c: vec![0.6, 0.2],
        lambda: 0.5,
    }
}

/// `n x r` PRBS-like input of independent ±1 samples.
fn prbs(n: usize, r: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
    DMatrix::from_fn(n, r, |_, _| if rng.random::<bool>() { 1.0 } else { -1.0 })
}

/// Simulates every output with its own innovation sequence; `c_of(t, k)` selects the noise
/// polynomial of output `k` at sample `t` (switched MA for regional tests).
fn simulate(
    systems: &[MisoSystem],
    inputs: &DMatrix<f64>,
    rng: &mut ChaCha8Rng,
    c_of: impl Fn(usize, usize) -> Vec<f64>,
) -> DMatrix<f64> {
    simulate_with_innovations(systems, inputs, rng, c_of).0
}

/// [`simulate`], also returning the innovations `e` (`N x m`).
fn simulate_with_innovations(
    systems: &[MisoSystem],
    inputs: &DMatrix<f64>,
    rng: &mut ChaCha8Rng,
    c_of: impl Fn(usize, usize) -> Vec<f64>,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = inputs.nrows();
    let mut y = DMatrix::zeros(n, systems.len());
    let mut innovations = DMatrix::zeros(n, systems.len());
    for (k, s) in systems.iter().enumerate() {
        let e: Vec<f64> = (0..n)
            .map(|_| s.lambda.sqrt() * rng.sample::<f64, _>(StandardNormal))
            .collect();
        for t in 0..n {
            let c = c_of(t, k);
            let mut v = e[t];
            for j in 1..=s.a.len() {
                if t >= j {
                    v += -s.a[j - 1] * y[(t - j, k)] + c[j - 1] * e[t - j];
                    for (l, b_l) in s.b.iter().enumerate() {
                        v += b_l[j - 1] * inputs[(t - j, l)];
                    }
                }
            }
            y[(t, k)] = v;
        }
        innovations.set_column(k, &nalgebra::DVector::from_vec(e));
    }
    (y, innovations)
}

fn theta_of(s: &MisoSystem) -> Vec<f64> {
    s.a.iter()
        .chain(s.b.iter().flatten())
        .chain(&s.c)
        .copied()
        .collect()
}

fn record(systems: &[MisoSystem], n: usize, seed: u64) -> IoData {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let u = prbs(n, systems[0].b.len(), &mut rng);
    let y = simulate(systems, &u, &mut rng, |_, k| systems[k].c.clone());
    IoData::unnamed(u, y, 1.0).unwrap()
}

/// method.md §7 T2 on the system of §1.3 (N = 5000): every estimate within 3 standard errors of
/// its own covariance (or within 0.03), V within 5 % of λ/2, a few Gauss-Newton iterations and no
/// flagged stop, on three seeds. The whiteness of the residuals is tested over many seeds in
/// [`pem_residuals_are_white_over_many_seeds`].
#[test]
fn pem_recovers_the_miso_armax_of_method_1_3() {
    let sys = system_1_3();
    for seed in [13, 14, 15] {
        let data = record(std::slice::from_ref(&sys), 5000, seed);
        let fit = ident::armax_miso(&data, 0, 2, None, &PemConfig::standard()).unwrap();
        let est = fit.params.theta();
        let std = fit.summary.std_errors();
        for (j, (e, t)) in est.iter().zip(theta_of(&sys)).enumerate() {
            assert!(
                (e - t).abs() < 3.0 * std[j] || (e - t).abs() < 0.03,
                "seed {seed}, parameter {j}: {e} vs {t} (std {})",
                std[j]
            );
        }
        let v = fit.summary.cost;
        assert!(
            (v - sys.lambda / 2.0).abs() < 0.05 * sys.lambda / 2.0,
            "seed {seed}: V = {v}"
        );
        assert!((fit.summary.lambda - 2.0 * v).abs() < 1e-12);
        assert!(!fit.summary.stop_reason.is_flagged());
        assert!(
            fit.summary.iterations <= 10,
            "seed {seed}: {} iterations",
            fit.summary.iterations
        );
    }
}

/// method.md §7 T2, residual autocorrelation inside ±2.58/√N over lags 1..20, as a statistical
/// statement over `S = 40` seeds of the §1.3 system (N = 5000, the first 50 one-step errors
/// dropped). For a white sequence each lag leaves the band with probability
/// `p = 2 (1 - Φ(2.58)) = 0.00988`, the lags asymptotically independently, so the number of lags
/// outside over all `20 S = 800` is Binomial(800, p) (mean 7.9); estimating the 8 parameters only
/// lowers the variance of the small lags (Box & Pierce 1970), which makes the count smaller. The
/// test asserts a count of at most `k`, the smallest with `P(X > k) <= 1e-4` (k = 20,
/// `P(X > 20) = 7.2e-5`): its false-failure probability is below 1e-4. The ARX(2) residuals of
/// the same records are coloured (the MA part `1 + 0.6 z^-1 + 0.2 z^-2` is not modelled) and
/// must exceed the same bound.
#[test]
fn pem_residuals_are_white_over_many_seeds() {
    const N_SEEDS: u64 = 40;
    const N_LAGS: usize = 20;
    let sys = system_1_3();
    let mut outside = 0;
    let mut outside_arx = 0;
    for seed in 0..N_SEEDS {
        let data = record(std::slice::from_ref(&sys), 5000, 1000 + seed);
        let model = ident::armax(&data, 2, &PemConfig::standard())
            .unwrap()
            .model;
        let eps = ident::prediction_errors(&model, &data, None).unwrap();
        outside += ident::whiteness(&eps.as_slice()[50..], N_LAGS)
            .unwrap()
            .n_outside;
        let arx = ident::arx(&data, 2).unwrap().model;
        let arx_eps = ident::prediction_errors(&arx, &data, None).unwrap();
        outside_arx += ident::whiteness(&arx_eps.as_slice()[50..], N_LAGS)
            .unwrap()
            .n_outside;
    }
    let p_outside = statrs::function::erf::erfc(2.58 / std::f64::consts::SQRT_2);
    let n_trials = N_SEEDS * N_LAGS as u64;
    let binomial = Binomial::new(p_outside, n_trials).unwrap();
    let bound = (0..=n_trials).find(|&k| binomial.sf(k) <= 1e-4).unwrap();
    assert_eq!(bound, 20, "the bound of the doc comment");
    assert!(
        outside as u64 <= bound,
        "{outside} of {n_trials} lags outside the 99 % band (bound {bound})"
    );
    assert!(
        outside_arx as u64 > bound,
        "ARX: only {outside_arx} of {n_trials} lags outside"
    );
}

/// The §1.3 system with N = 200,000: the standard errors are about 0.003, so every parameter
/// lies within 0.01 (at N = 5000 the standard errors of c are 0.017-0.018, too large for 0.01).
#[test]
fn pem_is_within_0_01_per_parameter_on_a_long_record() {
    let sys = system_1_3();
    let data = record(std::slice::from_ref(&sys), 200_000, 21);
    let fit = ident::armax_miso(&data, 0, 2, None, &PemConfig::standard()).unwrap();
    for (j, (e, t)) in fit.params.theta().iter().zip(theta_of(&sys)).enumerate() {
        assert!((e - t).abs() < 0.01, "parameter {j}: {e} vs {t}");
    }
    assert!((fit.summary.cost - 0.25).abs() < 0.0125 * 0.25 * 4.0);
}

/// Six diagonal outputs with common inputs (issue 3): all 48 parameters within 3 sigma of their
/// own covariance, and the normalised errors have a mean square near 1 (the covariance is right).
#[test]
fn six_output_diagonal_model_within_three_sigma() {
    let systems: Vec<MisoSystem> = (0..6)
        .map(|k| {
            let kf = k as f64;
            MisoSystem {
                a: vec![-1.3 + 0.12 * kf, 0.6 - 0.05 * kf],
                b: vec![vec![0.7 - 0.1 * kf, 0.3], vec![-0.4, 0.2 + 0.1 * kf]],
                c: vec![0.5 - 0.15 * kf, 0.1 + 0.02 * kf],
                lambda: 0.2 + 0.1 * kf,
            }
        })
        .collect();
    let data = record(&systems, 10_000, 99);
    let fit = ident::armax(&data, 2, &PemConfig::standard()).unwrap();
    let mut sum_z2 = 0.0;
    for (k, (sys, out)) in systems.iter().zip(&fit.outputs).enumerate() {
        let std = out.summary.std_errors();
        for (j, (e, t)) in out.params.theta().iter().zip(theta_of(sys)).enumerate() {
            let z = (e - t) / std[j];
            assert!(
                z.abs() < 3.0,
                "output {k}, parameter {j}: {e} vs {t}, z = {z}"
            );
            sum_z2 += z * z;
        }
        assert!(
            (out.summary.lambda - sys.lambda).abs() < 0.05 * sys.lambda,
            "output {k}: λ̂ {}",
            out.summary.lambda
        );
    }
    let mean_z2 = sum_z2 / 48.0;
    assert!((0.5..1.6).contains(&mean_z2), "mean z^2 = {mean_z2}");
    // The model carries Q, P, D_0 and the innovation covariance Λ_0 (diagonal ≈ λ_k).
    let model = &fit.model;
    assert_eq!(
        (
            model.n_outputs(),
            model.n_inputs(),
            model.order(),
            model.n_regions()
        ),
        (6, 2, 2, 1)
    );
    assert!((model.q()[0][(3, 3)] - fit.outputs[3].params.a()[0]).abs() < 1e-15);
    assert_eq!(model.q()[0][(3, 2)], 0.0);
    assert!((model.p()[1][(4, 1)] - fit.outputs[4].params.b()[1][1]).abs() < 1e-15);
    assert!((model.d(0).unwrap()[1][(5, 5)] - fit.outputs[5].params.c()[1]).abs() < 1e-15);
    let lambda = model.lambda(0).unwrap();
    for k in 0..6 {
        assert!((lambda[(k, k)] - fit.outputs[k].summary.lambda).abs() < 1e-3 * lambda[(k, k)]);
    }
}

/// Three regions of random length 300..800 samples, visited in turn: one label per sample.
fn region_labels(n: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut labels = Vec::with_capacity(n);
    let mut region = 0;
    while labels.len() < n {
        let len = rng.random_range(300..800);
        labels.extend(std::iter::repeat_n(region, len.min(n - labels.len())));
        region = (region + 1) % 3;
    }
    labels
}

/// Noise polynomials of output `k` in region `i` for the regional tests.
fn regional_c(region: usize, k: usize) -> Vec<f64> {
    let kf = k as f64;
    match region {
        0 => vec![0.6 - 0.1 * kf, 0.2],
        1 => vec![-0.3, 0.1 + 0.05 * kf],
        _ => vec![0.1 + 0.1 * kf, -0.4],
    }
}

fn regional_systems() -> Vec<MisoSystem> {
    (0..2)
        .map(|k| {
            let kf = k as f64;
            MisoSystem {
                a: vec![-1.2 + 0.3 * kf, 0.5 - 0.2 * kf],
                b: vec![vec![0.8, 0.3 - 0.2 * kf], vec![-0.5 + 0.3 * kf, 0.4]],
                c: regional_c(0, k),
                lambda: 0.5 - 0.2 * kf,
            }
        })
        .collect()
}

/// method.md §7 T3 from known labels: a common Q, P with three D_i switched by region; the
/// regional fit recovers every D_i within 0.05 (stage B and the joint stage C), Λ_i ≈ diag(λ_k),
/// and the true model's switched predictor returns the simulated innovations exactly.
#[test]
fn regional_d_recovered_from_known_labels() {
    let systems = regional_systems();
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let n = 30_000;
    let labels = region_labels(n, &mut rng);
    let u = prbs(n, 2, &mut rng);
    let (y, innovations) =
        simulate_with_innovations(&systems, &u, &mut rng, |t, k| regional_c(labels[t], k));
    let data = IoData::unnamed(u, y, 1.0).unwrap();
    let weights =
        ident::RegionWeights::from_labels(&labels, 3, &ident::HardWeightRule::standard(2)).unwrap();
    let mut config = ident::RegionalConfig::standard(2);
    config.joint_refinement = true;
    let fit = ident::regional_armax(&data, &weights, &config).unwrap();
    let joint = fit.joint.as_ref().unwrap();
    for region in 0..3 {
        for k in 0..2 {
            let truth = regional_c(region, k);
            let stage_b = &fit.regions[region][k].c;
            let stage_c = &joint[k].region_c[region];
            let model_d = fit.model.d(region).unwrap();
            for j in 0..2 {
                assert!(
                    (stage_b[j] - truth[j]).abs() < 0.05,
                    "stage B region {region} output {k}: {stage_b:?} vs {truth:?}"
                );
                assert!(
                    (stage_c[j] - truth[j]).abs() < 0.05,
                    "stage C region {region} output {k}: {stage_c:?} vs {truth:?}"
                );
                assert!((model_d[j][(k, k)] - stage_c[j]).abs() < 1e-15);
            }
            let lambda = fit.model.lambda(region).unwrap()[(k, k)];
            assert!(
                (lambda - systems[k].lambda).abs() < 0.1 * systems[k].lambda,
                "Λ region {region} output {k}: {lambda}"
            );
        }
    }
    // The common Q, P are close to the truth.
    for (k, sys) in systems.iter().enumerate() {
        for j in 0..2 {
            assert!((fit.model.q()[j][(k, k)] - sys.a[j]).abs() < 0.05);
            for l in 0..2 {
                assert!((fit.model.p()[j][(k, l)] - sys.b[l][j]).abs() < 0.05);
            }
        }
    }
    // Switched predictor of the true model = the innovations (zero initial conditions on both sides).
    let true_d: Vec<Vec<DMatrix<f64>>> = (0..3)
        .map(|i| {
            (0..2)
                .map(|j| {
                    DMatrix::from_fn(2, 2, |r, c| if r == c { regional_c(i, r)[j] } else { 0.0 })
                })
                .collect()
        })
        .collect();
    let q = (0..2)
        .map(|j| DMatrix::from_fn(2, 2, |r, c| if r == c { systems[r].a[j] } else { 0.0 }))
        .collect();
    let p = (0..2)
        .map(|j| DMatrix::from_fn(2, 2, |r, l| systems[r].b[l][j]))
        .collect();
    let truth = fdd::model::MimoArmax::new(q, p, true_d, vec![DMatrix::identity(2, 2); 3]).unwrap();
    let eps = ident::prediction_errors(&truth, &data, Some(&labels)).unwrap();
    assert!((eps - &innovations).abs().max() < 1e-9);
    // Near-hard fuzzy memberships (0.9 in the own region) give the same D_i within 0.05.
    let memberships = DMatrix::from_fn(n, 3, |t, i| if labels[t] == i { 0.9 } else { 0.05 });
    let fuzzy = ident::RegionWeights::fuzzy(&memberships, 2.0).unwrap();
    let fuzzy_fit =
        ident::regional_armax(&data, &fuzzy, &ident::RegionalConfig::standard(2)).unwrap();
    for region in 0..3 {
        for k in 0..2 {
            let truth = regional_c(region, k);
            let c = &fuzzy_fit.regions[region][k].c;
            assert!(
                (c[0] - truth[0]).abs() < 0.05 && (c[1] - truth[1]).abs() < 0.05,
                "fuzzy region {region} output {k}: {c:?}"
            );
        }
    }
    // Validation on a fresh record: in every region the regional D_i predict at least as well as
    // the global D_0 (the switched predictor against D_0 everywhere).
    let mut rng = ChaCha8Rng::seed_from_u64(78);
    let val_labels = region_labels(9000, &mut rng);
    let u = prbs(9000, 2, &mut rng);
    let y = simulate(&systems, &u, &mut rng, |t, k| regional_c(val_labels[t], k));
    let val = IoData::unnamed(u, y, 1.0).unwrap();
    let report = ident::validate(
        &fit.model,
        &val,
        Some(&val_labels),
        &ident::ValidationConfig::standard(),
    )
    .unwrap();
    let e_regional = ident::prediction_errors(&fit.model, &val, Some(&val_labels)).unwrap();
    let e_global = ident::prediction_errors(&fit.global.model, &val, None).unwrap();
    for k in 0..2 {
        for region in 0..3 {
            let idx: Vec<usize> = (50..9000).filter(|&t| val_labels[t] == region).collect();
            let mse = |e: &DMatrix<f64>| {
                idx.iter().map(|&t| e[(t, k)].powi(2)).sum::<f64>() / idx.len() as f64
            };
            assert!(
                mse(&e_regional) <= mse(&e_global),
                "output {k} region {region}"
            );
            let fit_r = &report.outputs[k].regions[region];
            assert_eq!(fit_r.n_samples, idx.len());
            assert!(fit_r.one_step_fit_pct.unwrap() > fit_r.simulation_fit_pct.unwrap());
        }
    }
}

/// Validation identities: on a noise-free record the true model's simulation and one-step fits
/// are 100 %; on a noisy record the one-step fit is `100 (1 - ||e|| / ||y - mean y||)`.
#[test]
fn validation_fits_of_the_true_model() {
    let mut sys = system_1_3();
    let truth = |sys: &MisoSystem| {
        let q = (0..2)
            .map(|j| DMatrix::from_element(1, 1, sys.a[j]))
            .collect();
        let p = (0..2)
            .map(|j| DMatrix::from_fn(1, 2, |_, l| sys.b[l][j]))
            .collect();
        let d = vec![
            (0..2)
                .map(|j| DMatrix::from_element(1, 1, sys.c[j]))
                .collect(),
        ];
        fdd::model::MimoArmax::new(q, p, d, vec![DMatrix::from_element(1, 1, sys.lambda)]).unwrap()
    };
    let config = ident::ValidationConfig::standard();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let u = prbs(2000, 2, &mut rng);
    let (y, e) = simulate_with_innovations(std::slice::from_ref(&sys), &u, &mut rng, |_, _| {
        vec![0.6, 0.2]
    });
    let noisy = IoData::unnamed(u.clone(), y.clone(), 1.0).unwrap();
    let report = ident::validate(&truth(&sys), &noisy, None, &config).unwrap();
    let y_col = &y.as_slice()[50..];
    let y_hat: Vec<f64> = y_col
        .iter()
        .zip(&e.as_slice()[50..])
        .map(|(a, b)| a - b)
        .collect();
    let expected = ident::fit_pct(y_col, &y_hat).unwrap();
    assert!((report.outputs[0].one_step_fit_pct.unwrap() - expected).abs() < 1e-9);
    assert!(report.outputs[0].simulation_fit_pct.unwrap() < expected);
    sys.lambda = 0.0;
    let (y, _) = simulate_with_innovations(std::slice::from_ref(&sys), &u, &mut rng, |_, _| {
        vec![0.6, 0.2]
    });
    let clean = IoData::unnamed(u, y, 1.0).unwrap();
    let report = ident::validate(&truth(&sys), &clean, None, &config).unwrap();
    assert!((report.outputs[0].simulation_fit_pct.unwrap() - 100.0).abs() < 1e-9);
    assert!((report.outputs[0].one_step_fit_pct.unwrap() - 100.0).abs() < 1e-9);
    let wrong = IoData::unnamed(DMatrix::zeros(100, 1), DMatrix::zeros(100, 1), 1.0).unwrap();
    assert!(matches!(
        ident::validate(&truth(&sys), &wrong, None, &config),
        Err(ident::IdentError::Dimension { .. })
    ));
}

/// Bad input gives typed errors naming the output (and region), never a panic.
#[test]
fn bad_input_gives_typed_errors() {
    use fdd::ident::{IdentError, RankCause, StopReason};
    let sys = system_1_3();
    let data = record(std::slice::from_ref(&sys), 600, 3);
    let config = PemConfig::standard();
    // NaN in the data: the data layer names the channel and the sample.
    let mut y = data.outputs().clone();
    y[(123, 0)] = f64::NAN;
    let err = IoData::unnamed(data.inputs().clone(), y, 1.0).unwrap_err();
    assert_eq!(
        err.to_string(),
        "output channel 0 (y1) has a non-finite value at sample 123"
    );
    // Too few samples for the order and the initialisation lags.
    let short = data.slice(0..20).unwrap();
    let err = ident::armax_miso(&short, 0, 2, None, &config).unwrap_err();
    assert!(
        matches!(
            err,
            IdentError::TooFewSamples {
                output_idx: 0,
                region_idx: None,
                ..
            }
        ),
        "{err}"
    );
    // A constant input makes the regressor rank-deficient; the error names the output and the input.
    let mut u = data.inputs().clone();
    u.column_mut(1).fill(1.0);
    let constant = IoData::unnamed(u, data.outputs().clone(), 1.0).unwrap();
    let err = ident::armax(&constant, 2, &config).unwrap_err();
    match &err {
        IdentError::RankDeficient {
            output_idx: 0,
            cause: RankCause::ConstantInput { input_idx: 1 },
            ..
        } => {}
        other => panic!("unexpected {other}"),
    }
    assert!(err.to_string().contains("input 1 is constant"), "{err}");
    assert!(matches!(
        ident::arx(&constant, 2),
        Err(IdentError::RankDeficient {
            cause: RankCause::ConstantInput { input_idx: 1 },
            ..
        })
    ));
    // An initial D with roots on the unit circle cannot be stabilised; one outside is reflected.
    let init = |c: Vec<f64>| ident::MisoArmaxParams::new(sys.a.clone(), sys.b.clone(), c).unwrap();
    let err = ident::armax_miso_from(&data, 0, &init(vec![-2.0, 1.0]), None, &config).unwrap_err();
    assert!(
        matches!(
            err,
            IdentError::UnstableInit {
                output_idx: 0,
                region_idx: None,
                ..
            }
        ),
        "{err}"
    );
    let fit = ident::armax_miso_from(&data, 0, &init(vec![-2.5, 1.0]), None, &config).unwrap();
    assert!((fit.init.c()[0] + 1.0).abs() < 1e-9 && (fit.init.c()[1] - 0.25).abs() < 1e-9);
    assert!(
        (fit.params.c()[0] - 0.6).abs() < 0.1,
        "{:?}",
        fit.params.c()
    );
    // Mismatched dimensions.
    let err = ident::armax_miso(&data, 0, 2, Some(&[1.0; 10]), &config).unwrap_err();
    assert!(
        matches!(
            err,
            IdentError::Dimension {
                expected: 600,
                found: 10,
                ..
            }
        ),
        "{err}"
    );
    assert!(matches!(
        ident::armax_miso(&data, 3, 2, None, &config),
        Err(IdentError::OutputIndex { output_idx: 3, .. })
    ));
    let weights = ident::RegionWeights::new(DMatrix::from_element(500, 2, 1.0)).unwrap();
    let regional = ident::RegionalConfig::standard(2);
    assert!(matches!(
        ident::regional_armax(&data, &weights, &regional),
        Err(IdentError::Dimension { .. })
    ));
    // A region without data names the region.
    let mut w = DMatrix::from_element(600, 2, 1.0);
    w.column_mut(1).fill(0.0);
    let err = ident::regional_armax(&data, &ident::RegionWeights::new(w).unwrap(), &regional)
        .unwrap_err();
    assert!(
        matches!(
            err,
            IdentError::TooFewSamples {
                output_idx: 0,
                region_idx: Some(1),
                ..
            }
        ),
        "{err}"
    );
    // Non-convergence in strict mode.
    let strict = PemConfig {
        max_iterations: 1,
        strict: true,
        ..PemConfig::standard()
    };
    let err = ident::armax_miso(&data, 0, 2, None, &strict).unwrap_err();
    assert!(
        matches!(
            err,
            IdentError::NotConverged {
                output_idx: 0,
                iterations: 1,
                stop_reason: StopReason::MaxIterations,
                ..
            }
        ),
        "{err}"
    );
    // Invalid settings.
    assert!(matches!(
        ident::armax(&data, 0, &config),
        Err(IdentError::InvalidConfig { name: "order", .. })
    ));
}

/// General order (the order-3 path of the filters) and per-sample weights: an ARMAX(3) system
/// with one input is recovered within 3 sigma, unweighted and with half the samples weighted out.
#[test]
fn order_three_and_weighted_fit() {
    // A = (1 - 0.5 z^-1)(1 - 0.3 z^-1)(1 + 0.2 z^-1), C = (1 + 0.4 z^-1)(1 - 0.2 z^-1)(1 + 0.1 z^-1).
    let sys = MisoSystem {
        a: vec![-0.6, -0.01, 0.03],
        b: vec![vec![1.0, 0.5, -0.3]],
        c: vec![0.3, -0.06, -0.008],
        lambda: 0.3,
    };
    let data = record(std::slice::from_ref(&sys), 8000, 31);
    let weights: Vec<f64> = (0..8000)
        .map(|t| if (t / 500) % 2 == 0 { 1.0 } else { 0.0 })
        .collect();
    for w in [None, Some(weights.as_slice())] {
        let fit = ident::armax_miso(&data, 0, 3, w, &PemConfig::standard()).unwrap();
        let std = fit.summary.std_errors();
        for (j, (e, t)) in fit.params.theta().iter().zip(theta_of(&sys)).enumerate() {
            assert!(
                (e - t).abs() < 3.0 * std[j],
                "weighted {}: parameter {j}: {e} vs {t} (std {})",
                w.is_some(),
                std[j]
            );
        }
        let expected_weight = if w.is_some() {
            4000.0 - 3.0
        } else {
            8000.0 - 3.0
        };
        assert!(
            (fit.summary.weight_sum - expected_weight).abs() <= 3.0,
            "{}",
            fit.summary.weight_sum
        );
        assert!((fit.summary.lambda - sys.lambda).abs() < 0.1 * sys.lambda);
    }
}
