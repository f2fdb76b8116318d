//! Write time of one logged-run recording (issue 12): a synthetic run of the paper's shape (the
//! inspected span of a 1,666-sample record, 1,200 samples after T0 = 466: 6 input, 12 output and
//! 18 residual series, 36 two-point thresholds, onset and alarm markers, 4 lanes, the events and a
//! summary), written as `.rrd` with its blueprint, at decimation 1 and 4. The size of the file is
//! printed once per case.

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use runner::recording::{
    Arrangement, Block, Document, Event, Lane, Layout, Level, LoggedRun, Property, Series,
    StateStyle, Style, ViewKind,
};

const DESIGNS: [&str; 3] = ["classical", "decoupled", "dead_beat"];
const OUTPUTS: [&str; 6] = ["p_ic", "p_oc", "p_ot", "t_oc", "t_ot", "p_e"];

fn line(entity: String, time_secs: Vec<f64>, values: Vec<f64>) -> Series {
    Series {
        name: format!("{entity} [unit]"),
        entity,
        color: [230, 159, 0],
        style: Style::Line { width: 1.0 },
        time_secs,
        values,
    }
}

/// A run of `n` inspected samples, every `step`-th logged.
fn synthetic_run(n: usize, step: usize) -> LoggedRun {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let times: Vec<f64> = (0..n).step_by(step).map(|k| k as f64 * 0.1).collect();
    let end = times.last().copied().unwrap_or(0.0);
    let mut noise = || -> Vec<f64> { times.iter().map(|_| rng.random::<f64>()).collect() };
    let mut series = Vec::new();
    for input in ["alpha", "m_f"] {
        for channel in ["commanded", "actuated", "measured"] {
            series.push(line(
                format!("plant/inputs/{input}/{channel}"),
                times.clone(),
                noise(),
            ));
        }
    }
    for output in OUTPUTS {
        for channel in ["true", "measured"] {
            series.push(line(
                format!("plant/outputs/{output}/{channel}"),
                times.clone(),
                noise(),
            ));
        }
    }
    let mut views = Vec::new();
    for design in DESIGNS {
        let mut column = Vec::new();
        for output in OUTPUTS {
            let base = format!("fdi/{design}/{output}");
            series.push(line(format!("{base}/residual"), times.clone(), noise()));
            for which in ["upper", "lower"] {
                series.push(line(
                    format!("{base}/{which}"),
                    vec![0.0, end],
                    vec![1.0, 1.0],
                ));
            }
            for which in ["onset", "alarm"] {
                series.push(line(
                    format!("{base}/{which}"),
                    vec![60.0, 60.0],
                    vec![-1.0, 1.0],
                ));
            }
            column.push(Block::view(
                ViewKind::TimeSeries { legend: false },
                &base,
                &base,
            ));
        }
        views.push(Block::container(Arrangement::Rows, design, column));
    }
    let lane = |entity: &str| Lane {
        entity: entity.to_owned(),
        states: vec![
            StateStyle {
                value: "off".to_owned(),
                color: [110, 110, 110],
            },
            StateStyle {
                value: "on".to_owned(),
                color: [86, 180, 233],
            },
        ],
        changes: vec![(0.0, "off".to_owned()), (60.0, "on".to_owned())],
    };
    LoggedRun {
        application_id: "gtfdd-bench",
        recording_id: format!("bench-{n}-{step}"),
        name: "bench".to_owned(),
        properties: vec![
            Property::text("scenario", "bench"),
            Property::number("size_pct", 2.0),
        ],
        series,
        lanes: ["markers/fault", "markers/a", "markers/b", "markers/c"]
            .into_iter()
            .map(lane)
            .collect(),
        events: (0..5)
            .map(|i| Event {
                t_secs: f64::from(i) * 10.0,
                level: Level::Info,
                text: format!("event {i}"),
            })
            .collect(),
        documents: vec![Document {
            entity: "summary".to_owned(),
            markdown: "## bench\n\n| a | b |\n|---|---|\n| 1 | 2 |\n".to_owned(),
        }],
        layout: Layout {
            root: Block::container(
                Arrangement::Rows,
                "root",
                vec![
                    Block::container(Arrangement::Columns, "residuals", views),
                    Block::view(ViewKind::TextLog, "events", "events"),
                ],
            ),
            selection_secs: Some((60.0, end)),
        },
    }
}

fn write(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let mut group = c.benchmark_group("recording_write");
    for step in [1_usize, 4] {
        let run = synthetic_run(1_200, step);
        let path = dir.path().join(format!("run-{step}.rrd"));
        runner::recording::write(&path, &run).expect("a recording");
        let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        println!(
            "recording of 1200 samples at decimation {step}: {} series, {bytes} bytes",
            run.series.len()
        );
        group.bench_with_input(
            BenchmarkId::new("samples_1200_decimation", step),
            &run,
            |b, run| b.iter(|| runner::recording::write(&path, run).expect("a recording")),
        );
    }
    group.finish();
}

criterion_group!(benches, write);
criterion_main!(benches);
