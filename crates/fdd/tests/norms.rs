//! Integration tests of the norms and of the optimal-E selection (method.md §3.6, §7 T12).

use fdd::model::MimoArmax;
use fdd::norms::{
    CandidateId, NormError, NormKind, RegionAggregate, SelectConfig, TransferMatrix, dc_gain,
    dc_norm, dc_norm_columns, frequency_grid, h2_norm, h2_norm_columns, hinf_norm,
    hinf_norm_columns, score_design, select_optimal_e,
};
use fdd::observer::{
    DesignError, FaultDirections, InputFaultKind, classical, dead_beat, decoupled,
    decoupled_for_region, default_poles,
};
use fdd::realise::realise;
use nalgebra::{Complex, DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| {
        scale * rng.sample::<f64, _>(StandardNormal)
    })
}

/// Diagonal order-2 model: per output `k`, `Q_kk` with roots `q_roots[k]`, and per region `i`
/// `D_i,kk` with roots `d_roots[i][k]` and variance `lambda[i][k]`.
fn diagonal_model(
    q_roots: &[[f64; 2]],
    d_roots: &[Vec<[f64; 2]>],
    lambda: &[Vec<f64>],
    p_seed: u64,
) -> MimoArmax {
    let m = q_roots.len();
    let diag_pair = |roots: &[[f64; 2]]| {
        let mut c1 = DMatrix::zeros(m, m);
        let mut c2 = DMatrix::zeros(m, m);
        for (k, [a, b]) in roots.iter().enumerate() {
            c1[(k, k)] = -(a + b);
            c2[(k, k)] = a * b;
        }
        vec![c1, c2]
    };
    let mut rng = ChaCha8Rng::seed_from_u64(p_seed);
    let p = vec![
        random_matrix(&mut rng, m, 2, 1.0),
        random_matrix(&mut rng, m, 2, 0.5),
    ];
    MimoArmax::new(
        diag_pair(q_roots),
        p,
        d_roots.iter().map(|r| diag_pair(r)).collect(),
        lambda
            .iter()
            .map(|l| DMatrix::from_diagonal(&DVector::from_vec(l.clone())))
            .collect(),
    )
    .unwrap()
}

fn three_region_model() -> MimoArmax {
    diagonal_model(
        &[[0.9, 0.5], [0.95, 0.3], [0.8, 0.7]],
        &[
            vec![[-0.3, 0.2], [0.4, -0.1], [0.1, 0.0]],
            vec![[0.5, -0.2], [-0.3, 0.3], [0.6, 0.2]],
            vec![[0.1, 0.1], [0.2, 0.0], [-0.5, 0.4]],
        ],
        &[
            vec![1.0, 0.5, 2.0],
            vec![0.8, 1.5, 1.0],
            vec![1.2, 0.7, 0.4],
        ],
        1,
    )
}

/// Scalar `N(z) / D(z)` with monic `D`, `N = n_0 + n_1 z^-1 + ..`, evaluated on the unit circle.
fn scalar_response(num: &[f64], den: &[f64], omega: f64) -> Complex<f64> {
    let z_inv = Complex::new(omega.cos(), -omega.sin());
    let eval = |c: &[f64]| {
        c.iter()
            .rev()
            .fold(Complex::new(0.0, 0.0), |acc, &v| acc * z_inv + v)
    };
    eval(num) / eval(den)
}

/// Impulse response energy `Σ h(t)^2` of scalar `N(z)/D(z)` (monic `D`), long enough to converge.
fn scalar_h2_squared(num: &[f64], den: &[f64]) -> f64 {
    let mut h = vec![0.0; 4000];
    for t in 0..h.len() {
        let mut v = num.get(t).copied().unwrap_or(0.0);
        for (j, &d_j) in den.iter().enumerate().skip(1) {
            if t >= j {
                v -= d_j * h[t - j];
            }
        }
        h[t] = v;
    }
    h.iter().map(|v| v * v).sum()
}

/// Grid average `(1/π) ∫_0^π ||G||_F^2 dω` by the trapezoid rule on `ω_k = kπ/1024`.
fn grid_average_h2_squared(g: &TransferMatrix) -> f64 {
    let values: Vec<f64> = frequency_grid()
        .map(|w| g.frequency_response(w).unwrap().norm_squared())
        .collect();
    let n = values.len() - 1;
    let inner: f64 = values[1..n].iter().sum();
    (inner + 0.5 * (values[0] + values[n])) / n as f64
}

#[test]
fn t12_first_order_low_pass() {
    // G(z) = 1 / (1 - 0.5 z^-1) = 1 + 0.5 (z - 0.5)^{-1}.
    let g = TransferMatrix::new(
        DMatrix::from_element(1, 1, 0.5),
        DMatrix::from_element(1, 1, 0.5),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
    )
    .unwrap();
    let hinf = hinf_norm(&g).unwrap();
    assert!((hinf.value - 2.0).abs() < 1e-12);
    assert_eq!(hinf.omega_rad, 0.0);
    let h2 = h2_norm(&g).unwrap();
    assert!((h2 * h2 - 4.0 / 3.0).abs() < 1e-12);
    assert!((dc_norm(&g).unwrap() - 2.0).abs() < 1e-12);
    assert!((grid_average_h2_squared(&g) - h2 * h2).abs() < 1e-3);
    // The minimum of |G| is at ω = π: 1/1.5.
    let at_pi = g.frequency_response(std::f64::consts::PI).unwrap()[(0, 0)];
    assert!((at_pi.norm() - 2.0 / 3.0).abs() < 1e-12);
}

#[test]
fn t12_markov_sum_equals_grid_average_for_a_mimo_system() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut a = random_matrix(&mut rng, 5, 5, 0.4);
    let rho = a
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    a *= 0.8 / rho;
    let g = TransferMatrix::new(
        a,
        random_matrix(&mut rng, 5, 3, 1.0),
        random_matrix(&mut rng, 2, 5, 1.0),
        random_matrix(&mut rng, 2, 3, 1.0),
    )
    .unwrap();
    let h2 = h2_norm(&g).unwrap();
    let grid = grid_average_h2_squared(&g);
    assert!(
        (grid - h2 * h2).abs() < 1e-3 * h2 * h2,
        "grid {grid}, markov {}",
        h2 * h2
    );
    // Column norms square-sum to the matrix norm; a column of H-inf is at most the matrix H-inf.
    let cols = h2_norm_columns(&g).unwrap();
    assert!((cols.iter().map(|c| c * c).sum::<f64>() - h2 * h2).abs() < 1e-12 * h2 * h2);
    let hinf = hinf_norm(&g).unwrap().value;
    assert!(
        hinf_norm_columns(&g)
            .unwrap()
            .iter()
            .all(|&c| c <= hinf * (1.0 + 1e-12))
    );
    // H2^2 = (1/π)∫|G|^2 <= H-inf^2.
    assert!(h2 <= hinf * 2.0_f64.sqrt());
    // The DC gain is the grid response at ω = 0.
    let dc = dc_gain(&g).unwrap();
    let at_zero = g.frequency_response(0.0).unwrap();
    assert!((at_zero.map(|z| z.re) - &dc).amax() < 1e-12 && at_zero.map(|z| z.im).amax() < 1e-12);
    let dc_cols = dc_norm_columns(&g).unwrap();
    assert!((dc_cols[1] - dc.column(1).norm()).abs() < 1e-15);
}

#[test]
fn disturbance_norms_match_the_siso_polynomial_form() {
    let model = three_region_model();
    let sys = realise(&model).unwrap();
    for i in 0..3 {
        let generator = decoupled_for_region(&sys, i).unwrap();
        let d_i = model.d(i).unwrap();
        for j in 0..3 {
            let g = TransferMatrix::disturbance(&sys, &generator, j).unwrap();
            let d_j = model.d(j).unwrap();
            let lambda_j = model.lambda(j).unwrap();
            // W = I, diagonal D: G_d(i,j) = diag(D_j,kk / D_i,kk) Λ_j^{1/2}.
            let channel = |k: usize| {
                let num = [1.0, d_j[0][(k, k)], d_j[1][(k, k)]];
                let den = [1.0, d_i[0][(k, k)], d_i[1][(k, k)]];
                (num, den, lambda_j[(k, k)])
            };
            let mut hinf_expected: f64 = 0.0;
            let mut h2_expected = 0.0;
            for k in 0..3 {
                let (num, den, lambda) = channel(k);
                for w in frequency_grid() {
                    hinf_expected =
                        hinf_expected.max(scalar_response(&num, &den, w).norm() * lambda.sqrt());
                }
                h2_expected += lambda * scalar_h2_squared(&num, &den);
            }
            let hinf = hinf_norm(&g).unwrap().value;
            let h2 = h2_norm(&g).unwrap();
            assert!(
                (hinf - hinf_expected).abs() < 1e-10 * hinf_expected,
                "({i}, {j})"
            );
            assert!(
                (h2 * h2 - h2_expected).abs() < 1e-10 * h2_expected,
                "({i}, {j})"
            );
            if i == j {
                // Matched region: G_d = Λ^{1/2}, static.
                assert!((h2 * h2 - lambda_j.trace()).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn dead_beat_h2_is_a_finite_sum() {
    let model = three_region_model();
    let sys = realise(&model).unwrap();
    let generator = dead_beat(&sys).unwrap();
    for j in 0..3 {
        let g = TransferMatrix::disturbance(&sys, &generator, j).unwrap();
        let d_j = model.d(j).unwrap();
        let lambda = model.lambda(j).unwrap();
        let expected: f64 = (0..3)
            .map(|k| lambda[(k, k)] * (1.0 + d_j[0][(k, k)].powi(2) + d_j[1][(k, k)].powi(2)))
            .sum();
        let h2 = h2_norm(&g).unwrap();
        assert!((h2 * h2 - expected).abs() < 1e-12 * expected);
    }
}

#[test]
fn fault_transfer_matches_a_simulated_step_fault() {
    let model = three_region_model();
    let sys = realise(&model).unwrap();
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let generator = classical(&sys, &default_poles(6)).unwrap();
    let g_f = TransferMatrix::fault(&generator, &faults).unwrap();
    let dc = dc_gain(&g_f).unwrap();
    // Unit step on each fault signal from t = 0, no disturbance, no input: the residual is the
    // step response of G_f, which settles at G_f(1).
    for s in 0..faults.n_faults() {
        let mut x = DVector::zeros(6);
        let mut state = generator.initial_state();
        let mut r_t = vec![0.0; 3];
        let mut step_response = DVector::zeros(3);
        let mut markov_x = g_f.b().column(s).into_owned();
        for t in 0..600 {
            let y = sys.c() * &x + faults.r2().column(s);
            generator
                .step(&mut state, &[0.0, 0.0], y.as_slice(), &mut r_t)
                .unwrap();
            // Step response from the Markov parameters: Σ_{τ<=t} g(τ) e_s.
            if t == 0 {
                step_response += g_f.d().column(s);
            } else {
                step_response += g_f.c() * &markov_x;
                markov_x = g_f.a() * markov_x;
            }
            let r = DVector::from_column_slice(&r_t);
            assert!((&r - &step_response).amax() < 1e-10, "fault {s}, t = {t}");
            x = sys.a() * x + faults.r1().column(s);
        }
        assert!(
            (DVector::from_column_slice(&r_t) - dc.column(s)).amax() < 1e-9,
            "fault {s}"
        );
    }
}

#[test]
fn selection_table_is_consistent_and_picks_the_minimum() {
    let model = three_region_model();
    let sys = realise(&model).unwrap();
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let weights = vec![0.5, 0.3, 0.2];
    let config = SelectConfig {
        criterion: NormKind::H2,
        aggregate: RegionAggregate::Max,
        region_weights: Some(weights.clone()),
    };
    let selection = select_optimal_e(&sys, &faults, &config).unwrap();
    assert_eq!(selection.candidates.len(), 4);
    assert_eq!(selection.candidates[3].id, CandidateId::Mean);
    assert_eq!(selection.candidates[3].e, sys.e_mean());
    for (idx, candidate) in selection.candidates.iter().enumerate() {
        let score = candidate.score.as_ref().unwrap();
        // The stacked evaluation equals the norms of the individual transfer matrices.
        let generator = decoupled(&sys, &candidate.e).unwrap();
        let g_f = TransferMatrix::fault(&generator, &faults).unwrap();
        assert!((score.fault.h2 - h2_norm(&g_f).unwrap()).abs() < 1e-12 * score.fault.h2);
        assert!(
            (score.fault.hinf - hinf_norm(&g_f).unwrap().value).abs() < 1e-12 * score.fault.hinf
        );
        assert!((score.fault.dc - dc_norm(&g_f).unwrap()).abs() < 1e-12 * score.fault.dc);
        let hinf_cols = hinf_norm_columns(&g_f).unwrap();
        for (s, col) in score.fault_columns.iter().enumerate() {
            assert!((col.hinf - hinf_cols[s]).abs() < 1e-12 * col.hinf);
        }
        for (j, dist) in score.disturbance.iter().enumerate() {
            let g_d = TransferMatrix::disturbance(&sys, &generator, j).unwrap();
            assert!((dist.h2 - h2_norm(&g_d).unwrap()).abs() < 1e-12 * dist.h2);
            assert!((dist.hinf - hinf_norm(&g_d).unwrap().value).abs() < 1e-12 * dist.hinf);
            assert!((dist.dc - dc_norm(&g_d).unwrap()).abs() < 1e-12 * dist.dc);
        }
        // J under the three criteria: H2/H2, Hinf/Hinf, H2/DC.
        let max_h2 = score.disturbance.iter().map(|d| d.h2).fold(0.0, f64::max);
        let max_hinf = score.disturbance.iter().map(|d| d.hinf).fold(0.0, f64::max);
        assert!((score.j_max.h2 - max_h2 / score.fault.h2).abs() < 1e-14);
        assert!((score.j_max.hinf - max_hinf / score.fault.hinf).abs() < 1e-14);
        assert!((score.j_max.dc - max_h2 / score.fault.dc).abs() < 1e-14);
        let weighted: f64 = score
            .disturbance
            .iter()
            .zip(&weights)
            .map(|(d, w)| w * d.h2)
            .sum();
        assert!((score.j_weighted.unwrap().h2 - weighted / score.fault.h2).abs() < 1e-14);
        assert_eq!(score.j_per_fault.len(), 5);
        assert!((score.j_per_fault[2].dc - max_h2 / score.fault_columns[2].dc).abs() < 1e-14);
        // The matched region's disturbance transfer is the static Λ^{1/2}.
        if let CandidateId::Region(i) = candidate.id {
            assert!(
                (score.disturbance[i].h2 - model.lambda(i).unwrap().trace().sqrt()).abs() < 1e-12
            );
        }
        assert!(selection.j(idx).unwrap() >= selection.j(selection.chosen).unwrap());
    }
    assert_eq!(
        selection.e_star().unwrap(),
        &selection.candidates[selection.chosen].e
    );
    // Every criterion and aggregation gives a valid choice.
    for criterion in [NormKind::H2, NormKind::HInf, NormKind::Dc] {
        for aggregate in [RegionAggregate::Max, RegionAggregate::Weighted] {
            let config = SelectConfig {
                criterion,
                aggregate,
                region_weights: Some(weights.clone()),
            };
            let sel = select_optimal_e(&sys, &faults, &config).unwrap();
            let best = (0..4)
                .map(|i| sel.j(i).unwrap())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(sel.j(sel.chosen).unwrap(), best);
        }
    }
    // Any design can be scored, e.g. the dead-beat row.
    let db = score_design(&sys, &dead_beat(&sys).unwrap(), &faults, None).unwrap();
    assert!(db.j_weighted.is_none() && db.j_max.h2 > 0.0);
}

#[test]
fn unstable_candidates_are_skipped_and_bad_input_is_an_error() {
    // Region 2 has a non-minimum-phase D (zero at 1.5): its candidate is unstable.
    let model = diagonal_model(
        &[[0.9, 0.5], [0.6, 0.3]],
        &[vec![[0.2, 0.1], [0.3, 0.0]], vec![[1.5, 0.1], [0.2, 0.0]]],
        &[vec![1.0, 1.0], vec![1.0, 1.0]],
        2,
    );
    let sys = realise(&model).unwrap();
    let faults = FaultDirections::all(&sys, InputFaultKind::Measurement);
    let selection = select_optimal_e(&sys, &faults, &SelectConfig::h2_max()).unwrap();
    assert!(selection.candidates[1].score.is_none());
    assert!(selection.candidates[1].spectral_radius > 1.0);
    assert!(selection.j(1).is_none());
    assert_ne!(selection.chosen, 1);
    // All unstable.
    let bad = diagonal_model(
        &[[0.9, 0.5]],
        &[vec![[1.5, 0.1]], vec![[1.2, 0.9]]],
        &[vec![1.0], vec![1.0]],
        3,
    );
    let bad_sys = realise(&bad).unwrap();
    let bad_faults = FaultDirections::all(&bad_sys, InputFaultKind::Actuator);
    assert_eq!(
        select_optimal_e(&bad_sys, &bad_faults, &SelectConfig::h2_max()).unwrap_err(),
        NormError::NoStableCandidate { n_candidates: 3 }
    );
    // Weights.
    let mut config = SelectConfig {
        criterion: NormKind::H2,
        aggregate: RegionAggregate::Weighted,
        region_weights: None,
    };
    assert_eq!(
        select_optimal_e(&sys, &faults, &config).unwrap_err(),
        NormError::MissingRegionWeights
    );
    config.region_weights = Some(vec![1.0]);
    assert!(matches!(
        select_optimal_e(&sys, &faults, &config),
        Err(NormError::RegionWeightsLength {
            len: 1,
            expected: 2
        })
    ));
    config.region_weights = Some(vec![1.0, -0.5]);
    assert!(matches!(
        select_optimal_e(&sys, &faults, &config),
        Err(NormError::RegionWeight { index: 1, .. })
    ));
    config.region_weights = Some(vec![0.0, 0.0]);
    assert!(matches!(
        select_optimal_e(&sys, &faults, &config),
        Err(NormError::RegionWeight { .. })
    ));
    config.region_weights = Some(vec![f64::NAN, 1.0]);
    assert!(matches!(
        select_optimal_e(&sys, &faults, &config),
        Err(NormError::RegionWeight { index: 0, .. })
    ));
    // Unstable transfer matrices have no norm.
    let unstable = TransferMatrix::new(
        DMatrix::from_element(1, 1, 1.2),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::from_element(1, 1, 1.0),
        DMatrix::zeros(1, 1),
    )
    .unwrap();
    assert!(matches!(
        h2_norm(&unstable),
        Err(NormError::Unstable { .. })
    ));
    assert!(matches!(
        hinf_norm(&unstable),
        Err(NormError::Unstable { .. })
    ));
    assert!(matches!(
        dc_gain(&unstable),
        Err(NormError::Unstable { .. })
    ));
    // Shapes and values.
    let shape = TransferMatrix::new(
        DMatrix::zeros(2, 2),
        DMatrix::zeros(3, 1),
        DMatrix::zeros(1, 2),
        DMatrix::zeros(1, 1),
    );
    assert!(matches!(
        shape,
        Err(NormError::Design(DesignError::Shape { .. }))
    ));
    let nan = TransferMatrix::new(
        DMatrix::from_element(1, 1, f64::NAN),
        DMatrix::zeros(1, 1),
        DMatrix::zeros(1, 1),
        DMatrix::zeros(1, 1),
    );
    assert!(matches!(
        nan,
        Err(NormError::Design(DesignError::NonFinite { .. }))
    ));
    let generator = decoupled_for_region(&sys, 0).unwrap();
    assert!(matches!(
        TransferMatrix::disturbance(&sys, &generator, 5),
        Err(NormError::Design(DesignError::Region {
            index: 5,
            n_regions: 2
        }))
    ));
    let other = realise(&three_region_model()).unwrap();
    let other_faults = FaultDirections::all(&other, InputFaultKind::Actuator);
    assert!(matches!(
        TransferMatrix::fault(&generator, &other_faults),
        Err(NormError::Design(DesignError::Shape { .. }))
    ));
    assert!(matches!(
        score_design(&other, &generator, &faults, None),
        Err(NormError::Design(_))
    ));
}

#[test]
fn the_matched_innovation_design_has_the_smallest_disturbance_h2() {
    // With K = E_j the residual is the innovation d itself, the minimum-variance one-step
    // prediction error: any other gain adds filtered past disturbances (method.md §3.5a).
    let model = three_region_model();
    let sys = realise(&model).unwrap();
    let others = [
        classical(&sys, &default_poles(6)).unwrap(),
        dead_beat(&sys).unwrap(),
    ];
    for j in 0..3 {
        let matched = h2_norm(
            &TransferMatrix::disturbance(&sys, &decoupled_for_region(&sys, j).unwrap(), j).unwrap(),
        )
        .unwrap();
        for i in (0..3).filter(|&i| i != j) {
            let mismatched = decoupled_for_region(&sys, i).unwrap();
            assert!(
                matched
                    < h2_norm(&TransferMatrix::disturbance(&sys, &mismatched, j).unwrap()).unwrap()
            );
        }
        for other in &others {
            assert!(
                matched < h2_norm(&TransferMatrix::disturbance(&sys, other, j).unwrap()).unwrap()
            );
        }
    }
}
