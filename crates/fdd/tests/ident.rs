//! Integration tests of identification (method.md §7 T2, T3): known MISO and MIMO ARMAX systems
//! simulated by the small seeded simulators below, recovered by the prediction error method.

use fdd::data::IoData;
use fdd::ident::{self, PemConfig};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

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
    let n = inputs.nrows();
    let mut y = DMatrix::zeros(n, systems.len());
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
    }
    y
}

fn theta_of(s: &MisoSystem) -> Vec<f64> {
    s.a.iter()
        .chain(s.b.iter().flatten())
        .chain(&s.c)
        .copied()
        .collect()
}

/// method.md §7 T2 / §1.3: every parameter within 0.01, V within 5 % of λ/2, white residuals.
#[test]
fn pem_recovers_the_miso_armax_of_method_1_3() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let sys = system_1_3();
    let u = prbs(5000, 2, &mut rng);
    let y = simulate(std::slice::from_ref(&sys), &u, &mut rng, |_, _| {
        vec![0.6, 0.2]
    });
    let data = IoData::unnamed(u, y, 1.0).unwrap();
    let fit = ident::armax_miso(&data, 0, 2, None, &PemConfig::standard()).unwrap();
    let est = fit.params.theta();
    eprintln!(
        "est {est:?}\nstd {:?}\ninit {:?}\nV {} it {} stop {}",
        fit.summary.std_errors(),
        fit.init.theta(),
        fit.summary.cost,
        fit.summary.iterations,
        fit.summary.stop_reason
    );
    for (j, (e, t)) in est.iter().zip(theta_of(&sys)).enumerate() {
        assert!((e - t).abs() < 0.01, "parameter {j}: {e} vs {t}");
    }
    let v = fit.summary.cost;
    assert!(
        (v - sys.lambda / 2.0).abs() < 0.05 * sys.lambda / 2.0,
        "V = {v}"
    );
    assert!(!fit.summary.stop_reason.is_flagged());
    assert!(
        fit.summary.iterations <= 10,
        "{} iterations",
        fit.summary.iterations
    );
    eprintln!(
        "T2: {est:?} V = {v} iterations {} stop {}",
        fit.summary.iterations, fit.summary.stop_reason
    );
}
