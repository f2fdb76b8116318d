//! Detector throughput (ids `fdd/detect/<name>/...`, issue 15): every detector on a seeded white
//! Gaussian 6-component residual of correlated components, `N = 100 000` samples, in the batch
//! form (`max_statistic`, the calibration and ROC pass), the online form (`Online::push`, one
//! sample at a time) and the superposition fast path of the MDF search (`Superposed::reduce` over
//! a run whose onset is halfway: only the half after the onset is run per size, and counted).
//!
//! Time is the benchmark thread's own CPU time (`/proc/thread-self/schedstat`, nanoseconds on a
//! core), so that the figures are one core's throughput even on a shared, loaded machine; where
//! that file is missing, wall-clock time.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use fdd::evaluate::{
    AnyDetector, Chi2Config, CusumConfig, CusumInput, Detect, Detector, DetectorConfig,
    DetectorKind, GlrConfig, Online, Reference, RunWindow, ScalarThreshold, Thresholds, Window,
};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const N_SAMPLES: usize = 100_000;
const P: usize = 6;

/// CPU time of this thread, if the kernel reports it.
fn thread_cpu_time() -> Option<Duration> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let nanos = stat.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(nanos))
}

/// Runs `routine` `iters` times and returns the CPU time it took (wall clock as a fallback).
fn timed<O>(iters: u64, mut routine: impl FnMut() -> O) -> Duration {
    let (cpu0, wall0) = (thread_cpu_time(), Instant::now());
    for _ in 0..iters {
        black_box(routine());
    }
    match (cpu0, thread_cpu_time()) {
        (Some(a), Some(b)) => b.saturating_sub(a),
        _ => wall0.elapsed(),
    }
}

/// `r = A z`, `A` lower triangular with unit diagonal and 0.3 below it.
fn residual(rng: &mut ChaCha8Rng) -> (DMatrix<f64>, DMatrix<f64>) {
    let a = DMatrix::from_fn(P, P, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Less => 0.0,
        std::cmp::Ordering::Equal => 1.0,
        std::cmp::Ordering::Greater => 0.3,
    });
    let z = DMatrix::<f64>::from_fn(N_SAMPLES, P, |_, _| StandardNormal.sample(rng));
    (&z * a.transpose(), &a * a.transpose())
}

/// The detectors with their settings in the id.
fn detectors(reference: &Reference, sigma: &DMatrix<f64>) -> Vec<(String, AnyDetector)> {
    let h = ScalarThreshold::fixed(1e9).expect("threshold");
    let scalar = |config: DetectorConfig| {
        AnyDetector::from_reference(&config, reference)
            .and_then(|d| d.with_threshold(h))
            .expect("detector")
    };
    let band = |persistence| {
        let tau = (0..P).map(|i| 1e9 * sigma[(i, i)].sqrt()).collect();
        AnyDetector::from(
            Detector::new(
                Thresholds::fixed(vec![0.0; P], tau).expect("thresholds"),
                persistence,
            )
            .expect("band"),
        )
    };
    vec![
        ("threshold/n_p=1".into(), band(1)),
        ("threshold/n_p=3".into(), band(3)),
        (
            "chi2/w=1".into(),
            scalar(DetectorConfig::standard(DetectorKind::Chi2)),
        ),
        (
            "chi2/w=10".into(),
            scalar(DetectorConfig::Chi2(Chi2Config { window_len: 10 })),
        ),
        (
            "cusum/components,nu=0.5".into(),
            scalar(DetectorConfig::standard(DetectorKind::Cusum)),
        ),
        (
            "cusum/chi2,nu=0.5".into(),
            scalar(DetectorConfig::Cusum(CusumConfig::for_shift(
                CusumInput::ChiSquare,
                1.0,
            ))),
        ),
        (
            "glr/M=200,r=1.2".into(),
            scalar(DetectorConfig::standard(DetectorKind::Glr)),
        ),
        (
            "glr/M=200,r=1.5".into(),
            scalar(DetectorConfig::Glr(GlrConfig {
                window_len: 200,
                lag_ratio: 1.5,
            })),
        ),
        (
            "glr/M=200,r=1".into(),
            scalar(DetectorConfig::Glr(GlrConfig {
                window_len: 200,
                lag_ratio: 1.0,
            })),
        ),
    ]
}

fn detect(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (r, sigma) = residual(&mut rng);
    let reference = Reference::new(vec![0.0; P], &sigma).expect("reference");
    let rows: Vec<f64> = (0..N_SAMPLES)
        .flat_map(|t| r.row(t).iter().copied().collect::<Vec<_>>())
        .collect();
    let unit = DMatrix::from_fn(N_SAMPLES, P, |t, i| {
        if t >= N_SAMPLES / 2 {
            0.1 * (i as f64 + 1.0)
        } else {
            0.0
        }
    });
    let run = RunWindow {
        inspect_start_idx: 0,
        onset_idx: N_SAMPLES / 2,
        horizon_samples: N_SAMPLES,
    };
    let mut group = c.benchmark_group("fdd/detect");
    group.throughput(Throughput::Elements(N_SAMPLES as u64));
    for (label, detector) in detectors(&reference, &sigma) {
        let id = |form: &str| {
            BenchmarkId::new(format!("{label}/{form}"), format!("p={P},N={N_SAMPLES}"))
        };
        group.bench_with_input(id("batch"), &detector, |b, d| {
            b.iter_custom(|iters| {
                timed(iters, || {
                    d.max_statistic(black_box(&r), Window::whole(N_SAMPLES))
                        .expect("batch")
                })
            });
        });
        group.bench_with_input(id("online"), &detector, |b, d| {
            b.iter_custom(|iters| {
                timed(iters, || {
                    let mut online = Online::new(d);
                    let mut max = 0.0_f64;
                    for sample in black_box(&rows).chunks_exact(P) {
                        max = max.max(online.push(sample).expect("push").statistic);
                    }
                    max
                })
            });
        });
        // Only the samples after the onset are run per size: count those.
        let fast = detector.superposed(&r, &unit, &run).expect("superposed");
        group.throughput(Throughput::Elements((N_SAMPLES - N_SAMPLES / 2) as u64));
        group.bench_with_input(id("superposed"), &fast, |b, f| {
            b.iter_custom(|iters| timed(iters, || f.reduce(black_box(0.5)).expect("reduce")));
        });
        group.throughput(Throughput::Elements(N_SAMPLES as u64));
    }
    group.finish();
}

criterion_group!(benches, detect);
criterion_main!(benches);
