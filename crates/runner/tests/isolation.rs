//! The isolation study of the runner (issue 14) on the paper protocol:
//!
//! - on the quick scenario (scenarios/paper_quick.toml, run through the binary), the isolation
//!   table is complete: for every design, scheme, size multiple and class the confusion matrix has
//!   one row per true class and one column per decided class (`unknown` included), each faulty
//!   row holds exactly the runs its sizes call for (evaluable loads x test seeds, less the failed
//!   runs), the `no fault` row every fault-free test record, every evaluable class a correct
//!   classification rate with its Wilson interval, and `isolation.md`, `isolation.csv` and one
//!   confusion figure per design are written;
//! - on the tiny scenario (through the library), the superposition path and the explicit path
//!   (a measured record simulated for every run) give the same decisions for sensor faults: the
//!   same alarm, the same verdict at the same sample and the same size estimate, for every design,
//!   scheme, sensor, size and seed.
//!
//! Determinism on 1 and 2 threads is in `determinism.rs` (the quick scenario has `[isolation]`).

mod common;

use std::path::Path;

use common::{TINY, assert_success, edit, run_scenario, snapshot, write_scenario};
use runner::design::Design;
use runner::pipeline::bench::Bench;
use runner::pipeline::isolation::runs::{self, ResidualPath, Sources};
use runner::pipeline::isolation::setup::Setup;
use runner::pipeline::{Context, Silent, calibrate, model, records};
use runner::scenario::parse;
use runner::signal::Signal;
use serde_json::Value;

const QUICK: &str = include_str!("../../../scenarios/paper_quick.toml");

/// Decided classes: the eight signals, `no_fault`, `unknown`.
const N_DECIDED: usize = 10;

fn json(files: &std::collections::BTreeMap<std::path::PathBuf, Vec<u8>>, name: &str) -> Value {
    serde_json::from_slice(&files[Path::new(name)]).unwrap()
}

/// See the module documentation (first item).
#[test]
fn quick_protocol_isolation_table_is_complete() {
    let dir = tempfile::tempdir().unwrap();
    let source = edit(QUICK, "rrd = true", "rrd = false");
    let scenario = write_scenario(dir.path(), "paper_quick.toml", &source);
    let out = dir.path().join("out");
    assert_success(&run_scenario(&scenario, &out, &[]));
    let files = snapshot(&out, None);
    for design in Design::ALL {
        let figure = format!("figures/isolation_{}.png", design.name());
        assert!(files.contains_key(Path::new(&figure)), "missing {figure}");
    }
    let summary = json(&files, "summary.json");
    let iso = &summary["isolation"];
    let protocol = &iso["protocol"];
    let seeds = protocol["test_seeds"].as_u64().unwrap();
    let loads = protocol["loads_pct"].as_array().unwrap().len() as u64;
    let multiples: Vec<f64> = protocol["size_multiples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(multiples, [1.0, 2.0, 4.0]);
    assert_eq!((seeds, loads), (20, 3));
    let schemes = ["signature", "glr"];
    let md = String::from_utf8(files[Path::new("isolation.md")].clone()).unwrap();
    let csv = String::from_utf8(files[Path::new("isolation.csv")].clone()).unwrap();
    let mut evaluable_classes = 0;
    for design in Design::ALL {
        let d = design.name();
        for scheme in schemes {
            for (m, multiple) in multiples.iter().enumerate() {
                let key = format!("{multiple}x");
                let scores = &iso["by_size"][d][scheme][&key];
                let confusion = scores["confusion"].as_object().unwrap();
                assert_eq!(confusion.len(), Signal::ALL.len() + 1, "{d} {scheme} {key}");
                for sig in Signal::ALL {
                    let row = confusion[sig.name()].as_object().unwrap();
                    assert_eq!(row.len(), N_DECIDED);
                    let total: u64 = row.values().map(|v| v.as_u64().unwrap()).sum();
                    // The runs the sizes call for: one per evaluable load and seed.
                    let per_load = iso["sizes"][d][sig.name()].as_array().unwrap();
                    assert_eq!(per_load.len() as u64, loads);
                    let mut expected = 0;
                    for load in per_load {
                        if load["not_evaluable"].is_null() {
                            let mdf = load["mdf_pct"].as_f64().unwrap();
                            let size = load["sizes_pct"][m].as_f64().unwrap();
                            assert!((size - multiple * mdf).abs() <= 1e-12 * size.abs());
                            expected += seeds;
                        } else {
                            assert!(load["sizes_pct"].as_array().unwrap().is_empty());
                        }
                    }
                    let failed = scores["failed"][sig.name()].as_u64().unwrap();
                    assert_eq!(
                        total + failed,
                        expected,
                        "{d} {scheme} {key} {}",
                        sig.name()
                    );
                    let ccr = &scores["ccr"][sig.name()];
                    if total > 0 {
                        evaluable_classes += 1;
                        let (lo, est, hi) = (
                            ccr["lower"].as_f64().unwrap(),
                            ccr["estimate"].as_f64().unwrap(),
                            ccr["upper"].as_f64().unwrap(),
                        );
                        assert!(lo <= est && est <= hi, "{d} {scheme} {key} {}", sig.name());
                        let correct = row[sig.name()].as_u64().unwrap();
                        assert_eq!(ccr["successes"].as_u64(), Some(correct));
                        assert_eq!(ccr["trials"].as_u64(), Some(total));
                    } else {
                        assert!(ccr.is_null());
                    }
                }
                let fault_free: u64 = confusion["no_fault"]
                    .as_object()
                    .unwrap()
                    .values()
                    .map(|v| v.as_u64().unwrap())
                    .sum();
                assert_eq!(
                    fault_free,
                    loads * seeds,
                    "{d} {scheme} {key}: no-fault runs"
                );
                let row_label = format!("| {d} {scheme} {multiple}x MDF |");
                assert!(md.contains(&row_label), "isolation.md lacks `{row_label}`");
                let csv_prefix = format!("{d},{scheme},{multiple},all,");
                assert_eq!(
                    csv.lines().filter(|l| l.starts_with(&csv_prefix)).count(),
                    Signal::ALL.len() + 1,
                    "isolation.csv rows `{csv_prefix}`"
                );
            }
            assert!(iso["kappa"][d][scheme].is_number(), "{d} {scheme}: kappa");
        }
    }
    // Most classes are evaluable on the quick protocol (the search detects them).
    assert!(evaluable_classes >= 3 * 2 * 3 * 6, "{evaluable_classes}");
    // The protocol is stated.
    assert!(md.contains("Isolation protocol:") && md.contains("S = 20 test seeds"));
}

/// See the module documentation (second item).
#[test]
fn superposition_and_explicit_paths_give_the_same_isolation_decisions() {
    let source = edit(
        TINY,
        "signals = [\"p_ot\"]",
        "signals = [\"p_ot\", \"t_oc\"]",
    );
    // The signature scheme's firing thresholds over 8 bank outputs need 80 records at P_fa 0.05.
    let source = edit(&source, "seeds = 60", "seeds = 80");
    let source = edit(
        &source,
        "[[faults]]",
        "[isolation]\nsize_multiples = [1.0, 4.0]\nwindow_secs = 10.0\n\n[[faults]]",
    );
    let scn = parse("tiny.toml", &source).unwrap();
    let ctx = Context::new(&scn).unwrap();
    let scales = records::Scales {
        noise: 1.0,
        process: 0.0,
    };
    let (ident, _, _) = model::identify(&scn, &ctx.setup, scales).unwrap();
    let sigmas = ctx.setup.noise(&scn.noise, 1.0).unwrap();
    let layout = runner::pipeline::layout(&scn, &ident).unwrap();
    let bench = Bench::new(&ctx, &ident, sigmas, layout, 0.0).unwrap();
    let calibrated = calibrate::calibrate(&bench, &scn, &Silent).unwrap();
    let table2 = runner::pipeline::table2::table2(&bench, &scn, &calibrated, &Silent)
        .unwrap()
        .unwrap();
    let iso = scn.isolation.as_ref().unwrap();
    let setup = Setup::new(&ctx, &bench, &scn, iso).unwrap();
    let plan = runs::plan(&table2, &scn, iso);
    let sources = Sources::new(&bench, &plan).unwrap();
    let detectors = calibrated.detectors(&scn).unwrap();
    let load_idx = 0;
    let (mut compared, mut named_right) = (0, 0);
    for seed_idx in 0..scn.test.seeds {
        let base = sources.base(load_idx, seed_idx).unwrap();
        for design in Design::ALL {
            let isolators = &setup.at(design, load_idx).unwrap().isolators;
            for sig in [Signal::POt, Signal::TOc] {
                let j = Signal::ALL.iter().position(|s| *s == sig).unwrap();
                let sizes = &plan[design][j][load_idx];
                assert!(
                    sizes.not_evaluable.is_none(),
                    "{}: {} not evaluable",
                    design.name(),
                    sig.name()
                );
                for &size in &sizes.sizes_pct {
                    let decide = |path| {
                        let residual = sources
                            .fault_residual(design, load_idx, seed_idx, sig, size, &base, path)
                            .unwrap()
                            .unwrap();
                        runs::decide(
                            &detectors[design],
                            isolators,
                            &residual,
                            &layout,
                            layout.onset_idx,
                        )
                        .unwrap()
                    };
                    let fast = decide(ResidualPath::Superposition);
                    let explicit = decide(ResidualPath::Explicit);
                    let what = format!(
                        "{} design, {} bias of {size} %, seed {seed_idx}",
                        design.name(),
                        sig.name()
                    );
                    assert_eq!(fast.alarm_idx, explicit.alarm_idx, "{what}: alarm");
                    assert_eq!(fast.decisions.len(), iso.schemes.len());
                    for (a, b) in fast.decisions.iter().zip(&explicit.decisions) {
                        let (a, b) = (a.as_ref(), b.as_ref());
                        assert_eq!(a.map(|d| d.verdict), b.map(|d| d.verdict), "{what}");
                        assert_eq!(a.map(|d| d.decided_idx), b.map(|d| d.decided_idx), "{what}");
                        if let (Some(a), Some(b)) = (a, b) {
                            let tol = 1e-6 * a.size.value.abs().max(1e-3);
                            assert!(
                                (a.size.value - b.size.value).abs() <= tol,
                                "{what}: size {} against {}",
                                a.size.value,
                                b.size.value
                            );
                            if a.hypothesis() == Some(j) {
                                named_right += 1;
                            }
                        }
                        compared += 1;
                    }
                }
            }
        }
    }
    // 20 seeds x 3 designs x 2 sensors x 2 sizes x 2 schemes.
    assert_eq!(compared, 480);
    // The comparison is not between two empty verdicts: most runs name their fault.
    assert!(named_right > compared / 2, "{named_right} of {compared}");
}
