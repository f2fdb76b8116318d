//! Norm computations (ids `fdd/norms/...`): the H2 norm by the Stein equation and the certified
//! H-infinity norm (grid start plus level-set iteration) on random stable systems of `n` states
//! (`ρ(A) = 0.95`, 6 outputs, 6 inputs), and the whole E* selection (4 candidates, 3 regions, 8
//! faults) on a 12-state realisation shaped like the paper's model.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use fdd::model::MimoArmax;
use fdd::norms::{SelectConfig, TransferMatrix, h2_norm, hinf_norm, select_optimal_e};
use fdd::observer::{FaultDirections, InputFaultKind};
use fdd::realise::realise;
use nalgebra::{DMatrix, DVector};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| {
        scale * rng.sample::<f64, _>(StandardNormal)
    })
}

/// A random system of `n` states, 6 outputs and 6 inputs with `ρ(A) = 0.95`.
fn system(n: usize, seed: u64) -> TransferMatrix {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut a = random_matrix(&mut rng, n, n, 1.0);
    let rho = a
        .complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    a *= 0.95 / rho;
    TransferMatrix::new(
        a,
        random_matrix(&mut rng, n, 6, 1.0),
        random_matrix(&mut rng, 6, n, 1.0),
        random_matrix(&mut rng, 6, 6, 0.3),
    )
    .expect("valid system")
}

/// A diagonal order-2 model with 6 outputs, 2 inputs and 3 regions (the paper's class).
fn paper_like_model(seed: u64) -> MimoArmax {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let m = 6;
    let mut diagonal_pair = |lo: f64, hi: f64| {
        let (mut c1, mut c2) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
        for k in 0..m {
            let (a, b) = (rng.random_range(lo..hi), rng.random_range(lo..hi));
            c1[(k, k)] = -(a + b);
            c2[(k, k)] = a * b;
        }
        vec![c1, c2]
    };
    let q = diagonal_pair(0.5, 0.95);
    let d = (0..3).map(|_| diagonal_pair(-0.6, 0.9)).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed + 1);
    let p = vec![
        random_matrix(&mut rng, m, 2, 1.0),
        random_matrix(&mut rng, m, 2, 0.5),
    ];
    let lambda = (0..3)
        .map(|i| DMatrix::from_diagonal(&DVector::from_element(m, 0.5 + 0.2 * i as f64)))
        .collect();
    MimoArmax::new(q, p, d, lambda).expect("valid model")
}

fn norms(c: &mut Criterion) {
    let mut group = c.benchmark_group("fdd/norms");
    group.sample_size(10);
    for n in [12, 48, 96] {
        let g = system(n, 3);
        let label = format!("n={n},p=6,s=6");
        group.bench_with_input(BenchmarkId::new("h2_stein", &label), &g, |b, g| {
            b.iter(|| h2_norm(black_box(g)).expect("h2"));
        });
        group.bench_with_input(BenchmarkId::new("hinf_certified", &label), &g, |b, g| {
            b.iter(|| hinf_norm(black_box(g)).expect("hinf"));
        });
    }
    let sys = realise(&paper_like_model(11)).expect("realisation");
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let config = SelectConfig::h2_max();
    group.bench_function(
        BenchmarkId::new("select_optimal_e", "nx=12,m=6,regions=3,faults=8"),
        |b| b.iter(|| select_optimal_e(black_box(&sys), &faults, &config).expect("selection")),
    );
    group.finish();
}

criterion_group!(benches, norms);
criterion_main!(benches);
