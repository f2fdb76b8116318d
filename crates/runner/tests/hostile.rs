//! Hostile scenario files (issues 5 and 9): every committed scenario, mutated by a proptest
//! generator (deleted, swapped and duplicated lines, retyped values, random bytes, huge and
//! negative numbers, NaN and inf, empty tables, deep nesting, duplicate keys, files of several MB),
//! through the library loader and a few hundred times through `gtfdd check`. The loader never
//! panics, never takes long, and every rejection names the file, a line and column, and a key.
//! And "limits before work": scenarios that ask for absurd work are refused at once with the limit
//! in the message.
//!
//! The cases are deterministic (a fixed seed of proptest's ChaCha generator) and a failing case is
//! shrunk to a minimal one (fewer, smaller mutations at earlier positions), printed as the
//! [`Case`] to replay and the start of its bytes.

#[path = "common/scenario_files.rs"]
mod common;

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::sample::{Index, select};
use proptest::test_runner::{Config, RngAlgorithm, TestError, TestRng, TestRunner};

use common::{Invalid, fields, gtfdd, parse, scenario_files_for_this_build, split_position};

/// Library cases (spread over the committed files).
const LIBRARY_CASES: u32 = 5_000;
/// Cases through the binary.
const BINARY_CASES: u32 = 200;
/// Seed of the case generator (the binary cases use the next one).
const SEED: u64 = 0x6774_6664_6400_0005;
/// Slowest acceptable single load (the loader does no work beyond parsing and validating).
const CASE_LIMIT: Duration = Duration::from_secs(1);
/// A case still running after this long is a hang.
const WATCHDOG: Duration = Duration::from_secs(30);

/// Every key of the schema (scenarios/README.md), to rename keys into and insert.
const KEYS: &[&str] = &[
    "schema_version",
    "name",
    "description",
    "seed",
    "mode",
    "step_secs",
    "params",
    "v_b_m3",
    "disturbances",
    "t_amb_drift_k",
    "p_amb_drift_pa",
    "drift_period_secs",
    "grid_frequency_pct",
    "fouling_flow_pct",
    "fouling_efficiency_pct",
    "scale",
    "sigma",
    "sigma_pct",
    "control",
    "excitation",
    "alpha_amplitude_deg",
    "alpha_clock_secs",
    "m_f_amplitude_pct",
    "m_f_clock_secs",
    "identification",
    "validation",
    "calibration",
    "test",
    "loads_pct",
    "dwell_secs",
    "ramp_secs",
    "seeds",
    "excitation_realisations",
    "transient_secs",
    "pre_onset_secs",
    "horizon_secs",
    "false_alarm_seeds",
    "method",
    "regions",
    "fuzzifier",
    "restarts",
    "max_iterations",
    "tolerance",
    "weights",
    "order",
    "arx_lags",
    "stage_c",
    "classical_poles",
    "e_star_norm",
    "direct",
    "direct_tolerance",
    "rule",
    "kappa",
    "false_alarm_probability",
    "consecutive_samples",
    "sigma_k",
    "signals",
    "min_pct",
    "max_pct",
    "scan_points",
    "bisection_rel_tol",
    "detection_fraction",
    "noise_scales",
    "kind",
    "signal",
    "load_pct",
    "onset_secs",
    "end_secs",
    "size_pct",
    "size",
    "sizes_pct",
    "log",
    "rrd",
    "decimation",
    "figures",
    "figure_fault",
    "p_oc",
    "t_ot",
    "",
    "records.test.seeds",
    "\"quoted key\"",
    "'lit'",
];

/// Every table header of the schema, and a few that are not.
const HEADERS: &[&str] = &[
    "[plant]",
    "[plant.params]",
    "[plant.disturbances]",
    "[noise]",
    "[noise.sigma]",
    "[noise.sigma_pct]",
    "[programme]",
    "[records]",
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
    "[[faults]]",
    "[outputs]",
    "[[records.test]]",
    "[[noise]]",
    "[faults]",
    "[nope]",
    "[]",
    "[[]]",
    "[records.]",
    "[ \"records\" . 'test' ]",
];

/// Values of every type and of hostile sizes and signs.
const VALUES: &[&str] = &[
    "0",
    "1",
    "-1",
    "2",
    "3",
    "20",
    "300",
    "-0.0",
    "0.5",
    "1e-320",
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "9223372036854775807",
    "-9223372036854775808",
    "99999999999999999999",
    "1e12",
    "1e9",
    "1_000_000_000",
    "0x7fff_ffff_ffff_ffff",
    "0o777",
    "0b101",
    "nan",
    "+nan",
    "-nan",
    "inf",
    "+inf",
    "-inf",
    "1e400",
    "true",
    "false",
    "\"\"",
    "\"text\"",
    "\"1.0\"",
    "\"grid\"",
    "\"gk\"",
    "\"alpha\"",
    "\"p_ot\"",
    "\"sensor_bias\"",
    "\"actuator_stuck\"",
    "\"monte_carlo\"",
    "\"alpha_actuator\"",
    "\"caf\\u00e9\"",
    "\"a\\nb\"",
    "\"\\u0000\"",
    "'literal'",
    "\"\"\"multi\nline\"\"\"",
    "1979-05-27T07:32:00Z",
    "07:32:00",
    "[]",
    "[1, 2]",
    "[100.0, 75.0]",
    "[\"alpha\", \"beta\"]",
    "[[1], [\"a\"]]",
    "[0.5, 1.5, -1.0]",
    "{}",
    "{ a = 1 }",
    "{ seeds = 3, seeds = 4 }",
    "{ loads_pct = [50.0], dwell_secs = 10.0 }",
];

/// Bytes that matter to TOML, favoured by the random-byte mutation (then ASCII, then any byte).
const SIGNIFICANT: &[u8] = b"[]{}=\".,'#\n\r\t\\ 0123456789-+_eE";

/// Multi-byte and invisible characters.
const UNICODE: &[&str] = &[
    "é", "😀", "\u{2028}", "\u{feff}", "\u{0}", "\u{7f}", "\u{200b}", "ﬁ",
];

/// One small mutation; positions are [`Index`]es into whatever the text is when it applies.
#[derive(Debug, Clone)]
enum Small {
    DeleteLine(Index),
    SwapLines(Index, Index),
    DuplicateLine(Index, Index),
    /// Retype or resize the value of an assignment: huge, negative, NaN, inf, another type.
    ReplaceValue(Index, &'static str),
    InsertKey(Index, &'static str, &'static str),
    RenameKey(Index, &'static str),
    /// An empty table: a bare header inserted...
    InsertHeader(Index, &'static str),
    /// ... or a table whose body is deleted.
    EmptyTable(Index),
    /// Random bytes, favouring TOML's significant ones.
    RandomBytes(Index, Vec<u8>),
    Unicode(Index, &'static str),
    /// Every `\n` as `\r\n` (true) or `\r`.
    LineEndings(bool),
    Truncate(Index),
    /// A whole table (header and body) copied elsewhere: duplicate keys and tables.
    DuplicateTable(Index, Index),
}

/// How a file is blown up to several MB.
#[derive(Debug, Clone, Copy)]
enum Padding {
    Comments,
    /// The file repeated: every key duplicated.
    Repeated,
    GiantString,
}

/// One large mutation.
#[derive(Debug, Clone)]
enum Big {
    /// Nested arrays (true) or inline tables.
    DeepNesting(usize, bool, &'static str, Index),
    /// A long array for an array key, replacing it or inserted.
    LongArray(usize, &'static str, &'static str, Index),
    /// Several MB (the number of MiB).
    SeveralMb(usize, Padding),
    /// Just under the size limit: a long description the parser must read through.
    LongString(usize, Index),
}

/// A hostile case: a committed file and the mutations applied to it in order.
#[derive(Debug, Clone)]
struct Case {
    file: Index,
    small: Vec<Small>,
    big: Option<Big>,
}

impl Small {
    fn name(&self) -> &'static str {
        match self {
            Small::DeleteLine(_) => "delete a line",
            Small::SwapLines(..) => "swap two lines",
            Small::DuplicateLine(..) => "duplicate a line",
            Small::ReplaceValue(..) => "replace a value",
            Small::InsertKey(..) => "insert a key",
            Small::RenameKey(..) => "rename a key",
            Small::InsertHeader(..) | Small::EmptyTable(_) => "empty a table",
            Small::RandomBytes(..) => "random bytes",
            Small::Unicode(..) => "unicode",
            Small::LineEndings(_) => "line endings",
            Small::Truncate(_) => "truncate",
            Small::DuplicateTable(..) => "duplicate a table",
        }
    }
}

impl Big {
    fn name(&self) -> &'static str {
        match self {
            Big::DeepNesting(..) => "deep nesting",
            Big::LongArray(..) => "long array",
            Big::SeveralMb(..) => "several MB",
            Big::LongString(..) => "long string",
        }
    }
}

impl Case {
    /// The names of the mutations, in order.
    fn names(&self) -> Vec<&'static str> {
        self.small
            .iter()
            .map(Small::name)
            .chain(self.big.iter().map(Big::name))
            .collect()
    }

    /// The mutated bytes.
    fn bytes(&self, files: &[(PathBuf, String)]) -> Vec<u8> {
        let base = &files[self.file.index(files.len())].1;
        let mut text = base.as_bytes().to_vec();
        for small in &self.small {
            apply_small(small, &mut text);
        }
        if let Some(big) = &self.big {
            apply_big(big, &mut text);
        }
        text
    }
}

/// A byte, mostly one that matters to TOML, else ASCII, else any.
fn hostile_byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        7 => select(SIGNIFICANT),
        2 => 0..0x80u8,
        1 => any::<u8>(),
    ]
}

fn small() -> impl Strategy<Value = Small> {
    let at = any::<Index>;
    prop_oneof![
        2 => at().prop_map(Small::DeleteLine),
        1 => (at(), at()).prop_map(|(a, b)| Small::SwapLines(a, b)),
        1 => (at(), at()).prop_map(|(a, b)| Small::DuplicateLine(a, b)),
        3 => (at(), select(VALUES)).prop_map(|(a, v)| Small::ReplaceValue(a, v)),
        1 => (at(), select(KEYS), select(VALUES)).prop_map(|(a, k, v)| Small::InsertKey(a, k, v)),
        1 => (at(), select(KEYS)).prop_map(|(a, k)| Small::RenameKey(a, k)),
        1 => prop_oneof![
            (at(), select(HEADERS)).prop_map(|(a, h)| Small::InsertHeader(a, h)),
            at().prop_map(Small::EmptyTable),
        ],
        2 => (at(), prop::collection::vec(hostile_byte(), 1..=16))
            .prop_map(|(a, b)| Small::RandomBytes(a, b)),
        1 => (at(), select(UNICODE)).prop_map(|(a, u)| Small::Unicode(a, u)),
        1 => any::<bool>().prop_map(Small::LineEndings),
        1 => at().prop_map(Small::Truncate),
        1 => (at(), at()).prop_map(|(a, b)| Small::DuplicateTable(a, b)),
    ]
}

fn big() -> impl Strategy<Value = Big> {
    let at = any::<Index>;
    let array_keys: &'static [&'static str] = &[
        "loads_pct",
        "sizes_pct",
        "classical_poles",
        "noise_scales",
        "signals",
    ];
    prop_oneof![
        (
            select(&[10usize, 100, 1_000, 10_000, 50_000][..]),
            any::<bool>(),
            select(KEYS),
            at()
        )
            .prop_map(|(d, arrays, k, a)| Big::DeepNesting(d, arrays, k, a)),
        (
            prop_oneof![19 => 100..10_000usize, 1 => 10_000..100_000usize],
            select(&["100.0", "1.0", "0.5", "\"alpha\""][..]),
            select(array_keys),
            at()
        )
            .prop_map(|(n, item, k, a)| Big::LongArray(n, item, k, a)),
        (
            2..=5usize,
            prop_oneof![
                Just(Padding::Comments),
                Just(Padding::Repeated),
                Just(Padding::GiantString)
            ]
        )
            .prop_map(|(mib, padding)| Big::SeveralMb(mib, padding)),
        (100_000..MAX_FILE_BYTES - 60_000, at()).prop_map(|(n, a)| Big::LongString(n, a)),
    ]
}

/// A committed file with one to three small mutations, or in one case of six zero to three small
/// mutations and a large one after them.
fn case() -> impl Strategy<Value = Case> {
    prop_oneof![
        5 => (any::<Index>(), prop::collection::vec(small(), 1..=3))
            .prop_map(|(file, small)| Case { file, small, big: None }),
        1 => (any::<Index>(), prop::collection::vec(small(), 0..=3), big())
            .prop_map(|(file, small, big)| Case { file, small, big: Some(big) }),
    ]
}

/// The largest file the loader reads.
const MAX_FILE_BYTES: usize = runner::scenario::limits::MAX_FILE_BYTES;

/// The lines of `text`.
fn lines_of(text: &[u8]) -> Vec<Vec<u8>> {
    text.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect()
}

/// The lines of the `[table]` at `pick` among the tables: its header and body.
fn table_at(pick: &Index, lines: &[Vec<u8>]) -> Option<std::ops::Range<usize>> {
    let headers: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].starts_with(b"["))
        .collect();
    if headers.is_empty() {
        return None;
    }
    let at = headers[pick.index(headers.len())];
    let end = (at + 1..lines.len())
        .find(|&i| lines[i].starts_with(b"["))
        .unwrap_or(lines.len());
    Some(at..end)
}

/// The line with an `=` at `pick` among them: its index and the position of the `=`.
fn assignment_at(pick: &Index, lines: &[Vec<u8>]) -> Option<(usize, usize)> {
    let candidates: Vec<(usize, usize)> = lines
        .iter()
        .enumerate()
        .filter_map(|(i, line)| line.iter().position(|&b| b == b'=').map(|eq| (i, eq)))
        .collect();
    (!candidates.is_empty()).then(|| candidates[pick.index(candidates.len())])
}

/// Applies a mutation that works on bytes; `false` for one that works on lines.
fn apply_to_bytes(small: &Small, text: &mut Vec<u8>) -> bool {
    match small {
        Small::RandomBytes(at, bytes) => {
            let at = at.index(text.len() + 1);
            text.splice(at..at, bytes.iter().copied());
        }
        Small::Unicode(at, chars) => {
            let at = at.index(text.len() + 1);
            text.splice(at..at, chars.bytes());
        }
        Small::LineEndings(crlf) => {
            let ending: &[u8] = if *crlf { b"\r\n" } else { b"\r" };
            let mut out = Vec::with_capacity(text.len() * 2);
            for &b in text.iter() {
                if b == b'\n' {
                    out.extend_from_slice(ending);
                } else {
                    out.push(b);
                }
            }
            *text = out;
        }
        Small::Truncate(at) => text.truncate(at.index(text.len() + 1)),
        _ => return false,
    }
    true
}

fn apply_small(small: &Small, text: &mut Vec<u8>) {
    if apply_to_bytes(small, text) {
        return;
    }
    let mut lines = lines_of(text);
    let n = lines.len();
    match small {
        Small::DeleteLine(at) if n > 0 => {
            lines.remove(at.index(n));
        }
        Small::SwapLines(a, b) if n > 0 => lines.swap(a.index(n), b.index(n)),
        Small::DuplicateLine(from, to) if n > 0 => {
            let line = lines[from.index(n)].clone();
            lines.insert(to.index(n + 1), line);
        }
        Small::ReplaceValue(pick, value) => {
            if let Some((at, eq)) = assignment_at(pick, &lines) {
                lines[at].truncate(eq + 1);
                lines[at].push(b' ');
                lines[at].extend_from_slice(value.as_bytes());
            }
        }
        Small::InsertKey(at, key, value) => {
            lines.insert(at.index(n + 1), format!("{key} = {value}").into_bytes());
        }
        Small::RenameKey(pick, key) => {
            if let Some((at, eq)) = assignment_at(pick, &lines) {
                let mut line = key.as_bytes().to_vec();
                line.push(b' ');
                line.extend_from_slice(&lines[at][eq..]);
                lines[at] = line;
            }
        }
        Small::InsertHeader(at, header) => {
            lines.insert(at.index(n + 1), header.as_bytes().to_vec())
        }
        Small::EmptyTable(pick) => {
            if let Some(table) = table_at(pick, &lines) {
                lines.drain(table.start + 1..table.end);
            }
        }
        Small::DuplicateTable(pick, to) => {
            if let Some(table) = table_at(pick, &lines) {
                let block: Vec<Vec<u8>> = lines[table].to_vec();
                let to = to.index(n + 1);
                lines.splice(to..to, block);
            }
        }
        _ => {}
    }
    *text = lines.join(&b'\n');
}

fn apply_big(big: &Big, text: &mut Vec<u8>) {
    let mut lines = lines_of(text);
    let n = lines.len();
    match big {
        Big::DeepNesting(depth, arrays, key, at) => {
            let nested = if *arrays {
                format!("{}1{}", "[".repeat(*depth), "]".repeat(*depth))
            } else {
                format!("{}1{}", "{ a = ".repeat(*depth), " }".repeat(*depth))
            };
            lines.insert(at.index(n + 1), format!("{key} = {nested}").into_bytes());
        }
        Big::LongArray(count, item, key, at) => {
            // Under the file limit: the length limits, not the parser, refuse it.
            let array = format!("{key} = [{}]", vec![*item; *count].join(", ")).into_bytes();
            let candidates: Vec<usize> = (0..n)
                .filter(|&i| lines[i].starts_with(key.as_bytes()))
                .collect();
            if candidates.is_empty() {
                lines.insert(at.index(n + 1), array);
            } else {
                lines[candidates[at.index(candidates.len())]] = array;
            }
        }
        Big::SeveralMb(mib, padding) => {
            let target = mib << 20;
            match padding {
                Padding::Comments => {
                    while text.len() < target {
                        text.extend_from_slice(b"# padding padding padding padding padding\n");
                    }
                }
                Padding::Repeated => {
                    let copy = text.clone();
                    while text.len() < target && !copy.is_empty() {
                        text.extend_from_slice(&copy);
                    }
                }
                Padding::GiantString => {
                    text.extend_from_slice(b"description = \"");
                    text.resize(target, b'x');
                    text.extend_from_slice(b"\"\n");
                }
            }
            return;
        }
        Big::LongString(len, at) => {
            let mut line = b"description = \"".to_vec();
            line.resize(line.len() + len, b'y');
            line.push(b'"');
            lines.insert(at.index(n + 1), line);
        }
    }
    *text = lines.join(&b'\n');
}

/// A test runner of `cases` cases from `seed`, deterministic, without failure files.
fn runner(cases: u32, seed: u64) -> TestRunner {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config {
        cases,
        failure_persistence: None,
        max_shrink_iters: 500,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &bytes))
}

/// The message of a failed run: the minimal case and the start of its bytes.
fn failure_report(err: TestError<Case>, files: &[(PathBuf, String)]) -> String {
    match err {
        TestError::Fail(why, case) => format!(
            "{why}\n  minimal case: {case:?}\n  input: {}",
            excerpt(&case.bytes(files))
        ),
        TestError::Abort(why) => format!("aborted: {why}"),
    }
}

/// What the loader did with one case.
enum Verdict {
    Accepted,
    Rejected(Invalid),
}

/// Loads `bytes` as `path` through the library (via a file when it is not UTF-8) and checks that
/// it did not panic, was quick, and, when it refused, named the file, line, column and key.
fn load_checked(bytes: &[u8], path: &Path, shown: &str) -> Result<(Verdict, Duration), String> {
    let load = || {
        let start = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| match std::str::from_utf8(bytes) {
            Ok(text) => parse(shown, text),
            Err(_) => {
                std::fs::write(path, bytes).expect("writing the case");
                runner::scenario::load(path)
            }
        }));
        (outcome, start.elapsed())
    };
    let (outcome, mut elapsed) = load();
    let result = outcome.map_err(|_| "the loader panicked".to_owned())?;
    // A slow case is timed twice more and its fastest run counts: a real hang or a slow path
    // repeats, a descheduling of this thread on the shared machine does not.
    for _ in 0..2 {
        if elapsed > CASE_LIMIT {
            elapsed = elapsed.min(load().1);
        }
    }
    if elapsed > CASE_LIMIT {
        return Err(format!("the loader took {elapsed:?}"));
    }
    let err = match result {
        Ok(_) => return Ok((Verdict::Accepted, elapsed)),
        Err(err) => err,
    };
    let got = fields(&err).ok_or_else(|| format!("not an Invalid error: {err}"))?;
    let n_lines = bytes.iter().filter(|&&b| b == b'\n' || b == b'\r').count() + 1;
    let (line, column, rest) = split_position(&got.shown, shown).ok_or_else(|| {
        format!(
            "the error does not start with `{shown}:line:col: `: {}",
            got.shown
        )
    })?;
    let well_formed = got.path == shown
        && (line, column) == (got.line, got.column)
        && line >= 1
        && line <= n_lines
        && column >= 1
        && !got.key.trim().is_empty()
        && rest.starts_with(&format!("{}: ", got.key))
        && !got.message.trim().is_empty();
    if well_formed {
        Ok((Verdict::Rejected(got), elapsed))
    } else {
        Err(format!(
            "badly formed rejection (file has {n_lines} lines): {}",
            got.shown
        ))
    }
}

/// The start of a case, for failure messages.
fn excerpt(bytes: &[u8]) -> String {
    let shown: String = String::from_utf8_lossy(&bytes[..bytes.len().min(600)]).into_owned();
    format!("{shown:?} ({} bytes)", bytes.len())
}

/// The outcomes of the library cases that passed.
#[derive(Default)]
struct Tally {
    cases: u64,
    accepted: u64,
    /// Cases and load time by mutation.
    by_mutation: BTreeMap<&'static str, (u64, Duration)>,
    generating: Duration,
    /// Rejections whose key is the top level.
    top_level: u64,
    /// Rejections by the first words of their message.
    by_message: BTreeMap<String, u64>,
    /// Slowest load and the mutations of its case.
    slowest: (Duration, Vec<&'static str>),
    largest: usize,
}

impl Tally {
    fn record(&mut self, bytes: &[u8], applied: &[&'static str], done: (Verdict, Duration)) {
        let (verdict, elapsed) = done;
        self.cases += 1;
        self.largest = self.largest.max(bytes.len());
        for name in applied {
            let entry = self.by_mutation.entry(name).or_default();
            entry.0 += 1;
            entry.1 += elapsed;
        }
        if elapsed > self.slowest.0 {
            self.slowest = (elapsed, applied.to_vec());
        }
        match verdict {
            Verdict::Accepted => self.accepted += 1,
            Verdict::Rejected(got) => {
                if got.key == "(top level)" {
                    self.top_level += 1;
                }
                let kind: Vec<&str> = got.message.split_whitespace().take(3).collect();
                *self.by_message.entry(kind.join(" ")).or_default() += 1;
            }
        }
    }

    /// What ran, for the test output.
    fn summary(&self, total: Duration) -> String {
        let mut summary = format!(
            "{} library cases in {total:?} ({:?} generating them): {} accepted, {} rejected ({} of them at the top level); slowest load {:?} ({:?}); largest {} bytes\nmutations (cases, load time): {:?}\nmost frequent rejections:",
            self.cases,
            self.generating,
            self.accepted,
            self.cases - self.accepted,
            self.top_level,
            self.slowest.0,
            self.slowest.1,
            self.largest,
            self.by_mutation
        );
        let mut kinds: Vec<(&String, &u64)> = self.by_message.iter().collect();
        kinds.sort_by(|a, b| b.1.cmp(a.1));
        for (kind, count) in kinds.iter().take(15) {
            let _ = write!(summary, "\n  {count:>6}  {kind} ...");
        }
        summary
    }
}

#[test]
fn hostile_files_through_the_library_never_panic_hang_or_reject_without_a_position() {
    // The cases run on a worker; this thread is the watchdog, so that a hang fails the test with
    // the case that hangs instead of stalling it.
    let (progress, watch) = std::sync::mpsc::channel::<()>();
    let start = Instant::now();
    let worker = std::thread::spawn(move || {
        let files = scenario_files_for_this_build();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("hostile.toml");
        let shown = path.display().to_string();
        let tally = RefCell::new(Tally::default());
        let outcome = runner(LIBRARY_CASES, SEED).run(&case(), |case| {
            let generated = Instant::now();
            let bytes = case.bytes(&files);
            tally.borrow_mut().generating += generated.elapsed();
            let outcome = load_checked(&bytes, &path, &shown);
            let _ = progress.send(());
            match outcome {
                Ok(done) => {
                    tally.borrow_mut().record(&bytes, &case.names(), done);
                    Ok(())
                }
                Err(why) => Err(TestCaseError::fail(why)),
            }
        });
        (
            outcome.map_err(|err| failure_report(err, &files)),
            tally.into_inner(),
        )
    });
    loop {
        match watch.recv_timeout(WATCHDOG) {
            Ok(()) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                panic!("a case did not finish within {WATCHDOG:?}: the loader hangs")
            }
        }
    }
    let (outcome, tally) = worker.join().expect("the case loop does not panic");
    if let Err(report) = outcome {
        panic!("a hostile case failed (shrunk):\n{report}");
    }
    let summary = tally.summary(start.elapsed());
    println!("{summary}");
    // The mutations reach both outcomes and every operator ran.
    let n_cases = u64::from(LIBRARY_CASES);
    assert_eq!(tally.cases, n_cases, "{summary}");
    assert!(
        tally.accepted > 0 && tally.accepted < n_cases / 2,
        "{summary}"
    );
    assert_eq!(tally.by_mutation.len(), 16, "{summary}");
    assert!(
        tally.largest > 2 << 20,
        "several-MB files were generated: {summary}"
    );
}

#[test]
fn hostile_files_through_gtfdd_check_exit_cleanly_with_one_line() {
    let files = scenario_files_for_this_build();
    let dir = tempfile::tempdir().unwrap();
    let slowest = RefCell::new(Duration::ZERO);
    let accepted = RefCell::new(0u32);
    let start = Instant::now();
    let outcome = runner(BINARY_CASES, SEED + 1).run(&case(), |case| {
        let bytes = case.bytes(&files);
        let name = "case.toml";
        let path = dir.path().join(name);
        std::fs::write(&path, &bytes).unwrap();
        let library = runner::scenario::load(&path);
        let run = gtfdd(&["check", name], dir.path(), Duration::from_secs(20));
        std::fs::remove_file(&path).unwrap();
        let mut slowest = slowest.borrow_mut();
        *slowest = (*slowest).max(run.elapsed);
        let lines: Vec<&str> = run.stderr.lines().collect();
        let ok = match run.code {
            _ if run.timed_out => false,
            _ if run.stderr.contains("panicked") || run.stderr.contains("internal error") => false,
            Some(0) => {
                *accepted.borrow_mut() += 1;
                library.is_ok() && run.stdout.contains("is valid") && run.stderr.is_empty()
            }
            Some(1) => {
                lines.len() == 1
                    && run.stdout.is_empty()
                    && lines[0].strip_prefix("gtfdd: ").is_some_and(|shown| {
                        split_position(shown, name).is_some_and(|(line, column, rest)| {
                            line >= 1
                                && column >= 1
                                && !rest.starts_with(": ")
                                && rest.contains(": ")
                        })
                    })
                    && library.is_err()
            }
            _ => false,
        };
        prop_assert!(ok, "{:?}: {run:?}", case.names());
        Ok(())
    });
    if let Err(err) = outcome {
        panic!(
            "a hostile case failed through the binary (shrunk):\n{}",
            failure_report(err, &files)
        );
    }
    println!(
        "{BINARY_CASES} binary cases in {:?}: {} accepted; slowest {:?}",
        start.elapsed(),
        accepted.borrow(),
        slowest.borrow()
    );
    assert!(
        common::listing(dir.path()).is_empty(),
        "gtfdd check wrote nothing"
    );
}

/// The base document of the limit cases (lines 1-6); the body follows.
fn limit_doc(body: &str) -> String {
    format!(
        "schema_version = 1\nname = \"absurd\"\nseed = 1\n[records.identification]\nloads_pct = [100.0, 75.0, 50.0]\ndwell_secs = 300.0\n{body}"
    )
}

#[test]
fn absurd_work_is_refused_at_once_with_the_limit_in_the_message() {
    let sweep: Vec<String> = (0..10_000).map(|i| format!("{}.0", 1 + i % 50)).collect();
    let loads = vec!["100.0"; 10_000].join(", ");
    let scales = vec!["1.0"; 10_000].join(", ");
    let mut many_faults = String::new();
    for i in 0..1_001 {
        let _ = write!(
            many_faults,
            "[[faults]]\nname = \"f{i}\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nsize_pct = 1.0\n"
        );
    }
    let big_sweep: Vec<String> = (0..1_000).map(|i| format!("{}.0", 1 + i)).collect();
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "an identification record of 1e12 samples",
            "schema_version = 1\nname = \"absurd\"\nseed = 1\n[records.identification]\nloads_pct = [100.0]\ndwell_secs = 1e11\n".to_owned(),
            "records.identification.dwell_secs",
            "the record would have 1,000,000,000,000 samples (dwells 1 x 100000000000 s, ramps 0 x 60 s), more than the limit of 10,000,000",
        ),
        (
            "a test record of 2e7 samples",
            limit_doc("[records.test]\npre_onset_secs = 1e6\nhorizon_secs = 1e6\n"),
            "records.test.horizon_secs",
            "the record would have 20,000,100 samples (transient 100 + pre-onset 10,000,000 + horizon 10,000,000), more than the limit of 10,000,000",
        ),
        (
            "1e9 test seeds",
            limit_doc("[records.test]\nseeds = 1000000000\n"),
            "records.test.seeds",
            "1000000000 seeds exceeds the limit of 100000",
        ),
        (
            "1e9 false-alarm seeds",
            limit_doc("[records.test]\nfalse_alarm_seeds = 1000000000\n"),
            "records.test.false_alarm_seeds",
            "exceeds the limit of 100000",
        ),
        (
            "1e9 calibration seeds",
            limit_doc("[records.calibration]\nseeds = 1000000000\n"),
            "records.calibration.seeds",
            "exceeds the limit of 100000",
        ),
        (
            "1e9 excitation realisations",
            limit_doc("[records.calibration]\nexcitation_realisations = 1000000000\n"),
            "records.calibration.excitation_realisations",
            "exceeds the limit of 1000",
        ),
        (
            "1e9 scan points",
            limit_doc("[mdf]\nscan_points = 1000000000\n"),
            "mdf.scan_points",
            "1000000000 scan points exceeds the limit of 1000",
        ),
        (
            "a sweep of 1e4 sizes",
            limit_doc(&format!(
                "[[faults]]\nname = \"f\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nsizes_pct = [{}]\n",
                sweep.join(", ")
            )),
            "faults[0].sizes_pct",
            "10000 sizes exceed the limit of 1000",
        ),
        (
            "1001 explicit faults",
            limit_doc(&many_faults),
            "faults",
            "1001 [[faults]] entries exceed the limit of 1000",
        ),
        (
            "1e4 test loads",
            limit_doc(&format!("[records.test]\nloads_pct = [{loads}]\n")),
            "records.test.loads_pct",
            "10000 loads exceed the limit of 100",
        ),
        (
            "1e4 regime scales",
            limit_doc(&format!("[regimes]\nnoise_scales = [{scales}]\n")),
            "regimes.noise_scales",
            "10000 scales exceed the limit of 20",
        ),
        (
            "1e9 clustering restarts",
            limit_doc("[clustering]\nrestarts = 1000000000\n"),
            "clustering.restarts",
            "exceeds the limit of 100000",
        ),
        (
            "1e9 identification iterations",
            limit_doc("[identification]\nmax_iterations = 1000000000\n"),
            "identification.max_iterations",
            "exceeds the limit of 100000",
        ),
        (
            "order 1e9",
            limit_doc("[identification]\norder = 1000000000\n"),
            "identification.order",
            "exceeds the limit of 10",
        ),
        (
            "1e9 regions",
            limit_doc("[clustering]\nregions = 1000000000\n"),
            "clustering.regions",
            "exceeds the limit of 20",
        ),
        (
            "a huge total of seeds times samples",
            limit_doc(
                "[records.calibration]\nseeds = 100000\nexcitation_realisations = 1\n[records.test]\nseeds = 100000\nfalse_alarm_seeds = 100000\nhorizon_secs = 100000.0\n",
            ),
            // Calibration 2*3*C*3*W with C = 100,000 and W = 100 + 600 + 1,000,000: the window
            // is the factor furthest above its default (one trajectory per load, so that the
            // plant samples stay within their limit).
            "records.test.horizon_secs",
            "residual samples (the calibration runs: 1,801,260,000,000), more than the limit of 20,000,000,000",
        ),
        (
            "explicit fault sweeps of huge total work",
            limit_doc(&format!(
                "[records.test]\nseeds = 100000\n[[faults]]\nname = \"f\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nsizes_pct = [{}]\n",
                big_sweep.join(", ")
            )),
            // 1,000 sizes x S = 100,000 seeds x W = 1,300 plant samples.
            "records.test.seeds",
            "plant samples (the explicit fault runs: 130,000,000,000), more than the limit of 2,000,000,000",
        ),
        (
            "a file of 5 MB",
            limit_doc(&"# padding padding padding padding padding padding\n".repeat(100_000)),
            "(top level)",
            "the file has 5,000,120 bytes, more than the limit of 1,048,576 bytes",
        ),
    ];
    let mut failures = Vec::new();
    for (what, text, key, fragment) in &cases {
        let start = Instant::now();
        let result = catch_unwind(AssertUnwindSafe(|| parse("absurd.toml", text)));
        let elapsed = start.elapsed();
        let got = match result {
            Err(_) => {
                failures.push(format!("{what}: panicked"));
                continue;
            }
            Ok(Ok(_)) => {
                failures.push(format!("{what}: accepted"));
                continue;
            }
            Ok(Err(err)) => fields(&err),
        };
        match got {
            Some(got)
                if got.key == *key
                    && got.message.contains(fragment)
                    && elapsed < Duration::from_millis(250) => {}
            other => failures.push(format!("{what}: in {elapsed:?} got {other:?}")),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_huge_file_or_an_endless_device_is_refused_unread() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("huge.toml");
    // 8 MB, not even UTF-8: refused for its size before it is decoded or parsed.
    let mut bytes = limit_doc("").into_bytes();
    bytes.resize(8 << 20, 0xff);
    std::fs::write(&path, &bytes).unwrap();
    let mut sources = vec![path];
    if Path::new("/dev/zero").exists() {
        sources.push("/dev/zero".into());
    }
    for source in sources {
        let start = Instant::now();
        let err = runner::scenario::load(&source).unwrap_err();
        let elapsed = start.elapsed();
        let got = fields(&err).expect("an Invalid error");
        assert_eq!(
            (got.line, got.column, got.key.as_str()),
            (1, 1, "(top level)")
        );
        assert!(
            got.message
                .ends_with("more than the limit of 1,048,576 bytes"),
            "{}",
            got.shown
        );
        assert!(
            elapsed < Duration::from_millis(250),
            "{} took {elapsed:?}",
            got.shown
        );
    }
}
