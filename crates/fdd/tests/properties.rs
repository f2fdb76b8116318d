//! Properties over random stable models (proptest, with shrinking): the realisation of method.md
//! §2 equals the polynomial recursion (§7 T1) for any order and size, and every residual
//! generator is linear from `x̂(0) = 0`, the superposition that the Monte Carlo thresholds and the
//! sensor-fault search rely on (decision 8). Fixed seed, no failure files: the runs are
//! deterministic.

mod simulate;

use approx::relative_eq;
use fdd::model::MimoArmax;
use fdd::observer::{ResidualGenerator, classical, dead_beat, decoupled_for_region, default_poles};
use fdd::realise::{StateSpace, realise};
use nalgebra::{DMatrix, DVector};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use simulate::{simulate_polynomial, simulate_state_space};

/// Samples per record.
const N_SAMPLES: usize = 60;

/// Spectral radius that the accepted `Q` and `D` stay below.
const MAX_RHO: f64 = 0.95;

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 64,
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(20_020_101),
        ..ProptestConfig::default()
    }
}

fn spectral_radius(a: &DMatrix<f64>) -> f64 {
    a.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// `n` coefficient matrices `rows x cols` from `values`, the `j`-th scaled by `scale / j`.
fn coefficients(
    values: &[f64],
    n: usize,
    rows: usize,
    cols: usize,
    scale: f64,
) -> Vec<DMatrix<f64>> {
    values
        .chunks_exact(rows * cols)
        .take(n)
        .enumerate()
        .map(|(j, chunk)| DMatrix::from_column_slice(rows, cols, chunk) * (scale / (j + 1) as f64))
        .collect()
}

/// A model of order `n` (1-3), `m` outputs (1-3), `r` inputs (1-2) and full coefficient matrices,
/// kept when `Q` and `D` have their roots inside `|z| < 0.95`, with its realisation.
fn stable_model() -> impl Strategy<Value = (MimoArmax, StateSpace)> {
    (1usize..=3, 1usize..=3, 1usize..=2)
        .prop_flat_map(|(n, m, r)| {
            (
                vec(-1.0..1.0_f64, n * m * m),
                vec(-1.0..1.0_f64, n * m * r),
                vec(-1.0..1.0_f64, n * m * m),
                vec(-1.0..1.0_f64, m * m),
                Just((n, m, r)),
            )
        })
        .prop_filter_map("Q or D not stable", |(q, p, d, l, (n, m, r))| {
            let spread = 0.6 / (m as f64).sqrt();
            let l = DMatrix::from_column_slice(m, m, &l);
            let lambda = &l * l.transpose() + DMatrix::identity(m, m) * 0.1;
            let model = MimoArmax::new(
                coefficients(&q, n, m, m, spread),
                coefficients(&p, n, m, r, 1.0),
                vec![coefficients(&d, n, m, m, 0.5 * spread)],
                vec![lambda],
            )
            .ok()?;
            let sys = realise(&model).ok()?;
            let rho_d = spectral_radius(&(sys.a() - sys.e(0)? * sys.c()));
            (spectral_radius(sys.a()) < MAX_RHO && rho_d < MAX_RHO).then_some((model, sys))
        })
}

/// A record of `N_SAMPLES x channels` standard normal samples from `seed`.
fn record(seed: u64, channels: usize) -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    DMatrix::from_fn(N_SAMPLES, channels, |_, _| StandardNormal.sample(&mut rng))
}

/// The designs of decision 4 that exist on this model (`decoupled` needs a stable `D`).
fn designs(sys: &StateSpace) -> Vec<(&'static str, ResidualGenerator)> {
    let mut out = vec![
        ("dead_beat", dead_beat(sys).unwrap()),
        (
            "classical",
            classical(sys, &default_poles(sys.n_states())).unwrap(),
        ),
    ];
    if let Ok(generator) = decoupled_for_region(sys, 0) {
        out.push(("decoupled", generator));
    }
    out
}

proptest! {
    #![proptest_config(config())]

    /// method.md §7 T1: `x(t+1) = A x + B u + E d`, `y = C x + d` from `x(0) = 0` reproduces
    /// `Q(z) y = P(z) u + D(z) d`, and the first Markov parameters are `C B = P_1`,
    /// `C A B = P_2 - Q_1 P_1`.
    #[test]
    fn realisation_equals_the_polynomial_recursion((model, sys) in stable_model(), seed in any::<u64>()) {
        let u = record(seed, model.n_inputs());
        let d = record(seed ^ 1, model.n_outputs());
        let y_poly = simulate_polynomial(&model, 0, &u, &d);
        let y_ss = simulate_state_space(&sys, 0, &u, &d, &DVector::zeros(sys.n_states()), None);
        let scale = 1.0 + y_poly.amax();
        prop_assert!(relative_eq!(y_ss, y_poly, epsilon = 1e-10 * scale, max_relative = 1e-10));
        let p = model.p();
        prop_assert!(relative_eq!(sys.c() * sys.b(), p[0], epsilon = 1e-14));
        if model.order() >= 2 {
            let expected = &p[1] - &model.q()[0] * &p[0];
            prop_assert!(relative_eq!(sys.c() * sys.a() * sys.b(), expected, epsilon = 1e-13));
        }
    }

    /// Every generator is linear from `x̂(0) = 0`: `r(α u_1 + β u_2, α y_1 + β y_2)
    /// = α r(u_1, y_1) + β r(u_2, y_2)` for any records (they need not come from the model).
    #[test]
    fn residual_generators_are_linear(
        (_, sys) in stable_model(),
        seed in any::<u64>(),
        alpha in -3.0..3.0_f64,
        beta in -3.0..3.0_f64,
    ) {
        let (r, m) = (sys.n_inputs(), sys.n_outputs());
        let (u1, y1) = (record(seed, r), record(seed ^ 2, m));
        let (u2, y2) = (record(seed ^ 3, r), record(seed ^ 4, m));
        for (name, generator) in designs(&sys) {
            let run = |u: &DMatrix<f64>, y: &DMatrix<f64>| generator.run(u, y).unwrap();
            let combined = run(&(&u1 * alpha + &u2 * beta), &(&y1 * alpha + &y2 * beta));
            let superposed = run(&u1, &y1) * alpha + run(&u2, &y2) * beta;
            let scale = 1.0 + superposed.amax();
            prop_assert!(
                relative_eq!(combined, superposed, epsilon = 1e-10 * scale, max_relative = 1e-10),
                "{name}"
            );
        }
    }
}
