//! Benchmarks of identification: the full stage A (Hannan-Rissanen initialisation plus
//! Gauss-Newton PEM) on a 6-output, 2-input, order-2 diagonal ARMAX system with N = 30,000 samples
//! (issue 3 target: at most 50 ms on one core), and the ARX baseline on the same record.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fdd::data::IoData;
use fdd::ident::{self, PemConfig};
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// A seeded 6-output record: output `k` has `a = [-1.2 + 0.1 k, 0.5 - 0.04 k]`, full `b`,
/// `c = [0.6 - 0.1 k, 0.2]` and unit-variance innovations; inputs are ±1 PRBS.
fn record(n: usize) -> IoData {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let m = 6;
    let u = DMatrix::from_fn(n, 2, |_, _| if rng.random::<bool>() { 1.0 } else { -1.0 });
    let mut y = DMatrix::zeros(n, m);
    for k in 0..m {
        let kf = k as f64;
        let a = [-1.2 + 0.1 * kf, 0.5 - 0.04 * kf];
        let b = [[0.8 - 0.1 * kf, 0.3], [-0.5, 0.4 + 0.05 * kf]];
        let c = [0.6 - 0.1 * kf, 0.2];
        let e: Vec<f64> = (0..n)
            .map(|_| rng.sample::<f64, _>(StandardNormal))
            .collect();
        for t in 0..n {
            let mut v = e[t];
            for j in 1..=2 {
                if t >= j {
                    v += -a[j - 1] * y[(t - j, k)]
                        + c[j - 1] * e[t - j]
                        + b[0][j - 1] * u[(t - j, 0)]
                        + b[1][j - 1] * u[(t - j, 1)];
                }
            }
            y[(t, k)] = v;
        }
    }
    IoData::unnamed(u, y, 0.1).expect("finite record")
}

fn armax_pem(c: &mut Criterion) {
    let data = record(30_000);
    let config = PemConfig::standard();
    let mut group = c.benchmark_group("fdd/armax_pem");
    group.sample_size(20);
    group.bench_function("stage_a/m=6/n=2/r=2/N=30000", |b| {
        b.iter(|| ident::armax(black_box(&data), 2, &config).expect("fit"));
    });
    group.bench_function("arx/m=6/n=2/r=2/N=30000", |b| {
        b.iter(|| ident::arx(black_box(&data), 2).expect("fit"));
    });
    group.finish();
}

criterion_group!(benches, armax_pem);
criterion_main!(benches);
