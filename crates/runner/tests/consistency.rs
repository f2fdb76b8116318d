//! `gtfdd check` finds everything `gtfdd run` would reject (issue 11): a property test over the
//! committed scenarios and generated variants of them. Each case takes a committed scenario on a
//! tiny protocol (short records, the fewest seeds the validation allows, no regime study, the
//! studies shortened) and applies one to three edits of the keys a user changes most (model
//! order and lags, regions, poles, integrator step, control mode, excitation, loads, threshold
//! rule, searched signals, fault kinds and signs, detectors, isolation schemes), drawn with
//! ordinary and boundary values. Whenever the loader accepts the result, the whole run
//! (`pipeline::run`) and `gtfdd simulate`'s records (identification, calibration, test with a
//! fault) must not fail on configuration: a failure counts unless it is a typed numerical or
//! physical outcome of the data (the plant leaving its domain, a rank-deficient or
//! non-converging fit, an infeasible design, a singular covariance), which no loader can
//! foresee. The cases are deterministic (a fixed seed of proptest's ChaCha generator).

#[path = "common/scenario_files.rs"]
mod common;

use proptest::prelude::*;
use proptest::sample::select;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use runner::app::simulate::{RecordKind, RecordRequest, simulate_record};
use runner::pipeline::{self, Silent};
use runner::scenario::parse;
use toml::{Table, Value};

/// Generated variants (each is a whole tiny run, about a second in release).
const CASES: u32 = 24;
/// Seed of the case generator.
const SEED: u64 = 0x6774_6664_6400_0011;

/// `path` (dotted) in `table`, created as tables on the way.
fn set(table: &mut Table, path: &str, value: Value) {
    let mut keys: Vec<&str> = path.split('.').collect();
    let last = keys.pop().expect("a key");
    let mut here = table;
    for key in keys {
        here = here
            .entry(key)
            .or_insert_with(|| Value::Table(Table::new()))
            .as_table_mut()
            .expect("a table on the path");
    }
    here.insert(last.to_owned(), value);
}

fn floats(values: &[f64]) -> Value {
    Value::Array(values.iter().map(|v| Value::Float(*v)).collect())
}

fn strings(values: &[&str]) -> Value {
    Value::Array(
        values
            .iter()
            .map(|v| Value::String((*v).to_owned()))
            .collect(),
    )
}

/// The committed scenario `text` on the tiny protocol of `tests/data/tiny.toml`.
fn tiny(text: &str) -> Table {
    let mut table: Table = toml::from_str(text).expect("a committed scenario parses");
    for record in ["identification", "validation"] {
        let key = format!("records.{record}");
        set(
            &mut table,
            &format!("{key}.loads_pct"),
            floats(&[100.0, 75.0, 50.0]),
        );
        set(
            &mut table,
            &format!("{key}.dwell_secs"),
            Value::Float(200.0),
        );
        set(&mut table, &format!("{key}.ramp_secs"), Value::Float(30.0));
    }
    set(&mut table, "records.calibration.seeds", Value::Integer(80));
    set(
        &mut table,
        "records.calibration.excitation_realisations",
        Value::Integer(2),
    );
    for (key, value) in [
        ("transient_secs", 10.0),
        ("pre_onset_secs", 20.0),
        ("horizon_secs", 20.0),
    ] {
        set(
            &mut table,
            &format!("records.test.{key}"),
            Value::Float(value),
        );
    }
    set(&mut table, "records.test.loads_pct", floats(&[75.0]));
    set(&mut table, "records.test.seeds", Value::Integer(20));
    set(
        &mut table,
        "records.test.false_alarm_seeds",
        Value::Integer(20),
    );
    set(&mut table, "clustering.restarts", Value::Integer(2));
    set(
        &mut table,
        "thresholds.false_alarm_probability",
        Value::Float(0.05),
    );
    if table.contains_key("mdf") {
        set(&mut table, "mdf.scan_points", Value::Integer(7));
    }
    table.remove("regimes");
    if table.contains_key("isolation") {
        set(
            &mut table,
            "isolation.calibration_seeds",
            Value::Integer(80),
        );
        set(&mut table, "isolation.window_secs", Value::Float(10.0));
        set(&mut table, "isolation.size_multiples", floats(&[2.0]));
        set(
            &mut table,
            "isolation.max_onset_lag_secs",
            Value::Float(1.0),
        );
    }
    if table.contains_key("detection") {
        set(&mut table, "detection.far_hours", Value::Float(0.05));
        set(&mut table, "detection.roc_points", Value::Integer(20));
        set(&mut table, "detection.shapes", strings(&["abrupt"]));
    }
    // Faults at a test load of the tiny protocol, not logged.
    if let Some(Value::Array(faults)) = table.get_mut("faults") {
        for fault in faults.iter_mut().filter_map(Value::as_table_mut) {
            fault.insert("load_pct".to_owned(), Value::Float(75.0));
            fault.remove("log");
            fault.insert("onset_secs".to_owned(), Value::Float(20.0));
            fault.remove("end_secs");
        }
    }
    set(&mut table, "outputs.rrd", Value::Boolean(false));
    set(&mut table, "outputs.figures", Value::Boolean(false));
    table
}

/// Applies one edit: sets the key, or appends a `[[faults]]` entry (named after the count, so
/// that the names stay unique and `outputs.figure_fault` keeps its entry).
fn apply(table: &mut Table, key: &str, value: &Value) {
    if key != "faults" {
        set(table, key, value.clone());
        return;
    }
    let faults = table
        .entry("faults")
        .or_insert_with(|| Value::Array(Vec::new()));
    if let (Some(faults), Value::Array(new)) = (faults.as_array_mut(), value) {
        for entry in new {
            let mut entry = entry.clone();
            if let Some(fields) = entry.as_table_mut() {
                let name = format!("edit_{}", faults.len());
                fields.insert("name".to_owned(), Value::String(name));
            }
            faults.push(entry);
        }
    }
}

/// One edit: a dotted key and its new value.
#[derive(Debug, Clone)]
struct Edit(&'static str, Value);

/// The edits a case draws from.
fn edits() -> Vec<Edit> {
    let poles = |n: usize, p: f64| floats(&vec![p; n]);
    vec![
        Edit("identification.order", Value::Integer(1)),
        Edit("identification.order", Value::Integer(3)),
        Edit("identification.arx_lags", Value::Integer(3)),
        Edit("identification.arx_lags", Value::Integer(4)),
        Edit("identification.arx_lags", Value::Integer(20)),
        Edit("identification.stage_c", Value::Boolean(true)),
        Edit("clustering.regions", Value::Integer(1)),
        Edit("clustering.regions", Value::Integer(2)),
        Edit("clustering.regions", Value::Integer(4)),
        Edit("clustering.method", Value::String("gk".to_owned())),
        Edit("clustering.weights", Value::String("fuzzy".to_owned())),
        Edit("observers.classical_poles", poles(6, 0.6)),
        Edit("observers.classical_poles", poles(12, 0.6)),
        Edit("observers.classical_poles", poles(18, 0.6)),
        Edit("observers.classical_poles", poles(12, 0.0)),
        Edit("observers.classical_poles", poles(12, 0.999)),
        Edit("observers.e_star_norm", Value::String("hinf".to_owned())),
        Edit("observers.e_star_norm", Value::String("dc".to_owned())),
        Edit("observers.direct", Value::Boolean(true)),
        Edit("plant.step_secs", Value::Float(0.001)),
        Edit("plant.step_secs", Value::Float(0.0005)),
        Edit("plant.step_secs", Value::Float(0.05)),
        Edit("plant.step_secs", Value::Float(0.1)),
        Edit("plant.mode", Value::String("islanded".to_owned())),
        Edit("programme.control", Value::String("closed_loop".to_owned())),
        Edit("programme.control", Value::String("open_loop".to_owned())),
        Edit(
            "programme.excitation",
            Value::String("multilevel".to_owned()),
        ),
        Edit("programme.excitation", Value::String("none".to_owned())),
        Edit("programme.alpha_amplitude_deg", Value::Float(0.0)),
        Edit("programme.alpha_amplitude_deg", Value::Float(10.0)),
        Edit("programme.m_f_amplitude_pct", Value::Float(20.0)),
        Edit("records.test.loads_pct", floats(&[100.0])),
        Edit("records.test.loads_pct", floats(&[20.0, 75.0])),
        Edit("records.test.transient_secs", Value::Float(0.0)),
        Edit("records.test.pre_onset_secs", Value::Float(0.1)),
        Edit("records.identification.loads_pct", floats(&[100.0])),
        Edit("records.identification.loads_pct", floats(&[100.0, 20.0])),
        Edit("records.identification.dwell_secs", Value::Float(30.0)),
        Edit("thresholds.rule", Value::String("paper".to_owned())),
        Edit("thresholds.rule", Value::String("sigma".to_owned())),
        Edit("thresholds.consecutive_samples", Value::Integer(5)),
        Edit("thresholds.kappa", Value::Float(0.0)),
        Edit("mdf.signals", strings(&["alpha", "m_f"])),
        Edit("mdf.signals", strings(&["p_ot"])),
        Edit("mdf.max_pct", Value::Float(10_000.0)),
        Edit("mdf.detection_fraction", Value::Float(1.0)),
        Edit("noise.scale", Value::Float(0.0)),
        Edit("noise.scale", Value::Float(100.0)),
        Edit("plant.process_noise.scale", Value::Float(1.0)),
        Edit("plant.disturbances.t_amb_drift_k", Value::Float(30.0)),
        Edit("plant.disturbances.fouling_flow_pct", Value::Float(-20.0)),
        Edit("detection.detectors", strings(&["glr"])),
        Edit("detection.glr_window_samples", Value::Integer(1)),
        Edit("detection.glr_window_samples", Value::Integer(100_000)),
        Edit("detection.shapes", strings(&["drift", "intermittent"])),
        Edit("detection.intermittent_period_secs", Value::Float(0.1)),
        Edit("isolation.schemes", strings(&["glr"])),
        Edit("isolation.schemes", strings(&["signature"])),
        Edit("isolation.window_secs", Value::Float(0.1)),
        Edit("isolation.max_onset_lag_secs", Value::Float(0.0)),
        Edit("faults", fault("sensor_bias", "p_ot", -0.5)),
        Edit("faults", fault("sensor_drift", "t_ot", -0.01)),
        Edit("faults", fault("actuator_bias", "alpha", -3.0)),
        Edit("faults", fault("actuator_bias", "m_f", 2.0)),
        Edit("faults", fault("sensor_gain", "p_e", -5.0)),
        Edit("faults", fault("sensor_stuck", "p_oc", 0.0)),
    ]
}

/// A `[[faults]]` array of one entry.
fn fault(kind: &str, signal: &str, size_pct: f64) -> Value {
    let mut entry = Table::new();
    entry.insert("name".to_owned(), Value::String("f".to_owned()));
    entry.insert("kind".to_owned(), Value::String(kind.to_owned()));
    entry.insert("signal".to_owned(), Value::String(signal.to_owned()));
    entry.insert("load_pct".to_owned(), Value::Float(75.0));
    entry.insert("onset_secs".to_owned(), Value::Float(5.0));
    entry.insert("size_pct".to_owned(), Value::Float(size_pct));
    Value::Array(vec![Value::Table(entry)])
}

/// Whether `err` is a numerical or physical outcome of the data, not a configuration error: the
/// typed causes of the plant and fdd that no rule on the file alone can foresee. A region with too
/// few samples is one when the identification record (`n_id` samples, `regions` regions) could
/// hold every region: the clustering starved it.
fn is_data_outcome(err: &anyhow::Error, n_id: usize, regions: usize) -> bool {
    use fdd::cluster::ClusterError;
    use fdd::evaluate::EvalError;
    use fdd::ident::IdentError;
    use turbine::TurbineError;
    let ident = |e: &IdentError| match e {
        IdentError::TooFewSamples {
            region_idx: Some(_),
            required,
            ..
        } => n_id >= regions * required,
        _ => matches!(
            e,
            IdentError::RankDeficient { .. }
                | IdentError::NotConverged { .. }
                | IdentError::UnstableInit { .. }
                | IdentError::NonFiniteCost { .. }
        ),
    };
    let cluster = |e: &ClusterError| {
        matches!(
            e,
            ClusterError::Empty { .. } | ClusterError::Degenerate { .. }
        )
    };
    let eval = |e: &EvalError| matches!(e, EvalError::SingularCovariance { .. });
    err.chain().any(|cause| {
        if let Some(e) = cause.downcast_ref::<TurbineError>() {
            return matches!(
                e,
                TurbineError::Unphysical { .. } | TurbineError::TrimNotConverged { .. }
            );
        }
        if let Some(e) = cause.downcast_ref::<fdd::FddError>() {
            return match e {
                fdd::FddError::Ident(e) => ident(e),
                fdd::FddError::Cluster(e) => cluster(e),
                fdd::FddError::Eval(e) => eval(e),
                fdd::FddError::Design(_) | fdd::FddError::Realise(_) => true,
                _ => false,
            };
        }
        cause.downcast_ref::<IdentError>().is_some_and(ident)
            || cause.downcast_ref::<ClusterError>().is_some_and(cluster)
            || cause.downcast_ref::<EvalError>().is_some_and(eval)
            || cause.downcast_ref::<fdd::observer::DesignError>().is_some()
    })
}

/// Check, then run and simulate a variant the loader accepts; `Ok(false)` if the loader rejects
/// it, `Err` names what failed.
fn consistent(label: &str, table: &Table) -> Result<bool, String> {
    let text = toml::to_string(table).map_err(|e| format!("{label}: serialising: {e}"))?;
    let Ok(scn) = parse("variant.toml", &text) else {
        // Rejected by the loader: nothing to hold the run to.
        return Ok(false);
    };
    let fail = |what: &str, err: anyhow::Error| -> Result<(), String> {
        if is_data_outcome(
            &err,
            scn.identification_record.n_samples(),
            scn.clustering.regions,
        ) {
            Ok(())
        } else {
            Err(format!(
                "{label}: `check` accepts it, but {what} fails on configuration: {err:#}\n{text}"
            ))
        }
    };
    if let Err(err) = pipeline::run(&scn, &Silent) {
        fail("`run`", err)?;
    }
    let mut requests = vec![
        RecordRequest::default(),
        RecordRequest {
            kind: Some(RecordKind::Calibration),
            seed_idx: Some(1),
            ..RecordRequest::default()
        },
    ];
    if let Some(first) = scn.faults.first() {
        requests.push(RecordRequest {
            kind: Some(RecordKind::Test),
            fault: Some(first.name.clone()),
            ..RecordRequest::default()
        });
    }
    for request in &requests {
        if let Err(err) = simulate_record(&scn, request) {
            fail(&format!("`simulate` ({request:?})"), err)?;
        }
    }
    Ok(true)
}

#[test]
fn committed_scenarios_on_a_tiny_protocol_are_accepted_and_run() {
    for (path, text) in common::scenario_files() {
        let table = tiny(&text);
        let source = toml::to_string(&table).unwrap();
        if let Err(err) = parse("tiny.toml", &source) {
            panic!("{} on the tiny protocol is rejected: {err}", path.display());
        }
        let accepted =
            consistent(&path.display().to_string(), &table).unwrap_or_else(|e| panic!("{e}"));
        assert!(accepted, "{}", path.display());
    }
}

#[test]
fn whenever_check_accepts_a_variant_run_and_simulate_do_not_fail_on_configuration() {
    let bases: Vec<(String, Table)> = common::scenario_files()
        .into_iter()
        .map(|(path, text)| (path.display().to_string(), tiny(&text)))
        .collect();
    let edits = edits();
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases: CASES,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed_bytes()),
    );
    let n_bases = bases.len();
    let accepted = std::cell::Cell::new(0_u32);
    let strategy = (0..n_bases, proptest::collection::vec(select(edits), 1..=3));
    let result = runner.run(&strategy, |(base, chosen)| {
        let (name, table) = &bases[base];
        let mut table = table.clone();
        for Edit(key, value) in &chosen {
            apply(&mut table, key, value);
        }
        let label = format!(
            "{name} with {}",
            chosen
                .iter()
                .map(|Edit(k, v)| format!("{k} = {v}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        if consistent(&label, &table).map_err(TestCaseError::fail)? {
            accepted.set(accepted.get() + 1);
        }
        Ok(())
    });
    if let Err(err) = result {
        panic!("{err}");
    }
    // Most edits are valid: a generator whose variants the loader mostly rejects tests nothing.
    assert!(
        accepted.get() >= CASES / 2,
        "only {} of {CASES} variants were accepted",
        accepted.get()
    );
    eprintln!("{} of {CASES} variants accepted and run", accepted.get());
}

fn seed_bytes() -> [u8; 32] {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&SEED.to_le_bytes());
    bytes
}
