//! Recordings (issue 12): the tiny protocol with a logged fault and the Table-2 recordings, run
//! twice through the binary. Every `.rrd` file is read back with the SDK's decoder
//! (`runner::recording::inspect`) and checked for its default blueprint (the views by name, class
//! and origin, one column per design and one row per residual), for the residual entities with
//! their two threshold entities beside them (two samples each, at μ ± τ of `models.json`), for the
//! markers and events (the first alarm where the residuals in the file first stay out of band for
//! the persistence, at the level the verdict calls for), for its identity (name and properties),
//! and for equal content across the two runs. Where the `rerun` CLI is on `PATH` (CI installs it:
//! `.ci/run`; `GTFDD_REQUIRE_RERUN_CLI=1` makes its absence a failure), `rerun rrd verify` and
//! `rerun rrd compare` must accept the files too. `gtfdd view` is tested with stand-in viewers.

mod common;

use std::path::{Path, PathBuf};

use common::{TINY, assert_one_line_failure, assert_success, edit, run_gtfdd, write_scenario};

/// A stand-in `rerun` that prints `version` for `--version` and records its arguments in
/// `args.txt` beside it.
fn fake_viewer(dir: &Path, version: &str) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let script = bin.join("rerun");
    let args = dir.join("args.txt");
    std::fs::write(
        &script,
        format!(
            "#!/bin/sh\nif [ \"$1\" = --version ]; then echo 'rerun-cli {version} (fake)'; exit 0; fi\necho \"$@\" > '{}'\n",
            args.display()
        ),
    )
    .unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    bin
}

#[cfg(unix)]
#[test]
fn view_opens_the_file_in_the_viewer_on_path() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.rrd");
    std::fs::write(&file, b"not checked by view").unwrap();
    let file_arg = file.to_str().unwrap();
    let bin = fake_viewer(dir.path(), "0.36.3");
    let path = bin.to_str().unwrap();
    assert_success(&run_gtfdd(&["view", file_arg], &[("PATH", path)]));
    let args = std::fs::read_to_string(dir.path().join("args.txt")).unwrap();
    assert_eq!(args.trim(), file_arg);
    assert_success(&run_gtfdd(&["view", "--web", file_arg], &[("PATH", path)]));
    let args = std::fs::read_to_string(dir.path().join("args.txt")).unwrap();
    assert_eq!(args.trim(), format!("{file_arg} --web-viewer"));
}

#[cfg(unix)]
#[test]
fn view_refuses_a_viewer_of_another_minor_version() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.rrd");
    std::fs::write(&file, b"x").unwrap();
    let file_arg = file.to_str().unwrap();
    let bin = fake_viewer(dir.path(), "0.35.1");
    let path = bin.to_str().unwrap();
    let line = assert_one_line_failure(&run_gtfdd(&["view", file_arg], &[("PATH", path)]));
    assert!(line.contains("version 0.35.1"), "{line}");
    assert!(line.contains("pip install rerun-sdk==0.36.3"), "{line}");
    assert!(
        !dir.path().join("args.txt").exists(),
        "the viewer was started"
    );
    assert_success(&run_gtfdd(
        &["view", "--any-version", file_arg],
        &[("PATH", path)],
    ));
    assert!(dir.path().join("args.txt").exists());
}

#[test]
fn view_without_a_viewer_says_how_to_install_it() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.rrd");
    std::fs::write(&file, b"x").unwrap();
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let line = assert_one_line_failure(&run_gtfdd(
        &["view", file.to_str().unwrap()],
        &[("PATH", empty.to_str().unwrap())],
    ));
    assert!(line.contains("no `rerun` viewer on PATH"), "{line}");
    assert!(line.contains("pip install rerun-sdk==0.36.3"), "{line}");
    let missing = dir.path().join("missing.rrd");
    let line = assert_one_line_failure(&run_gtfdd(&["view", missing.to_str().unwrap()], &[]));
    assert!(line.contains("no such recording"), "{line}");
}

#[test]
fn table2_recordings_need_an_mdf_section() {
    let dir = tempfile::tempdir().unwrap();
    let source = edit(TINY, "rrd = false", "rrd = false\nrrd_table2 = true");
    let start = source.find("\n[mdf]").unwrap();
    let end = source.find("\n[[faults]]").unwrap();
    let source = format!("{}{}", &source[..start], &source[end..]);
    // Without [mdf] the MDF checks of the seeds are not needed either.
    let path = write_scenario(dir.path(), "no_mdf.toml", &source);
    let line = assert_one_line_failure(&run_gtfdd(&["check", path.to_str().unwrap()], &[]));
    assert!(line.contains("outputs.rrd_table2"), "{line}");
    assert!(line.contains("[mdf]"), "{line}");
}

#[cfg(feature = "rrd")]
mod rrd {
    use std::collections::BTreeMap;
    use std::path::{Path, PathBuf};
    use std::process::Command;
    use std::sync::OnceLock;

    use runner::recording::inspect::{self, Inspection, Row, Store};
    use serde_json::Value;

    use super::common::{TINY, assert_success, edit, run_scenario, write_scenario};

    const DESIGNS: [&str; 3] = ["classical", "decoupled", "dead_beat"];
    const OUTPUTS: [&str; 6] = ["p_ic", "p_oc", "p_ot", "t_oc", "t_ot", "p_e"];
    const MDF_SIGNALS: [&str; 2] = ["p_ot", "alpha"];

    /// The tiny protocol with its fault logged and the Table-2 recordings of an output and an
    /// input.
    fn scenario_source() -> String {
        let source = edit(TINY, "rrd = false", "rrd = true\nrrd_table2 = true");
        let source = edit(&source, "size_pct = 2.0\n", "size_pct = 2.0\nlog = true\n");
        edit(
            &source,
            r#"signals = ["p_ot"]"#,
            r#"signals = ["p_ot", "alpha"]"#,
        )
    }

    /// Two runs of the scenario (kept for the whole test binary).
    struct Runs {
        _dir: tempfile::TempDir,
        first: PathBuf,
        second: PathBuf,
    }

    fn runs() -> &'static Runs {
        static RUNS: OnceLock<Runs> = OnceLock::new();
        RUNS.get_or_init(|| {
            let dir = tempfile::tempdir().unwrap();
            let scenario = write_scenario(dir.path(), "tiny.toml", &scenario_source());
            let first = dir.path().join("first");
            let second = dir.path().join("second");
            assert_success(&run_scenario(&scenario, &first, &[]));
            assert_success(&run_scenario(
                &scenario,
                &second,
                &[("RAYON_NUM_THREADS", "1")],
            ));
            Runs {
                _dir: dir,
                first,
                second,
            }
        })
    }

    fn rrd_files(out: &Path) -> Vec<PathBuf> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(out.join("runs"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        files.sort();
        files
    }

    fn main_recording(out: &Path) -> PathBuf {
        out.join("runs/tiny-alpha_actuator.rrd")
    }

    fn json(path: &Path) -> Value {
        serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
    }

    fn blueprint(inspection: &Inspection) -> &Store {
        inspection
            .blueprint
            .as_ref()
            .expect("the recording has no blueprint")
    }

    /// `(class, name, origin)` of every view of a blueprint.
    fn views(bp: &Store) -> Vec<(String, String, String)> {
        bp.entities_under("/view/")
            .filter(|path| path.matches('/').count() == 2)
            .map(|path| {
                let get = |component: &str| bp.text(path, component).unwrap_or_default().to_owned();
                (
                    get("ViewBlueprint:class_identifier"),
                    get("ViewBlueprint:display_name"),
                    get("ViewBlueprint:space_origin"),
                )
            })
            .collect()
    }

    /// The `(time s, value)` samples of a scalar entity.
    fn samples(store: &Store, entity: &str) -> Vec<(f64, f64)> {
        store
            .rows(entity, "Scalars:scalars")
            .iter()
            .map(|row| {
                (
                    row.times.get("sim_time").copied().unwrap_or(i64::MIN) as f64 * 1e-9,
                    row.value.numbers().first().copied().unwrap_or(f64::NAN),
                )
            })
            .collect()
    }

    fn series_name(store: &Store, entity: &str) -> String {
        store
            .text(entity, "SeriesLines:names")
            .or_else(|| store.text(entity, "SeriesPoints:names"))
            .unwrap_or_default()
            .to_owned()
    }

    /// The text of every property (numbers formatted with `{}`).
    fn properties(store: &Store) -> BTreeMap<String, String> {
        store
            .entities
            .get("/__properties/run")
            .map(|components| {
                components
                    .iter()
                    .filter_map(|(component, rows)| {
                        let row: &Row = rows.first()?;
                        let value = match (row.value.texts(), row.value.numbers()) {
                            ([text, ..], _) => text.clone(),
                            (_, [x, ..]) => x.to_string(),
                            _ => return None,
                        };
                        Some((component.rsplit(':').next()?.to_owned(), value))
                    })
                    .collect()
            })
            .unwrap_or_default()
    }

    /// The first sample index at which any component's residual has been out of `(lower, upper)`
    /// for `persistence` consecutive samples (an independent reading of the detector rule).
    fn first_alarm(store: &Store, design: &str, persistence: usize) -> Option<usize> {
        let mut runs = [0_usize; 6];
        let columns: Vec<Vec<(f64, f64)>> = OUTPUTS
            .iter()
            .map(|s| samples(store, &format!("fdi/{design}/{s}/residual")))
            .collect();
        let bands: Vec<(f64, f64)> = OUTPUTS
            .iter()
            .map(|s| {
                let upper = samples(store, &format!("fdi/{design}/{s}/upper"))[0].1;
                let lower = samples(store, &format!("fdi/{design}/{s}/lower"))[0].1;
                (lower, upper)
            })
            .collect();
        for t in 0..columns[0].len() {
            for ((column, &(lower, upper)), run) in columns.iter().zip(&bands).zip(runs.iter_mut())
            {
                let r = column[t].1;
                // |r - μ| > τ, with μ ± τ the band.
                let mu = 0.5 * (upper + lower);
                let tau = 0.5 * (upper - lower);
                *run = if (r - mu).abs() > tau { *run + 1 } else { 0 };
                if *run >= persistence {
                    return Some(t);
                }
            }
        }
        None
    }

    #[test]
    fn every_recording_reads_back_with_its_blueprint() {
        let out = &runs().first;
        let files = rrd_files(out);
        let mut expected: Vec<PathBuf> = MDF_SIGNALS
            .iter()
            .map(|s| out.join(format!("runs/tiny-table2-{s}.rrd")))
            .collect();
        expected.push(main_recording(out));
        expected.sort();
        assert_eq!(files, expected);
        for file in &files {
            let inspection = inspect::read(file).unwrap();
            assert_eq!(
                inspection.activation,
                Some((true, true)),
                "{}",
                file.display()
            );
            let bp = blueprint(&inspection);
            let viewport = "/viewport";
            assert_eq!(
                bp.rows(viewport, "ViewportBlueprint:auto_views")[0]
                    .value
                    .numbers(),
                [0.0],
                "the viewer's heuristic views are off"
            );
            assert_eq!(
                bp.text("time_panel", "TimePanelBlueprint:timeline"),
                Some("sim_time")
            );
            let views = views(bp);
            for design in DESIGNS {
                for output in OUTPUTS {
                    let view = (
                        "TimeSeries".to_owned(),
                        format!("r_{output} · {design}"),
                        format!("/fdi/{design}/{output}"),
                    );
                    assert!(views.contains(&view), "{}: no {view:?}", file.display());
                }
            }
            for (class, origin) in [
                ("StateTimeline", "/markers"),
                ("TextLog", "/events"),
                ("TextDocument", "/summary"),
            ] {
                assert!(
                    views.iter().any(|v| v.0 == class && v.2 == origin),
                    "{}: no {class} view of {origin}",
                    file.display()
                );
            }
            // Every view shows data.
            for (_, name, origin) in &views {
                assert!(
                    inspection.recording.entities_under(origin).next().is_some(),
                    "{}: the view `{name}` of {origin} is empty",
                    file.display()
                );
            }
            let main = file == &main_recording(out);
            let n_series = views.iter().filter(|v| v.0 == "TimeSeries").count();
            assert_eq!(n_series, if main { 18 + 2 + 6 } else { 18 + 3 });
            // One column per design: the residual container holds three named rows.
            let names: Vec<&str> = bp
                .entities_under("/container/")
                .filter_map(|c| bp.text(c, "ContainerBlueprint:display_name"))
                .collect();
            for design in DESIGNS {
                assert!(names.contains(&design), "{}: {names:?}", file.display());
            }
        }
    }

    #[test]
    fn each_residual_has_its_thresholds_beside_it() {
        let out = &runs().first;
        let models = json(&out.join("models.json"));
        for file in rrd_files(out) {
            let rec = inspect::read(&file).unwrap().recording;
            let residuals: Vec<String> = rec
                .entities_under("/fdi/")
                .filter(|p| p.ends_with("/residual"))
                .map(str::to_owned)
                .collect();
            assert_eq!(residuals.len(), 18, "{}", file.display());
            for residual in &residuals {
                let base = residual.trim_end_matches("/residual");
                let parts: Vec<&str> = base.split('/').collect();
                let (design, output) = (parts[2], parts[3]);
                let k = OUTPUTS.iter().position(|o| *o == output).unwrap();
                let thr = &models["designs"][design]["thresholds"]["monte_carlo"];
                let mu = thr["mean_pct"][k].as_f64().unwrap();
                let tau = thr["tau_pct"][k].as_f64().unwrap();
                let series = samples(&rec, residual);
                assert!(series.len() > 100, "{residual}: {} samples", series.len());
                assert_eq!(series[0].0, 0.0, "{residual} starts at T0");
                let end = series.last().unwrap().0;
                assert!(series_name(&rec, residual).contains("[% of mean]"));
                for (which, level) in [("upper", mu + tau), ("lower", mu - tau)] {
                    let entity = format!("{base}/{which}");
                    let band = samples(&rec, &entity);
                    assert_eq!(band.len(), 2, "{entity}: a two-point series");
                    assert_eq!((band[0].0, band[1].0), (0.0, end), "{entity}");
                    for (_, value) in band {
                        assert!(
                            (value - level).abs() <= 1e-12 * level.abs().max(1.0),
                            "{entity}: {value} vs μ±τ = {level}"
                        );
                    }
                    let name = series_name(&rec, &entity);
                    assert!(
                        name.contains("monte_carlo") && name.contains("P_fa"),
                        "{name}"
                    );
                    let color = rec.rows(&entity, "SeriesLines:colors")[0].value.numbers()[0];
                    // Packed RGBA: not black, which is invisible on the dark theme.
                    assert!((color as u32) >> 8 != 0, "{entity}: black thresholds");
                }
                let onset = samples(&rec, &format!("{base}/onset"));
                assert_eq!(onset.len(), 2, "{base}/onset: a vertical marker");
                assert_eq!(onset[0].0, onset[1].0);
            }
            // Units in every plant series name.
            for entity in rec.entities_under("/plant/") {
                if !rec.rows(entity, "Scalars:scalars").is_empty() {
                    let name = series_name(&rec, entity);
                    assert!(
                        name.ends_with(']') && name.contains(" ["),
                        "{entity}: {name}"
                    );
                }
            }
        }
    }

    #[test]
    fn markers_and_events_follow_the_residuals_in_the_file() {
        let out = &runs().first;
        let faults = std::fs::read_to_string(out.join("faults.csv")).unwrap();
        let mut lines = faults.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        let onset_col = header.iter().position(|h| *h == "onset_secs").unwrap();
        let onset_secs: f64 = row[onset_col].parse().unwrap();
        let inspection = inspect::read(&main_recording(out)).unwrap();
        let rec = &inspection.recording;
        // The onset reads on the timeline as in faults.csv.
        let lane = rec.rows("markers/fault", "StateChange:state");
        let states: Vec<(f64, &str)> = lane
            .iter()
            .map(|r| {
                (
                    r.times["sim_time"] as f64 * 1e-9,
                    r.value.texts()[0].as_str(),
                )
            })
            .collect();
        assert_eq!(states[0], (0.0, "fault-free"));
        assert!((states[1].0 - onset_secs).abs() < 1e-9, "{states:?}");
        assert_eq!(states[1].1, "fault active");
        let events: Vec<(f64, String)> = rec
            .rows("events", "TextLog:text")
            .iter()
            .zip(rec.rows("events", "TextLog:level"))
            .map(|(text, level)| {
                (
                    text.times["sim_time"] as f64 * 1e-9,
                    format!("{} {}", level.value.texts()[0], text.value.texts()[0]),
                )
            })
            .collect();
        assert!(events[0].1.starts_with("INFO T0"), "{events:?}");
        assert!(
            events
                .iter()
                .any(|e| (e.0 - onset_secs).abs() < 1e-9 && e.1.starts_with("INFO fault onset")),
            "{events:?}"
        );
        let horizon_end = samples(rec, "fdi/classical/p_ic/residual")
            .last()
            .unwrap()
            .0;
        let persistence: usize = properties(rec)["consecutive_samples"].parse().unwrap();
        for design in DESIGNS {
            let residual_t: Vec<f64> = samples(rec, &format!("fdi/{design}/p_ic/residual"))
                .iter()
                .map(|s| s.0)
                .collect();
            let expected = first_alarm(rec, design, persistence).map(|t| residual_t[t]);
            let alarm: Vec<(f64, f64)> = samples(rec, &format!("fdi/{design}/p_ic/alarm"));
            let event = events
                .iter()
                .find(|e| e.1.contains(&format!(" {design}: ")))
                .unwrap_or_else(|| panic!("no verdict event of {design}: {events:?}"));
            match expected {
                Some(t) if t >= onset_secs - 1e-9 => {
                    assert!((alarm[0].0 - t).abs() < 1e-9, "{design}: {alarm:?} vs {t}");
                    assert!((event.0 - t).abs() < 1e-9, "{design}: {event:?}");
                    assert!(event.1.starts_with("INFO") && event.1.contains("detected"));
                    // The out-of-band component carries a cross at the alarm sample.
                    let crosses = rec
                        .entities_under(&format!("/fdi/{design}/"))
                        .filter(|p| p.ends_with("/alarm_sample"))
                        .count();
                    assert!(crosses >= 1, "{design}: no highlighted component");
                }
                Some(t) => {
                    assert!((event.0 - t).abs() < 1e-9, "{design}: {event:?}");
                    assert!(event.1.starts_with("WARN") && event.1.contains("false alarm"));
                }
                None => {
                    assert!(alarm.is_empty(), "{design}: an alarm marker without alarm");
                    assert!((event.0 - horizon_end).abs() < 1e-9, "{design}: {event:?}");
                    assert!(
                        event.1.starts_with("WARN") && event.1.contains("not detected"),
                        "{event:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn recordings_name_their_run() {
        let out = &runs().first;
        let inspection = inspect::read(&main_recording(out)).unwrap();
        let rec = &inspection.recording;
        assert_eq!(rec.application_id, "gtfdd");
        assert_eq!(rec.store_id, "tiny-alpha_actuator");
        let name = rec
            .text("__properties", "RecordingInfo:name")
            .unwrap()
            .to_owned();
        assert!(
            name.contains("tiny") && name.contains("alpha_actuator"),
            "{name}"
        );
        let props = properties(rec);
        for (key, value) in [
            ("scenario", "tiny"),
            ("fault", "alpha_actuator"),
            ("size_pct", "2"),
            ("seed_index", "0"),
            ("master_seed", "7"),
            ("threshold_rule", "monte_carlo"),
            ("false_alarm_probability", "0.05"),
            ("rerun_sdk_version", "0.36.3"),
        ] {
            assert_eq!(props.get(key).map(String::as_str), Some(value), "{props:?}");
        }
        assert!(
            props.contains_key("t0_after_record_start_secs"),
            "{props:?}"
        );
        assert!(props.contains_key("gtfdd_version"), "{props:?}");
        // The Table-2 recordings: their own application, each design at its Table-2 size.
        let summary = json(&out.join("summary.json"));
        for signal in MDF_SIGNALS {
            let t2 = inspect::read(&out.join(format!("runs/tiny-table2-{signal}.rrd")))
                .unwrap()
                .recording;
            assert_eq!(t2.application_id, "gtfdd-table2");
            let props = properties(&t2);
            assert_eq!(props.get("signal").map(String::as_str), Some(signal));
            for design in DESIGNS {
                let mdf = summary["table2"][design][signal].as_f64();
                let size: f64 = props[&format!("size_pct_{design}")].parse().unwrap();
                match mdf {
                    Some(mdf) => {
                        assert_eq!(props[&format!("size_is_{design}")], "mdf");
                        assert!(
                            (size - mdf).abs() <= 1e-12 * mdf.abs(),
                            "{signal} {design}: {size} vs Table 2's {mdf}"
                        );
                    }
                    None => assert_eq!(props[&format!("size_is_{design}")], "cap"),
                }
            }
        }
    }

    #[test]
    fn two_runs_give_recordings_equal_in_content() {
        let runs = runs();
        let first = rrd_files(&runs.first);
        let second = rrd_files(&runs.second);
        assert_eq!(first.len(), second.len());
        for (a, b) in first.iter().zip(&second) {
            inspect::compare(a, b)
                .unwrap_or_else(|err| panic!("{} vs {}: {err:#}", a.display(), b.display()));
            // The same bytes up to the footer, too: ids come from counters, not from the clock
            // (what the merge of a sharded run relies on).
            let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
            let (x, y) = (
                inspect::without_footer(&x).unwrap(),
                inspect::without_footer(&y).unwrap(),
            );
            assert!(
                x.len() > 1000,
                "{}: {} bytes before the footer",
                a.display(),
                x.len()
            );
            assert!(
                x == y,
                "{} and {} differ in bytes",
                a.display(),
                b.display()
            );
        }
        // A different recording does not compare equal.
        assert!(inspect::compare(&first[0], &first[1]).is_err());
    }

    /// The `rerun` CLI on PATH, if any (required when `GTFDD_REQUIRE_RERUN_CLI=1`).
    fn rerun_cli() -> Option<PathBuf> {
        let found = runner::app::view::find_on_path(std::env::var_os("PATH"));
        if found.is_none() && std::env::var("GTFDD_REQUIRE_RERUN_CLI").as_deref() == Ok("1") {
            panic!(
                "GTFDD_REQUIRE_RERUN_CLI=1 but no `rerun` on PATH: {}",
                runner::app::view::install_hint()
            );
        }
        found
    }

    #[test]
    fn the_rerun_cli_verifies_and_compares_the_recordings() {
        let Some(cli) = rerun_cli() else {
            eprintln!("no `rerun` CLI on PATH: `rerun rrd verify` and `compare` not run");
            return;
        };
        let runs = runs();
        let first = rrd_files(&runs.first);
        let second = rrd_files(&runs.second);
        let status = Command::new(&cli)
            .args(["rrd", "verify"])
            .args(first.iter().chain(&second))
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "rerun rrd verify: {}",
            String::from_utf8_lossy(&status.stderr)
        );
        for (a, b) in first.iter().zip(&second) {
            let status = Command::new(&cli)
                .args(["rrd", "compare"])
                .args([a, b])
                .output()
                .unwrap();
            assert!(
                status.status.success(),
                "rerun rrd compare {} {}: {}",
                a.display(),
                b.display(),
                String::from_utf8_lossy(&status.stderr)
            );
        }
        let status = Command::new(&cli)
            .args(["rrd", "compare"])
            .args([&first[0], &first[1]])
            .output()
            .unwrap();
        assert!(
            !status.status.success(),
            "different recordings compared equal"
        );
    }
}
