//! The `[detection]` study on the quick protocol (scenarios/paper_quick.toml, `outputs.rrd =
//! false`), run once through the binary: its files are present and complete (every detector,
//! design, signal, shape and load), every file states its protocol, the ROC curves are monotone
//! from (0, 0) to (1, 1) with at least 20 points, every Wilson and Poisson interval contains its
//! estimate, and the `threshold` detector's abrupt MDF of every sensor equals Table 2's (the same
//! search on the same seeds; Table 2's physical caps only apply to actuators). Determinism over
//! one and two threads is checked with the other outputs in `determinism.rs`.

mod common;

use std::path::Path;

use common::{assert_success, edit, run_scenario, snapshot};
use serde_json::Value;

const QUICK: &str = include_str!("../../../scenarios/paper_quick.toml");
const DETECTORS: [&str; 6] = ["paper", "threshold", "chi2", "cusum", "cusum_chi2", "glr"];
const DESIGNS: [&str; 3] = ["classical", "decoupled", "dead_beat"];
const SIGNALS: [&str; 8] = [
    "alpha", "m_f", "p_ic", "p_oc", "p_ot", "t_oc", "t_ot", "p_e",
];
const SENSORS: [&str; 6] = ["p_ic", "p_oc", "p_ot", "t_oc", "t_ot", "p_e"];

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn the_quick_protocol_writes_a_complete_detection_study() {
    let dir = tempfile::tempdir().unwrap();
    let source = edit(QUICK, "rrd = true", "rrd = false");
    let scenario = common::write_scenario(dir.path(), "paper_quick.toml", &source);
    let out = dir.path().join("out");
    assert_success(&run_scenario(&scenario, &out, &[]));
    let files = snapshot(&out, None);
    for png in [
        "figures/roc.png",
        "figures/pd_curves.png",
        "figures/delays.png",
    ] {
        let bytes = files
            .get(Path::new(png))
            .unwrap_or_else(|| panic!("missing {png}"));
        assert!(
            bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{png} is not a PNG"
        );
    }

    let md = String::from_utf8(files[Path::new("detection.md")].clone()).unwrap();
    for section in [
        "Protocol: scenario `paper_quick`",
        "Detection study (issue 15)",
        "## Thresholds",
        "## Minimal detectable abrupt faults",
        "## Minimal detectable drift faults (% of mean per minute",
        "## Minimal detectable intermittent faults",
        "## Summary (ProDiMES style)",
        "## Area under the ROC curves",
        "## P_d and delays against fault size",
        "## False alarms per hour",
    ] {
        assert!(md.contains(section), "detection.md lacks `{section}`");
    }
    for detector in DETECTORS {
        for design in DESIGNS {
            assert!(
                md.contains(&format!("| {detector} / {design} |")),
                "detection.md has no row {detector} / {design}"
            );
        }
    }

    let csv = String::from_utf8(files[Path::new("detection.csv")].clone()).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("table,shape,detector,design,signal,load_pct,x,value,low,high,n,note")
    );
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("protocol,,,,,,,,,,,\"Detection study")
    );
    for table in [
        "threshold",
        "mdf",
        "pd",
        "roc",
        "auc",
        "far_per_hour",
        "window_p_fa",
        "tpr_1x",
        "fpr",
    ] {
        assert!(
            csv.lines().any(|l| l.starts_with(&format!("{table},"))),
            "detection.csv has no `{table}` rows"
        );
    }

    let summary: Value = serde_json::from_slice(&files[Path::new("summary.json")]).unwrap();
    let det = &summary["detection"];
    assert!(det["protocol"].as_str().unwrap().contains("P_fa = 0.05"));
    for key in ["mdf", "mdf_drift", "mdf_intermittent"] {
        for detector in DETECTORS {
            for design in DESIGNS {
                for signal in SIGNALS {
                    let v = &det[key][detector][design][signal];
                    assert!(
                        v.is_null() || f(v).is_finite(),
                        "{key}[{detector}][{design}][{signal}] = {v}"
                    );
                    assert!(
                        det[key][detector][design]
                            .as_object()
                            .unwrap()
                            .contains_key(signal),
                        "{key}[{detector}][{design}] lacks {signal}"
                    );
                }
            }
        }
    }
    for design in DESIGNS {
        for signal in SENSORS {
            assert_eq!(
                det["mdf"]["threshold"][design][signal], summary["table2"][design][signal],
                "threshold MDF of {signal} ({design}) differs from Table 2"
            );
        }
    }
    let mut n_curves = 0;
    for (design, by_signal) in det["roc"].as_object().unwrap() {
        for (signal, by_detector) in by_signal.as_object().unwrap() {
            assert_eq!(by_detector.as_object().unwrap().len(), DETECTORS.len());
            for (detector, curve) in by_detector.as_object().unwrap() {
                let what = format!("roc[{design}][{signal}][{detector}]");
                let points: Vec<(f64, f64)> = curve
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|p| (f(&p[0]), f(&p[1])))
                    .collect();
                assert!(points.len() >= 20, "{what}: {} points", points.len());
                assert_eq!(points.first(), Some(&(0.0, 0.0)), "{what}");
                assert_eq!(points.last(), Some(&(1.0, 1.0)), "{what}");
                for w in points.windows(2) {
                    assert!(w[1].0 >= w[0].0 && w[1].1 >= w[0].1, "{what}: {w:?}");
                }
                let auc = f(&det["auc"][design][signal][detector]);
                assert!((0.0..=1.0).contains(&auc), "{what}: AUC {auc}");
                for p in det["pd"][design][signal][detector].as_array().unwrap() {
                    let (low, p_d, high) = (f(&p["low"]), f(&p["p_d"]), f(&p["high"]));
                    assert!(
                        low <= p_d && p_d <= high,
                        "{what}: Wilson {low} {p_d} {high}"
                    );
                }
                n_curves += 1;
            }
        }
    }
    // Every design and signal whose reference MDF exists has its curves.
    let with_reference: usize = DESIGNS
        .iter()
        .map(|d| {
            SIGNALS
                .iter()
                .filter(|s| !det["mdf"]["threshold"][d][s].is_null())
                .count()
        })
        .sum();
    assert_eq!(n_curves, with_reference * DETECTORS.len());
    assert!(n_curves > 0);
    let far = det["far_per_hour"].as_object().unwrap();
    assert_eq!(far.len(), 3, "one entry per test load");
    for (load, by_design) in far {
        for design in DESIGNS {
            for detector in DETECTORS {
                let e = &by_design[design][detector];
                let (low, rate, high) = (f(&e["low"]), f(&e["per_hour"]), f(&e["high"]));
                assert!(
                    low <= rate && rate <= high,
                    "far[{load}][{design}][{detector}]: {low} {rate} {high}"
                );
                assert!(f(&e["hours"]) > 0.0 && e["windows"].as_u64().unwrap() > 0);
            }
        }
    }
    assert_eq!(
        det["summary"].as_array().unwrap().len(),
        DETECTORS.len() * DESIGNS.len()
    );
}
