//! The `glr` isolator of `models.json` written by `gtfdd run` (issue 13): calibrated as
//! `gtfdd identify` does on the run's fault-free calibration records when the scenario has
//! `[isolation]` with the `glr` scheme, `null` otherwise:
//!
//! - a tiny run with `[isolation] schemes = ["glr"]` writes a `models.json` whose isolator loads
//!   and, in `gtfdd diagnose`, names `p_ot` at the first alarm of every design on an exported test
//!   record with a 3 % p_ot sensor bias (about 40 times the tiny protocol's p_ot MDF);
//! - a tiny run without `[isolation]` writes `isolation: null` and says why in `summary.json`;
//! - the isolator is bit-identical on one and two threads.

mod common;

use std::fs;
use std::path::Path;

use common::diagnosis::{assert_isolated, onset_and_value};
use common::{TINY, assert_success, edit, run_gtfdd, run_scenario, write_scenario};
use runner::design::Design;
use runner::measured::Model;
use runner::pipeline::{self, Silent};
use runner::scenario::parse;
use serde_json::Value;

/// The tiny protocol with the `glr` isolation study (the signature scheme's firing thresholds
/// would need 80 calibration records, the tiny protocol has 60), one size multiple, no figures,
/// and a 3 % p_ot sensor bias among the explicit faults. The tiny protocol's p_ot MDF is 0.07 %
/// (classical, decoupled) and 0.13 % (dead-beat), so the bias is over 20 times every design's.
fn with_isolation() -> String {
    let text = edit(TINY, "figures = true", "figures = false");
    let text = edit(
        &text,
        "[[faults]]",
        "[isolation]\nschemes = [\"glr\"]\nsize_multiples = [4.0]\n\n[[faults]]",
    );
    format!(
        "{text}\n[[faults]]\nname = \"p_ot_bias\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nload_pct = 75.0\nsize_pct = 3.0\n"
    )
}

fn path_str(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn read_json(path: &Path) -> Value {
    serde_json::from_slice(&fs::read(path).unwrap()).unwrap()
}

/// See the module documentation (first item). The isolator is calibrated on the 60 calibration
/// records of the one test load, each inspected over the 400 samples after T0 (20 s before the
/// onset, 20 s of horizon): with the default `D = 2 s` (20 samples) and `L = 18 s` (180
/// samples), pseudo-alarms at `T0 + 20` and `T0 + 220` open two disjoint windows per record, 120
/// in all. Every design alarms after the onset (the 3 % bias is far above the MDF) and names
/// `p_ot`, whose model signature is exact (the generator is linear in the measured output); the
/// size estimate lies within twice its interval's width of the injected bias (about four
/// standard errors: a false failure of order 1e-4 per design).
#[test]
fn a_run_with_glr_isolation_writes_an_isolator_that_names_a_sensor_bias() {
    let dir = tempfile::tempdir().unwrap();
    let scn_path = write_scenario(dir.path(), "tiny.toml", &with_isolation());
    let out = dir.path().join("out");
    assert_success(&run_scenario(&scn_path, &out, &[]));
    let models = out.join("models.json");
    let model = Model::load(&models).unwrap();
    let iso = model
        .file
        .isolation
        .as_ref()
        .expect("models.json isolation");
    assert_eq!(iso.scheme, "glr");
    assert_eq!(iso.calibration_windows, 120);
    assert_eq!((iso.max_onset_lag_samples, iso.window_samples), (20, 180));
    let names: Vec<&str> = iso.hypotheses.iter().map(|h| h.name.as_str()).collect();
    assert_eq!(names.len(), 8);
    assert_eq!(&names[..2], &["alpha", "m_f"]);
    assert!(names.contains(&"p_ot"));
    assert!(model.isolators.is_some());
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["models_isolation"]["scheme"], "glr");
    assert_eq!(summary["models_isolation"]["calibration_windows"], 120);

    let record = dir.path().join("sensor.csv");
    assert_success(&run_gtfdd(
        &[
            "simulate",
            path_str(&scn_path),
            "--csv",
            path_str(&record),
            "--record",
            "test",
            "--fault",
            "p_ot_bias",
        ],
        &[],
    ));
    let diag = dir.path().join("diag");
    let output = run_gtfdd(
        &[
            "diagnose",
            "--model",
            path_str(&models),
            "--data",
            path_str(&record),
            "--out",
            path_str(&diag),
            "--no-figures",
            "--no-recording",
        ],
        &[],
    );
    assert_success(&output);
    let verdict = String::from_utf8_lossy(&output.stdout);
    assert!(
        verdict.contains("isolated at the first alarm (glr)"),
        "{verdict}"
    );
    let (onset, size) = onset_and_value(&record, "fault_p_ot_bias");
    let summary = read_json(&diag.join("summary.json"));
    for design in Design::ALL {
        let entry = &summary["designs"][design.name()];
        let first = entry["first_alarm_secs"]
            .as_f64()
            .unwrap_or_else(|| panic!("{} did not alarm: {entry}", design.name()));
        assert!(
            first >= onset - 1e-9 && first <= onset + 20.0,
            "{}: alarm at {first} s, onset {onset} s",
            design.name()
        );
        assert_isolated(&summary, design, "p_ot", Some(size));
    }
}

/// See the module documentation (second item).
#[test]
fn a_run_without_isolation_writes_a_null_isolation_and_says_why() {
    let dir = tempfile::tempdir().unwrap();
    let text = edit(TINY, "figures = true", "figures = false");
    let scn_path = write_scenario(dir.path(), "tiny.toml", &text);
    let out = dir.path().join("out");
    assert_success(&run_scenario(&scn_path, &out, &[]));
    let models = read_json(&out.join("models.json"));
    assert_eq!(models["isolation"], Value::Null);
    assert!(
        Model::load(&out.join("models.json"))
            .unwrap()
            .isolators
            .is_none()
    );
    let summary = read_json(&out.join("summary.json"));
    assert_eq!(summary["models_isolation"]["scheme"], Value::Null);
    assert_eq!(
        summary["models_isolation"]["note"],
        "not calibrated: the scenario has no [isolation]"
    );
}

/// See the module documentation (third item): the library run on a one-thread and on a
/// two-thread pool gives the same isolator, bit for bit (compared as values and as JSON).
#[test]
fn the_runs_isolator_is_the_same_on_one_and_two_threads() {
    let scn = parse("tiny.toml", &with_isolation()).unwrap();
    let isolator = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let results = pool.install(|| pipeline::run(&scn, &Silent)).unwrap();
        results
            .main()
            .unwrap()
            .model
            .isolation
            .clone()
            .expect("an isolator")
    };
    let one = isolator(1);
    let two = isolator(2);
    assert_eq!(
        serde_json::to_string(&one).unwrap(),
        serde_json::to_string(&two).unwrap()
    );
    assert_eq!(one, two);
}
