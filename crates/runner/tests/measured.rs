//! Measured-data mode (issue 13) end to end:
//!
//! - the round trip `gtfdd simulate --csv` -> `gtfdd identify` -> `gtfdd diagnose` on the tiny
//!   protocol: a sensor bias and an IGV actuator bias well above their minimal detectable faults
//!   alarm after their onset and never before; fault-free records alarm at most at the
//!   calibrated rate;
//! - the model identified from CSV exports equals, to 1e-12, the model the run identifies from
//!   the same records in memory;
//! - a synthetic 1-input, 2-output ARMAX system written as CSV with custom column names: the
//!   identified parameters lie within 3 standard errors of the true ones and diagnosis detects
//!   its sensor and actuator faults;
//! - `models.json` of `gtfdd run` loads in `gtfdd diagnose` and gives the run's residuals, Table 1
//!   recomputed from the exported validation record equals `table1.csv`, and `gtfdd validate`
//!   reports the run's fits.

mod common;

use std::fs;
use std::path::Path;

use common::diagnosis::{assert_isolated, onset_and_value, onset_secs};
use common::synthetic::{
    A, Actuator, B, C, SAMPLE_SECS, SYNTHETIC_COLUMNS, Sensor, synthetic, write_synthetic,
};
use common::{TINY, assert_success, edit, run_gtfdd, run_scenario, write_scenario};
use nalgebra::DMatrix;
use runner::app::simulate::{Exported, RecordKind, RecordRequest, Simulator, record_csv};
use runner::design::{Design, PerDesign};
use runner::measured::columns::{self, ColumnMap};
use runner::measured::{Model, csv, diagnose, identify};
use runner::pipeline::model::identify_records;
use runner::pipeline::residuals::mean_squares;
use runner::pipeline::{self, Silent};
use runner::scenario::parse;
use serde_json::Value;

/// The tiny protocol with a p_ot sensor bias of 3 % and the IGV actuator bias set to -30 %: the
/// tiny protocol's minimal detectable faults (`gtfdd run` with both signals in `[mdf]`) are
/// 0.07 %, 0.07 % and 0.13 % for p_ot and 1.5 %, 1.9 % and -13.8 % for the IGV (classical,
/// decoupled, dead-beat), so both faults are at least twice every design's MDF.
fn scenario() -> String {
    let text = edit(TINY, "size_pct = 2.0\n", "size_pct = -30.0\n");
    format!(
        "{text}\n[[faults]]\nname = \"p_ot_bias\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nload_pct = 75.0\nsize_pct = 3.0\n"
    )
}

/// COLUMNS.toml for a `gtfdd simulate` record: no mapping, the tiny protocol's model settings,
/// thresholds from disjoint held-out windows of 40 s (the span a tiny test record inspects after
/// the observer transient), `P_fa = 0.05` as in the tiny protocol.
const TINY_COLUMNS: &str = "schema_version = 1\nseed = 7\n\
    [clustering]\nregions = 3\nrestarts = 2\n\
    [identification]\norder = 2\n\
    [observers]\ndirect = false\n\
    [thresholds]\nfalse_alarm_probability = 0.05\n\
    [calibration]\nmethod = \"held_out\"\nwindow_secs = 40.0\n";

fn path_str(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn request(kind: RecordKind) -> RecordRequest {
    RecordRequest {
        kind: Some(kind),
        ..RecordRequest::default()
    }
}

/// Writes `exported` as the CSV `gtfdd simulate` writes.
fn read_summary(dir: &Path) -> Value {
    serde_json::from_slice(&fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

/// `gtfdd simulate` (the identification record, [`N_HELD_OUT`] calibration records at the test
/// load as held-out data, three test records) -> `gtfdd identify` -> `gtfdd diagnose`. The 3 %
/// p_ot bias and the -30 % IGV bias alarm in every design after their onset (within the 20 s
/// horizon) and never before; the fault-free record does not alarm. Then 20 fault-free test
/// records (the run's false-alarm seeds, each inspected over one calibration window): each design
/// alarms on at most 5 of them. With the calibrated `P_fa = 0.05` per window,
/// `P(Bin(20, 0.05) >= 6) = 2.6e-3` per design; a pre-onset alarm of a fault record has
/// probability at most 0.05 per design.
///
/// The held-out data are one window per calibration record at the load diagnosed, as the
/// calibration's assumption requires (held-out data covering the conditions diagnosed), and as
/// many windows as the quantile needs (`m / (2 P_fa)` = 60): the validation record, whose
/// regional residual means differ from the 75 % steady state, gave the dead-beat design 6 false
/// alarms in 20, and a bootstrap of 20 calibration records at `P_fa = 0.01` (whose extremes are
/// those of 25 windows, where the quantile needs 300) 4 in 12.
/// Fault-free calibration records held out for the thresholds (one window each).
const N_HELD_OUT: usize = 60;

#[test]
fn simulate_identify_diagnose_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let scn_path = write_scenario(dir.path(), "tiny.toml", &scenario());
    let cols = dir.path().join("columns.toml");
    fs::write(&cols, TINY_COLUMNS).unwrap();
    let csv_of = |name: &str| dir.path().join(format!("{name}.csv"));
    let cal_names: Vec<String> = (0..N_HELD_OUT).map(|k| format!("cal{k}")).collect();
    let cal_seeds: Vec<String> = (0..N_HELD_OUT).map(|k| k.to_string()).collect();
    let held_out = cal_names.iter().zip(&cal_seeds).map(|(name, seed)| {
        (
            name.as_str(),
            vec!["--record", "calibration", "--seed-idx", seed.as_str()],
        )
    });
    for (name, args) in [
        ("ident", vec!["--record", "identification"]),
        ("sensor", vec!["--record", "test", "--fault", "p_ot_bias"]),
        ("igv", vec!["--record", "test", "--fault", "alpha_actuator"]),
        ("free", vec!["--record", "test", "--seed-idx", "3"]),
    ]
    .into_iter()
    .chain(held_out)
    {
        let out = csv_of(name);
        let mut all = vec!["simulate", path_str(&scn_path), "--csv", path_str(&out)];
        all.extend(args);
        assert_success(&run_gtfdd(&all, &[]));
    }
    let ident_path = csv_of("ident");
    let model = dir.path().join("model.json");
    let cal_paths: Vec<_> = cal_names.iter().map(|name| csv_of(name)).collect();
    let mut args = vec!["identify", "--data", path_str(&ident_path)];
    for path in &cal_paths {
        args.extend(["--holdout", path_str(path)]);
    }
    args.extend(["--columns", path_str(&cols), "--out", path_str(&model)]);
    let out = run_gtfdd(&args, &[]);
    assert_success(&out);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("from 60 held-out windows"), "{stdout}");
    // One isolation window of D + L = 20 + 380 samples per 40 s calibration record.
    assert!(
        stdout.contains("isolation (glr, 8 hypotheses: a bias on each input and output) from 60 held-out windows of 20 + 380 samples"),
        "{stdout}"
    );
    for (name, fault) in [("sensor", "p_ot_bias"), ("igv", "alpha_actuator")] {
        let diag = dir.path().join(format!("diag-{name}"));
        let out = run_gtfdd(
            &[
                "diagnose",
                "--model",
                path_str(&model),
                "--data",
                path_str(&csv_of(name)),
                "--out",
                path_str(&diag),
            ],
            &[],
        );
        assert_success(&out);
        let verdict = String::from_utf8_lossy(&out.stdout);
        assert!(verdict.contains("fault detected"), "{name}: {verdict}");
        assert_eq!(verdict.lines().count(), 1, "{verdict}");
        let onset = onset_secs(&csv_of(name), &format!("fault_{fault}"));
        let summary = read_summary(&diag);
        assert!(
            verdict.contains("isolated at the first alarm (glr)"),
            "{verdict}"
        );
        for design in Design::ALL {
            let first = summary["designs"][design.name()]["first_alarm_secs"]
                .as_f64()
                .unwrap_or_else(|| {
                    panic!(
                        "{name}: {} did not alarm: {}",
                        design.name(),
                        summary["designs"][design.name()]
                    )
                });
            assert!(
                // 1e-9 s: the CSV's time stamps and the alarm time (t_0 + k T_s) differ by rounding.
                first >= onset - 1e-9 && first <= onset + 20.0,
                "{name}: {} alarms at {first} s, onset {onset} s",
                design.name()
            );
        }
        // The isolator names the injected signal in every design: the p_ot sensor bias (whose
        // model signature is exact: the generator is linear in the measured output) and the IGV
        // actuator bias (the identified model's signature of a bias on α).
        // The sensor bias's size (Pa, the value the fault adds to the measurement) is estimated
        // within twice its interval's width.
        let (isolated, size) = if name == "sensor" {
            (
                "p_ot",
                Some(onset_and_value(&csv_of(name), &format!("fault_{fault}")).1),
            )
        } else {
            ("alpha", None)
        };
        for design in Design::ALL {
            assert_isolated(&summary, design, isolated, size);
        }
        let alarms = fs::read_to_string(diag.join("alarms.csv")).unwrap();
        assert!(
            alarms
                .lines()
                .next()
                .unwrap()
                .contains("isolated_fault,fault_size"),
            "{alarms}"
        );
        for file in [
            "residuals.csv",
            "alarms.csv",
            "figures/residuals_decoupled.png",
        ] {
            assert!(diag.join(file).is_file(), "{name}: {file} missing");
        }
    }
    let diag = dir.path().join("diag-free");
    let free_csv = csv_of("free");
    let diagnose_free = |flags: &[&str]| {
        let mut args = vec![
            "diagnose",
            "--model",
            path_str(&model),
            "--data",
            path_str(&free_csv),
            "--out",
            path_str(&diag),
        ];
        args.extend_from_slice(flags);
        run_gtfdd(&args, &[])
    };
    let out = diagnose_free(&[]);
    assert_success(&out);
    assert!(String::from_utf8_lossy(&out.stdout).contains("no fault detected"));
    assert_eq!(read_summary(&diag)["fault_detected"], Value::Bool(false));
    assert_eq!(read_summary(&diag)["residuals"], "residuals.csv");
    // Again into the same directory without the residuals and figures: the files of the first
    // diagnosis that this one did not write are gone, the verdict is the same.
    let again = diagnose_free(&["--no-residuals", "--no-figures"]);
    assert_success(&again);
    assert_eq!(again.stdout, out.stdout);
    let summary = read_summary(&diag);
    assert_eq!(summary["residuals"], "not requested");
    assert!(diag.join("alarms.csv").is_file());
    for file in diagnose::optional_files() {
        let written = file == "diagnose.rrd" && runner::recording::ENABLED;
        assert_eq!(diag.join(&file).is_file(), written, "{file}");
    }

    // The calibrated rate over 20 fault-free records, through the library (the same functions).
    let model = Model::load(&model).unwrap();
    let scn = parse("tiny.toml", &scenario()).unwrap();
    let simulator = Simulator::new(&scn).unwrap();
    let mut alarmed = PerDesign::<usize>::default();
    for seed_idx in 0..20 {
        let exported = simulator
            .record(&RecordRequest {
                seed_idx: Some(seed_idx),
                ..request(RecordKind::FalseAlarm)
            })
            .unwrap();
        let bytes = record_csv(&exported).unwrap();
        let record = csv::parse("free.csv", &bytes, &ColumnMap::of_model(&model.file)).unwrap();
        let diagnosis = diagnose::diagnose(&model, record).unwrap();
        assert!(diagnosis.n_inspected() <= model.file.detection.window_samples);
        for (design, verdict) in diagnosis.verdicts.iter() {
            if verdict.first_alarm_idx.is_some() {
                alarmed[design] += 1;
            }
        }
    }
    for (design, &n) in alarmed.iter() {
        assert!(
            n <= 5,
            "{}: {n} of 20 fault-free records alarm",
            design.name()
        );
    }
}

/// The largest absolute difference between two matrices of the same shape.
fn max_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    (a - b).amax()
}

/// The run's identification and validation records, exported as CSV and read back, identified
/// by `gtfdd identify`'s code path under the scenario's settings, give the run's model: the
/// normalisation, Q, P, every D_i and Λ_i, the realisation and every design's K agree to 1e-12.
#[test]
fn the_model_identified_from_csv_is_the_runs_model() {
    let scn = parse("tiny.toml", TINY).unwrap();
    let simulator = Simulator::new(&scn).unwrap();
    let ident = simulator
        .record(&request(RecordKind::Identification))
        .unwrap();
    let val = simulator.record(&request(RecordKind::Validation)).unwrap();
    let in_memory = identify_records(&scn, &ident.record, &val.record).unwrap();
    let map = ColumnMap::simulate_record();
    let read = |exported: &Exported| {
        csv::parse("record.csv", &record_csv(exported).unwrap(), &map).unwrap()
    };
    let mut config = columns::parse(
        "columns.toml",
        "schema_version = 1\n[calibration]\nmethod = \"block_bootstrap\"\n",
    )
    .unwrap();
    config.model = runner::pipeline::model::ModelSettings::of(&scn);
    let from_csv = identify::identify(&config, &[read(&ident)], &[read(&val)]).unwrap();
    let csv_model = &from_csv.identified;
    let mut worst = 0.0_f64;
    for (a, b) in in_memory
        .norm
        .inputs()
        .iter()
        .chain(in_memory.norm.outputs())
        .zip(
            csv_model
                .norm
                .inputs()
                .iter()
                .chain(csv_model.norm.outputs()),
        )
    {
        worst = worst.max((a.mean - b.mean).abs() / a.mean.abs().max(1.0));
        worst = worst.max((a.std - b.std).abs() / a.std);
    }
    let (ma, mb) = (in_memory.model(), csv_model.model());
    assert_eq!(ma.n_regions(), mb.n_regions());
    for (qa, qb) in ma.q().iter().zip(mb.q()) {
        worst = worst.max(max_diff(qa, qb));
    }
    for (pa, pb) in ma.p().iter().zip(mb.p()) {
        worst = worst.max(max_diff(pa, pb));
    }
    for i in 0..ma.n_regions() {
        for (da, db) in ma.d(i).unwrap().iter().zip(mb.d(i).unwrap()) {
            worst = worst.max(max_diff(da, db));
        }
        worst = worst.max(max_diff(ma.lambda(i).unwrap(), mb.lambda(i).unwrap()));
    }
    worst = worst.max(max_diff(in_memory.sys.a(), csv_model.sys.a()));
    worst = worst.max(max_diff(in_memory.sys.b(), csv_model.sys.b()));
    for design in Design::ALL {
        worst = worst.max(max_diff(
            in_memory.design(design).generator.k(),
            csv_model.design(design).generator.k(),
        ));
    }
    assert!(worst <= 1e-12, "largest difference {worst:e}");
    assert_eq!(in_memory.classical_poles, csv_model.classical_poles);
}

/// A 1-input, 2-output first-order ARMAX system, 40,000 samples as CSV with custom column names.
/// `gtfdd identify` estimates `a_k`, `b_k`, `c_k` of both outputs (in normalised units, `b` scaled
/// by `σ_u / σ_y`) within 3 of their standard errors (six parameters: a false failure of at most
/// 1.6 % for an unbiased estimator). `gtfdd diagnose` on 600-sample records with a sensor bias of
/// +3 K on `temp` (about 7 σ of its noise) and an actuator bias of +1 on the valve at sample 300:
/// every design alarms within 50 samples of the onset and none before (the window of 300 s covers
/// the whole inspected span, so a pre-onset alarm has probability at most `P_fa = 0.01` per
/// design); a fault-free record of the same length gives no alarm in any design (probability at
/// most 0.03).
#[test]
fn a_synthetic_one_input_two_output_system_is_identified_and_its_faults_detected() {
    let dir = tempfile::tempdir().unwrap();
    let cols = dir.path().join("cols.toml");
    fs::write(&cols, SYNTHETIC_COLUMNS).unwrap();
    let train = dir.path().join("train.csv");
    let (u, y) = synthetic(40_000, 11, None, None);
    write_synthetic(&train, &u, &y);
    let model_path = dir.path().join("model.json");
    assert_success(&run_gtfdd(
        &[
            "identify",
            "--data",
            path_str(&train),
            "--columns",
            path_str(&cols),
            "--out",
            path_str(&model_path),
        ],
        &[],
    ));
    // The parameters, through the library on the same file and settings.
    let config = columns::load(&cols).unwrap();
    let record = csv::read(&train, &config.map).unwrap();
    let outcome = identify::identify(&config, &[record], &[]).unwrap();
    let norm = &outcome.identified.norm;
    for (k, fit) in outcome.identified.fit.global.outputs.iter().enumerate() {
        let se = fit.summary.std_errors();
        let b_scale = norm.inputs()[0].std / norm.outputs()[k].std;
        let estimates = [
            (fit.params.a()[0], A[k], se[0]),
            (fit.params.b()[0][0], B[k] * b_scale, se[1]),
            (fit.params.c()[0], C[k], se[2]),
        ];
        for (name, (estimate, truth, sd)) in ["a", "b", "c"].iter().zip(estimates) {
            assert!(
                (estimate - truth).abs() <= 3.0 * sd,
                "output {k}: {name} = {estimate}, true {truth}, standard error {sd}"
            );
        }
    }
    let model = Model::load(&model_path).unwrap();
    assert_eq!(model.file.inputs, ["valve"]);
    assert_eq!(model.file.outputs, ["level", "temp"]);
    assert_eq!(
        model.file.columns.outputs,
        ["Tank level [m]", "Outlet temp [K]"]
    );
    assert_eq!(model.file.calibration.method, "block_bootstrap");
    let iso = model
        .file
        .isolation
        .as_ref()
        .expect("identify calibrates the isolation");
    let names: Vec<&str> = iso.hypotheses.iter().map(|h| h.name.as_str()).collect();
    assert_eq!(names, ["valve", "level", "temp"]);
    // (name, actuator, sensor, the hypothesis and size the isolator must give).
    type Injected = Option<(&'static str, f64)>;
    let cases: [(&str, Actuator, Sensor, Injected); 3] = [
        ("sensor", None, Some((1, 300, 3.0)), Some(("temp", 3.0))),
        ("actuator", Some((300, 1.0)), None, Some(("valve", 1.0))),
        ("free", None, None, None),
    ];
    for (name, actuator, sensor, injected) in cases {
        let data = dir.path().join(format!("{name}.csv"));
        let (u, y) = synthetic(600, 100, actuator, sensor);
        write_synthetic(&data, &u, &y);
        let diag = dir.path().join(format!("diag-{name}"));
        let out = run_gtfdd(
            &[
                "diagnose",
                "--model",
                path_str(&model_path),
                "--data",
                path_str(&data),
                "--out",
                path_str(&diag),
                "--no-figures",
                "--no-recording",
            ],
            &[],
        );
        assert_success(&out);
        let summary = read_summary(&diag);
        for design in Design::ALL {
            let first = summary["designs"][design.name()]["first_alarm_secs"].as_f64();
            if name == "free" {
                assert_eq!(first, None, "{}: a fault-free alarm", design.name());
            } else {
                let first = first.unwrap_or_else(|| panic!("{name}: {} missed", design.name()));
                let onset = 300.0 * SAMPLE_SECS;
                assert!(
                    first >= onset && first <= onset + 50.0 * SAMPLE_SECS,
                    "{name}: {} alarms at {first} s, onset {onset} s",
                    design.name()
                );
            }
            if let Some((fault, size)) = injected {
                assert_isolated(&summary, design, fault, Some(size));
            }
        }
    }
}

/// One run of the tiny protocol through the binary, then its `models.json`: loaded by
/// `gtfdd diagnose` on the exported record of the logged IGV fault run (test seed 0), it gives the
/// run's residuals of every design (to 1e-9 of each component's largest value: the JSON keeps 17
/// digits, read back within an ulp or two); Table 1 recomputed from the exported validation record
/// and `models.json` equals `table1.csv` to 1e-9 relative; `gtfdd validate` on the validation
/// record reports the fits of `summary.json` to 1e-9.
#[test]
fn a_runs_model_file_gives_its_residuals_table1_and_fits() {
    let dir = tempfile::tempdir().unwrap();
    let text = edit(TINY, "figures = true", "figures = false");
    let scn_path = write_scenario(dir.path(), "tiny.toml", &text);
    let out = dir.path().join("out");
    assert_success(&run_scenario(&scn_path, &out, &[]));
    let models = out.join("models.json");
    let fault_csv = dir.path().join("fault.csv");
    let val_csv = dir.path().join("val.csv");
    for (csv_path, args) in [
        (
            &fault_csv,
            vec!["--record", "test", "--fault", "alpha_actuator"],
        ),
        (&val_csv, vec!["--record", "validation"]),
    ] {
        let mut all = vec!["simulate", path_str(&scn_path), "--csv", path_str(csv_path)];
        all.extend(args);
        assert_success(&run_gtfdd(&all, &[]));
    }
    // The run's residuals of the logged fault run, from the library (the same deterministic run).
    let scn = parse(
        "tiny.toml",
        &edit(&text, "figures = false", "figures = true"),
    )
    .unwrap();
    let results = pipeline::run(&scn, &Silent).unwrap();
    let main = results.main().unwrap();
    let logged = main
        .logged
        .iter()
        .find(|run| run.fault == "alpha_actuator")
        .unwrap();
    let diag = dir.path().join("diag");
    assert_success(&run_gtfdd(
        &[
            "diagnose",
            "--model",
            path_str(&models),
            "--data",
            path_str(&fault_csv),
            "--out",
            path_str(&diag),
            "--no-figures",
            "--no-recording",
        ],
        &[],
    ));
    let mut reader = ::csv::Reader::from_path(diag.join("residuals.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let rows: Vec<Vec<f64>> = reader
        .records()
        .map(|r| r.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    for design in Design::ALL {
        for (k, run_values) in logged.residuals[design].iter().enumerate() {
            let name = format!("{}_{}", design.name(), turbine::OUTPUT_NAMES[k]);
            let col = header.iter().position(|h| h == name).unwrap();
            assert_eq!(rows.len(), run_values.len(), "{name}");
            let scale = run_values.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
            let worst = rows
                .iter()
                .zip(run_values)
                .fold(0.0_f64, |a, (row, v)| a.max((row[col] - v).abs()));
            assert!(worst <= 1e-9 * scale, "{name}: {worst:e} of {scale:e}");
        }
    }
    // Table 1 from the exported validation record and models.json.
    let model = Model::load(&models).unwrap();
    let record = csv::read(&val_csv, &ColumnMap::of_model(&model.file)).unwrap();
    let t0 = model.file.detection.transient_samples;
    assert_eq!(t0, main.layout.t0_idx);
    let table1 = fs::read_to_string(out.join("table1.csv")).unwrap();
    for design in Design::ALL {
        let res = model.designs[design]
            .run_raw(&record.inputs, &record.outputs)
            .unwrap();
        let ours = mean_squares(&res, t0);
        let line = table1
            .lines()
            .find(|l| l.starts_with(&format!("mse_pct2,{},", design.name())))
            .unwrap();
        let theirs: Vec<f64> = line
            .split(',')
            .skip(2)
            .map(|v| v.parse().unwrap())
            .collect();
        for (a, b) in ours.iter().zip(&theirs) {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs(),
                "{}: {a} vs {b}",
                design.name()
            );
        }
    }
    // gtfdd validate against summary.json.
    let json = dir.path().join("validation.json");
    let out_validate = run_gtfdd(
        &[
            "validate",
            "--model",
            path_str(&models),
            "--data",
            path_str(&val_csv),
            "--json",
            path_str(&json),
        ],
        &[],
    );
    assert_success(&out_validate);
    let ours: Value = serde_json::from_slice(&fs::read(&json).unwrap()).unwrap();
    let run: Value = serde_json::from_slice(&fs::read(out.join("summary.json")).unwrap()).unwrap();
    let theirs = &run["identification"]["validation"];
    close_json(&ours, theirs, "validation");
}

/// Two JSON values equal, numbers to 1e-9 relative.
fn close_json(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= 1e-9 * y.abs().max(1e-300),
                "{at}: {x} vs {y}"
            );
        }
        (Value::Array(xs), Value::Array(ys)) => {
            assert_eq!(xs.len(), ys.len(), "{at}");
            for (idx, (x, y)) in xs.iter().zip(ys).enumerate() {
                close_json(x, y, &format!("{at}[{idx}]"));
            }
        }
        (Value::Object(xs), Value::Object(ys)) => {
            assert_eq!(xs.len(), ys.len(), "{at}");
            for (key, x) in xs {
                close_json(x, &ys[key], &format!("{at}.{key}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

/// `gtfdd simulate` refuses every option that selects no record of the run, with the option, the
/// record and what the run has, and writes no CSV.
#[test]
fn simulate_refuses_options_that_select_no_record_of_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let scn_path = write_scenario(dir.path(), "tiny.toml", TINY);
    let csv_path = dir.path().join("record.csv");
    for (args, fragment) in [
        (
            vec!["--record", "identification", "--seed-idx", "1"],
            "--seed-idx does not apply to the identification record",
        ),
        (
            vec!["--record", "validation", "--fault", "alpha_actuator"],
            "--fault does not apply to the validation record",
        ),
        (
            vec!["--record", "calibration", "--fault", "alpha_actuator"],
            "--fault does not apply to the calibration record: the run's calibration and false-alarm records are fault-free",
        ),
        (
            vec!["--record", "test", "--seed-idx", "20"],
            "--seed-idx 20: the run's test records have seed indices 0 to 19 (records.test.seeds = 20)",
        ),
        (
            vec!["--record", "calibration", "--seed-idx", "60"],
            "indices 0 to 59 (records.calibration.seeds = 60)",
        ),
        (
            vec!["--record", "test", "--load-pct", "50"],
            "--load-pct 50: the run's test loads are [75.0] %",
        ),
        (
            vec!["--record", "test", "--fault", "nope"],
            "the scenario has no fault named `nope` (known: alpha_actuator)",
        ),
        (
            vec![
                "--record",
                "test",
                "--fault",
                "alpha_actuator",
                "--size-idx",
                "1",
            ],
            "--size-idx 1: fault `alpha_actuator` has 1 size(s), indices 0 to 0",
        ),
        (
            vec!["--record", "test", "--size-idx", "0"],
            "--size-idx selects a size of --fault, which is not given",
        ),
        (
            vec!["--noise-scale", "0.7"],
            "--noise-scale 0.7 --process-scale 0: the run has no such cell; its cells are (noise 1, process 0)",
        ),
    ] {
        let mut all = vec![
            "simulate",
            path_str(&scn_path),
            "--csv",
            path_str(&csv_path),
        ];
        all.extend(&args);
        let stderr = common::assert_one_line_failure(&run_gtfdd(&all, &[]));
        assert!(stderr.contains(fragment), "{args:?}: {stderr}");
        assert!(!csv_path.exists(), "{args:?} wrote a CSV");
    }
}
