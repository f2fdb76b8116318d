//! Residual generation throughput (ids `fdd/residual/...`): 12 states, 6 outputs, 2 inputs, a
//! dense gain, over a whole record (batch) and sample by sample (online), on the block companion
//! realisation of method.md §2 and on a general (similarity-transformed) realisation.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use fdd::model::MimoArmax;
use fdd::observer::{ResidualGenerator, classical, default_poles};
use fdd::realise::{StateSpace, realise};
use nalgebra::DMatrix;
use rand::RngExt;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

const N_SAMPLES: usize = 100_000;
const M: usize = 6;
const R: usize = 2;

fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| {
        scale * rng.sample::<f64, _>(StandardNormal)
    })
}

/// A full-coefficient order-2 model (dense `Q`, `P`, `D`), so that every gain is dense.
fn model(rng: &mut ChaCha8Rng) -> MimoArmax {
    let q = vec![
        random_matrix(rng, M, M, 0.15),
        random_matrix(rng, M, M, 0.1),
    ];
    let p = vec![random_matrix(rng, M, R, 1.0), random_matrix(rng, M, R, 0.5)];
    let d = vec![vec![
        random_matrix(rng, M, M, 0.1),
        random_matrix(rng, M, M, 0.05),
    ]];
    MimoArmax::new(q, p, d, vec![DMatrix::identity(M, M)]).expect("valid model")
}

fn generators() -> (ResidualGenerator, ResidualGenerator) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let companion = realise(&model(&mut rng)).expect("realisation");
    let companion_gen = classical(&companion, &default_poles(2 * M)).expect("classical design");
    let t = DMatrix::identity(2 * M, 2 * M) + random_matrix(&mut rng, 2 * M, 2 * M, 0.1);
    let t_inv = t.clone().try_inverse().expect("invertible transform");
    let general = StateSpace::new(
        &t * companion.a() * &t_inv,
        &t * companion.b(),
        companion.c() * &t_inv,
        companion.f().clone(),
        vec![&t * companion.e(0).expect("region")],
        vec![DMatrix::identity(M, M)],
    )
    .expect("general realisation");
    let general_gen =
        ResidualGenerator::new(&general, &t * companion_gen.k(), DMatrix::identity(M, M))
            .expect("general generator");
    (companion_gen, general_gen)
}

fn residual(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let u = random_matrix(&mut rng, N_SAMPLES, R, 1.0);
    let y = random_matrix(&mut rng, N_SAMPLES, M, 1.0);
    let (companion, general) = generators();
    let mut group = c.benchmark_group("fdd/residual");
    group.throughput(Throughput::Elements(N_SAMPLES as u64));
    let label = format!("nx=12,m=6,r=2,N={N_SAMPLES}");
    for (name, generator) in [("companion", &companion), ("general", &general)] {
        group.bench_with_input(
            BenchmarkId::new(format!("batch/{name}"), &label),
            generator,
            |b, g| {
                b.iter(|| g.run(black_box(&u), black_box(&y)).expect("run"));
            },
        );
        let mut out = DMatrix::zeros(N_SAMPLES, M);
        group.bench_with_input(
            BenchmarkId::new(format!("batch_into/{name}"), &label),
            generator,
            |b, g| {
                b.iter(|| {
                    let mut state = g.initial_state();
                    g.run_into(&mut state, black_box(&u), black_box(&y), &mut out)
                        .expect("run");
                });
            },
        );
    }
    // Online: samples already gathered row-major, one `step` per sample.
    let u_rows: Vec<f64> = (0..N_SAMPLES)
        .flat_map(|t| u.row(t).iter().copied().collect::<Vec<_>>())
        .collect();
    let y_rows: Vec<f64> = (0..N_SAMPLES)
        .flat_map(|t| y.row(t).iter().copied().collect::<Vec<_>>())
        .collect();
    group.bench_with_input(
        BenchmarkId::new("online/companion", &label),
        &companion,
        |b, g| {
            b.iter(|| {
                let mut state = g.initial_state();
                let mut r_t = [0.0; M];
                let mut acc = 0.0;
                for (u_t, y_t) in u_rows.chunks_exact(R).zip(y_rows.chunks_exact(M)) {
                    g.step(&mut state, u_t, y_t, &mut r_t).expect("step");
                    acc += r_t[0];
                }
                black_box(acc)
            });
        },
    );
    group.finish();
}

criterion_group!(benches, residual);
criterion_main!(benches);
