//! Bad inputs of the measured-data commands (issue 13): a corpus of malformed CSV records,
//! COLUMNS.toml files and model files, each given to `gtfdd identify`, `gtfdd diagnose` or
//! `gtfdd validate`. Every one is rejected with exit code 1 and one line on stderr that names the
//! file, the row, column or key, and the cause (the exact fragments below); nothing is written and
//! nothing panics.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use common::synthetic::{SYNTHETIC_COLUMNS, synthetic, write_synthetic};
use common::{assert_one_line_failure, run_gtfdd};
use serde_json::{Value, json};

/// Which command a case runs, and which of its inputs the case replaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Input {
    /// `identify --data CASE --columns good`.
    IdentifyData,
    /// `identify --data good --columns CASE`.
    IdentifyColumns,
    /// `diagnose --model good --data CASE`.
    DiagnoseData,
    /// `diagnose --model CASE --data good`.
    DiagnoseModel,
    /// `diagnose --model good --data good --columns CASE`.
    DiagnoseColumns,
    /// `validate --model CASE --data good`.
    ValidateModel,
}

struct Case {
    name: &'static str,
    input: Input,
    content: Vec<u8>,
    /// Fragments the error line must contain (besides the file name).
    expect: Vec<String>,
}

fn case(name: &'static str, input: Input, content: impl Into<Vec<u8>>, expect: &[&str]) -> Case {
    Case {
        name,
        input,
        content: content.into(),
        expect: expect.iter().map(|s| (*s).to_owned()).collect(),
    }
}

/// The good inputs every case starts from.
struct Fixture {
    dir: tempfile::TempDir,
    columns: PathBuf,
    train: PathBuf,
    data: PathBuf,
    model: PathBuf,
    model_json: Value,
    csv_lines: Vec<String>,
}

impl Fixture {
    fn new() -> Self {
        let dir = tempfile::tempdir().unwrap();
        let columns = dir.path().join("columns.toml");
        // Isolation windows of 20 + 120 samples: the held-out 2,400 samples give the 10 the
        // margin needs.
        fs::write(
            &columns,
            format!("{SYNTHETIC_COLUMNS}[isolation]\nwindow_secs = 60.0\n"),
        )
        .unwrap();
        let train = dir.path().join("train.csv");
        let (u, y) = synthetic(8_000, 5, None, None);
        write_synthetic(&train, &u, &y);
        let data = dir.path().join("data.csv");
        let (u, y) = synthetic(600, 6, None, None);
        write_synthetic(&data, &u, &y);
        let model = dir.path().join("model.json");
        runner::app::identify(std::slice::from_ref(&train), &[], Some(&columns), &model).unwrap();
        let model_json = serde_json::from_slice(&fs::read(&model).unwrap()).unwrap();
        let csv_lines = fs::read_to_string(&data)
            .unwrap()
            .lines()
            .map(str::to_owned)
            .collect();
        Self {
            dir,
            columns,
            train,
            data,
            model,
            model_json,
            csv_lines,
        }
    }

    /// The good record with line `row` (1-based, the header is 1) replaced by `f(line)`.
    fn csv_with(&self, row: usize, f: impl Fn(&str) -> String) -> Vec<u8> {
        let mut lines = self.csv_lines.clone();
        lines[row - 1] = f(&lines[row - 1]);
        (lines.join("\n") + "\n").into_bytes()
    }

    /// The good record with field `field` (0-based) of line `row` replaced by `value`.
    fn csv_cell(&self, row: usize, field: usize, value: &str) -> Vec<u8> {
        self.csv_with(row, |line| {
            let mut fields: Vec<String> = line.split(',').map(str::to_owned).collect();
            fields[field] = value.to_owned();
            fields.join(",")
        })
    }

    /// The first `n` data rows of the good record, or with field `field` set to `value` everywhere.
    fn csv_rows(&self, n: usize, constant: Option<(usize, &str)>) -> Vec<u8> {
        let mut lines: Vec<String> = self.csv_lines.iter().take(n + 1).cloned().collect();
        if let Some((field, value)) = constant {
            for line in lines.iter_mut().skip(1) {
                let mut fields: Vec<String> = line.split(',').map(str::to_owned).collect();
                fields[field] = value.to_owned();
                *line = fields.join(",");
            }
        }
        (lines.join("\n") + "\n").into_bytes()
    }

    /// The good model with `f` applied to its JSON.
    fn model_with(&self, f: impl Fn(&mut Value)) -> Vec<u8> {
        let mut value = self.model_json.clone();
        f(&mut value);
        serde_json::to_vec_pretty(&value).unwrap()
    }

    /// A mapping of the good record, with `old` replaced by `new` (must occur once).
    fn columns_with(&self, old: &str, new: &str) -> Vec<u8> {
        common::edit(SYNTHETIC_COLUMNS, old, new).into_bytes()
    }
}

// Fields of the synthetic CSV: 0 `Outlet temp [K]`, 1 `t [s]`, 2 `note`, 3 `Valve position [%]`,
// 4 `Tank level [m]`.
fn csv_cases(fx: &Fixture) -> Vec<Case> {
    use Input::DiagnoseData as D;
    vec![
        case(
            "empty file",
            D,
            "",
            &["the file is empty: it needs a header row"],
        ),
        case(
            "header only",
            D,
            fx.csv_rows(0, None),
            &["the file has a header but no data rows"],
        ),
        case(
            "empty cell",
            D,
            fx.csv_cell(10, 0, ""),
            &[
                "row 10, column `Outlet temp [K]`: missing value (empty or NaN)",
                "max_gap_samples",
            ],
        ),
        case(
            "NaN",
            D,
            fx.csv_cell(12, 4, "NaN"),
            &["row 12, column `Tank level [m]`: missing value (empty or NaN)"],
        ),
        case(
            "text in a numeric column",
            D,
            fx.csv_cell(15, 3, "abc"),
            &["row 15, column `Valve position [%]`: `abc` is not a number, expected a number"],
        ),
        case(
            "infinity",
            D,
            fx.csv_cell(16, 0, "inf"),
            &["row 16, column `Outlet temp [K]`: infinite value"],
        ),
        case(
            "a field too many",
            D,
            fx.csv_with(20, |l| format!("{l},7")),
            &["row 20: has 6 fields, the header has 5"],
        ),
        case(
            "a field too few",
            D,
            fx.csv_with(21, |l| l.rsplit_once(',').unwrap().0.to_owned()),
            &["row 21: has 4 fields, the header has 5"],
        ),
        case(
            "duplicate column name",
            D,
            fx.csv_with(1, |l| l.replace("note", "Tank level [m]")),
            &["row 1: duplicate column name `Tank level [m]` (columns 3 and 5)"],
        ),
        case(
            "unknown column",
            D,
            fx.csv_with(1, |l| l.replace("Outlet temp [K]", "Outlet temperature")),
            &[
                "row 1: unknown column `Outlet temp [K]` (output `temp`)",
                "`Outlet temperature`",
            ],
        ),
        case(
            "time stamps that do not increase",
            D,
            fx.csv_cell(30, 1, "13.5"),
            &[
                "row 30, column `t [s]`: time stamps do not increase: 13.5 s after 13.5 s (expected 14 s)",
            ],
        ),
        case(
            "a non-uniform time step",
            D,
            fx.csv_cell(31, 1, "14.7"),
            &[
                "row 31, column `t [s]`: non-uniform time step",
                "expected the sample time 0.5 s",
            ],
        ),
        case(
            "missing rows",
            D,
            {
                let mut lines = fx.csv_lines.clone();
                lines.drain(39..41);
                (lines.join("\n") + "\n").into_bytes()
            },
            &[
                "row 40, column `t [s]`: 2 missing samples between 18.5 s and 20 s",
                "max_gap_samples = 0",
            ],
        ),
        case(
            "a missing time stamp",
            D,
            fx.csv_cell(50, 1, ""),
            &["row 50, column `t [s]`: missing value, expected a time stamp in seconds"],
        ),
        case(
            "invalid UTF-8 in a cell",
            D,
            {
                let mut bytes = fx.csv_cell(60, 3, "@@");
                let at = bytes.windows(2).position(|w| w == b"@@").unwrap();
                bytes[at] = 0xff;
                bytes
            },
            &["row 60, column `Valve position [%]`:", "is not a number"],
        ),
        case(
            "invalid UTF-8 in the header",
            D,
            {
                let mut bytes = fx.csv_rows(5, None);
                let at = bytes.iter().position(|b| *b == b'n').unwrap();
                bytes[at] = 0xfe;
                bytes
            },
            &["row 1: header column 3 is not valid UTF-8"],
        ),
        case(
            "a record shorter than the model's transient",
            D,
            fx.csv_rows(20, None),
            &["the record has 20 samples, not more than the model's observer transient"],
        ),
        case(
            "too short for the order and lags",
            Input::IdentifyData,
            fx.csv_rows(40, None),
            &[
                "the identification data have 28 samples, too few for a model of order 1",
                "arx_lags = 10",
            ],
        ),
        case(
            "a constant input",
            Input::IdentifyData,
            fx.csv_rows(500, Some((3, "10"))),
            &[
                "input `valve` (column `Valve position [%]`) is constant",
                "does not excite the plant",
            ],
        ),
    ]
}

fn columns_cases(fx: &Fixture) -> Vec<Case> {
    use Input::IdentifyColumns as I;
    vec![
        case(
            "an unknown key",
            I,
            fx.columns_with("seed = 3", "smaple_secs = 3"),
            &[":4:1: smaple_secs:", "unknown"],
        ),
        case(
            "a channel without its unit",
            I,
            fx.columns_with("unit = \"m\"\n", ""),
            &["outputs[0]", "missing", "unit"],
        ),
        case(
            "a column mapped twice",
            I,
            fx.columns_with(
                "column = \"Tank level [m]\"",
                "column = \"Outlet temp [K]\"",
            ),
            &["outputs[1].column: column `Outlet temp [K]` is already mapped at outputs[0].column"],
        ),
        case(
            "a channel name used twice",
            I,
            fx.columns_with("name = \"temp\"", "name = \"level\""),
            &["outputs[1].name: channel name `level` is used twice"],
        ),
        case(
            "a table where an array of tables is needed",
            I,
            fx.columns_with("[[inputs]]", "[inputs]"),
            &["inputs: `inputs` must be an array of tables: write `[[inputs]]`"],
        ),
        case(
            "no sample time",
            I,
            fx.columns_with("sample_secs = 0.5\n", ""),
            &["sample_secs: missing key `sample_secs`"],
        ),
        case(
            "a negative sample time",
            I,
            fx.columns_with("sample_secs = 0.5", "sample_secs = -0.5"),
            &[":2:1: sample_secs:", "-0.5"],
        ),
        case(
            "classical poles of the wrong count",
            I,
            fx.columns_with(
                "direct = false",
                "direct = false\nclassical_poles = [0.5, 0.6, 0.7]",
            ),
            &[
                "observers.classical_poles: needs order x outputs = 1 x 2 = 2 poles",
                "got 3",
            ],
        ),
        case(
            "an unsupported schema version",
            I,
            fx.columns_with("schema_version = 1", "schema_version = 2"),
            &[":1:1: schema_version: schema_version 2 is not supported"],
        ),
        case(
            "inputs without outputs",
            I,
            {
                let text = SYNTHETIC_COLUMNS;
                let start = text.find("[[outputs]]").unwrap();
                let end = text.find("[clustering]").unwrap();
                format!("{}{}", &text[..start], &text[end..]).into_bytes()
            },
            &["outputs: the mapping needs at least one output channel: add a [[outputs]] table"],
        ),
        case(
            "an unknown calibration method",
            I,
            fx.columns_with("\"block_bootstrap\"", "\"bootstrap\""),
            &[
                "calibration.method: unknown value `bootstrap`, expected one of `held_out`, `block_bootstrap`",
            ],
        ),
        case(
            "a sample time without a mapping",
            I,
            "schema_version = 1\nsample_secs = 0.1\n",
            &["sample_secs: applies only with a mapping"],
        ),
        case(
            "too few bootstrap replicates",
            I,
            fx.columns_with(
                "window_secs = 300.0",
                "window_secs = 300.0\nreplicates = 50",
            ),
            &[
                "calibration.replicates: the quantile at 1 - P_fa/m = 1 - 0.01/2 needs at least 100 replicates, got 50",
            ],
        ),
        case(
            "a TOML syntax error",
            I,
            fx.columns_with("seed = 3", "seed = = 3"),
            &[":4:"],
        ),
        case(
            "an interpolation policy over its limit",
            I,
            fx.columns_with("seed = 3", "seed = 3\nmax_gap_samples = 20000"),
            &["max_gap_samples: 20000 samples exceeds the limit of 10000"],
        ),
        case(
            "an isolation confidence outside (0, 1)",
            I,
            fx.columns_with(
                "[calibration]",
                "[isolation]\nconfidence = 1.5\n[calibration]",
            ),
            &["isolation.confidence:"],
        ),
        case(
            "held-out data too short for the isolation windows it asks for",
            I,
            fx.columns_with(
                "[calibration]",
                "[isolation]\nconfidence = 0.9\n[calibration]",
            ),
            &["isolation: the held-out data give 3 fault-free windows of D + L = 20 + 580 samples"],
        ),
    ]
}

fn model_cases(fx: &Fixture) -> Vec<Case> {
    use Input::DiagnoseModel as M;
    vec![
        case(
            "not JSON",
            M,
            "{\"schema_version\": 2,",
            &["not valid JSON at line 1 column"],
        ),
        case(
            "an older schema version",
            M,
            fx.model_with(|v| v["schema_version"] = json!(1)),
            &["schema_version: schema_version 1 is not supported (this build reads 3 and 2"],
        ),
        case(
            "isolation in a version-2 file",
            M,
            fx.model_with(|v| v["schema_version"] = json!(2)),
            &["isolation: unknown key"],
        ),
        case(
            "an isolation hypothesis that is not the model's",
            M,
            fx.model_with(|v| v["isolation"]["hypotheses"][0]["name"] = json!("pump")),
            &["isolation.hypotheses[0]: is actuator `pump` in `%`, expected the actuator `valve`"],
        ),
        case(
            "an isolation inflation of the wrong shape",
            M,
            fx.model_with(|v| {
                v["isolation"]["designs"]["classical"]["inflation"]
                    .as_array_mut()
                    .unwrap()
                    .pop();
            }),
            &["isolation.designs.classical.inflation: has 2 rows, expected 3"],
        ),
        case(
            "an isolation noise covariance that is not positive definite",
            M,
            fx.model_with(|v| {
                v["isolation"]["designs"]["dead_beat"]["noise_covariance"] =
                    json!([[1.0, 2.0], [2.0, 1.0]]);
            }),
            &["isolation.designs.dead_beat.noise_covariance:"],
        ),
        case(
            "an unknown key",
            M,
            fx.model_with(|v| v["comment"] = json!("x")),
            &["comment: unknown key"],
        ),
        case(
            "a missing key",
            M,
            fx.model_with(|v| {
                v.as_object_mut().unwrap().remove("detection");
            }),
            &["detection: missing key"],
        ),
        case(
            "an observer gain of the wrong shape",
            M,
            fx.model_with(|v| {
                v["designs"]["classical"]["K"].as_array_mut().unwrap().pop();
            }),
            &["designs.classical.K: has 1 rows, expected 2"],
        ),
        case(
            "null in a matrix",
            M,
            fx.model_with(|v| v["A"][0][1] = Value::Null),
            &["A[0][1]: expected a finite number, got null"],
        ),
        case(
            "an unstable observer",
            M,
            fx.model_with(|v| v["designs"]["decoupled"]["K"] = json!([[-3.0, 0.0], [0.0, -3.0]])),
            &["designs.decoupled.K: the observer A - K C is not stable: spectral radius"],
        ),
        case(
            "a negative threshold",
            M,
            fx.model_with(|v| {
                v["designs"]["classical"]["thresholds"]["monte_carlo"]["tau_pct"][0] = json!(-1.0)
            }),
            &["designs.classical.thresholds.monte_carlo.tau_pct[0]: must be at least 0"],
        ),
        case(
            "a zero standard deviation",
            M,
            fx.model_with(|v| v["normalisation"]["outputs"][1]["std"] = json!(0.0)),
            &["normalisation.outputs[1].std: must be positive, got 0"],
        ),
        case(
            "a realisation that is not the polynomial's",
            M,
            fx.model_with(|v| {
                let a = v["A"][0][0].as_f64().unwrap();
                v["A"][0][0] = json!(a + 0.5);
            }),
            &[
                "A[0][0]: is",
                "but the block observer realisation of polynomial (method.md §2) gives",
            ],
        ),
        case(
            "a spectral radius that is not the observer's",
            M,
            fx.model_with(|v| v["designs"]["dead_beat"]["spectral_radius_a_minus_kc"] = json!(0.9)),
            &[
                "designs.dead_beat.spectral_radius_a_minus_kc: is 0.9, but A - K C has spectral radius",
            ],
        ),
        case(
            "an unknown rule",
            M,
            fx.model_with(|v| v["detection"]["rule"] = json!("median")),
            &["detection.rule: must be `monte_carlo`, `paper` or `sigma`, got `median`"],
        ),
        case(
            "an innovation covariance that is not positive semidefinite",
            M,
            fx.model_with(|v| v["polynomial"]["Lambda"][0] = json!([[-1.0, 0.0], [0.0, 1.0]])),
            &["polynomial.Lambda:"],
        ),
        case(
            "a missing output unit",
            Input::ValidateModel,
            fx.model_with(|v| {
                v["output_units"].as_array_mut().unwrap().pop();
            }),
            &["output_units: has 1 entries, expected 2 (one per output)"],
        ),
        case(
            "a mapping in other units than the model",
            Input::DiagnoseColumns,
            fx.columns_with("unit = \"K\"", "unit = \"degC\""),
            &["mismatched units: output `temp` is in `degC`, the model's in `K`"],
        ),
        case(
            "a mapping of other channels than the model",
            Input::DiagnoseColumns,
            {
                let text = SYNTHETIC_COLUMNS;
                let start = text.find("[[outputs]]\ncolumn = \"Outlet").unwrap();
                let end = text.find("[clustering]").unwrap();
                format!("{}{}", &text[..start], &text[end..]).into_bytes()
            },
            &["maps 1 inputs and 1 outputs, the model has 1 and 2"],
        ),
    ]
}

/// Runs one case: exit code 1, one line naming the case's file and its fragments, no output.
fn check(fx: &Fixture, idx: usize, case: &Case) -> Result<(), String> {
    let ext = match case.input {
        Input::IdentifyData | Input::DiagnoseData => "csv",
        Input::IdentifyColumns | Input::DiagnoseColumns => "toml",
        Input::DiagnoseModel | Input::ValidateModel => "json",
    };
    let bad = fx.dir.path().join(format!("case-{idx:02}.{ext}"));
    fs::write(&bad, &case.content).unwrap();
    let out_model = fx.dir.path().join(format!("out-{idx:02}.json"));
    let out_dir = fx.dir.path().join(format!("out-{idx:02}"));
    let s = |p: &Path| p.to_str().unwrap().to_owned();
    let args: Vec<String> = match case.input {
        Input::IdentifyData | Input::IdentifyColumns => {
            let (data, columns) = if case.input == Input::IdentifyData {
                (&bad, &fx.columns)
            } else {
                (&fx.train, &bad)
            };
            vec![
                "identify".into(),
                "--data".into(),
                s(data),
                "--columns".into(),
                s(columns),
                "--out".into(),
                s(&out_model),
            ]
        }
        Input::DiagnoseData | Input::DiagnoseModel | Input::DiagnoseColumns => {
            let (model, data) = match case.input {
                Input::DiagnoseData => (&fx.model, &bad),
                Input::DiagnoseModel => (&bad, &fx.data),
                _ => (&fx.model, &fx.data),
            };
            let mut args = vec![
                "diagnose".into(),
                "--model".into(),
                s(model),
                "--data".into(),
                s(data),
                "--out".into(),
                s(&out_dir),
            ];
            if case.input == Input::DiagnoseColumns {
                args.extend(["--columns".into(), s(&bad)]);
            }
            args
        }
        Input::ValidateModel => vec![
            "validate".into(),
            "--model".into(),
            s(&bad),
            "--data".into(),
            s(&fx.data),
        ],
    };
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    let output = run_gtfdd(&refs, &[]);
    if output.status.code() != Some(1) {
        return Err(format!(
            "exit code {:?}, stderr {}",
            output.status.code(),
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    let line = assert_one_line_failure(&output);
    let shown = bad.display().to_string();
    if !line.contains(&shown) {
        return Err(format!("the line does not name {shown}: {line}"));
    }
    for fragment in &case.expect {
        if !line.contains(fragment.as_str()) {
            return Err(format!("missing `{fragment}` in: {line}"));
        }
    }
    if out_model.exists() || out_dir.exists() {
        return Err("an output was written".to_owned());
    }
    Ok(())
}

#[test]
fn every_malformed_input_is_rejected_with_its_file_position_and_cause() {
    let fx = Fixture::new();
    let mut cases = csv_cases(&fx);
    cases.extend(columns_cases(&fx));
    cases.extend(model_cases(&fx));
    assert!(cases.len() >= 30, "{} cases", cases.len());
    let failures: Vec<String> = cases
        .iter()
        .enumerate()
        .filter_map(|(idx, case)| {
            check(&fx, idx, case)
                .err()
                .map(|err| format!("case {idx} ({}): {err}", case.name))
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// A CSV file over the size limit is refused from its length, before anything is read (a sparse
/// file: no disk space is used).
#[test]
fn a_data_file_over_the_size_limit_is_refused_unread() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.csv");
    let file = fs::File::create(&path).unwrap();
    file.set_len(runner::measured::csv::MAX_CSV_BYTES + 1)
        .unwrap();
    let out = dir.path().join("model.json");
    let output = run_gtfdd(
        &[
            "identify",
            "--data",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let line = assert_one_line_failure(&output);
    assert!(
        line.contains(
            "huge.csv: the file has 4,294,967,297 bytes, more than the limit of 4,294,967,296 bytes"
        ),
        "{line}"
    );
    assert!(!out.exists());
}
