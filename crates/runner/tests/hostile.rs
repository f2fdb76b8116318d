//! Hostile scenario files (issue 5): every committed scenario, mutated at random (deleted, swapped
//! and duplicated lines, retyped values, random bytes, huge and negative numbers, NaN and inf, empty
//! tables, deep nesting, duplicate keys, files of several MB), through the library loader and a few
//! hundred times through `gtfdd check`. The loader never panics, never takes long, and every
//! rejection names the file, a line and column, and a key. And "limits before work": scenarios that
//! ask for absurd work are refused at once with the limit in the message.
//!
//! The cases are deterministic: case `i` mutates with `ChaCha8Rng::seed_from_u64(SEED + i)`, so a
//! failure names a case that can be replayed alone.

#[path = "common/scenario_files.rs"]
mod common;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

use rand::seq::IndexedRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use common::{Invalid, fields, gtfdd, parse, scenario_files, split_position};

/// Library cases (spread over the committed files).
const LIBRARY_CASES: u64 = 12_000;
/// Cases through the binary.
const BINARY_CASES: u64 = 300;
/// Base seed of the case generator.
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

/// The lines of `text`.
fn lines_of(text: &[u8]) -> Vec<Vec<u8>> {
    text.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect()
}

/// A random `[table]`: the lines of its header and body.
fn random_table(rng: &mut ChaCha8Rng, lines: &[Vec<u8>]) -> Option<std::ops::Range<usize>> {
    let headers: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i].starts_with(b"["))
        .collect();
    let &at = headers.choose(rng)?;
    let end = (at + 1..lines.len())
        .find(|&i| lines[i].starts_with(b"["))
        .unwrap_or(lines.len());
    Some(at..end)
}

/// A random line with an `=`: its index and the position of the `=`.
fn random_assignment(rng: &mut ChaCha8Rng, lines: &[Vec<u8>]) -> Option<(usize, usize)> {
    let candidates: Vec<(usize, usize)> = lines
        .iter()
        .enumerate()
        .filter_map(|(i, line)| line.iter().position(|&b| b == b'=').map(|eq| (i, eq)))
        .collect();
    candidates.choose(rng).copied()
}

/// One random small mutation (lines, values, bytes); returns its name.
fn mutate(rng: &mut ChaCha8Rng, text: &mut Vec<u8>) -> &'static str {
    let mut lines = lines_of(text);
    let n = lines.len().max(1);
    let pick = |rng: &mut ChaCha8Rng| rng.random_range(0..n);
    let name = match rng.random_range(0..16u32) {
        0 | 1 => {
            let at = pick(rng);
            if at < lines.len() {
                lines.remove(at);
            }
            "delete a line"
        }
        2 => {
            let (a, b) = (pick(rng), pick(rng));
            if a < lines.len() && b < lines.len() {
                lines.swap(a, b);
            }
            "swap two lines"
        }
        3 => {
            let (from, to) = (pick(rng), pick(rng));
            if let Some(line) = lines.get(from).cloned() {
                lines.insert(to.min(lines.len()), line);
            }
            "duplicate a line"
        }
        4..=6 => {
            // Retype or resize a value: huge, negative, NaN, inf, another type.
            let value = VALUES.choose(rng).expect("values").as_bytes().to_vec();
            if let Some((at, eq)) = random_assignment(rng, &lines) {
                lines[at].truncate(eq + 1);
                lines[at].push(b' ');
                lines[at].extend_from_slice(&value);
            }
            "replace a value"
        }
        7 => {
            let key = KEYS.choose(rng).expect("keys");
            let value = VALUES.choose(rng).expect("values");
            let at = pick(rng).min(lines.len());
            lines.insert(at, format!("{key} = {value}").into_bytes());
            "insert a key"
        }
        8 => {
            let key = KEYS.choose(rng).expect("keys");
            if let Some((at, eq)) = random_assignment(rng, &lines) {
                let mut line = key.as_bytes().to_vec();
                line.push(b' ');
                line.extend_from_slice(&lines[at][eq..]);
                lines[at] = line;
            }
            "rename a key"
        }
        9 => {
            // An empty table: a bare header, or a header whose body is deleted.
            if rng.random_bool(0.5) {
                let header = HEADERS.choose(rng).expect("headers");
                let at = pick(rng).min(lines.len());
                lines.insert(at, header.as_bytes().to_vec());
            } else if let Some(table) = random_table(rng, &lines) {
                lines.drain(table.start + 1..table.end);
            }
            "empty a table"
        }
        10 | 11 => {
            // Random bytes, favouring TOML's significant ones.
            let count = rng.random_range(1..=16);
            let at = rng.random_range(0..=text.len());
            let bytes: Vec<u8> = (0..count)
                .map(|_| match rng.random_range(0..10u32) {
                    0..=6 => *SIGNIFICANT.choose(rng).expect("significant bytes"),
                    7 | 8 => rng.random_range(0..0x80u8),
                    _ => rng.random::<u8>(),
                })
                .collect();
            text.splice(at..at, bytes);
            return "random bytes";
        }
        12 => {
            let at = rng.random_range(0..=text.len());
            let chars = UNICODE.choose(rng).expect("unicode").as_bytes();
            text.splice(at..at, chars.iter().copied());
            return "unicode";
        }
        13 => {
            let ending: &[u8] = if rng.random_bool(0.5) { b"\r\n" } else { b"\r" };
            let mut out = Vec::with_capacity(text.len() * 2);
            for &b in text.iter() {
                if b == b'\n' {
                    out.extend_from_slice(ending);
                } else {
                    out.push(b);
                }
            }
            *text = out;
            return "line endings";
        }
        14 => {
            let at = rng.random_range(0..=text.len());
            text.truncate(at);
            return "truncate";
        }
        _ => {
            // Duplicate a whole table (its header and body): duplicate keys and tables.
            if let Some(table) = random_table(rng, &lines) {
                let block: Vec<Vec<u8>> = lines[table].to_vec();
                let to = pick(rng).min(lines.len());
                lines.splice(to..to, block);
            }
            "duplicate a table"
        }
    };
    *text = lines.join(&b'\n');
    name
}

/// One random large mutation (deep nesting, long arrays and strings, several MB); returns its name.
fn mutate_big(rng: &mut ChaCha8Rng, text: &mut Vec<u8>) -> &'static str {
    let mut lines = lines_of(text);
    let n = lines.len().max(1);
    let pick = |rng: &mut ChaCha8Rng| rng.random_range(0..n);
    let name = match rng.random_range(0..4u32) {
        0 => {
            // Deep nesting of arrays or inline tables.
            let depth = *[10usize, 100, 1_000, 10_000, 50_000]
                .choose(rng)
                .expect("depths");
            let nested = if rng.random_bool(0.5) {
                format!("{}1{}", "[".repeat(depth), "]".repeat(depth))
            } else {
                format!("{}1{}", "{ a = ".repeat(depth), " }".repeat(depth))
            };
            let key = KEYS.choose(rng).expect("keys");
            let at = pick(rng).min(lines.len());
            lines.insert(at, format!("{key} = {nested}").into_bytes());
            "deep nesting"
        }
        1 => {
            // A long array just under the file limit: the length limits, not the parser, refuse it.
            let count = if rng.random_bool(0.05) {
                rng.random_range(10_000..100_000usize)
            } else {
                rng.random_range(100..10_000usize)
            };
            let item = *["100.0", "1.0", "0.5", "\"alpha\""]
                .choose(rng)
                .expect("items");
            let key = *[
                "loads_pct",
                "sizes_pct",
                "classical_poles",
                "noise_scales",
                "signals",
            ]
            .choose(rng)
            .expect("array keys");
            let candidates: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].starts_with(key.as_bytes()))
                .collect();
            let array = format!("{key} = [{}]", vec![item; count].join(", ")).into_bytes();
            match candidates.choose(rng) {
                Some(&at) => lines[at] = array,
                None => {
                    let at = pick(rng).min(lines.len());
                    lines.insert(at, array);
                }
            }
            "long array"
        }
        2 => {
            // Several MB: padding, the file repeated (every key duplicated), or a giant string.
            let target = rng.random_range(2..=5usize) << 20;
            match rng.random_range(0..3u32) {
                0 => {
                    while text.len() < target {
                        text.extend_from_slice(b"# padding padding padding padding padding\n");
                    }
                }
                1 => {
                    let copy = text.clone();
                    while text.len() < target && !copy.is_empty() {
                        text.extend_from_slice(&copy);
                    }
                }
                _ => {
                    text.extend_from_slice(b"description = \"");
                    text.resize(target, b'x');
                    text.extend_from_slice(b"\"\n");
                }
            }
            return "several MB";
        }
        _ => {
            // Just under the size limit: a long description the parser must read through.
            let len = rng.random_range(
                100_000..runner::scenario::limits::MAX_FILE_BYTES - text.len().min(50_000) - 100,
            );
            let at = pick(rng).min(lines.len());
            let mut line = b"description = \"".to_vec();
            line.resize(line.len() + len, b'y');
            line.push(b'"');
            lines.insert(at, line);
            "long string"
        }
    };
    *text = lines.join(&b'\n');
    name
}

/// Case `idx`: a committed file with zero to three small mutations and, in one case of six, a
/// large one after them (at least one mutation in all).
fn hostile_case(files: &[(std::path::PathBuf, String)], idx: u64) -> (Vec<u8>, Vec<&'static str>) {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED.wrapping_add(idx));
    let (_, base) = files.choose(&mut rng).expect("committed files");
    let mut text = base.as_bytes().to_vec();
    let big = rng.random_bool(1.0 / 6.0);
    let n_small = *[0, 1, 1, 1, 2, 2, 3].choose(&mut rng).expect("counts");
    let n_small = if big { n_small } else { n_small.max(1) };
    let mut applied: Vec<&'static str> =
        (0..n_small).map(|_| mutate(&mut rng, &mut text)).collect();
    if big {
        applied.push(mutate_big(&mut rng, &mut text));
    }
    (text, applied)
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
                runner::scenario::load(path, &runner::plant::check_param)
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

/// The outcomes of the library cases.
#[derive(Default)]
struct Tally {
    failures: Vec<String>,
    accepted: u64,
    /// Cases and load time by mutation.
    by_mutation: BTreeMap<&'static str, (u64, Duration)>,
    generating: Duration,
    /// Rejections whose key is the top level.
    top_level: u64,
    /// Rejections by the first words of their message.
    by_message: BTreeMap<String, u64>,
    /// Slowest load and its case.
    slowest: (Duration, u64),
    largest: usize,
}

impl Tally {
    fn record(
        &mut self,
        idx: u64,
        bytes: &[u8],
        applied: &[&'static str],
        outcome: Result<(Verdict, Duration), String>,
    ) {
        self.largest = self.largest.max(bytes.len());
        let (verdict, elapsed) = match outcome {
            Ok(done) => done,
            Err(why) => {
                self.failures.push(format!(
                    "case {idx} ({}): {why}\n  input: {}",
                    applied.join(", "),
                    excerpt(bytes)
                ));
                return;
            }
        };
        for name in applied {
            let entry = self.by_mutation.entry(name).or_default();
            entry.0 += 1;
            entry.1 += elapsed;
        }
        if elapsed > self.slowest.0 {
            self.slowest = (elapsed, idx);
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
}

#[test]
fn hostile_files_through_the_library_never_panic_hang_or_reject_without_a_position() {
    // The cases run on a worker; this thread is the watchdog, so that a hang fails the test with
    // the case that hangs instead of stalling it.
    let (progress, watch) = std::sync::mpsc::channel::<u64>();
    let start = Instant::now();
    let worker = std::thread::spawn(move || {
        let files = scenario_files();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("hostile.toml");
        let shown = path.display().to_string();
        let mut tally = Tally::default();
        for idx in 0..LIBRARY_CASES {
            let generated = Instant::now();
            let (bytes, applied) = hostile_case(&files, idx);
            tally.generating += generated.elapsed();
            tally.record(idx, &bytes, &applied, load_checked(&bytes, &path, &shown));
            if progress.send(idx).is_err() {
                break;
            }
        }
        tally
    });
    let mut finished = 0u64;
    loop {
        match watch.recv_timeout(WATCHDOG) {
            Ok(_) => finished += 1,
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                panic!("case {finished} did not finish within {WATCHDOG:?}: the loader hangs")
            }
        }
    }
    let Tally {
        failures,
        accepted,
        by_mutation,
        generating,
        top_level,
        by_message,
        slowest,
        largest,
    } = worker.join().expect("the case loop does not panic");
    assert_eq!(finished, LIBRARY_CASES);
    let total = start.elapsed();
    let mut summary = format!(
        "{LIBRARY_CASES} library cases in {total:?} ({generating:?} generating them): {accepted} accepted, {} rejected ({top_level} of them at the top level); slowest load {:?} (case {}); largest {} bytes\nmutations (cases, load time): {by_mutation:?}\nmost frequent rejections:",
        LIBRARY_CASES - accepted - failures.len() as u64,
        slowest.0,
        slowest.1,
        largest
    );
    let mut kinds: Vec<(&String, &u64)> = by_message.iter().collect();
    kinds.sort_by(|a, b| b.1.cmp(a.1));
    for (kind, count) in kinds.iter().take(15) {
        let _ = write!(summary, "\n  {count:>6}  {kind} ...");
    }
    println!("{summary}");
    assert!(
        failures.is_empty(),
        "{} of {LIBRARY_CASES} cases failed:\n{}",
        failures.len(),
        failures
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
    );
    // The mutations reach both outcomes and every operator ran.
    assert!(accepted > 0 && accepted < LIBRARY_CASES / 2, "{summary}");
    assert_eq!(by_mutation.len(), 16, "{summary}");
    assert!(
        largest > 2 << 20,
        "several-MB files were generated: {summary}"
    );
}

#[test]
fn hostile_files_through_gtfdd_check_exit_cleanly_with_one_line() {
    let files = scenario_files();
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    let mut slowest = Duration::ZERO;
    let mut accepted = 0;
    let start = Instant::now();
    for case in 0..BINARY_CASES {
        // Cases of their own, after the library's.
        let idx = LIBRARY_CASES + case;
        let (bytes, applied) = hostile_case(&files, idx);
        let name = format!("case{case}.toml");
        let path = dir.path().join(&name);
        std::fs::write(&path, &bytes).unwrap();
        let library = runner::scenario::load(&path, &runner::plant::check_param);
        let run = gtfdd(
            &["check", name.as_str()],
            dir.path(),
            Duration::from_secs(20),
        );
        slowest = slowest.max(run.elapsed);
        let context = format!(
            "case {idx} ({}): {run:?}\n  input: {}",
            applied.join(", "),
            excerpt(&bytes)
        );
        let lines: Vec<&str> = run.stderr.lines().collect();
        let ok = match run.code {
            _ if run.timed_out => false,
            _ if run.stderr.contains("panicked") || run.stderr.contains("internal error") => false,
            Some(0) => {
                accepted += 1;
                library.is_ok() && run.stdout.contains("is valid") && run.stderr.is_empty()
            }
            Some(1) => {
                lines.len() == 1
                    && run.stdout.is_empty()
                    && lines[0].strip_prefix("gtfdd: ").is_some_and(|shown| {
                        split_position(shown, &name).is_some_and(|(line, column, rest)| {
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
        if !ok {
            failures.push(context);
        }
        std::fs::remove_file(&path).unwrap();
    }
    println!(
        "{BINARY_CASES} binary cases in {:?}: {accepted} accepted; slowest {slowest:?}",
        start.elapsed()
    );
    assert!(
        failures.is_empty(),
        "{} of {BINARY_CASES} cases failed:\n{}",
        failures.len(),
        failures
            .iter()
            .take(10)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n")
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
            "the record would have 1.000e12 samples, more than the limit of 1e7",
        ),
        (
            "a test record of 2e7 samples",
            limit_doc("[records.test]\npre_onset_secs = 1e6\nhorizon_secs = 1e6\n"),
            "records.test.horizon_secs",
            "more than the limit of 1e7",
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
                "[records.calibration]\nseeds = 100000\n[records.test]\nseeds = 100000\nfalse_alarm_seeds = 100000\nhorizon_secs = 100000.0\n",
            ),
            "records",
            "residual samples, more than the limit of 2e10",
        ),
        (
            "explicit fault sweeps of huge total work",
            limit_doc(&format!(
                "[records.test]\nseeds = 100000\n[[faults]]\nname = \"f\"\nkind = \"sensor_bias\"\nsignal = \"p_ot\"\nsizes_pct = [{}]\n",
                big_sweep.join(", ")
            )),
            "records",
            "residual samples, more than the limit of 2e10",
        ),
        (
            "a file of 5 MB",
            limit_doc(&"# padding padding padding padding padding padding\n".repeat(100_000)),
            "(top level)",
            "more than the limit of 1048576 bytes",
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
        let err = runner::scenario::load(&source, &runner::plant::check_param).unwrap_err();
        let elapsed = start.elapsed();
        let got = fields(&err).expect("an Invalid error");
        assert_eq!(
            (got.line, got.column, got.key.as_str()),
            (1, 1, "(top level)")
        );
        assert!(
            got.message
                .ends_with("more than the limit of 1048576 bytes"),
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
