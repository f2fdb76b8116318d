//! The measured-data mode (issue 13) on records of the paper's plant (2 inputs, 6 outputs), each
//! simulated once from the paper scenario with its seed and exported as `gtfdd simulate --csv`
//! writes it:
//!
//! - `measured/identify`: `gtfdd identify`'s library function on 30,000 rows (the identification
//!   record with dwells of 920 s at 100, 75 and 50 % load), `M = 3` regions, the thresholds from a
//!   block bootstrap of the held-out last 30 % (issue target: at most 5 s);
//! - `measured/diagnose`: `gtfdd diagnose` end to end through the function the CLI calls (reading
//!   and checking the CSV, the residuals of the three designs, the detectors, `residuals.csv`,
//!   `alarms.csv`, `summary.json`, the three figures, into a temporary directory), on a record of
//!   about 10^5 rows; throughput in samples (issue target: 10^6 samples/s on one core, so run it
//!   with `RAYON_NUM_THREADS=1`); and the same without `residuals.csv` (`--no-residuals`).

use std::path::Path;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use runner::app::simulate::{RecordKind, RecordRequest, Simulator, record_csv};
use runner::measured::diagnose::DiagnoseOutputs;
use runner::measured::{ColumnMap, columns, csv, identify};
use runner::pipeline::model::ModelSettings;
use runner::scenario::parse;

const PAPER: &str = include_str!("../../../scenarios/paper.toml");

/// The paper scenario with identification dwells of `dwell_secs` (and no recording, which a
/// bench does not need).
fn scenario_text(dwell_secs: f64) -> String {
    PAPER
        .replacen(
            "dwell_secs = 900.0",
            &format!("dwell_secs = {dwell_secs:.1}"),
            1,
        )
        .replace("rrd = true", "rrd = false")
}

/// The identification record of the paper scenario with dwells of `dwell_secs`, as CSV bytes.
fn identification_csv(dwell_secs: f64) -> Vec<u8> {
    let scn = parse("paper.toml", &scenario_text(dwell_secs)).expect("paper scenario");
    let simulator = Simulator::new(&scn).expect("simulator");
    let exported = simulator
        .record(&RecordRequest {
            kind: Some(RecordKind::Identification),
            ..RecordRequest::default()
        })
        .expect("identification record");
    record_csv(&exported).expect("CSV")
}

/// `gtfdd identify`'s settings for a simulate record: the paper's model settings, the thresholds
/// from a block bootstrap of the held-out last 30 %.
fn config() -> columns::ColumnsConfig {
    let mut config = columns::parse(
        "columns.toml",
        "schema_version = 1\n[calibration]\nmethod = \"block_bootstrap\"\nholdout_fraction = 0.3\n",
    )
    .expect("COLUMNS.toml");
    let scn = parse("paper.toml", &scenario_text(900.0)).expect("paper scenario");
    config.model = ModelSettings::of(&scn);
    config
}

fn bench_identify(c: &mut Criterion) {
    // 3 x 920 s dwell + 2 x 120 s ramps at 0.1 s: 30,000 rows.
    let bytes = identification_csv(920.0);
    let config = config();
    let record = csv::parse("ident.csv", &bytes, &ColumnMap::simulate_record()).expect("record");
    let rows = record.n_samples();
    let mut group = c.benchmark_group("measured/identify");
    group.sample_size(10);
    group.bench_with_input(
        BenchmarkId::new("rows_outputs_inputs_regions", format!("{rows}x6x2xM3")),
        &record,
        |b, record| {
            b.iter(|| {
                identify::identify(&config, std::slice::from_ref(record), &[]).expect("identify")
            });
        },
    );
    group.finish();
}

fn bench_diagnose(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = config();
    let ident = csv::parse(
        "ident.csv",
        &identification_csv(920.0),
        &ColumnMap::simulate_record(),
    )
    .expect("record");
    let outcome = identify::identify(&config, &[ident], &[]).expect("identify");
    let model_path = dir.path().join("model.json");
    std::fs::write(
        &model_path,
        serde_json::to_vec(&outcome.model).expect("model JSON"),
    )
    .expect("model.json");
    // 3 x 3,254 s dwell + 2 x 120 s ramps at 0.1 s: 100,020 rows.
    let data_path = dir.path().join("data.csv");
    let bytes = identification_csv(3_254.0);
    let rows = bytes.iter().filter(|&&b| b == b'\n').count() - 1;
    std::fs::write(&data_path, &bytes).expect("data.csv");
    let out_dir = dir.path().join("out");
    let run = |data: &Path, residuals: bool| {
        runner::app::diagnose(
            &model_path,
            data,
            None,
            &out_dir,
            DiagnoseOutputs {
                residuals,
                figures: true,
                recording: false,
            },
        )
        .expect("diagnose")
    };
    let mut group = c.benchmark_group("measured/diagnose");
    group.sample_size(10);
    group.throughput(Throughput::Elements(rows as u64));
    for (name, residuals) in [
        ("end_to_end_rows_outputs", true),
        ("no_residuals_csv_rows_outputs", false),
    ] {
        group.bench_with_input(
            BenchmarkId::new(name, format!("{rows}x6")),
            &data_path,
            |b, data| b.iter(|| run(data, residuals)),
        );
    }
    group.finish();
}

criterion_group!(benches, bench_identify, bench_diagnose);
criterion_main!(benches);
