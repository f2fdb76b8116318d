//! `gtfdd check` on broken scenario files (issues 4 and 11): every kind of mistake gives an error
//! naming the exact key path, line and column with the right message, through the library loader
//! and through the binary (non-zero exit, one `gtfdd: ` line on stderr, nothing on stdout, nothing
//! written). The rules the run would apply later (classical poles per state, integrator
//! sub-steps, parameter relations, whole-sample fault timing, the Monte Carlo calibration seeds,
//! the work limits) are among the cases, as are headers and dates where values are expected, long
//! keys and duplicate list entries. Every committed scenario file passes `check`, the permissive
//! rules (fault sizes of either sign) accept what they should, and scenarios/README.md has an
//! example, valid as a whole, for every key of the schema.

#[path = "common/scenario_files.rs"]
mod common;

use std::path::Path;
use std::time::Duration;

use common::{Invalid, fields, gtfdd, listing, parse, scenario_files, split_position};
use runner::scenario::FaultSizes;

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

fn cases() -> Vec<Case> {
    [
        unknown_keys(),
        wrong_types(),
        out_of_range(),
        missing_keys(),
        versions_and_names(),
        unknown_values(),
        signals(),
        fault_timing(),
        fault_sizes(),
        names_that_must_match(),
        model_structure(),
        plant_parameters(),
        across_sections(),
        toml_itself(),
        limits_before_work(),
        wrong_headers(),
        dates_for_values(),
        rules_of_the_run(),
        duplicates(),
        work_limits(),
        detection_section(),
    ]
    .into_iter()
    .flatten()
    .collect()
}

/// Unknown keys.
fn unknown_keys() -> Vec<Case> {
    vec![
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
    ]
}

/// Wrong types.
fn wrong_types() -> Vec<Case> {
    vec![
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
            "`observers.classical_poles` must be an array, not a table",
        ),
        case(
            "array of tables for a table",
            doc("[[noise]]\nscale = 1.0\n"),
            "noise",
            (4, 3),
            "invalid type: array, expected a table",
        ),
    ]
}

/// Out-of-range values.
fn out_of_range() -> Vec<Case> {
    vec![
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
            doc(&format!(
                "[observers]\nclassical_poles = [0.5, 1.2{}]\n",
                ", 0.5".repeat(10)
            )),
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
            "zero bias size",
            doc(&format!("{FAULT}size_pct = 0.0\n")),
            "faults[0].size_pct",
            (8, 1),
            "a `sensor_bias` fault needs a non-zero size (of either sign), got 0",
        ),
        case(
            "integrator step not dividing the sample",
            doc("[plant]\nstep_secs = 0.03\n"),
            "plant.step_secs",
            (5, 1),
            "must divide the 0.1 s sample into a whole number of steps, got 0.03",
        ),
    ]
}

/// Missing required keys.
fn missing_keys() -> Vec<Case> {
    vec![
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
    ]
}

/// Versions and names.
fn versions_and_names() -> Vec<Case> {
    vec![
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
    ]
}

/// Unknown enumeration values.
fn unknown_values() -> Vec<Case> {
    vec![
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
    ]
}

/// Signals.
fn signals() -> Vec<Case> {
    vec![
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
    ]
}

/// Fault timing: onsets count from the end of the observer transient, within the inspected span
/// of the default test record (60 s before the onset + 60 s horizon = 120 s), in whole samples.
fn fault_timing() -> Vec<Case> {
    vec![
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
        case(
            "onset rounded to the end of the inspected span",
            doc(&format!("{FAULT}size_pct = 1.0\nonset_secs = 119.96\n")),
            "faults[0].onset_secs",
            (9, 1),
            "onset 119.96 s is not before the end of the 120 s inspected span",
        ),
        case(
            "end within the onset's sample",
            doc(&format!(
                "{FAULT}size_pct = 1.0\nonset_secs = 80.0\nend_secs = 80.04\n"
            )),
            "faults[0].end_secs",
            (10, 1),
            "end 80.04 s is not after the onset 80 s (a fault lasts at least one 0.1 s sample)",
        ),
    ]
}

/// Fault sizes.
fn fault_sizes() -> Vec<Case> {
    vec![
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
    ]
}

/// Names that must match.
fn names_that_must_match() -> Vec<Case> {
    vec![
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
    ]
}

/// Model structure.
fn model_structure() -> Vec<Case> {
    vec![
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
    ]
}

/// Plant parameters.
fn plant_parameters() -> Vec<Case> {
    vec![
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
    ]
}

/// Checks across sections.
fn across_sections() -> Vec<Case> {
    vec![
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
            "isolation without Table 2",
            doc("[isolation]\nschemes = [\"glr\"]\n"),
            "isolation",
            (4, 2),
            "the isolation sizes are multiples of the Table-2 minimal detectable faults: add an [mdf] section",
        ),
        case(
            "isolation window and onset lags longer than the test horizon",
            doc("[mdf]\n[isolation]\nwindow_secs = 59.0\nmax_onset_lag_secs = 2.0\n"),
            "isolation.window_secs",
            (6, 1),
            "must fit in the test horizon of 600 samples",
        ),
        case(
            "a glr margin quantile the isolation seeds cannot resolve",
            doc(
                "[mdf]\n[isolation]\ncalibration_seeds = 9\n[isolation.glr]\nmargin_alpha = 0.05\n",
            ),
            "isolation.calibration_seeds",
            (6, 1),
            "it needs at least 10 seeds, got 9",
        ),
        case(
            "fault load not a test load",
            doc(&format!("{FAULT}size_pct = 1.0\nload_pct = 60.0\n")),
            "faults[0].load_pct",
            (9, 1),
            "load 60 % is not one of the test loads [100.0, 75.0, 50.0]",
        ),
    ]
}

/// `[detection]` (issue 15).
fn detection_section() -> Vec<Case> {
    vec![
        case(
            "detection study without Table 2",
            doc("[detection]\n"),
            "detection",
            (4, 2),
            "needs an [mdf] section",
        ),
        case(
            "unknown detector",
            doc("[mdf]\n[detection]\ndetectors = [\"chi2\", \"bogus\"]\n"),
            "detection.detectors[1]",
            (6, 22),
            "unknown detector `bogus`, expected one of `paper`, `threshold`",
        ),
        case(
            "detector listed twice",
            doc("[mdf]\n[detection]\ndetectors = [\"glr\", \"glr\"]\n"),
            "detection.detectors[1]",
            (6, 21),
            "`glr` is listed twice",
        ),
        case(
            "shapes without the abrupt fault",
            doc("[mdf]\n[detection]\nshapes = [\"drift\"]\n"),
            "detection.shapes",
            (6, 1),
            "must include `abrupt`",
        ),
        case(
            "too few ROC points",
            doc("[mdf]\n[detection]\nroc_points = 10\n"),
            "detection.roc_points",
            (6, 1),
            "must be at least 20, got 10",
        ),
        case(
            "drift scan cap below its start",
            doc("[mdf]\n[detection]\ndrift_min_pct_per_min = 1.0\ndrift_max_pct_per_min = 0.5\n"),
            "detection.drift_max_pct_per_min",
            (7, 1),
            "must exceed drift_min_pct_per_min = 1, got 0.5",
        ),
        case(
            "intermittent duty above 1",
            doc("[mdf]\n[detection]\nintermittent_duty = 1.5\n"),
            "detection.intermittent_duty",
            (6, 1),
            "must be greater than 0 and at most 1, got 1.5",
        ),
        case(
            "zero false-alarm hours",
            doc("[mdf]\n[detection]\nfar_hours = 0.0\n"),
            "detection.far_hours",
            (6, 1),
            "must be greater than 0",
        ),
    ]
}

/// TOML itself.
fn toml_itself() -> Vec<Case> {
    vec![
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
            "a date/time (`1979-05-27`) was given where a number was expected",
        ),
        case(
            "empty file",
            String::new(),
            "schema_version",
            (1, 1),
            "missing field `schema_version`",
        ),
    ]
}

/// Limits before work.
fn limits_before_work() -> Vec<Case> {
    vec![
        case(
            "record of 1e12 samples",
            doc("[records.validation]\nloads_pct = [100.0]\ndwell_secs = 1e11\n"),
            "records.validation.dwell_secs",
            (6, 1),
            "the record would have 1,000,000,000,000 samples (dwells 1 x 100000000000 s, ramps 0 x 60 s), more than the limit of 10,000,000",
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

/// A `[header]` (or `[[header]]`, or an inline table) where the schema has an array or a value:
/// the header is named, with what to write instead (issue 11).
fn wrong_headers() -> Vec<Case> {
    vec![
        case(
            "[faults] written for [[faults]]",
            doc("[regimes]\nnoise_scales = [1.0]\n[faults]\nname = \"f1\"\n"),
            "faults",
            (6, 1),
            "`faults` must be an array of tables: write `[[faults]]`",
        ),
        case(
            "a [header] where a number is expected",
            doc("[records.test.seeds]\n"),
            "records.test.seeds",
            (4, 1),
            "`records.test.seeds` must be a whole number, not a table: write `seeds = ...` in `[records.test]`",
        ),
        case(
            "a [header] where an array is expected",
            doc("[observers.classical_poles]\nfirst = 0.5\n"),
            "observers.classical_poles",
            (4, 1),
            "`observers.classical_poles` must be an array, not a table: write `classical_poles = ...` in `[observers]`",
        ),
        case(
            "a [header] where a string is expected",
            doc("[plant.mode]\n"),
            "plant.mode",
            (4, 1),
            "`plant.mode` must be a string, not a table: write `mode = ...` in `[plant]`",
        ),
        case(
            "a [header] where a top-level number is expected",
            format!("schema_version = 1\nname = \"broken\"\n{RECORDS}[seed]\n"),
            "seed",
            (6, 1),
            "`seed` must be a whole number, not a table: write `seed = ...` at the top level",
        ),
        case(
            "a [[header]] where a number is expected",
            doc("[[records.test.seeds]]\n"),
            "records.test.seeds",
            (4, 1),
            "`records.test.seeds` must be a whole number, not an array of tables",
        ),
        case(
            "a sub-table header that makes [faults] a table",
            doc("[[faults.x]]\n"),
            "faults",
            (4, 3),
            "`faults` must be an array of tables: write `[[faults]]`, not a table",
        ),
        case(
            "a [header] for a plant parameter",
            doc("[plant.params.v_b_m3.x]\n"),
            "plant.params.v_b_m3",
            (4, 15),
            "`plant.params.v_b_m3` must be a number, not a table: write `v_b_m3 = ...` in `[plant.params]`",
        ),
        case(
            "a [[header]] where a table is expected",
            doc("[[plant.params]]\n"),
            "plant.params",
            (4, 1),
            "`plant.params` must be a table: write `[plant.params]`, not an array of tables",
        ),
        case(
            "an inline table where a number is expected",
            doc("[records.test]\nseeds = { a = 1 }\n"),
            "records.test.seeds",
            (5, 9),
            "`records.test.seeds` must be a whole number, not a table",
        ),
    ]
}

/// TOML dates and times where numbers are expected (issue 11).
fn dates_for_values() -> Vec<Case> {
    vec![
        case(
            "date for a whole number",
            format!("schema_version = 1\nname = \"broken\"\nseed = 2002-01-01\n{RECORDS}"),
            "seed",
            (3, 8),
            "a date/time (`2002-01-01`) was given where a whole number was expected",
        ),
        case(
            "time for a duration",
            doc("[records.validation]\nloads_pct = [100.0]\ndwell_secs = 00:05:00\n"),
            "records.validation.dwell_secs",
            (6, 14),
            "a date/time (`00:05:00`) was given where a number was expected",
        ),
        case(
            "date in an array of numbers",
            doc("[records.test]\nloads_pct = [100.0, 2002-01-01]\n"),
            "records.test.loads_pct[1]",
            (5, 21),
            "a date/time (`2002-01-01`) was given where a number was expected",
        ),
    ]
}

/// Rules the run applies later, checked at load time (issue 11).
fn rules_of_the_run() -> Vec<Case> {
    let twelve = ["0.5"; 12].join(", ");
    vec![
        case(
            "classical poles for another order",
            doc("[observers]\nclassical_poles = [0.5, 0.6, 0.7, 0.5, 0.6, 0.7]\n"),
            "observers.classical_poles",
            (5, 1),
            "needs order x outputs = 2 x 6 = 12 poles (one per state of the model, 2 per output), got 6",
        ),
        case(
            "classical poles of order 2 at order 3",
            doc(&format!(
                "[identification]\norder = 3\n[observers]\nclassical_poles = [{twelve}]\n"
            )),
            "observers.classical_poles",
            (7, 1),
            "needs order x outputs = 3 x 6 = 18 poles (one per state of the model, 3 per output), got 12",
        ),
        case(
            "integrator step finer than the plant allows",
            doc("[plant]\nstep_secs = 0.0001\n"),
            "plant.step_secs",
            (5, 1),
            "0.0001 s gives 1000 integrator sub-steps per 0.1 s sample, which the plant refuses: invalid configuration `step_secs` = 0.0001: must lie in [0.001, 0.1] s (1 to 100 sub-steps per sample)",
        ),
        case(
            "test record made too long by its pre-onset span",
            doc("[records.test]\npre_onset_secs = 1e6\n"),
            "records.test.pre_onset_secs",
            (5, 1),
            "the record would have 10,000,700 samples (transient 100 + pre-onset 10,000,000 + horizon 600), more than the limit of 10,000,000",
        ),
        case(
            "test record made too long by its transient",
            doc("[records.test]\ntransient_secs = 1e6\n"),
            "records.test.transient_secs",
            (5, 1),
            "the record would have 10,001,200 samples (transient 10,000,000 + pre-onset 600 + horizon 600)",
        ),
        case(
            "horizon shorter than one sample",
            doc("[records.test]\nhorizon_secs = 0.01\n"),
            "records.test.horizon_secs",
            (5, 1),
            "must be between 0.1 (one sample) and 1000000 s, got 0.01",
        ),
        case(
            "too few calibration seeds under the paper rule",
            doc("[thresholds]\nrule = \"paper\"\n[records.calibration]\nseeds = 100\n"),
            "records.calibration.seeds",
            (7, 1),
            "(P_fa = 0.01, m = 6), which every run calibrates, needs at least 300 calibration seeds, got 100",
        ),
        case(
            "bisection tolerance of 1",
            doc("[mdf]\nbisection_rel_tol = 1.0\n"),
            "mdf.bisection_rel_tol",
            (5, 1),
            "must be greater than 0 and less than 1, got 1",
        ),
        case(
            "more ARX lags than the identification record supports",
            format!(
                "{HEAD}[identification]\narx_lags = 50\n[records.identification]\nloads_pct = [100.0]\ndwell_secs = 20.0\n"
            ),
            "identification.arx_lags",
            (5, 1),
            "the ARX initialiser fits 150 coefficients per output from the 150 samples of records.identification after its 50 lags, which is too few: use fewer than 50 lags",
        ),
        case(
            "parameter override breaking a relation",
            doc("[plant.params]\npr_surge = 12.0\n"),
            "plant.params.pr_surge",
            (5, 1),
            "must exceed base_pr",
        ),
        case(
            "parameter override breaking the relation of another parameter",
            doc("[plant.params]\nbase_pr = 15.0\n"),
            "plant.params.base_pr",
            (5, 1),
            "invalid parameter `pr_surge` = 14.4: must exceed base_pr",
        ),
        case(
            "zero drift in a sweep",
            doc(
                "[[faults]]\nname = \"f1\"\nkind = \"sensor_drift\"\nsignal = \"t_ot\"\nsizes_pct = [-1.0, 0.0]\n",
            ),
            "faults[0].sizes_pct[1]",
            (8, 20),
            "a `sensor_drift` fault needs a non-zero size (of either sign), got 0",
        ),
        case(
            "zero actuator bias in SI units",
            doc(
                "[[faults]]\nname = \"f1\"\nkind = \"actuator_bias\"\nsignal = \"alpha\"\nsize = 0.0\n",
            ),
            "faults[0].size",
            (8, 1),
            "a `actuator_bias` fault needs a non-zero size (of either sign), got 0",
        ),
    ]
}

/// Lists whose entries must differ (issue 11).
fn duplicates() -> Vec<Case> {
    vec![
        case(
            "duplicate test loads",
            doc("[records.test]\nloads_pct = [100.0, 75.0, 100.0]\n"),
            "records.test.loads_pct[2]",
            (5, 27),
            "load 100 % is listed twice",
        ),
        case(
            "duplicate noise scales",
            doc("[regimes]\nnoise_scales = [1.0, 0.5, 1.0]\n"),
            "regimes.noise_scales[2]",
            (5, 27),
            "noise scale 1 is listed twice",
        ),
        case(
            "duplicate Table 2 signals",
            doc("[mdf]\nsignals = [\"p_ot\", \"p_ot\"]\n"),
            "mdf.signals[1]",
            (5, 20),
            "`p_ot` is listed twice",
        ),
    ]
}

/// The work estimate against its limits (scenarios/README.md, `limits.rs` for the formulas), the
/// expected counts worked out by hand from the documented formulas.
fn work_limits() -> Vec<Case> {
    vec![
        // Closed loop with the default scan (K = 26, B = 6 halvings of ln(1e5)/25 down to
        // -ln(0.99)), 8 signals (2 actuators, each searched in both signs: 6 + 4 = 10 searches),
        // L = 3, S = 40, W = 100 + 600 + 30,000 = 30,700: Table 2 = 4*3*32*W (the actuator
        // searches' cap trajectories) + 3*10*3*32*40*W = 3,548,428,800; calibration and false alarms
        // 300*3*W = 27,630,000 each; records 2*10,200; signal means 10,200. The window is the
        // factor furthest above its default (1300 samples), its horizon the longest span.
        case(
            "closed-loop Table 2 beyond the plant-sample limit",
            doc(
                "[programme]\ncontrol = \"closed_loop\"\n[mdf]\n[records.test]\nseeds = 40\nhorizon_secs = 3000.0\n",
            ),
            "records.test.horizon_secs",
            (9, 1),
            "the run would simulate about 3,603,719,400 plant samples (the Table 2 search: 3,548,428,800), more than the limit of 2,000,000,000",
        ),
        // Open loop, C = 100,000, W = 100 + 600 + 100,000 = 100,700: calibration 2*3*C*3*W =
        // 181,260,000,000; false alarms 3*300*3*W = 271,890,000; trajectories 3*3*W = 906,300;
        // Table 1 3*10,200 = 30,600.
        case(
            "open-loop calibration beyond the residual-sample limit",
            doc("[records.calibration]\nseeds = 100000\n[records.test]\nhorizon_secs = 10000.0\n"),
            "records.calibration.seeds",
            (5, 1),
            "the run would compute about 181,532,826,900 residual samples (the calibration runs: 181,260,000,000), more than the limit of 20,000,000,000",
        ),
        // The regime study repeats the protocol at each scale other than 1: 4 protocols, each with
        // false alarms 3*100,000*3*W, W = 100 + 600 + 10,000 = 10,700.
        case(
            "false-alarm runs over several noise scales",
            doc(
                "[records.test]\nfalse_alarm_seeds = 100000\nhorizon_secs = 1000.0\n[regimes]\nnoise_scales = [0.5, 1.0, 2.0, 3.0]\n",
            ),
            "records.test.false_alarm_seeds",
            (5, 1),
            "(the false-alarm runs: 38,520,000,000 over 4 noise scales (regimes.noise_scales)), more than the limit of 20,000,000,000",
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
    let twelve = ["0.5"; 12].join(", ");
    let eighteen = ["0.5"; 18].join(", ");
    let accepted = [
        "[noise]\nscale = 1000.0\n".to_owned(),
        "[thresholds]\nfalse_alarm_probability = 0.49\n[records.calibration]\nseeds = 300\n".to_owned(),
        format!("[observers]\nclassical_poles = [-0.999, {twelve}]\n").replacen(", 0.5]", "]", 1),
        format!("[identification]\norder = 3\narx_lags = 4\n[observers]\nclassical_poles = [{eighteen}]\n"),
        "[mdf]\n[records.test]\nseeds = 20\n".to_owned(),
        "[mdf]\nbisection_rel_tol = 0.99\n".to_owned(),
        "[plant.params]\nv_b_m3 = 12.0\n".to_owned(),
        "[plant.params]\nbase_pr = 14.0\npr_surge = 15.0\n".to_owned(),
        "[plant]\nstep_secs = 0.025\n".to_owned(),
        "[plant]\nstep_secs = 0.001\n".to_owned(),
        "[records.test]\npre_onset_secs = 0.1\nhorizon_secs = 0.1\n".to_owned(),
        // A test window just under the record limit, with the fewest seeds the rules allow.
        "[thresholds]\nfalse_alarm_probability = 0.49\n[records.calibration]\nseeds = 7\n[records.test]\npre_onset_secs = 999000.0\nseeds = 1\nfalse_alarm_seeds = 1\n".to_owned(),
        "[records.validation]\nloads_pct = [100.0, 50.0, 100.0]\ndwell_secs = 300.0\n".to_owned(),
        "[thresholds]\nrule = \"paper\"\n[records.calibration]\nseeds = 300\n".to_owned(),
        "[regimes]\nnoise_scales = [0.5, 1.0, 2.0]\n".to_owned(),
        "[mdf]\n[detection]\n".to_owned(),
        "[mdf]\n[detection]\ndetectors = [\"cusum\"]\nshapes = [\"abrupt\"]\nroc_points = 20\nintermittent_duty = 1.0\nfar_hours = 0.5\n".to_owned(),
        "[mdf]\n[isolation]\nwindow_secs = 58.0\nmax_onset_lag_secs = 2.0\n".to_owned(),
        "[mdf]\n[isolation]\nschemes = [\"glr\"]\ncalibration_seeds = 10\n".to_owned(),
        format!("{FAULT}size_pct = 1.0\nonset_secs = 119.94\n"),
        format!("{FAULT}size_pct = 1.0\nonset_secs = 80.0\nend_secs = 80.06\n"),
    ];
    for body in &accepted {
        if let Err(err) = parse("ok.toml", &doc(body)) {
            panic!("{body:?} must be valid: {err}");
        }
    }
}

#[test]
fn biases_and_drifts_take_either_sign_and_gains_and_stuck_ats_take_zero() {
    let fault = |kind: &str, signal: &str, size: &str| {
        format!("[[faults]]\nname = \"f1\"\nkind = \"{kind}\"\nsignal = \"{signal}\"\n{size}\n")
    };
    let cases = [
        (
            fault("sensor_bias", "p_ot", "size_pct = -1.0"),
            FaultSizes::Pct(vec![-1.0]),
        ),
        (
            fault("sensor_drift", "t_ot", "size_pct = -0.02"),
            FaultSizes::Pct(vec![-0.02]),
        ),
        // The IGV -3 deg step of turbine-model.md, as an actuator bias in SI units.
        (
            fault("actuator_bias", "alpha", "size = -3.0"),
            FaultSizes::Absolute(-3.0),
        ),
        (
            fault("actuator_bias", "m_f", "sizes_pct = [-2.0, -1.0, 1.0]"),
            FaultSizes::Pct(vec![-2.0, -1.0, 1.0]),
        ),
        (
            fault("sensor_gain", "p_oc", "size_pct = 0.0"),
            FaultSizes::Pct(vec![0.0]),
        ),
        (
            fault("sensor_stuck", "p_oc", "size_pct = -5.0"),
            FaultSizes::Pct(vec![-5.0]),
        ),
        (
            fault("actuator_stuck", "alpha", "size = 0.0"),
            FaultSizes::Absolute(0.0),
        ),
    ];
    for (body, size) in cases {
        match parse("ok.toml", &doc(&body)) {
            Ok(scn) => assert_eq!(scn.faults[0].size, size, "{body}"),
            Err(err) => panic!("{body:?} must be valid: {err}"),
        }
    }
}

#[test]
fn long_user_text_gives_a_short_message() {
    let long = "k".repeat(500_000);
    let shortened = format!("\"{}…\"", "k".repeat(32));
    let texts = [
        (format!("{long} = 1\n"), shortened.clone()),
        (
            format!("[plant.params]\n{long} = 1.0\n"),
            format!("plant.params.{shortened}"),
        ),
        (
            format!("[noise.sigma]\n{long} = 1.0\n"),
            format!("noise.sigma.{shortened}"),
        ),
        (
            format!("[programme]\ncontrol = \"{long}\"\n"),
            "programme.control".to_owned(),
        ),
        (
            format!("{FAULT}size_pct = 1.0\n[outputs]\nfigure_fault = \"{long}\"\n"),
            "outputs.figure_fault".to_owned(),
        ),
        (
            format!(
                "[[faults]]\nname = \"{long}\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nsize_pct = 1.0\n"
            ),
            "faults[0].name".to_owned(),
        ),
        (
            format!(
                "[[faults]]\nname = \"f\"\nkind = \"{long}\"\nsignal = \"p_ot\"\nsize_pct = 1.0\n"
            ),
            "faults[0].kind".to_owned(),
        ),
        (
            format!("[records.test]\n{long} = 1\n{long} = 2\n"),
            format!("records.test.{shortened}"),
        ),
    ];
    for (body, key) in texts {
        let err = parse("long.toml", &doc(&body)).expect_err("rejected");
        let got = fields(&err).expect("an Invalid error");
        assert_eq!(got.key, key, "{}", &got.shown[..got.shown.len().min(300)]);
        assert!(
            got.shown.len() < 400,
            "{} characters: {}",
            got.shown.len(),
            &got.shown[..400]
        );
        assert!(!got.message.contains(&"k".repeat(33)), "{}", got.shown);
    }
}

#[test]
fn invalid_utf8_names_the_line_column_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("latin1.toml");
    std::fs::write(&path, latin1_doc()).unwrap();
    let err = runner::scenario::load(&path).unwrap_err();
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
        got.message
            .contains("more than the limit of 1,048,576 bytes"),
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

/// The cases also run through the binary: `check`, `run` and `simulate` refuse them alike.
const BINARY_KINDS: [&str; 13] = [
    // Rules that `run` and `simulate` applied only later, without a position (issue 11).
    "classical poles for another order",
    "integrator step finer than the plant allows",
    "too few calibration seeds under the paper rule",
    "[faults] written for [[faults]]",
    "closed-loop Table 2 beyond the plant-sample limit",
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

/// The ```toml blocks of scenarios/README.md, in order.
fn readme_blocks() -> Vec<String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/README.md");
    let text = std::fs::read_to_string(path).expect("scenarios/README.md");
    text.split("```toml\n")
        .skip(1)
        .map(|block| block.split("```").next().unwrap_or_default().to_owned())
        .collect()
}

/// The keys the loader accepts in the table at `header` (`""` for the top level), read from its
/// own message for an unknown key.
fn schema_keys(header: &str) -> Vec<String> {
    let text = match header {
        "" => doc("zz_unknown = 1\n"),
        "[[faults]]" => doc(&format!("{FAULT}size_pct = 1.0\nzz_unknown = 1\n")),
        // RECORDS ends in [records.identification].
        "[records.identification]" => format!("{HEAD}{RECORDS}zz_unknown = 1\n"),
        _ => doc(&format!("{header}\nzz_unknown = 1\n")),
    };
    let err = parse("probe.toml", &text).expect_err("an unknown key");
    let got = fields(&err).expect("an Invalid error");
    // Serde lists them as "expected `a`", "expected `a` or `b`" or "expected one of `a`, `b`, ...".
    let list = got
        .message
        .split_once("expected ")
        .map_or_else(|| panic!("{}", got.shown), |(_, list)| list.to_owned());
    list.trim_start_matches("one of ")
        .split(", ")
        .flat_map(|part| part.split(" or "))
        .map(|name| name.trim_matches('`').to_owned())
        .collect()
}

#[test]
fn the_readme_documents_every_key_with_an_example_and_its_examples_pass_check() {
    let blocks = readme_blocks();
    // Every key of every table has an example line (`key = ...`, possibly commented out as an
    // alternative) under its header.
    let mut documented: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for block in &blocks {
        let mut header = String::new();
        for line in block.lines() {
            let line = line.trim_start();
            if line.starts_with('[') {
                header = line
                    .split_whitespace()
                    .next()
                    .unwrap_or_default()
                    .to_owned();
                continue;
            }
            let assignment = line.trim_start_matches(['#', ' ']);
            if let Some((key, _)) = assignment.split_once(" = ") {
                documented
                    .entry(header.clone())
                    .or_default()
                    .push(key.trim().to_owned());
            }
        }
    }
    let tables = [
        "",
        "[plant]",
        "[plant.disturbances]",
        "[noise]",
        "[programme]",
        "[records.identification]",
        "[records.validation]",
        "[records.calibration]",
        "[records.test]",
        "[clustering]",
        "[identification]",
        "[observers]",
        "[thresholds]",
        "[mdf]",
        "[regimes]",
        "[isolation]",
        "[isolation.glr]",
        "[isolation.signature]",
        "[[faults]]",
        "[outputs]",
    ];
    let name_of = |header: &str| header.trim_matches(['[', ']']).to_owned();
    let headers: Vec<String> = documented.keys().map(|h| name_of(h)).collect();
    let mut missing = Vec::new();
    for table in tables {
        let keys = documented.get(table).cloned().unwrap_or_default();
        for key in schema_keys(table) {
            // A sub-table is documented by its own header (`[records.test]`, `[[faults]]`).
            let path = if table.is_empty() {
                key.clone()
            } else {
                format!("{}.{key}", name_of(table))
            };
            let has_header = headers
                .iter()
                .any(|h| h == &path || h.starts_with(&format!("{path}.")));
            if !keys.contains(&key) && !has_header {
                missing.push(path);
            }
        }
    }
    assert!(
        missing.is_empty(),
        "keys without an example in scenarios/README.md: {missing:?}"
    );
    // The examples, taken together, are a scenario that passes check.
    let mut text = blocks.concat();
    if !runner::recording::ENABLED {
        text = text.replace("rrd = true", "rrd = false");
    }
    if let Err(err) = parse("README.md", &text) {
        panic!("the README's examples must form a valid scenario: {err}");
    }
}
