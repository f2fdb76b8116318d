//! Integration tests of the norms and of the optimal-E selection (method.md §3.6, §7 T12).

use fdd::model::MimoArmax;
use fdd::norms::{
    CandidateId, HINF_RELATIVE_TOLERANCE, HinfNorm, NormError, NormKind, RegionAggregate,
    SelectConfig, TransferMatrix, dc_gain, dc_norm, dc_norm_columns, frequency_grid, h2_norm,
    h2_norm_columns, hinf_norm, hinf_norm_columns, score_design, select_optimal_e,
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

/// Maximum of a smooth `f` on `[0, π]`: the best of 4097 points, then golden-section search on
/// the bracket around it (a reference independent of the level-set method).
fn dense_maximum(f: impl Fn(f64) -> f64) -> (f64, f64) {
    let n = 4096;
    let h = std::f64::consts::PI / n as f64;
    let k_best = (0..=n)
        .max_by(|&i, &j| f(i as f64 * h).total_cmp(&f(j as f64 * h)))
        .unwrap();
    let (mut lo, mut hi) = (
        (k_best as f64 - 1.0).max(0.0) * h,
        (k_best as f64 + 1.0).min(n as f64) * h,
    );
    let ratio = (5.0_f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (x1, x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
        if f(x1) > f(x2) {
            hi = x2;
        } else {
            lo = x1;
        }
    }
    let omega = 0.5 * (lo + hi);
    (f(omega), omega)
}

/// `σ_max(G(e^{jω}))`.
fn sigma_max(g: &TransferMatrix, omega: f64) -> f64 {
    g.frequency_response(omega)
        .unwrap()
        .svd(false, false)
        .singular_values
        .max()
}

/// `G(z) = b / (1 - a z^-1) = b + a b (z - a)^{-1}`.
fn first_order(a: f64, b: f64) -> TransferMatrix {
    let el = |v| DMatrix::from_element(1, 1, v);
    TransferMatrix::new(el(a), el(1.0), el(a * b), el(b)).unwrap()
}

/// `G(z) = 1 / (1 + c_1 z^-1 + c_2 z^-2)` in controllable canonical form:
/// `G = 1 + (-c_1 z - c_2) / (z^2 + c_1 z + c_2)`.
fn second_order(c1: f64, c2: f64) -> TransferMatrix {
    TransferMatrix::new(
        DMatrix::from_row_slice(2, 2, &[-c1, -c2, 1.0, 0.0]),
        DMatrix::from_row_slice(2, 1, &[1.0, 0.0]),
        DMatrix::from_row_slice(1, 2, &[-c1, -c2]),
        DMatrix::from_element(1, 1, 1.0),
    )
    .unwrap()
}

/// `||G||_∞ = peak` (certified: value within `tol`, upper bound above it) and `||G||_2^2 = h2_sq`.
fn assert_closed_forms(g: &TransferMatrix, peak: f64, h2_sq: f64, tol: f64) -> HinfNorm {
    let hinf = hinf_norm(g).unwrap();
    assert!((hinf.value - peak).abs() < tol * peak, "{hinf:?} vs {peak}");
    assert!(
        hinf.upper_bound >= peak * (1.0 - 1e-12),
        "{hinf:?} vs {peak}"
    );
    assert!(hinf.upper_bound <= hinf.value * (1.0 + 2.0 * HINF_RELATIVE_TOLERANCE));
    assert!(hinf.grid_lower_bound <= hinf.value);
    let h2 = h2_norm(g).unwrap();
    assert!(
        (h2 * h2 - h2_sq).abs() < tol * h2_sq,
        "{} vs {h2_sq}",
        h2 * h2
    );
    hinf
}

/// A random `p x s` system of `n` states with `ρ(A) = rho`.
fn random_stable(
    rng: &mut ChaCha8Rng,
    (n, p, s): (usize, usize, usize),
    rho: f64,
    d_scale: f64,
) -> TransferMatrix {
    let mut a = random_matrix(rng, n, n, 0.4);
    let rho_a = a
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    a *= rho / rho_a;
    TransferMatrix::new(
        a,
        random_matrix(rng, n, s, 1.0),
        random_matrix(rng, p, n, 1.0),
        random_matrix(rng, p, s, d_scale),
    )
    .unwrap()
}

/// A random orthogonal `n x n` matrix (Q of the QR of a Gaussian matrix).
fn random_orthogonal(rng: &mut ChaCha8Rng, n: usize) -> DMatrix<f64> {
    random_matrix(rng, n, n, 1.0).qr().q()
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
fn first_order_closed_forms_down_to_rho_0_9999() {
    // G = b / (1 - a z^-1): H2^2 = b^2 / (1 - a^2), H-inf = |b| / (1 - |a|) at ω = 0 (a > 0) or
    // ω = π (a < 0).
    for a in [0.5, -0.5, 0.9, 0.999, 0.9999, -0.9999] {
        for b in [1.0, -2.5] {
            let g = first_order(a, b);
            let h2_sq = b * b / (1.0 - a * a);
            let peak = b.abs() / (1.0 - a.abs());
            let hinf = assert_closed_forms(&g, peak, h2_sq, 1e-9);
            let omega = if a > 0.0 { 0.0 } else { std::f64::consts::PI };
            assert_eq!(hinf.omega_rad, omega);
        }
    }
    // What a Markov sum stopped at 10^4 terms returned at a = 0.9999: 1 - a^{2e4} = 86.5 % of
    // the exact value, a loss the Stein solution does not have.
    let a: f64 = 0.9999;
    let truncated: f64 = (0..10_000).map(|t| a.powi(2 * t)).sum();
    assert!(truncated < 0.87 / (1.0 - a * a));
}

#[test]
fn second_order_resonance_between_grid_points_is_found() {
    // Poles r e^{±jθ}, r = 0.9999: |G| peaks at cos ω_p = (1 + r^2) cos θ / (2r) with
    // |G(ω_p)| = 1 / ((1 - r^2) sin θ), and H2^2 = (1 + c_2) / ((1 - c_2)((1 + c_2)^2 - c_1^2)).
    let (r, theta) = (0.9999_f64, 0.3_f64);
    let (c1, c2) = (-2.0 * r * theta.cos(), r * r);
    let g = second_order(c1, c2);
    let peak = 1.0 / ((1.0 - r * r) * theta.sin());
    let omega_p = ((1.0 + r * r) * theta.cos() / (2.0 * r)).acos();
    let h2_sq = (1.0 + c2) / ((1.0 - c2) * ((1.0 + c2).powi(2) - c1 * c1));
    let hinf = assert_closed_forms(&g, peak, h2_sq, 1e-9);
    assert!((hinf.omega_rad - omega_p).abs() < 1e-6);
    // The resonance is 2 (1 - r) = 2e-4 rad wide and ω_p = 97.78 grid steps (π / 1024): the
    // nearest grid point is 0.22 steps = 6.7 (1 - r) away, where |G| is about
    // peak / sqrt(1 + 6.7^2) = 0.15 peak.
    assert!(hinf.grid_lower_bound < 0.5 * peak);
}

#[test]
fn mimo_near_the_unit_circle_against_closed_forms() {
    // G = U diag(g_1, g_2, g_3) V with orthogonal U, V and a dense state similarity: the
    // singular values are the |g_k|, so H-inf = max_k peak_k and H2^2 = Σ_k H2(g_k)^2.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let channels = [
        (0.9999_f64, 1.1_f64, 0.7),
        (0.9995, 2.0, 1.0),
        (0.99, 0.4, 3.0),
    ];
    let n = 2 * channels.len();
    let mut a = DMatrix::zeros(n, n);
    let mut b = DMatrix::zeros(n, 3);
    let mut c = DMatrix::zeros(3, n);
    let mut d = DMatrix::zeros(3, 3);
    let mut peak: f64 = 0.0;
    let mut h2_sq = 0.0;
    for (k, &(r, theta, gain)) in channels.iter().enumerate() {
        let (c1, c2) = (-2.0 * r * theta.cos(), r * r);
        let g_k = second_order(c1, c2);
        a.view_mut((2 * k, 2 * k), (2, 2)).copy_from(g_k.a());
        b.view_mut((2 * k, k), (2, 1)).copy_from(&(g_k.b() * gain));
        c.view_mut((k, 2 * k), (1, 2)).copy_from(g_k.c());
        d[(k, k)] = gain;
        peak = peak.max(gain / ((1.0 - r * r) * theta.sin()));
        h2_sq += gain * gain * (1.0 + c2) / ((1.0 - c2) * ((1.0 + c2).powi(2) - c1 * c1));
    }
    let (u, v) = (
        random_orthogonal(&mut rng, 3),
        random_orthogonal(&mut rng, 3),
    );
    let t = DMatrix::identity(n, n) + random_matrix(&mut rng, n, n, 0.2);
    let t_inv = t.clone().try_inverse().unwrap();
    let g =
        TransferMatrix::new(&t_inv * a * &t, &t_inv * b * &v, &u * c * &t, &u * d * &v).unwrap();
    assert_closed_forms(&g, peak, h2_sq, 1e-8);
}

#[test]
fn certified_hinf_brackets_the_grid_and_dense_probes_on_random_mimo_systems() {
    // Well-damped random systems (ρ = 0.8): the grid is close to the peak, the certified value at
    // least the grid and at most the grid plus the grid's discretisation error (curvature times
    // the squared half spacing, well below 1e-3 relative here), the upper bound above every
    // σ_max found by 2000 random probes.
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for (n, p, s) in [(4, 2, 3), (6, 3, 2), (12, 6, 8)] {
        let g = random_stable(&mut rng, (n, p, s), 0.8, 0.3);
        let hinf = hinf_norm(&g).unwrap();
        let grid = frequency_grid()
            .map(|w| sigma_max(&g, w))
            .fold(0.0, f64::max);
        assert_eq!(hinf.grid_lower_bound, grid);
        assert!(
            grid <= hinf.value && hinf.value <= grid * (1.0 + 1e-3),
            "{hinf:?}"
        );
        let (dense, _) = dense_maximum(|w| sigma_max(&g, w));
        assert!(
            (hinf.value - dense).abs() < 1e-9 * dense,
            "{hinf:?} vs {dense}"
        );
        for _ in 0..2000 {
            let w = rng.random_range(0.0..std::f64::consts::PI);
            assert!(sigma_max(&g, w) <= hinf.upper_bound);
        }
        let columns = hinf_norm_columns(&g).unwrap();
        assert!(columns.iter().all(|&c| c <= hinf.upper_bound));
    }
}

#[test]
fn t12_h2_equals_grid_average_for_a_mimo_system() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let g = random_stable(&mut rng, (5, 2, 3), 0.8, 1.0);
    let h2 = h2_norm(&g).unwrap();
    let grid = grid_average_h2_squared(&g);
    assert!(
        (grid - h2 * h2).abs() < 1e-3 * h2 * h2,
        "grid {grid}, stein {}",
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
            let mut grid_expected: f64 = 0.0;
            let mut h2_expected = 0.0;
            for k in 0..3 {
                let (num, den, lambda) = channel(k);
                let gain = |w: f64| scalar_response(&num, &den, w).norm() * lambda.sqrt();
                for w in frequency_grid() {
                    grid_expected = grid_expected.max(gain(w));
                }
                hinf_expected = hinf_expected.max(dense_maximum(gain).0);
                h2_expected += lambda * scalar_h2_squared(&num, &den);
            }
            let hinf = hinf_norm(&g).unwrap();
            let h2 = h2_norm(&g).unwrap();
            // W = I and diagonal D: G_d is diagonal, its largest singular value the largest channel
            // gain; the grid value is the grid maximum, the certified value the true peak.
            assert!(
                (hinf.grid_lower_bound - grid_expected).abs() < 1e-10 * grid_expected,
                "({i}, {j})"
            );
            assert!(
                (hinf.value - hinf_expected).abs() < 1e-9 * hinf_expected,
                "({i}, {j}): {} vs {hinf_expected}",
                hinf.value
            );
            assert!(hinf.upper_bound >= hinf_expected * (1.0 - 1e-12));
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
        max_spectral_radius: 1.0,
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
    // The radius bound: the chosen candidate excluded, the best of the others is chosen (scored
    // as before); a bound below every radius leaves none.
    let chosen_radius = selection.candidates[selection.chosen].spectral_radius;
    let bounded = SelectConfig {
        max_spectral_radius: chosen_radius,
        ..config.clone()
    };
    match select_optimal_e(&sys, &faults, &bounded) {
        Ok(sel) => {
            assert!(sel.candidates[sel.chosen].spectral_radius < chosen_radius);
            let best = (0..4)
                .filter(|&i| sel.candidates[i].spectral_radius < chosen_radius)
                .map(|i| sel.j(i).unwrap())
                .fold(f64::INFINITY, f64::min);
            assert_eq!(sel.j(sel.chosen).unwrap(), best);
            assert_eq!(sel.candidates, selection.candidates);
        }
        Err(err) => assert!(
            selection
                .candidates
                .iter()
                .all(|c| c.spectral_radius >= chosen_radius),
            "{err}"
        ),
    }
    let none = SelectConfig {
        max_spectral_radius: 0.0,
        ..config.clone()
    };
    assert_eq!(
        select_optimal_e(&sys, &faults, &none).unwrap_err(),
        NormError::NoStableCandidate {
            n_candidates: 4,
            max_spectral_radius: 0.0
        }
    );
    // Every criterion and aggregation gives a valid choice.
    for criterion in [NormKind::H2, NormKind::HInf, NormKind::Dc] {
        for aggregate in [RegionAggregate::Max, RegionAggregate::Weighted] {
            let config = SelectConfig {
                criterion,
                aggregate,
                region_weights: Some(weights.clone()),
                max_spectral_radius: 1.0,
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
        NormError::NoStableCandidate {
            n_candidates: 3,
            max_spectral_radius: fdd::norms::DEFAULT_MAX_SPECTRAL_RADIUS
        }
    );
    // Weights.
    let mut config = SelectConfig {
        criterion: NormKind::H2,
        aggregate: RegionAggregate::Weighted,
        region_weights: None,
        max_spectral_radius: 1.0,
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
