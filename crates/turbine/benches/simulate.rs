//! Criterion bench `turbine/simulate`: samples per second of the plant with measurement noise
//! (open-loop identification programme with PRBS on both inputs, §3.4 noise), at the integrator
//! settings the crate uses ([`IntegratorSettings::fast`]) and, for comparison, plain RK4 with
//! h = 0.01 s (the specification's default).

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use turbine::{
    Disturbances, IntegratorSettings, LoadProgramme, NoiseSpec, Plant, PlantSpec, Programme,
    SignalMeans, simulate,
};

const DURATION_SECS: f64 = 600.0;

fn bench_simulate(c: &mut Criterion) {
    let plant = Plant::new(PlantSpec::nominal()).expect("nominal plant");
    let load = LoadProgramme::staircase(&[1.0, 0.8, 0.6], 180.0, 10.0).expect("load programme");
    let programme = Programme::identification(load, DURATION_SECS, 1);
    let sigmas = NoiseSpec::section_3_4()
        .resolve(&SignalMeans::base_load(&plant))
        .expect("noise");
    let n_samples = programme.n_samples() as u64;
    let mut group = c.benchmark_group("turbine");
    group.throughput(Throughput::Elements(n_samples));
    group.sample_size(10);
    let settings = [
        ("fast", IntegratorSettings::fast()),
        ("rk4_h0.01", IntegratorSettings::spec_default()),
    ];
    for (name, integrator) in settings {
        group.bench_with_input(
            BenchmarkId::new("simulate", format!("{name}/samples={n_samples}")),
            &integrator,
            |b, integrator| {
                b.iter(|| {
                    simulate(
                        &plant,
                        &programme,
                        &Disturbances::none(),
                        &[],
                        &sigmas,
                        black_box(7),
                        integrator,
                    )
                    .expect("simulation")
                });
            },
        );
    }
    group.finish();
}

criterion_group!(benches, bench_simulate);
criterion_main!(benches);
