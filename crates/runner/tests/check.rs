//! `gtfdd check` on broken scenario files (issue 4): every kind of mistake gives an error naming
//! the exact key path, line and column with the right message, through the library loader and
//! through the binary (non-zero exit, one `gtfdd: ` line on stderr, nothing on stdout, nothing
//! written); and every committed scenario file passes `check`.

#[path = "common/scenario_files.rs"]
mod common;

use std::path::Path;
use std::time::Duration;

use common::{Invalid, fields, gtfdd, listing, parse, scenario_files, split_position};

/// Lines 1-3 of every test document; the body of a case starts at line 4.
const HEAD: &str = "schema_version = 1\nname = \"broken\"\nseed = 7\n";
/// The required identification record, appended after the body.
const RECORDS: &str =
    "[records.identification]\nloads_pct = [100.0, 75.0, 50.0]\ndwell_secs = 300.0\n";
/// A sensor fault without its size, lines 4-7 of a document (its size goes on line 8).
const FAULT: &str = "[[faults]]\nname = \"f1\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\n";

/// HEAD, then `body` from line 4, then RECORDS.
fn doc(body: &str) -> String {
    format!("{HEAD}{body}{RECORDS}")
}

/// A document whose line 4 is Latin-1, not UTF-8: `description = "café"` with `é` as 0xe9, at
/// column 19.
fn latin1_doc() -> Vec<u8> {
    let mut bytes = HEAD.as_bytes().to_vec();
    bytes.extend_from_slice(b"description = \"caf\xe9\"\n");
    bytes.extend_from_slice(RECORDS.as_bytes());
    bytes
}

/// One broken file and the error it must give.
struct Case {
    /// The kind of mistake.
    what: &'static str,
    text: String,
    key: &'static str,
    line: usize,
    /// `None` where the column is not meaningful (the whole line is at fault).
    column: Option<usize>,
    fragment: &'static str,
}

fn case(
    what: &'static str,
    text: String,
    key: &'static str,
    (line, column): (usize, usize),
    fragment: &'static str,
) -> Case {
    Case {
        what,
        text,
        key,
        line,
        column: Some(column),
        fragment,
    }
}

#[allow(clippy::too_many_lines)]
fn cases() -> Vec<Case> {
    vec![
        // Unknown keys.
        case(
            "unknown top-level key",
            doc("colour = \"red\"\n"),
            "colour",
            (4, 1),
            "unknown field `colour`, expected one of `schema_version`",
        ),
        case(
            "unknown nested key",
            doc("[records.test]\nseedz = 20\n"),
            "records.test.seedz",
            (5, 1),
            "unknown field `seedz`, expected one of `loads_pct`",
        ),
        case(
            "unknown key two tables deep",
            doc("[plant.disturbances]\nwind_mps = 3.0\n"),
            "plant.disturbances.wind_mps",
            (5, 1),
            "unknown field `wind_mps`",
        ),
        case(
            "unknown key in [[faults]]",
            doc(&format!("{FAULT}size_pct = 1.0\ncolour = \"red\"\n")),
            "faults[0].colour",
            (9, 1),
            "unknown field `colour`, expected one of `name`",
        ),
        // Wrong types.
        case(
            "string for an integer",
            doc("[records.test]\nseeds = \"20\"\n"),
            "records.test.seeds",
            (5, 9),
            "invalid type: string \"20\", expected u64",
        ),
        case(
            "string for a number",
            doc("[noise]\nscale = \"1.0\"\n"),
            "noise.scale",
            (5, 9),
            "invalid type: string \"1.0\", expected f64",
        ),
        case(
            "bool for an integer",
            doc("[clustering]\nregions = true\n"),
            "clustering.regions",
            (5, 11),
            "invalid type: boolean `true`, expected u64",
        ),
        case(
            "fraction for an integer",
            doc("[records.test]\nseeds = 20.5\n"),
            "records.test.seeds",
            (5, 9),
            "invalid type: floating point `20.5`, expected u64",
        ),
        case(
            "negative integer for a count",
            doc("[records.test]\nseeds = -3\n"),
            "records.test.seeds",
            (5, 9),
            "invalid value: integer `-3`, expected u64",
        ),
        case(
            "array for a table",
            doc("plant = [1, 2]\n"),
            "plant",
            (4, 1),
            "invalid type: array, expected a table",
        ),
        case(
            "array for a table given positionally",
            doc("noise = [2.0]\n"),
            "noise",
            (4, 1),
            "invalid type: array, expected a table",
        ),
        case(
            "array for a [[faults]] entry",
            doc("faults = [[\"f1\", \"sensor_bias\", \"p_ot\"]]\n"),
            "faults[0]",
            (4, 11),
            "invalid type: array, expected a table",
        ),
        case(
            "table for an array",
            doc("[observers]\nclassical_poles = { first = 0.5 }\n"),
            "observers.classical_poles",
            (5, 19),
            "invalid type: map, expected a sequence",
        ),
        case(
            "array of tables for a table",
            doc("[[noise]]\nscale = 1.0\n"),
            "noise",
            (4, 3),
            "invalid type: array, expected a table",
        ),
        // Out-of-range values.
        case(
            "negative dwell",
            doc("[records.validation]\nloads_pct = [100.0]\ndwell_secs = -5.0\n"),
            "records.validation.dwell_secs",
            (6, 1),
            "must be greater than 0, got -5",
        ),
        case(
            "noise scale above 1000",
            doc("[noise]\nscale = 1000.5\n"),
            "noise.scale",
            (5, 1),
            "must be between 0 and 1000, got 1000.5",
        ),
        case(
            "pole outside the unit circle",
            doc("[observers]\nclassical_poles = [0.5, 1.2]\n"),
            "observers.classical_poles[1]",
            (5, 25),
            "pole 1.2 is not inside the unit circle",
        ),
        case(
            "false-alarm probability 0",
            doc("[thresholds]\nfalse_alarm_probability = 0.0\n"),
            "thresholds.false_alarm_probability",
            (5, 1),
            "must be greater than 0 and less than 0.5, got 0",
        ),
        case(
            "false-alarm probability 0.5",
            doc("[thresholds]\nfalse_alarm_probability = 0.5\n"),
            "thresholds.false_alarm_probability",
            (5, 1),
            "must be greater than 0 and less than 0.5, got 0.5",
        ),
        case(
            "load outside 20-100 %",
            doc("[records.test]\nloads_pct = [100.0, 120.0]\n"),
            "records.test.loads_pct[1]",
            (5, 21),
            "must be between 20 and 100, got 120",
        ),
        case(
            "NaN",
            doc("[noise]\nscale = nan\n"),
            "noise.scale",
            (5, 1),
            "must be a finite number, got NaN",
        ),
        case(
            "infinity",
            doc("[records.test]\nhorizon_secs = inf\n"),
            "records.test.horizon_secs",
            (5, 1),
            "must be a finite number, got inf",
        ),
        case(
            "negative bias size",
            doc(&format!("{FAULT}size_pct = -1.0\n")),
            "faults[0].size_pct",
            (8, 1),
            "fault size must be positive, got -1",
        ),
        case(
            "integrator step not dividing the sample",
            doc("[plant]\nstep_secs = 0.03\n"),
            "plant.step_secs",
            (5, 1),
            "must divide the 0.1 s sample into a whole number of steps, got 0.03",
        ),
        // Missing required keys.
        case(
            "missing schema_version",
            format!("name = \"broken\"\nseed = 7\n{RECORDS}"),
            "schema_version",
            (1, 1),
            "missing field `schema_version`",
        ),
        case(
            "missing name",
            format!("schema_version = 1\nseed = 7\n{RECORDS}"),
            "name",
            (1, 1),
            "missing field `name`",
        ),
        case(
            "missing seed",
            format!("schema_version = 1\nname = \"broken\"\n{RECORDS}"),
            "seed",
            (1, 1),
            "missing field `seed`",
        ),
        case(
            "missing records.identification",
            format!("{HEAD}[records.test]\nseeds = 20\n"),
            "records.identification",
            (4, 2),
            "missing field `identification`",
        ),
        case(
            "missing [records]",
            HEAD.to_owned(),
            "records",
            (1, 1),
            "missing field `records`",
        ),
        case(
            "missing fault kind",
            doc("[[faults]]\nname = \"f1\"\nsignal = \"p_ot\"\nsize_pct = 1.0\n"),
            "faults[0].kind",
            (4, 1),
            "missing field `kind`",
        ),
        // Versions and names.
        case(
            "wrong schema_version",
            format!("schema_version = 2\nname = \"broken\"\nseed = 7\n{RECORDS}"),
            "schema_version",
            (1, 1),
            "schema_version 2 is not supported (this build reads 1)",
        ),
        case(
            "bad name characters",
            format!("schema_version = 1\nname = \"Paper Run\"\nseed = 7\n{RECORDS}"),
            "name",
            (2, 1),
            "`Paper Run` must be 1-64 characters of a-z, 0-9, `_` or `-`",
        ),
        case(
            "bad fault name characters",
            doc(
                "[[faults]]\nname = \"f/1\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nsize_pct = 1.0\n",
            ),
            "faults[0].name",
            (5, 1),
            "`f/1` must be 1-64 characters",
        ),
        // Unknown enumeration values.
        case(
            "unknown control",
            doc("[programme]\ncontrol = \"manual\"\n"),
            "programme.control",
            (5, 1),
            "unknown value `manual`, expected one of `open_loop`, `closed_loop`",
        ),
        case(
            "unknown excitation",
            doc("[programme]\nexcitation = \"chirp\"\n"),
            "programme.excitation",
            (5, 1),
            "unknown value `chirp`, expected one of `prbs`, `multilevel`, `none`",
        ),
        case(
            "unknown plant mode",
            doc("[plant]\nmode = \"offshore\"\n"),
            "plant.mode",
            (5, 1),
            "unknown value `offshore`, expected one of `grid`, `islanded`",
        ),
        case(
            "unknown clustering method",
            doc("[clustering]\nmethod = \"kmeans\"\n"),
            "clustering.method",
            (5, 1),
            "unknown value `kmeans`, expected one of `fcm`, `gk`",
        ),
        case(
            "unknown region weights",
            doc("[clustering]\nweights = \"soft\"\n"),
            "clustering.weights",
            (5, 1),
            "unknown value `soft`, expected one of `hard`, `fuzzy`",
        ),
        case(
            "unknown threshold rule",
            doc("[thresholds]\nrule = \"magic\"\n"),
            "thresholds.rule",
            (5, 1),
            "unknown value `magic`, expected one of `monte_carlo`, `paper`, `sigma`",
        ),
        case(
            "unknown e_star_norm",
            doc("[observers]\ne_star_norm = \"l1\"\n"),
            "observers.e_star_norm",
            (5, 1),
            "unknown value `l1`, expected one of `h2`, `hinf`, `dc`",
        ),
        case(
            "unknown fault kind",
            doc(
                "[[faults]]\nname = \"f1\"\nkind = \"sensor_melt\"\nsignal = \"p_ot\"\nsize_pct = 1.0\n",
            ),
            "faults[0].kind",
            (6, 1),
            "unknown fault kind `sensor_melt`, expected one of `sensor_bias`",
        ),
        // Signals.
        case(
            "unknown fault signal",
            doc(
                "[[faults]]\nname = \"f1\"\nkind = \"sensor_bias\"\nsignal = \"p_xx\"\nsize_pct = 1.0\n",
            ),
            "faults[0].signal",
            (7, 1),
            "unknown signal `p_xx`, expected one of alpha, m_f, p_ic",
        ),
        case(
            "unknown noise signal",
            doc("[noise.sigma]\nt_xx = 1.0\n"),
            "noise.sigma.t_xx",
            (5, 1),
            "unknown signal `t_xx`",
        ),
        case(
            "unknown Table 2 signal",
            doc("[mdf]\nsignals = [\"alpha\", \"beta\"]\n"),
            "mdf.signals[1]",
            (5, 21),
            "unknown signal `beta`",
        ),
        case(
            "signal in noise.sigma and noise.sigma_pct",
            doc("[noise.sigma]\np_oc = 1000.0\n[noise.sigma_pct]\np_oc = 0.1\n"),
            "noise.sigma_pct.p_oc",
            (7, 1),
            "`p_oc` is set both in noise.sigma and noise.sigma_pct",
        ),
        case(
            "actuator kind on a sensor signal",
            doc(
                "[[faults]]\nname = \"f1\"\nkind = \"actuator_bias\"\nsignal = \"p_ot\"\nsize_pct = 1.0\n",
            ),
            "faults[0].signal",
            (7, 1),
            "a `actuator_bias` fault needs an actuator (alpha, m_f), got `p_ot`",
        ),
        case(
            "sensor kind on an actuator signal",
            doc(
                "[[faults]]\nname = \"f1\"\nkind = \"sensor_drift\"\nsignal = \"m_f\"\nsize_pct = 1.0\n",
            ),
            "faults[0].signal",
            (7, 1),
            "a `sensor_drift` fault needs a sensor (p_ic, p_oc, p_ot, t_oc, t_ot, p_e), got `m_f`",
        ),
        // Fault timing: onsets count from the end of the observer transient, within the inspected
        // span of the default test record (60 s before the onset + 60 s horizon = 120 s).
        case(
            "onset after the end of the test record",
            doc(&format!("{FAULT}size_pct = 1.0\nonset_secs = 500.0\n")),
            "faults[0].onset_secs",
            (9, 1),
            "onset 500 s is not before the end of the 120 s inspected span",
        ),
        case(
            "negative onset",
            doc(&format!("{FAULT}size_pct = 1.0\nonset_secs = -5.0\n")),
            "faults[0].onset_secs",
            (9, 1),
            "must be at least 0, got -5",
        ),
        case(
            "end before the onset",
            doc(&format!(
                "{FAULT}size_pct = 1.0\nonset_secs = 80.0\nend_secs = 75.0\n"
            )),
            "faults[0].end_secs",
            (10, 1),
            "end 75 s is not after the onset 80 s",
        ),
        // Fault sizes.
        case(
            "size and size_pct",
            doc(&format!("{FAULT}size_pct = 1.0\nsize = 3.0\n")),
            "faults[0]",
            (4, 1),
            "give exactly one of `size_pct`, `size` or `sizes_pct`",
        ),
        case(
            "size_pct and sizes_pct",
            doc(&format!("{FAULT}size_pct = 1.0\nsizes_pct = [1.0, 2.0]\n")),
            "faults[0]",
            (4, 1),
            "give exactly one of `size_pct`, `size` or `sizes_pct`",
        ),
        case(
            "no size",
            doc(FAULT),
            "faults[0]",
            (4, 1),
            "give exactly one of `size_pct`, `size` or `sizes_pct`",
        ),
        case(
            "empty size sweep",
            doc(&format!("{FAULT}sizes_pct = []\n")),
            "faults[0].sizes_pct",
            (8, 1),
            "needs at least one size",
        ),
        // Names that must match.
        case(
            "duplicate fault names",
            doc(&format!(
                "{FAULT}size_pct = 1.0\n[[faults]]\nname = \"f1\"\nkind = \"sensor_bias\"\nsignal = \"p_oc\"\nsize_pct = 1.0\n"
            )),
            "faults[1].name",
            (10, 1),
            "fault name `f1` is used twice",
        ),
        case(
            "figure_fault naming no fault",
            doc(&format!(
                "{FAULT}size_pct = 1.0\n[outputs]\nfigure_fault = \"f2\"\n"
            )),
            "outputs.figure_fault",
            (10, 1),
            "no [[faults]] entry is named `f2` (known: `f1`)",
        ),
        // Model structure.
        case(
            "M = 0 regions",
            doc("[clustering]\nregions = 0\n"),
            "clustering.regions",
            (5, 1),
            "must be at least 1, got 0",
        ),
        case(
            "fuzzifier 1",
            doc("[clustering]\nfuzzifier = 1.0\n"),
            "clustering.fuzzifier",
            (5, 1),
            "must be greater than 1 and at most 10, got 1",
        ),
        case(
            "order 0",
            doc("[identification]\norder = 0\n"),
            "identification.order",
            (5, 1),
            "must be at least 1, got 0",
        ),
        case(
            "arx_lags not above the order",
            doc("[identification]\norder = 3\narx_lags = 3\n"),
            "identification.arx_lags",
            (6, 1),
            "must exceed the model order 3, got 3",
        ),
        // Plant parameters.
        case(
            "unknown plant parameter",
            doc("[plant.params]\nfoo_bar = 1.0\n"),
            "plant.params.foo_bar",
            (5, 1),
            "unknown plant parameter `foo_bar` (`gtfdd params` lists them)",
        ),
        case(
            "invalid plant parameter value",
            doc("[plant.params]\nv_b_m3 = -1.0\n"),
            "plant.params.v_b_m3",
            (5, 1),
            "invalid parameter `v_b_m3` = -1",
        ),
        // Checks across sections.
        case(
            "Table 2 with fewer than 20 seeds",
            doc("[mdf]\n[records.test]\nseeds = 19\n"),
            "records.test.seeds",
            (6, 1),
            "needs at least 20 seeds (decision 8), got 19",
        ),
        case(
            "too few calibration seeds for the Monte Carlo quantile",
            doc("[records.calibration]\nseeds = 100\n"),
            "records.calibration.seeds",
            (5, 1),
            "needs at least 300 calibration seeds, got 100",
        ),
        case(
            "more realisations than calibration seeds",
            doc("[records.calibration]\nseeds = 300\nexcitation_realisations = 400\n"),
            "records.calibration.excitation_realisations",
            (6, 1),
            "400 realisations need at least as many seeds, got 300",
        ),
        case(
            "fault load not a test load",
            doc(&format!("{FAULT}size_pct = 1.0\nload_pct = 60.0\n")),
            "faults[0].load_pct",
            (9, 1),
            "load 60 % is not one of the test loads [100.0, 75.0, 50.0]",
        ),
        // TOML itself.
        case(
            "duplicate key",
            doc("[records.test]\nseeds = 20\nseeds = 30\n"),
            "records.test.seeds",
            (6, 1),
            "duplicate key `seeds`",
        ),
        case(
            "duplicate key in an inline table",
            doc("[plant]\nparams = { v_b_m3 = 12.0, v_b_m3 = 13.0 }\n"),
            "plant.params.v_b_m3",
            (5, 27),
            "duplicate key `v_b_m3`",
        ),
        case(
            "duplicate table",
            doc("[noise]\nscale = 1.0\n[noise]\n"),
            "noise",
            (6, 2),
            "duplicate key `noise`",
        ),
        case(
            "key without a value",
            doc("[records.test]\nseeds = 20\ngarbage\n"),
            "records.test",
            (6, 8),
            "key with no value, expected `=`",
        ),
        case(
            "unterminated string",
            doc("description = \"abc\n"),
            "description",
            (4, 19),
            "invalid basic string, expected `\"`",
        ),
        case(
            "unclosed table header",
            doc("[noise\nscale = 1.0\n"),
            "(top level)",
            (4, 7),
            "unclosed table, expected `]`",
        ),
        case(
            "integer overflow",
            doc("[records.test]\nseeds = 99999999999999999999\n"),
            "records.test.seeds",
            (5, 9),
            "invalid type: integer `99999999999999999999` as i128, expected u64",
        ),
        case(
            "date for a number",
            doc("[noise]\nscale = 1979-05-27\n"),
            "noise.scale",
            (5, 9),
            "expected f64",
        ),
        case(
            "empty file",
            String::new(),
            "schema_version",
            (1, 1),
            "missing field `schema_version`",
        ),
        // Limits before work.
        case(
            "record of 1e12 samples",
            doc("[records.validation]\nloads_pct = [100.0]\ndwell_secs = 1e11\n"),
            "records.validation.dwell_secs",
            (6, 1),
            "the record would have 1.000e12 samples, more than the limit of 1e7",
        ),
        case(
            "1e9 seeds",
            doc("[records.test]\nseeds = 1000000000\n"),
            "records.test.seeds",
            (5, 1),
            "1000000000 seeds exceeds the limit of 100000",
        ),
        case(
            "1e9 scan points",
            doc("[mdf]\nscan_points = 1000000000\n"),
            "mdf.scan_points",
            (5, 1),
            "1000000000 scan points exceeds the limit of 1000",
        ),
    ]
}

/// Compares one error with its case; `Err` describes the difference.
fn compare(case: &Case, got: &Invalid) -> Result<(), String> {
    let column_ok = case.column.is_none_or(|column| column == got.column);
    if got.path == "broken.toml"
        && got.key == case.key
        && got.line == case.line
        && column_ok
        && got.message.contains(case.fragment)
        && got.shown
            == format!(
                "broken.toml:{}:{}: {}: {}",
                got.line, got.column, got.key, got.message
            )
    {
        Ok(())
    } else {
        Err(format!(
            "{}: expected `{}` at {}:{:?} with `{}`, got `{}`",
            case.what, case.key, case.line, case.column, case.fragment, got.shown
        ))
    }
}

#[test]
fn every_kind_of_mistake_names_its_key_line_and_column() {
    let cases = cases();
    let mut kinds: Vec<&str> = cases.iter().map(|c| c.what).collect();
    kinds.sort_unstable();
    kinds.dedup();
    assert_eq!(kinds.len(), cases.len(), "each case is a distinct kind");
    assert!(cases.len() >= 20, "at least 20 kinds of mistake");
    let mut failures = Vec::new();
    for case in &cases {
        match parse("broken.toml", &case.text) {
            Ok(_) => failures.push(format!("{}: accepted", case.what)),
            Err(err) => match fields(&err) {
                Some(got) => {
                    if let Err(diff) = compare(case, &got) {
                        failures.push(diff);
                    }
                }
                None => failures.push(format!("{}: not an Invalid error: {err}", case.what)),
            },
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases wrong:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

#[test]
fn the_fixes_of_the_cases_are_accepted() {
    // The base document, and a fault like the cases' but well formed, are valid: the cases fail for
    // the one mistake each makes.
    parse("ok.toml", &doc("")).expect("the base document is valid");
    let scn = parse(
        "ok.toml",
        &doc(&format!(
            "{FAULT}size_pct = 1.0\nonset_secs = 80.0\nend_secs = 100.0\nload_pct = 75.0\n"
        )),
    )
    .expect("a well-formed fault is valid");
    assert_eq!(scn.faults.len(), 1);
    assert!((scn.faults[0].onset_secs - 80.0).abs() < 1e-12);
    // Just inside the ranges the cases leave.
    for body in [
        "[noise]\nscale = 1000.0\n",
        "[thresholds]\nfalse_alarm_probability = 0.49\n[records.calibration]\nseeds = 300\n",
        "[observers]\nclassical_poles = [0.5, -0.999]\n",
        "[identification]\norder = 3\narx_lags = 4\n",
        "[mdf]\n[records.test]\nseeds = 20\n",
        "[plant.params]\nv_b_m3 = 12.0\n",
        "[plant]\nstep_secs = 0.025\n",
    ] {
        if let Err(err) = parse("ok.toml", &doc(body)) {
            panic!("{body:?} must be valid: {err}");
        }
    }
}

#[test]
fn invalid_utf8_names_the_line_column_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("latin1.toml");
    std::fs::write(&path, latin1_doc()).unwrap();
    let err = runner::scenario::load(&path, &runner::plant::check_param).unwrap_err();
    let got = fields(&err).expect("an Invalid error");
    assert_eq!(got.path, path.display().to_string());
    assert_eq!((got.line, got.column), (4, 19));
    assert_eq!(got.key, "description");
    assert!(got.message.contains("not valid UTF-8"), "{}", got.shown);
}

#[test]
fn a_file_over_the_size_limit_is_rejected_before_parsing() {
    let mut text = doc("");
    text.push_str(&"# padding\n".repeat(2 * runner::scenario::limits::MAX_FILE_BYTES / 10));
    let got = fields(&parse("big.toml", &text).unwrap_err()).expect("an Invalid error");
    assert_eq!((got.line, got.column), (1, 1));
    assert_eq!(got.key, "(top level)");
    assert!(
        got.message.contains("more than the limit of 1048576 bytes"),
        "{}",
        got.shown
    );
}

/// Writes `bytes` as `broken.toml` in a fresh directory and checks that `check`, `run` and
/// `simulate` all fail the same way: exit 1, one `gtfdd: broken.toml:line:col: key: ` line on
/// stderr, nothing on stdout, nothing written.
fn binary_rejects(
    what: &str,
    bytes: &[u8],
    key: &str,
    (line, column): (usize, usize),
    fragment: &str,
) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("broken.toml"), bytes).unwrap();
    let before = listing(dir.path());
    let commands: [&[&str]; 3] = [
        &["check", "broken.toml"],
        &["run", "broken.toml", "--out", "out", "--quiet"],
        &["simulate", "broken.toml", "--csv", "record.csv"],
    ];
    for args in commands {
        let run = gtfdd(args, dir.path(), Duration::from_secs(20));
        let context = format!("{what}: gtfdd {}: {run:?}", args.join(" "));
        assert_eq!(run.code, Some(1), "{context}");
        assert!(run.stdout.is_empty(), "{context}");
        let lines: Vec<&str> = run.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{context}");
        let shown = lines[0].strip_prefix("gtfdd: ").expect(&context);
        let (got_line, got_column, rest) = split_position(shown, "broken.toml").expect(&context);
        assert_eq!((got_line, got_column), (line, column), "{context}");
        assert!(rest.starts_with(&format!("{key}: ")), "{context}");
        assert!(rest.contains(fragment), "{context}");
        assert_eq!(listing(dir.path()), before, "{context}: nothing written");
    }
}

/// The cases also run through the binary.
const BINARY_KINDS: [&str; 8] = [
    "unknown top-level key",
    "string for an integer",
    "onset after the end of the test record",
    "duplicate key",
    "invalid plant parameter value",
    "key without a value",
    "empty file",
    "record of 1e12 samples",
];

#[test]
fn the_binary_rejects_broken_files_with_one_line_and_writes_nothing() {
    let cases = cases();
    let chosen: Vec<&Case> = cases
        .iter()
        .filter(|case| BINARY_KINDS.contains(&case.what))
        .collect();
    assert_eq!(chosen.len(), BINARY_KINDS.len());
    for case in chosen {
        let column = case.column.expect("a column");
        binary_rejects(
            case.what,
            case.text.as_bytes(),
            case.key,
            (case.line, column),
            case.fragment,
        );
    }
    binary_rejects(
        "invalid UTF-8",
        &latin1_doc(),
        "description",
        (4, 19),
        "the file is not valid UTF-8",
    );
}

#[test]
fn the_binary_reports_a_missing_file_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let run = gtfdd(
        &["check", "absent.toml"],
        dir.path(),
        Duration::from_secs(20),
    );
    assert_eq!(run.code, Some(1), "{run:?}");
    assert!(run.stdout.is_empty(), "{run:?}");
    let lines: Vec<&str> = run.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{run:?}");
    assert!(
        lines[0].starts_with("gtfdd: absent.toml: cannot read the scenario: "),
        "{run:?}"
    );
    assert!(listing(dir.path()).is_empty());
}

#[test]
fn every_committed_scenario_passes_check() {
    for (path, text) in scenario_files() {
        let shown = path.display().to_string();
        let dir = tempfile::tempdir().unwrap();
        let run = gtfdd(
            &[Path::new("check"), &path],
            dir.path(),
            Duration::from_secs(20),
        );
        let context = format!("{shown}: {run:?}");
        if runner::recording::ENABLED {
            assert_eq!(run.code, Some(0), "{context}");
            assert!(run.stderr.is_empty(), "{context}");
            assert!(run.stdout.contains("is valid"), "{context}");
        } else {
            // Built without Rerun, the logged faults of a committed file ask for recordings this
            // build cannot write: that, and only that, is refused.
            assert_eq!(run.code, Some(1), "{context}");
            assert!(run.stdout.is_empty(), "{context}");
            assert_eq!(run.stderr.lines().count(), 1, "{context}");
            assert!(
                run.stderr
                    .contains(": outputs.rrd: this gtfdd was built without the `rrd` feature"),
                "{context}"
            );
            let without_rrd = text.replace("rrd = true", "rrd = false");
            assert_ne!(without_rrd, text, "{shown} sets outputs.rrd");
            if let Err(err) = parse(&shown, &without_rrd) {
                panic!("{shown} with outputs.rrd = false must be valid: {err}");
            }
            let copy = dir.path().join("copy.toml");
            std::fs::write(&copy, &without_rrd).unwrap();
            let run = gtfdd(
                &[Path::new("check"), &copy],
                dir.path(),
                Duration::from_secs(20),
            );
            assert_eq!(run.code, Some(0), "{shown} without rrd: {run:?}");
            assert!(
                run.stdout.contains("is valid"),
                "{shown} without rrd: {run:?}"
            );
        }
        assert!(
            listing(dir.path()).iter().all(|name| name == "copy.toml"),
            "{context}: nothing written"
        );
    }
}
