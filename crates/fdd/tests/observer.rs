//! Integration tests of the realisation and the residual generators (method.md §7: T1, T4-T10),
//! online/batch equality and bad-input errors.

mod simulate;

use fdd::model::MimoArmax;
use fdd::observer::{
    DesignError, DirectConfig, DirectForm, EigvecConfig, FaultDirections, FaultSignal,
    InputFaultKind, ResidualGenerator, approximate_assignment, attainable_subspace, classical,
    dead_beat, decoupled, decoupled_for_region, default_poles, direct, gain_from_left_eigenvectors,
    project_left_eigenvector, psi_left_null_space,
};
use fdd::realise::{RealiseError, StateSpace, Structure, realise};
use nalgebra::{Complex, DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use simulate::{row, simulate_polynomial, simulate_state_space};

// ---------------------------------------------------------------------------------------------
// Helpers.

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| scale * normal(rng))
}

/// Coefficients `[c_1, c_2]` of `(1 - a z^-1)(1 - b z^-1)`.
fn second_order(a: f64, b: f64) -> [f64; 2] {
    [-(a + b), a * b]
}

/// A random order-2 model with diagonal `Q`, `D_i` (roots in the given ranges) and full `P`.
fn diagonal_model(rng: &mut ChaCha8Rng, m: usize, r: usize, n_regions: usize) -> MimoArmax {
    let mut q1 = DMatrix::zeros(m, m);
    let mut q2 = DMatrix::zeros(m, m);
    for k in 0..m {
        let [c1, c2] = second_order(rng.random_range(0.3..0.95), rng.random_range(0.1..0.9));
        q1[(k, k)] = c1;
        q2[(k, k)] = c2;
    }
    let p = vec![random_matrix(rng, m, r, 1.0), random_matrix(rng, m, r, 0.5)];
    let mut d = Vec::new();
    let mut lambda = Vec::new();
    for _ in 0..n_regions {
        let mut d1 = DMatrix::zeros(m, m);
        let mut d2 = DMatrix::zeros(m, m);
        let mut l = DMatrix::zeros(m, m);
        for k in 0..m {
            let [c1, c2] = second_order(rng.random_range(-0.6..0.6), rng.random_range(-0.6..0.6));
            d1[(k, k)] = c1;
            d2[(k, k)] = c2;
            l[(k, k)] = rng.random_range(0.5..2.0);
        }
        d.push(vec![d1, d2]);
        lambda.push(l);
    }
    MimoArmax::new(vec![q1, q2], p, d, lambda).unwrap()
}

/// A random model of order `n` with full coefficient matrices whose `Q` and `D` are stable.
fn full_model(rng: &mut ChaCha8Rng, m: usize, r: usize, n: usize) -> MimoArmax {
    loop {
        let q: Vec<DMatrix<f64>> = (0..n)
            .map(|j| random_matrix(rng, m, m, 0.5 / (j + 1) as f64))
            .collect();
        let p: Vec<DMatrix<f64>> = (0..n).map(|_| random_matrix(rng, m, r, 1.0)).collect();
        let d: Vec<DMatrix<f64>> = (0..n)
            .map(|j| random_matrix(rng, m, m, 0.3 / (j + 1) as f64))
            .collect();
        let l = random_matrix(rng, m, m, 0.5);
        let lambda = &l * l.transpose() + DMatrix::identity(m, m) * 0.1;
        let model = MimoArmax::new(q, p, vec![d], vec![lambda]).unwrap();
        let sys = realise(&model).unwrap();
        let rho_a = spectral_radius(sys.a());
        let rho_d = spectral_radius(&(sys.a() - sys.e(0).unwrap() * sys.c()));
        if rho_a < 0.95 && rho_d < 0.95 {
            return model;
        }
    }
}

fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

fn sorted_real_eigenvalues(a: &DMatrix<f64>) -> Vec<f64> {
    let eig = a.complex_eigenvalues();
    assert!(
        eig.iter().all(|z| z.im.abs() < 1e-9),
        "complex eigenvalues {eig:?}"
    );
    let mut v: Vec<f64> = eig.iter().map(|z| z.re).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The equation error `v = Q(z) y - P(z) u` from zero prehistory.
fn equation_error(model: &MimoArmax, u: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    let mut v = DMatrix::zeros(y.nrows(), y.ncols());
    for t in 0..y.nrows() {
        let mut v_t = row(y, t);
        for j in 1..=model.order() {
            if t >= j {
                v_t += &model.q()[j - 1] * row(y, t - j) - &model.p()[j - 1] * row(u, t - j);
            }
        }
        v.set_row(t, &v_t.transpose());
    }
    v
}

/// `e = D_K(z)^{-1} v` with `D_K = I + K_1 z^-1 + ..`, from zero prehistory.
fn inverse_filter(coeffs: &[DMatrix<f64>], v: &DMatrix<f64>) -> DMatrix<f64> {
    let mut e = DMatrix::zeros(v.nrows(), v.ncols());
    for t in 0..v.nrows() {
        let mut e_t = row(v, t);
        for (j, c_j) in coeffs.iter().enumerate() {
            if t > j {
                e_t -= c_j * row(&e, t - j - 1);
            }
        }
        e.set_row(t, &e_t.transpose());
    }
    e
}

/// `out = N(z) v` with `N = I + N_1 z^-1 + ..`, from zero prehistory.
fn fir_filter(coeffs: &[DMatrix<f64>], v: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = v.clone();
    for t in 0..v.nrows() {
        let mut o_t = row(v, t);
        for (j, c_j) in coeffs.iter().enumerate() {
            if t > j {
                o_t += c_j * row(v, t - j - 1);
            }
        }
        out.set_row(t, &o_t.transpose());
    }
    out
}

fn random_record(rng: &mut ChaCha8Rng, n_samples: usize, n_channels: usize) -> DMatrix<f64> {
    random_matrix(rng, n_samples, n_channels, 1.0)
}

fn worked_example() -> MimoArmax {
    let diag = |a: f64, b: f64| DMatrix::from_row_slice(2, 2, &[a, 0.0, 0.0, b]);
    MimoArmax::new(
        vec![diag(-1.2, -0.7), diag(0.5, 0.1)],
        vec![
            DMatrix::from_column_slice(2, 1, &[0.8, 0.5]),
            DMatrix::from_column_slice(2, 1, &[0.3, -0.2]),
        ],
        vec![vec![diag(0.6, 0.3), diag(0.2, 0.0)]],
        vec![DMatrix::identity(2, 2)],
    )
    .unwrap()
}

/// `K_j` blocks of a gain (`n_x x m`) for a realisation with `m` outputs.
fn blocks(k: &DMatrix<f64>, m: usize) -> Vec<DMatrix<f64>> {
    (0..k.nrows() / m)
        .map(|j| k.rows(j * m, m).into_owned())
        .collect()
}

fn assert_spectra_match(computed: &[Complex<f64>], expected: &[Complex<f64>], tol: f64) {
    assert_eq!(computed.len(), expected.len());
    let mut used = vec![false; computed.len()];
    for z in expected {
        let (idx, dist) = computed
            .iter()
            .enumerate()
            .filter(|(i, _)| !used[*i])
            .map(|(i, c)| (i, (c - z).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(
            dist < tol,
            "eigenvalue {z} missing (closest at distance {dist:e}) in {computed:?}"
        );
        used[idx] = true;
    }
}

// ---------------------------------------------------------------------------------------------
// T1: realisation.

#[test]
fn t1_worked_example_realisation() {
    let model = worked_example();
    let sys = realise(&model).unwrap();
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(4, 4, &[
        1.2, 0.0, 1.0, 0.0,
        0.0, 0.7, 0.0, 1.0,
        -0.5, 0.0, 0.0, 0.0,
        0.0, -0.1, 0.0, 0.0,
    ]);
    let e = DMatrix::from_row_slice(4, 2, &[1.8, 0.0, 0.0, 1.0, -0.3, 0.0, 0.0, -0.1]);
    assert!((sys.a() - a).amax() < 1e-15);
    assert!((sys.e(0).unwrap() - e).amax() < 1e-15);
    assert_eq!(sys.b().as_slice(), &[0.8, 0.5, 0.3, -0.2]);
    assert_eq!(
        sys.c(),
        &DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0])
    );
    assert_eq!(sys.structure(), Structure::BlockCompanion { order: 2 });
    let q2 = DMatrix::from_row_slice(2, 2, &[0.5, 0.0, 0.0, 0.1]);
    assert!((sys.q_coefficient(2).unwrap() - q2).amax() < 1e-15);
    assert!(sys.q_coefficient(3).is_none() && sys.q_coefficient(0).is_none());
    let eig_a: Vec<Complex<f64>> = sys.a().complex_eigenvalues().iter().copied().collect();
    let s = 0.14_f64.sqrt(); // 0.6 ± j sqrt(0.5 - 0.36)
    assert_spectra_match(
        &eig_a,
        &[
            Complex::new(0.6, s),
            Complex::new(0.6, -s),
            Complex::new(0.5, 0.0),
            Complex::new(0.2, 0.0),
        ],
        1e-12,
    );
    let a_ec = sys.a() - sys.e(0).unwrap() * sys.c();
    let eig_d: Vec<Complex<f64>> = a_ec.complex_eigenvalues().iter().copied().collect();
    let s_d = 0.11_f64.sqrt(); // -0.3 ± j sqrt(0.2 - 0.09)
    assert_spectra_match(
        &eig_d,
        &[
            Complex::new(-0.3, s_d),
            Complex::new(-0.3, -s_d),
            Complex::new(-0.3, 0.0),
            Complex::new(0.0, 0.0),
        ],
        1e-12,
    );
    assert!((sys.c() * sys.b() - DMatrix::from_column_slice(2, 1, &[0.8, 0.5])).amax() < 1e-15);
    assert!(
        (sys.c() * sys.a() * sys.b() - DMatrix::from_column_slice(2, 1, &[1.26, 0.15])).amax()
            < 1e-14
    );
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let u = random_record(&mut rng, 500, 1);
    let d = random_record(&mut rng, 500, 2);
    let y_poly = simulate_polynomial(&model, 0, &u, &d);
    let y_ss = simulate_state_space(&sys, 0, &u, &d, &DVector::zeros(4), None);
    assert!((y_poly - y_ss).amax() < 1e-10);
}

#[test]
fn t1_random_full_models_of_any_order() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for (n, m, r) in [(1, 3, 2), (2, 3, 2), (3, 2, 1), (2, 6, 2)] {
        let model = full_model(&mut rng, m, r, n);
        let sys = realise(&model).unwrap();
        assert_eq!(sys.n_states(), n * m);
        assert_eq!(sys.structure(), Structure::BlockCompanion { order: n });
        // Simulation equals the polynomial recursion.
        let u = random_record(&mut rng, 400, r);
        let d = random_record(&mut rng, 400, m);
        let y_poly = simulate_polynomial(&model, 0, &u, &d);
        let y_ss = simulate_state_space(&sys, 0, &u, &d, &DVector::zeros(n * m), None);
        assert!(
            (&y_poly - y_ss).amax() < 1e-10 * (1.0 + y_poly.amax()),
            "n = {n}, m = {m}"
        );
        // Markov parameters.
        assert!((sys.c() * sys.b() - &model.p()[0]).amax() < 1e-14);
        if n >= 2 {
            let expected = &model.p()[1] - &model.q()[0] * &model.p()[0];
            assert!((sys.c() * sys.a() * sys.b() - expected).amax() < 1e-13);
        }
        // eig(A) are roots of det(z^n Q(z)), eig(A - E C) roots of det(z^n D(z)).
        let check_roots = |mat: &DMatrix<f64>, coeffs: &[DMatrix<f64>]| {
            for lambda in mat.complex_eigenvalues().iter() {
                let mut poly = DMatrix::<Complex<f64>>::identity(m, m) * lambda.powu(n as u32);
                for (j, c_j) in coeffs.iter().enumerate() {
                    poly += c_j.map(|v| Complex::new(v, 0.0)) * lambda.powu((n - j - 1) as u32);
                }
                let sv = poly.clone().svd(false, false).singular_values;
                let smallest = sv.iter().copied().fold(f64::INFINITY, f64::min);
                assert!(
                    smallest < 1e-9 * (1.0 + poly.norm()),
                    "lambda {lambda}: sigma_min {smallest:e}"
                );
            }
        };
        check_roots(sys.a(), model.q());
        check_roots(
            &(sys.a() - sys.e(0).unwrap() * sys.c()),
            model.d(0).unwrap(),
        );
    }
}

// ---------------------------------------------------------------------------------------------
// T4-T7: the designs on the realisation of §2.

#[test]
fn t4_innovation_equals_polynomial_filter_for_a_full_gain() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let model = full_model(&mut rng, 3, 2, 2);
    let sys = realise(&model).unwrap();
    let base = classical(&sys, &default_poles(6)).unwrap();
    let k = base.k() + random_matrix(&mut rng, 6, 3, 0.01);
    let generator = ResidualGenerator::new(&sys, k.clone(), DMatrix::identity(3, 3)).unwrap();
    assert!(
        generator.spectral_radius() < 1.0,
        "rho = {}",
        generator.spectral_radius()
    );
    // The identity is algebraic: it holds for any data.
    let u = random_record(&mut rng, 300, 2);
    let y = random_record(&mut rng, 300, 3);
    let r = generator.run(&u, &y).unwrap();
    let d_k: Vec<DMatrix<f64>> = blocks(&k, 3)
        .iter()
        .zip(model.q())
        .map(|(k_j, q_j)| q_j + k_j)
        .collect();
    let expected = inverse_filter(&d_k, &equation_error(&model, &u, &y));
    assert!((r - &expected).amax() < 1e-10 * (1.0 + expected.amax()));
}

#[test]
fn t5_decoupled_gives_r_equal_d_after_the_transient() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let model = diagonal_model(&mut rng, 6, 2, 3);
    let sys = realise(&model).unwrap();
    let u = random_record(&mut rng, 400, 2);
    let d = random_record(&mut rng, 400, 6);
    for region in 0..3 {
        let generator = decoupled_for_region(&sys, region).unwrap();
        assert!(generator.spectral_radius() < 0.9);
        // From x(0) = 0: r = d exactly.
        let y = simulate_state_space(&sys, region, &u, &d, &DVector::zeros(12), None);
        let r = generator.run(&u, &y).unwrap();
        assert!((&r - &d).amax() < 1e-12, "region {region}");
        // From a random x(0): r = d once the transient has decayed.
        let x0 = DVector::from_fn(12, |_, _| 5.0 * normal(&mut rng));
        let y = simulate_state_space(&sys, region, &u, &d, &x0, None);
        let r = generator.run(&u, &y).unwrap();
        let late = (r.rows(300, 100) - d.rows(300, 100)).amax();
        assert!(late < 1e-10, "region {region}: {late:e}");
        assert!(
            (r.rows(0, 5) - d.rows(0, 5)).amax() > 1e-3,
            "the transient is visible"
        );
    }
    // Mismatched region j with E* = E_0: r = D_0(z)^{-1} D_j(z) d.
    let generator = decoupled(&sys, sys.e(0).unwrap()).unwrap();
    let y = simulate_state_space(&sys, 2, &u, &d, &DVector::zeros(12), None);
    let r = generator.run(&u, &y).unwrap();
    let expected = inverse_filter(model.d(0).unwrap(), &fir_filter(model.d(2).unwrap(), &d));
    assert!((r - &expected).amax() < 1e-10 * (1.0 + expected.amax()));
}

#[test]
fn t6_dead_beat_is_nilpotent_with_the_equation_error_as_residual() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for n in [2, 3] {
        let model = full_model(&mut rng, 3, 2, n);
        let sys = realise(&model).unwrap();
        let generator = dead_beat(&sys).unwrap();
        let mut power = DMatrix::identity(3 * n, 3 * n);
        for _ in 0..n {
            power = generator.a_c() * power;
        }
        assert_eq!(power.amax(), 0.0, "A_c^n = 0 exactly");
        let u = random_record(&mut rng, 200, 2);
        let y = random_record(&mut rng, 200, 3);
        let r = generator.run(&u, &y).unwrap();
        let v = equation_error(&model, &u, &y);
        assert!((&r - &v).amax() < 1e-12);
        // Finite memory: from any x̂(0) the residual is exact after n samples.
        let x0: Vec<f64> = (0..3 * n).map(|_| 10.0 * normal(&mut rng)).collect();
        let mut state = generator.state_from(&x0).unwrap();
        let r_any = generator.run_from(&mut state, &u, &y).unwrap();
        assert!((r_any.rows(n, 200 - n) - v.rows(n, 200 - n)).amax() < 1e-11);
        assert!((r_any.rows(0, n) - v.rows(0, n)).amax() > 1e-3);
    }
}

#[test]
fn t7_classical_eigenvalues_equal_the_requested_poles() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let model = full_model(&mut rng, 6, 2, 2);
    let sys = realise(&model).unwrap();
    let poles = default_poles(12);
    assert!((poles[0] - 0.5).abs() < 1e-15 && (poles[11] - 0.8).abs() < 1e-15);
    let generator = classical(&sys, &poles).unwrap();
    let placed = sorted_real_eigenvalues(generator.a_c());
    for (p, q) in placed.iter().zip(&poles) {
        assert!((p - q).abs() < 1e-8, "{placed:?}");
    }
    assert!(generator.w() == &DMatrix::identity(6, 6));
    // D_K = diag((1 - π_{k1} z^-1)(1 - π_{k2} z^-1)): the residual is D_L^{-1} (Q y - P u).
    let u = random_record(&mut rng, 200, 2);
    let y = random_record(&mut rng, 200, 6);
    let r = generator.run(&u, &y).unwrap();
    let mut d1 = DMatrix::zeros(6, 6);
    let mut d2 = DMatrix::zeros(6, 6);
    for k in 0..6 {
        let [c1, c2] = second_order(poles[2 * k], poles[2 * k + 1]);
        d1[(k, k)] = c1;
        d2[(k, k)] = c2;
    }
    let expected = inverse_filter(&[d1, d2], &equation_error(&model, &u, &y));
    assert!((r - &expected).amax() < 1e-9 * (1.0 + expected.amax()));
    // Order 3 with repeated poles per output.
    let model3 = full_model(&mut rng, 2, 1, 3);
    let sys3 = realise(&model3).unwrap();
    let poles3 = [0.2, 0.2, 0.6, -0.4, 0.1, 0.3];
    let g3 = classical(&sys3, &poles3).unwrap();
    let mut coeffs = g3
        .a_c()
        .complex_eigenvalues()
        .iter()
        .map(|z| z.re)
        .collect::<Vec<_>>();
    coeffs.sort_by(f64::total_cmp);
    let mut want = poles3.to_vec();
    want.sort_by(f64::total_cmp);
    for (p, q) in coeffs.iter().zip(&want) {
        assert!((p - q).abs() < 1e-6, "{coeffs:?}"); // a double pole is only sqrt(eps)-accurate
    }
}

#[test]
fn t7_classical_on_a_general_realisation_uses_dual_pole_placement() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let model = full_model(&mut rng, 3, 2, 2);
    let companion = realise(&model).unwrap();
    // A similarity transform destroys the companion structure.
    let t = DMatrix::identity(6, 6) + random_matrix(&mut rng, 6, 6, 0.2);
    let t_inv = t.clone().try_inverse().unwrap();
    let e = vec![&t * companion.e(0).unwrap()];
    let sys = StateSpace::new(
        &t * companion.a() * &t_inv,
        &t * companion.b(),
        companion.c() * &t_inv,
        companion.f().clone(),
        e,
        vec![model.lambda(0).unwrap().clone()],
    )
    .unwrap();
    assert_eq!(sys.structure(), Structure::General);
    let poles = default_poles(6);
    let generator = classical(&sys, &poles).unwrap();
    let placed = sorted_real_eigenvalues(generator.a_c());
    for (p, q) in placed.iter().zip(&poles) {
        assert!((p - q).abs() < 1e-8, "{placed:?}");
    }
    assert!(matches!(
        dead_beat(&sys),
        Err(DesignError::NotCompanion { .. })
    ));
    // K = E works on any structure: r = d.
    let g = decoupled_for_region(&sys, 0).unwrap();
    let u = random_record(&mut rng, 200, 2);
    let d = random_record(&mut rng, 200, 3);
    let y = simulate_state_space(&sys, 0, &u, &d, &DVector::zeros(6), None);
    assert!((g.run(&u, &y).unwrap() - d).amax() < 1e-10);
}

// ---------------------------------------------------------------------------------------------
// T8-T9: the direct design.

/// The feasible system of T8: `n_x = 3`, `m = 3`, `C = I`, `q = 1`, Chen-Patton form (`F = 0`).
fn feasible_system(rng: &mut ChaCha8Rng) -> StateSpace {
    let a = random_matrix(rng, 3, 3, 0.4);
    let b = random_matrix(rng, 3, 1, 1.0);
    let e = random_matrix(rng, 3, 1, 1.0);
    StateSpace::new(
        a,
        b,
        DMatrix::identity(3, 3),
        DMatrix::zeros(3, 1),
        vec![e],
        vec![DMatrix::identity(1, 1)],
    )
    .unwrap()
}

#[test]
fn t8_direct_design_decouples_exactly_on_a_feasible_system() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let sys = feasible_system(&mut rng);
    let e = sys.e(0).unwrap().clone();
    let design = direct(&sys, &e, &DirectConfig::exact(DirectForm::ChenPatton)).unwrap();
    let generator = &design.generator;
    let h = generator.h();
    assert_eq!(design.rank, 4);
    assert_eq!(generator.n_residuals(), 2);
    assert!((&h * generator.a_c()).norm() < 1e-10);
    assert!((&h * &e).norm() < 1e-10);
    assert!(design.h_ac_norm < 1e-10 && design.h_ed_norm < 1e-10);
    assert!(generator.spectral_radius() < 1.0);
    // r ≡ 0 for t >= 1 whatever e(0) and whatever the disturbance amplitude.
    let n_samples = 300;
    let u = random_record(&mut rng, n_samples, 1);
    let d = random_record(&mut rng, n_samples, 1);
    let x0 = DVector::from_fn(3, |_, _| normal(&mut rng));
    let y = simulate_state_space(&sys, 0, &u, &d, &x0, None);
    let r = generator.run(&u, &y).unwrap();
    let y_100 = simulate_state_space(&sys, 0, &u, &(&d * 100.0), &x0, None);
    let r_100 = generator.run(&u, &y_100).unwrap();
    let scale = 1.0 + y_100.amax();
    assert!(r.rows(1, n_samples - 1).amax() < 1e-10 * scale);
    assert!((r.rows(1, n_samples - 1) - r_100.rows(1, n_samples - 1)).amax() < 1e-10 * scale);
    // Parity form: r(t) = W y(t) - M y(t-1) - W C B u(t-1), for any data.
    let y_any = random_record(&mut rng, 50, 3);
    let u_any = random_record(&mut rng, 50, 1);
    let r_any = generator.run(&u_any, &y_any).unwrap();
    let wcb = generator.w() * sys.c() * sys.b();
    for t in 1..50 {
        let expected = generator.w() * row(&y_any, t)
            - &design.m_gain * row(&y_any, t - 1)
            - &wcb * row(&u_any, t - 1);
        assert!((row(&r_any, t) - expected).amax() < 1e-12);
    }
    // Faults: r(t) = W R2 f(t) + H (R1 - K R2) f(t-1) for t >= 1.
    let faults =
        FaultDirections::new(&sys, &[FaultSignal::Sensor(1), FaultSignal::Actuator(0)]).unwrap();
    let f = random_record(&mut rng, n_samples, 2);
    let y_f = simulate_state_space(&sys, 0, &u, &d, &x0, Some((&faults, &f)));
    let r_f = generator.run(&u, &y_f).unwrap();
    let g1 = generator.w() * faults.r2();
    let g2 = &h * (faults.r1() - generator.k() * faults.r2());
    for t in 1..n_samples {
        let expected = &g1 * row(&f, t) + &g2 * row(&f, t - 1);
        assert!((row(&r_f, t) - expected).amax() < 1e-10 * scale, "t = {t}");
    }
}

#[test]
fn t8_direct_design_in_the_innovations_form_leaves_only_w_d() {
    // n_x = 1 < m = 3: Ψ_in is 6 x 4, so decoupled residuals exist; r(t) = W d(t) for t >= 1.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let a = DMatrix::from_element(1, 1, 0.7);
    let b = random_matrix(&mut rng, 1, 2, 1.0);
    let c = random_matrix(&mut rng, 3, 1, 1.0);
    let e = random_matrix(&mut rng, 1, 3, 1.0);
    let sys = StateSpace::new(
        a,
        b,
        c,
        DMatrix::identity(3, 3),
        vec![e.clone()],
        vec![DMatrix::identity(3, 3)],
    )
    .unwrap();
    let design = direct(&sys, &e, &DirectConfig::exact(DirectForm::Innovations)).unwrap();
    let generator = &design.generator;
    let h = generator.h();
    assert!((&h * generator.a_c()).norm() < 1e-10);
    assert!((&h * (&e - generator.k())).norm() < 1e-10);
    let u = random_record(&mut rng, 200, 2);
    let d = random_record(&mut rng, 200, 3);
    let y = simulate_state_space(&sys, 0, &u, &d, &DVector::from_element(1, 3.0), None);
    let r = generator.run(&u, &y).unwrap();
    let expected = d * generator.w().transpose();
    assert!((r.rows(1, 199) - expected.rows(1, 199)).amax() < 1e-10);
}

#[test]
fn t9_direct_design_is_infeasible_on_the_paper_class() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    for m in [3, 6] {
        let model = diagonal_model(&mut rng, m, 2, 3);
        let sys = realise(&model).unwrap();
        for form in [DirectForm::Innovations, DirectForm::ChenPatton] {
            for e in [sys.e(0).unwrap().clone(), sys.e_mean()] {
                let (rank, z) = psi_left_null_space(&sys, &e, form, 1e-10).unwrap();
                assert_eq!((rank, z.nrows()), (2 * m, 0));
                let res = direct(&sys, &e, &DirectConfig::exact(form));
                assert_eq!(
                    res.unwrap_err(),
                    DesignError::Infeasible {
                        rank: 2 * m,
                        required: 2 * m - 1
                    }
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// T10: left eigenvectors.

#[test]
fn t10_left_eigenvector_gain_formula_and_projection() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let a = random_matrix(&mut rng, 4, 4, 0.5);
    let c = random_matrix(&mut rng, 2, 4, 1.0);
    let lambdas = [0.1, -0.2, 0.35, 0.5];
    let mut v = DMatrix::zeros(4, 4);
    let mut w_v = DMatrix::zeros(2, 4);
    for (i, &lambda) in lambdas.iter().enumerate() {
        let (p, _) = attainable_subspace(&a, &c, lambda).unwrap();
        let w = DVector::from_fn(2, |_, _| normal(&mut rng));
        v.set_column(i, &(&p * &w));
        w_v.set_column(i, &w);
    }
    let k = gain_from_left_eigenvectors(&v, &w_v).unwrap();
    let a_c = &a - &k * &c;
    for (i, &lambda) in lambdas.iter().enumerate() {
        let h = v.column(i);
        assert!((h.transpose() * &a_c - h.transpose() * lambda).amax() < 1e-10);
    }
    // An attainable h^d is returned unchanged, with its w.
    let (p, _) = attainable_subspace(&a, &c, 0.25).unwrap();
    let w_d = DVector::from_vec(vec![0.3, -1.2]);
    let h_d = &p * &w_d;
    let projected = project_left_eigenvector(&a, &c, 0.25, &h_d).unwrap();
    assert!((&projected.h - &h_d).amax() < 1e-12);
    assert!((&projected.w - &w_d).amax() < 1e-10);
    // A non-attainable h^d: the residual is orthogonal to span P(λ).
    let h_any = DVector::from_vec(vec![1.0, 0.0, 0.0, 0.0]);
    let projected = project_left_eigenvector(&a, &c, 0.25, &h_any).unwrap();
    assert!((p.transpose() * (&h_any - &projected.h)).amax() < 1e-12);
    assert!((&h_any - &projected.h).norm() > 1e-3);
    // Dependent eigenvectors are an error, not a garbage gain.
    let mut v_bad = v.clone();
    v_bad.set_column(3, &v.column(0).clone_owned());
    assert!(matches!(
        gain_from_left_eigenvectors(&v_bad, &w_v),
        Err(DesignError::Placement { .. })
    ));
}

#[test]
fn t10_approximate_assignment_diagnostic_on_the_realisation() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let model = diagonal_model(&mut rng, 3, 2, 2);
    let sys = realise(&model).unwrap();
    let e_star = sys.e_mean();
    let config = EigvecConfig::with_defaults(&sys, 2);
    let diag = approximate_assignment(&sys, &e_star, &config).unwrap();
    let a_c = diag.generator.a_c();
    // The assigned rows are exact left eigenvectors of A_c with the requested eigenvalues.
    for (h, &lambda) in diag.h_assigned.row_iter().zip(&config.decoupling_poles) {
        assert!((h * a_c - h * lambda).amax() < 1e-9);
    }
    let requested: Vec<Complex<f64>> = config
        .decoupling_poles
        .iter()
        .chain(&config.completion_poles)
        .map(|&p| Complex::new(p, 0.0))
        .collect();
    assert_spectra_match(
        &a_c.complex_eigenvalues()
            .iter()
            .copied()
            .collect::<Vec<_>>(),
        &requested,
        1e-7,
    );
    // Key finding 2: the desired rows C^T w are not attainable, and H = W C keeps a coupling.
    assert!(diag.projection_errors.iter().all(|&err| err > 1e-3));
    assert!(diag.coupling_h2 > 1e-3);
    assert!(diag.relative_coupling.is_finite());
}

// ---------------------------------------------------------------------------------------------
// Runtime: online equals batch; fault directions; bad input.

#[test]
fn online_steps_equal_the_batch_run_bit_for_bit() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let model = full_model(&mut rng, 6, 2, 2);
    let sys = realise(&model).unwrap();
    let mut generators = vec![
        classical(&sys, &default_poles(12)).unwrap(),
        decoupled_for_region(&sys, 0).unwrap(),
        dead_beat(&sys).unwrap(),
    ];
    let weighted = ResidualGenerator::new(
        &sys,
        generators[0].k().clone(),
        random_matrix(&mut rng, 4, 6, 1.0),
    )
    .unwrap();
    generators.push(weighted);
    let feasible = feasible_system(&mut rng);
    let e = feasible.e(0).unwrap().clone();
    let general = direct(&feasible, &e, &DirectConfig::exact(DirectForm::ChenPatton))
        .unwrap()
        .generator;
    for (idx, generator) in generators
        .iter()
        .chain(std::iter::once(&general))
        .enumerate()
    {
        let n_in = generator.n_inputs();
        let n_out = generator.n_outputs();
        let u = random_record(&mut rng, 257, n_in);
        let y = random_record(&mut rng, 257, n_out);
        let batch = generator.run(&u, &y).unwrap();
        let mut state = generator.initial_state();
        let mut r_t = vec![0.0; generator.n_residuals()];
        for t in 0..257 {
            let u_t: Vec<f64> = u.row(t).iter().copied().collect();
            let y_t: Vec<f64> = y.row(t).iter().copied().collect();
            generator.step(&mut state, &u_t, &y_t, &mut r_t).unwrap();
            for (j, &r_j) in r_t.iter().enumerate() {
                assert_eq!(
                    r_j.to_bits(),
                    batch[(t, j)].to_bits(),
                    "generator {idx}, sample {t}"
                );
            }
        }
        // A record split in two continues exactly.
        let mut state = generator.initial_state();
        let first = generator
            .run_from(
                &mut state,
                &u.rows(0, 100).into_owned(),
                &y.rows(0, 100).into_owned(),
            )
            .unwrap();
        let second = generator
            .run_from(
                &mut state,
                &u.rows(100, 157).into_owned(),
                &y.rows(100, 157).into_owned(),
            )
            .unwrap();
        assert_eq!(first, batch.rows(0, 100).into_owned());
        assert_eq!(second, batch.rows(100, 157).into_owned());
    }
}

#[test]
fn fault_directions_for_all_signals() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let model = diagonal_model(&mut rng, 6, 2, 1);
    let sys = realise(&model).unwrap();
    let all = FaultDirections::all(&sys, InputFaultKind::Actuator);
    assert_eq!(all.n_faults(), 8);
    assert_eq!(all.r1().columns(0, 6).amax(), 0.0);
    assert_eq!(&all.r1().columns(6, 2).into_owned(), sys.b());
    assert_eq!(all.r2().columns(0, 6).into_owned(), DMatrix::identity(6, 6));
    assert_eq!(all.r2().columns(6, 2).amax(), 0.0);
    let meas = FaultDirections::all(&sys, InputFaultKind::Measurement);
    assert_eq!(meas.r1().columns(6, 2).into_owned(), -sys.b());
    let picked = FaultDirections::new(
        &sys,
        &[FaultSignal::InputMeasurement(1), FaultSignal::Sensor(5)],
    )
    .unwrap();
    assert_eq!(picked.r1().column(0).into_owned(), -sys.b().column(1));
    assert_eq!(picked.r2()[(5, 1)], 1.0);
    assert!(matches!(
        FaultDirections::new(&sys, &[FaultSignal::Sensor(6)]),
        Err(DesignError::Parameter { .. })
    ));
    assert!(matches!(
        FaultDirections::new(&sys, &[FaultSignal::Actuator(2)]),
        Err(DesignError::Parameter { .. })
    ));
    assert!(matches!(
        FaultDirections::new(&sys, &[]),
        Err(DesignError::Length { .. })
    ));
    // A sensor fault seen by the decoupled design: r = d + D*^{-1} Q f.
    let generator = decoupled_for_region(&sys, 0).unwrap();
    let u = random_record(&mut rng, 200, 2);
    let d = random_record(&mut rng, 200, 6);
    let mut f = DMatrix::zeros(200, 8);
    for t in 100..200 {
        f[(t, 2)] = 0.5;
    }
    let y = simulate_state_space(&sys, 0, &u, &d, &DVector::zeros(12), Some((&all, &f)));
    let r = generator.run(&u, &y).unwrap() - &d;
    let q: Vec<DMatrix<f64>> = (1..=2).map(|j| sys.q_coefficient(j).unwrap()).collect();
    let f_sensor = f.columns(0, 6).into_owned();
    let expected = inverse_filter(model.d(0).unwrap(), &fir_filter(&q, &f_sensor));
    assert!((r - expected).amax() < 1e-10);
}

#[test]
fn bad_input_gives_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let sys = realise(&diagonal_model(&mut rng, 3, 2, 2)).unwrap();
    let generator = classical(&sys, &default_poles(6)).unwrap();
    // Poles.
    assert!(matches!(
        classical(&sys, &default_poles(5)),
        Err(DesignError::Length { .. })
    ));
    let mut poles = default_poles(6);
    poles[2] = 1.0;
    assert_eq!(
        classical(&sys, &poles).unwrap_err(),
        DesignError::UnstablePole {
            index: 2,
            value: 1.0
        }
    );
    poles[2] = -1.5;
    assert!(matches!(
        classical(&sys, &poles),
        Err(DesignError::UnstablePole { index: 2, .. })
    ));
    poles[2] = f64::NAN;
    assert!(matches!(
        classical(&sys, &poles),
        Err(DesignError::UnstablePole { index: 2, .. })
    ));
    // Records.
    let u = random_record(&mut rng, 10, 2);
    let y = random_record(&mut rng, 10, 3);
    assert!(matches!(
        generator.run(&u.rows(0, 9).into_owned(), &y),
        Err(DesignError::Samples { .. })
    ));
    assert!(matches!(
        generator.run(&u, &random_record(&mut rng, 10, 4)),
        Err(DesignError::Shape { .. })
    ));
    assert!(matches!(
        generator.run(&random_record(&mut rng, 10, 1), &y),
        Err(DesignError::Shape { .. })
    ));
    let mut y_nan = y.clone();
    y_nan[(7, 2)] = f64::NAN;
    assert_eq!(
        generator.run(&u, &y_nan).unwrap_err(),
        DesignError::NonFinite {
            name: "y".to_owned(),
            row: 7,
            col: 2
        }
    );
    let mut out = DMatrix::zeros(9, 3);
    let mut state = generator.initial_state();
    assert!(matches!(
        generator.run_into(&mut state, &u, &y, &mut out),
        Err(DesignError::Shape { .. })
    ));
    // Online steps.
    let mut r_t = vec![0.0; 3];
    assert!(matches!(
        generator.step(&mut state, &[0.0], &[0.0; 3], &mut r_t),
        Err(DesignError::Length { .. })
    ));
    assert!(matches!(
        generator.step(&mut state, &[0.0; 2], &[0.0; 2], &mut r_t),
        Err(DesignError::Length { .. })
    ));
    assert!(matches!(
        generator.step(&mut state, &[0.0; 2], &[0.0; 3], &mut [0.0; 2]),
        Err(DesignError::Length { .. })
    ));
    let before = state.clone();
    assert!(matches!(
        generator.step(&mut state, &[f64::INFINITY, 0.0], &[0.0; 3], &mut r_t),
        Err(DesignError::NonFinite { .. })
    ));
    assert_eq!(state, before);
    let other = classical(
        &realise(&diagonal_model(&mut rng, 2, 2, 1)).unwrap(),
        &default_poles(4),
    )
    .unwrap();
    let mut foreign = other.initial_state();
    assert!(matches!(
        generator.step(&mut foreign, &[0.0; 2], &[0.0; 3], &mut r_t),
        Err(DesignError::Length { .. })
    ));
    assert!(matches!(
        generator.state_from(&[0.0; 5]),
        Err(DesignError::Length { .. })
    ));
    // Gains and weights.
    assert!(matches!(
        ResidualGenerator::new(&sys, DMatrix::zeros(6, 2), DMatrix::identity(3, 3)),
        Err(DesignError::Shape { .. })
    ));
    assert!(matches!(
        ResidualGenerator::new(&sys, DMatrix::zeros(6, 3), DMatrix::zeros(0, 3)),
        Err(DesignError::Shape { .. })
    ));
    let mut k_nan = DMatrix::zeros(6, 3);
    k_nan[(4, 1)] = f64::NAN;
    assert!(matches!(
        ResidualGenerator::new(&sys, k_nan, DMatrix::identity(3, 3)),
        Err(DesignError::NonFinite { row: 4, col: 1, .. })
    ));
    assert!(matches!(
        decoupled(&sys, &DMatrix::zeros(5, 3)),
        Err(DesignError::Shape { .. })
    ));
    assert!(matches!(
        decoupled_for_region(&sys, 2),
        Err(DesignError::Region {
            index: 2,
            n_regions: 2
        })
    ));
    // An unstable D* (zero outside the unit circle) is refused by the decoupled design.
    let mut e_bad = sys.e(0).unwrap().clone();
    e_bad[(0, 0)] += 3.0;
    assert!(matches!(
        decoupled(&sys, &e_bad),
        Err(DesignError::Unstable { .. })
    ));
    // Systems.
    let eye = DMatrix::<f64>::identity(3, 3);
    let non_square = StateSpace::new(
        DMatrix::zeros(3, 2),
        DMatrix::zeros(3, 1),
        eye.clone(),
        eye.clone(),
        vec![eye.clone()],
        vec![eye.clone()],
    );
    assert!(matches!(non_square, Err(RealiseError::Shape { .. })));
    let empty = StateSpace::new(
        DMatrix::zeros(0, 0),
        DMatrix::zeros(0, 1),
        DMatrix::zeros(3, 0),
        eye.clone(),
        vec![DMatrix::zeros(0, 3)],
        vec![eye.clone()],
    );
    assert!(matches!(empty, Err(RealiseError::Empty { .. })));
    // Direct design settings.
    let e0 = sys.e(0).unwrap().clone();
    let mut config = DirectConfig::exact(DirectForm::Innovations);
    config.tol = f64::NAN;
    assert!(matches!(
        direct(&sys, &e0, &config),
        Err(DesignError::Parameter { name: "tol", .. })
    ));
    config.tol = 1e-10;
    config.remaining_pole_max = 1.2;
    assert!(matches!(
        direct(&sys, &e0, &config),
        Err(DesignError::UnstablePole { .. })
    ));
    assert!(matches!(
        direct(
            &sys,
            &DMatrix::zeros(6, 2),
            &DirectConfig::exact(DirectForm::Innovations)
        ),
        Err(DesignError::Shape { .. })
    ));
    // Eigenvector diagnostic settings.
    let mut eig_config = EigvecConfig::with_defaults(&sys, 2);
    eig_config.completion_poles.pop();
    assert!(matches!(
        approximate_assignment(&sys, &e0, &eig_config),
        Err(DesignError::Length { .. })
    ));
    assert!(matches!(
        attainable_subspace(sys.a(), sys.c(), f64::NAN),
        Err(DesignError::Parameter { .. })
    ));
}
