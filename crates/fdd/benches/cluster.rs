//! Criterion benches of fuzzy clustering (issue 3 performance: FCM and GK on 30,000 points x 8
//! features, M = 3, at most 100 ms each on one core). Ids `fdd/fcm/...` and `fdd/gk/...`, one run
//! (`restarts=1`) and the default ten restarts.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use fdd::cluster::{ClusterConfig, cluster};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const N_SAMPLES: usize = 30_000;
const N_FEATURES: usize = 8;

/// Three operating points in 8 features with correlated, unequal spreads (seeded).
fn operating_points() -> DMatrix<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let normal = Normal::new(0.0, 1.0).unwrap();
    let centres = [
        [0.0; N_FEATURES],
        [3.0; N_FEATURES],
        [6.0, 5.0, 7.0, 6.5, 5.5, 6.0, 7.0, 6.2],
    ];
    DMatrix::from_fn(N_SAMPLES, N_FEATURES, |t, k| {
        let c = &centres[t * 3 / N_SAMPLES];
        c[k] + (0.5 + 0.1 * k as f64) * normal.sample(&mut rng)
    })
}

fn benches(c: &mut Criterion) {
    let x = operating_points();
    let mut group = c.benchmark_group("fdd");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1));
    for (name, base) in [
        ("fcm", ClusterConfig::fcm(3, 1)),
        ("gk", ClusterConfig::gk(3, 1)),
    ] {
        for n_restarts in [1, 10] {
            let config = ClusterConfig {
                n_restarts,
                ..base.clone()
            };
            let result = cluster(&x, &config).unwrap();
            eprintln!(
                "{name} restarts={n_restarts}: {} iterations, converged {}, J = {:.6}",
                result.n_iterations(),
                result.converged(),
                result.objective()
            );
            let id = format!("{name}/n={N_SAMPLES}/p={N_FEATURES}/m=3/restarts={n_restarts}");
            group.bench_function(id, |b| {
                b.iter(|| cluster(black_box(&x), black_box(&config)).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(cluster_benches, benches);
criterion_main!(cluster_benches);
