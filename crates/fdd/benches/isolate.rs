//! Isolation throughput (ids `fdd/isolate/...`): 8 hypotheses (6 sensors, 2 actuators) on the
//! 6 residuals of a classical observer (12 states), a 600-sample isolation window, onset lags
//! `D = 20` (and `D = 0`). The margin is infinite and the firing thresholds unreachable, so
//! every run goes through the whole window (the worst case). Throughput counts the residual
//! samples of the window.
//!
//! Two groups: `fdd/isolate` in wall-clock time, and `fdd/isolate_cpu` in the CPU time of the
//! benchmark thread (`/proc/thread-self/schedstat`, scheduler-tick resolution, so flat sampling
//! with long samples), which gives the per-core figure on a shared machine.

use std::hint::black_box;

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{
    BenchmarkId, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use fdd::evaluate::{Thresholds, Window};
use fdd::isolate::{
    BankConfig, EstimatorConfig, FaultResponse, Glr, NoiseCalibration, SignatureConfig,
    SignatureIsolator, SizeEstimator, StructuredBank,
};
use fdd::model::MimoArmax;
use fdd::observer::{FaultDirections, InputFaultKind, classical, default_poles};
use fdd::realise::realise;
use nalgebra::DMatrix;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

const M: usize = 6;
const R: usize = 2;
const WINDOW: usize = 600;
const ALARM: usize = 100;
const N_SAMPLES: usize = ALARM + WINDOW;

fn random_matrix(rng: &mut ChaCha8Rng, rows: usize, cols: usize, scale: f64) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |_, _| {
        scale * rng.sample::<f64, _>(StandardNormal)
    })
}

/// Diagonal `Q` (roots 0.5 and 0.3 .. 0.55), full `P`, white innovations.
fn model(rng: &mut ChaCha8Rng) -> MimoArmax {
    let diag =
        |f: &dyn Fn(usize) -> f64| DMatrix::from_fn(M, M, |r, c| if r == c { f(r) } else { 0.0 });
    let root = |k: usize| 0.3 + 0.05 * k as f64;
    let q = vec![diag(&|k| -(0.5 + root(k))), diag(&|k| 0.5 * root(k))];
    let p = vec![random_matrix(rng, M, R, 1.0), random_matrix(rng, M, R, 0.5)];
    let d = vec![vec![DMatrix::zeros(M, M), DMatrix::zeros(M, M)]];
    MimoArmax::new(q, p, d, vec![DMatrix::identity(M, M)]).expect("valid model")
}

/// CPU time of the current thread in nanoseconds (first field of its schedstat).
fn thread_cpu_ns() -> u64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|text| text.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Criterion measurement in thread CPU time.
struct ThreadCpuTime;

static WALL_TIME: WallTime = WallTime;

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;

    fn start(&self) -> u64 {
        thread_cpu_ns()
    }

    fn end(&self, start: u64) -> u64 {
        thread_cpu_ns().saturating_sub(start)
    }

    fn add(&self, v1: &u64, v2: &u64) -> u64 {
        v1 + v2
    }

    fn zero(&self) -> u64 {
        0
    }

    fn to_f64(&self, value: &u64) -> f64 {
        *value as f64
    }

    fn formatter(&self) -> &dyn ValueFormatter {
        WALL_TIME.formatter()
    }
}

fn isolate(c: &mut Criterion) {
    benches_of(c, "fdd/isolate", false);
}

fn isolate_cpu(c: &mut Criterion<ThreadCpuTime>) {
    benches_of(c, "fdd/isolate_cpu", true);
}

fn benches_of<T: Measurement>(c: &mut Criterion<T>, group_name: &str, flat: bool) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let sys = realise(&model(&mut rng)).expect("realisation");
    let generator = classical(&sys, &default_poles(sys.n_states())).expect("classical design");
    let faults = FaultDirections::all(&sys, InputFaultKind::Actuator);
    let u = random_matrix(&mut rng, N_SAMPLES, R, 1.0);
    let y = random_matrix(&mut rng, N_SAMPLES, M, 1.0);
    let residuals = generator.run(&u, &y).expect("residuals");
    let mut noise_cal = NoiseCalibration::new(M).expect("calibration");
    noise_cal
        .add_record(&residuals, Window::whole(N_SAMPLES))
        .expect("record");
    let noise = noise_cal.noise_model().expect("noise model");
    let mut group = c.benchmark_group(group_name);
    group.throughput(Throughput::Elements(WINDOW as u64));
    if flat {
        group.sampling_mode(SamplingMode::Flat).sample_size(10);
    }
    for lag in [20, 0] {
        let response =
            FaultResponse::from_generator(&generator, &faults, WINDOW + lag).expect("response");
        let config = EstimatorConfig {
            window_samples: WINDOW,
            max_onset_lag: lag,
            confidence: 0.95,
        };
        let estimator = SizeEstimator::new(&response, noise.clone(), &config).expect("estimator");
        let glr = Glr::new(estimator.clone(), f64::INFINITY, 1).expect("glr");
        let label = format!("s=8,p=6,L={WINDOW},D={lag}");
        group.bench_with_input(BenchmarkId::new("glr/batch", &label), &glr, |b, glr| {
            b.iter(|| glr.isolate(black_box(&residuals), ALARM).expect("decision"));
        });
        let rows: Vec<Vec<f64>> = (0..N_SAMPLES)
            .map(|t| residuals.row(t).iter().copied().collect())
            .collect();
        group.bench_with_input(BenchmarkId::new("glr/online", &label), &glr, |b, glr| {
            b.iter(|| {
                let mut monitor = glr.monitor();
                let mut last = None;
                for (t, row) in rows.iter().enumerate().skip(ALARM - lag) {
                    monitor.set_sample_idx(t);
                    if let Some(decision) = monitor.push(row, t == ALARM).expect("push") {
                        last = Some(decision);
                    }
                }
                black_box(last)
            });
        });
        let bank = StructuredBank::new(&sys, &generator, &BankConfig::standard()).expect("bank");
        let firing = Thresholds::fixed(vec![0.0; M + R], vec![1e12; M + R]).expect("thresholds");
        let signature = SignatureIsolator::new(
            bank,
            &response,
            firing,
            estimator,
            SignatureConfig::standard(),
        )
        .expect("signature");
        group.bench_with_input(
            BenchmarkId::new("signature/batch", format!("{label},from_record_start")),
            &signature,
            |b, iso| {
                b.iter(|| iso.isolate(black_box(&residuals), ALARM).expect("decision"));
            },
        );
    }
    group.finish();
}

criterion_group!(benches, isolate);
criterion_group! {
    name = cpu;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = isolate_cpu
}
criterion_main!(benches, cpu);
