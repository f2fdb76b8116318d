//! The pipeline's numerics against their definitions (issues 4 and 5):
//!
//! - the superposition fast path of the open-loop protocol (`r(clean) + r(noise)` plus
//!   `size x unit response` for a sensor bias, or the faulty trajectory for an actuator bias) equals
//!   the explicit path (`turbine::measure`, then the residual generator on the measured record) for
//!   every design, and gives the same verdicts;
//! - numerical failure is a result: an actuator fault that surges the plant is counted as failed
//!   runs, the Table-2 search for `M_f` stops at the largest size the plant survives, a search that
//!   reaches its cap reports "not detected up to X %", and a failed identification is one line
//!   naming the signal and the cause.

mod common;

use std::path::Path;

use common::{
    STAGING_PREFIX, TINY, assert_one_line_failure, assert_success, edit, entries_with_prefix,
    run_scenario, snapshot, write_scenario,
};
use fdd::evaluate::{Detector, MdfConfig, Outcome, Thresholds, scan_sizes};
use nalgebra::DMatrix;
use runner::design::Design;
use runner::faults::{Size, plant_fault};
use runner::pipeline::model::{Identified, identify};
use runner::pipeline::residuals::NoiseMatrices;
use runner::plant::PlantSetup;
use runner::results::Layout;
use runner::scenario::{SAMPLE_SECS, Scenario, SignalFaultKind, parse};
use runner::seeds::{Stream, derive};
use runner::signal::{self, Signal};
use serde_json::Value;
use turbine::{NoiseSigmas, SignalMeans, Trajectory, TurbineError};

/// Tolerance of the fast path, relative to the largest residual of each component.
const REL_TOL: f64 = 1e-9;

/// The tiny scenario's model, designs and one fault-free test trajectory.
struct Fixture {
    scn: Scenario,
    setup: PlantSetup,
    means: SignalMeans,
    ident: Identified,
    sigmas: NoiseSigmas,
    layout: Layout,
    load_pct: f64,
}

impl Fixture {
    fn new(source: &str) -> Self {
        let scn = parse("tiny.toml", source).unwrap();
        let setup = PlantSetup::new(&scn).unwrap();
        let means = runner::app::reference_means(&scn, &setup).unwrap();
        let scales = runner::pipeline::records::Scales {
            noise: 1.0,
            process: 0.0,
        };
        let (ident, _, _) = identify(&scn, &setup, scales).unwrap();
        let sigmas = setup.noise(&scn.noise, 1.0).unwrap();
        let layout = runner::pipeline::layout(&scn, &ident).unwrap();
        let load_pct = scn.test.loads_pct[0];
        Self {
            scn,
            setup,
            means,
            ident,
            sigmas,
            layout,
            load_pct,
        }
    }

    fn n_samples(&self) -> usize {
        self.layout.n_samples
    }

    fn onset_secs(&self) -> f64 {
        self.layout.onset_idx as f64 * SAMPLE_SECS
    }

    /// The noise-free test trajectory of the first test load (the pipeline's excitation stream),
    /// with `actuator` faults.
    fn trajectory(&self, actuator: &[turbine::ResolvedFault]) -> Result<Trajectory, TurbineError> {
        let programme = self
            .setup
            .steady_programme(
                self.load_pct,
                self.n_samples() as f64 * SAMPLE_SECS,
                derive(self.scn.seed, Stream::TestExcitation, &[0]),
            )
            .unwrap();
        turbine::simulate_trajectory(
            &self.setup.plant,
            &programme,
            &self.setup.disturbances,
            actuator,
            &self.setup.settings,
        )
    }

    fn fault(&self, kind: SignalFaultKind, sig: Signal, size_pct: f64) -> turbine::ResolvedFault {
        plant_fault(kind, sig, self.onset_secs(), None, Size::Pct(size_pct))
            .resolve(&self.means)
            .unwrap()
    }

    fn noise_seed(&self, seed_idx: u64) -> u64 {
        derive(self.scn.seed, Stream::TestNoise, &[0, seed_idx])
    }
}

/// `max_k max_t |a - b| / max_t |a|` over the components `k` of two `N x m` residuals.
fn rel_diff(explicit: &DMatrix<f64>, fast: &DMatrix<f64>) -> f64 {
    assert_eq!(explicit.shape(), fast.shape());
    let mut worst = 0.0_f64;
    for k in 0..explicit.ncols() {
        let scale = explicit.column(k).amax();
        assert!(scale > 0.0 && scale.is_finite(), "component {k}: {scale}");
        let diff = (explicit.column(k) - fast.column(k)).amax();
        worst = worst.max(diff / scale);
    }
    worst
}

/// A detector whose band is 1.1 x the widest excursion of ten fault-free fast-path runs (noise
/// seeds other than the tested ones) around their mean, over the inspected window.
fn detector(fx: &Fixture, design: Design, clean: &DMatrix<f64>) -> Detector {
    let res = fx.ident.design(design);
    let n = fx.n_samples();
    let runs: Vec<DMatrix<f64>> = (100..110)
        .map(|s| {
            clean
                + res
                    .run_noise(&NoiseMatrices::draw(&fx.sigmas, fx.noise_seed(s), n))
                    .unwrap()
        })
        .collect();
    let m = clean.ncols();
    let window = (n - fx.layout.t0_idx) as f64;
    let mean: Vec<f64> = (0..m)
        .map(|k| {
            runs.iter()
                .map(|r| r.column(k).rows_range(fx.layout.t0_idx..).sum())
                .sum::<f64>()
                / (window * runs.len() as f64)
        })
        .collect();
    let tau: Vec<f64> = (0..m)
        .map(|k| {
            1.1 * runs
                .iter()
                .flat_map(|r| {
                    r.column(k)
                        .rows_range(fx.layout.t0_idx..)
                        .iter()
                        .copied()
                        .collect::<Vec<_>>()
                })
                .map(|v| (v - mean[k]).abs())
                .fold(0.0, f64::max)
        })
        .collect();
    Detector::new(Thresholds::fixed(mean, tau).unwrap(), 1).unwrap()
}

/// Counts of verdict kinds, to show that the agreement covers detected and undetected runs.
#[derive(Default, Debug)]
struct Verdicts {
    detected: usize,
    not_detected: usize,
}

impl Verdicts {
    fn add(&mut self, outcome: Outcome) {
        if outcome.is_detected() {
            self.detected += 1;
        } else {
            self.not_detected += 1;
        }
    }
}

/// `Residualiser::run_record(turbine::measure(trajectory, [sensor bias], sigmas, seed))` equals
/// `run_clean(trajectory) + run_noise(NoiseMatrices::draw(sigmas, seed, N)) + size x
/// sensor_step_response(...)` for every design, output, size and seed, to 1e-9 of the residual
/// scale; for an actuator bias the same with the faulty trajectory and no unit response. The
/// verdicts of the explicit residual and of `Detector::verdict_superposed` (as the pipeline calls
/// it) agree. Dropping the fault term must break the identity (the test discriminates).
#[test]
fn superposition_fast_path_equals_the_explicit_path() {
    let fx = Fixture::new(TINY);
    let n = fx.n_samples();
    let onset_idx = fx.layout.onset_idx;
    let run = fx.layout.run_window(onset_idx);
    let trajectory = fx.trajectory(&[]).unwrap();
    let seeds = [0_u64, 1, 2];
    let sensor_sizes = [0.003, 0.03, 0.3, 3.0];
    let mut worst = 0.0_f64;
    let mut cases = 0;
    let mut verdicts = Verdicts::default();
    for design in Design::ALL {
        let res = fx.ident.design(design);
        let clean = res.run_clean(&trajectory).unwrap();
        let det = detector(&fx, design, &clean);
        for &seed_idx in &seeds {
            let seed = fx.noise_seed(seed_idx);
            let noise = res
                .run_noise(&NoiseMatrices::draw(&fx.sigmas, seed, n))
                .unwrap();
            let base = &clean + &noise;
            // Fault-free: the noise term is real (the explicit record differs from the clean one).
            let explicit0 = res
                .run_record(&turbine::measure(&trajectory, &[], &fx.sigmas, seed).unwrap())
                .unwrap();
            worst = worst.max(rel_diff(&explicit0, &base));
            assert!(rel_diff(&explicit0, &clean) > 1e-3, "noise has no effect");
            cases += 1;
            for sig in signal::OUTPUTS {
                let k = signal::output_idx(sig).unwrap();
                let unit = res
                    .sensor_step_response(k, fx.means.get(sig).abs(), onset_idx, n)
                    .unwrap();
                for &size in &sensor_sizes {
                    let fault = fx.fault(SignalFaultKind::SensorBias, sig, size);
                    let record = turbine::measure(&trajectory, &[fault], &fx.sigmas, seed).unwrap();
                    let explicit = res.run_record(&record).unwrap();
                    let fast = &base + &unit * size;
                    let diff = rel_diff(&explicit, &fast);
                    assert!(
                        diff <= REL_TOL,
                        "{} design, {} bias of {size} %, seed {seed_idx}: relative difference {diff:e}",
                        design.name(),
                        sig.name()
                    );
                    worst = worst.max(diff);
                    cases += 1;
                    if size >= 3.0 {
                        assert!(
                            rel_diff(&explicit, &base) > 1e3 * REL_TOL,
                            "{} design, {} bias: the fault term does not matter",
                            design.name(),
                            sig.name()
                        );
                    }
                    let v_explicit = det.verdict(&explicit, &run).unwrap();
                    let v_fast = det.verdict_superposed(&base, &unit, size, &run).unwrap();
                    assert_eq!(
                        v_explicit,
                        v_fast,
                        "{} design, {} bias of {size} %, seed {seed_idx}",
                        design.name(),
                        sig.name()
                    );
                    verdicts.add(v_explicit);
                }
            }
        }
    }
    // Actuator biases: the faulty trajectory replaces the clean one; the noise is the same.
    for sig in [Signal::Alpha, Signal::MFuel] {
        for size in [0.05, 2.0] {
            let faulty = fx
                .trajectory(&[fx.fault(SignalFaultKind::ActuatorBias, sig, size)])
                .unwrap();
            for design in Design::ALL {
                let res = fx.ident.design(design);
                let clean = res.run_clean(&trajectory).unwrap();
                let det = detector(&fx, design, &clean);
                let faulty_clean = res.run_clean(&faulty).unwrap();
                for &seed_idx in &seeds {
                    let seed = fx.noise_seed(seed_idx);
                    let noise = res
                        .run_noise(&NoiseMatrices::draw(&fx.sigmas, seed, n))
                        .unwrap();
                    let record = turbine::measure(&faulty, &[], &fx.sigmas, seed).unwrap();
                    let explicit = res.run_record(&record).unwrap();
                    let diff = rel_diff(&explicit, &(&faulty_clean + &noise));
                    assert!(
                        diff <= REL_TOL,
                        "{} design, {} actuator bias of {size} %, seed {seed_idx}: relative difference {diff:e}",
                        design.name(),
                        sig.name()
                    );
                    worst = worst.max(diff);
                    cases += 1;
                    if size >= 2.0 {
                        assert!(
                            rel_diff(&explicit, &(&clean + &noise)) > 1e3 * REL_TOL,
                            "{} design, {} actuator bias: the fault does not matter",
                            design.name(),
                            sig.name()
                        );
                    }
                    // As in the pipeline: r = r(noise) + 1 x r(faulty trajectory).
                    let v_explicit = det.verdict(&explicit, &run).unwrap();
                    let v_fast = det
                        .verdict_superposed(&noise, &faulty_clean, 1.0, &run)
                        .unwrap();
                    assert_eq!(
                        v_explicit,
                        v_fast,
                        "{} design, {} actuator bias of {size} %, seed {seed_idx}",
                        design.name(),
                        sig.name()
                    );
                    verdicts.add(v_explicit);
                }
            }
        }
    }
    eprintln!(
        "superposition: {cases} residual comparisons, worst relative difference {worst:e}; verdicts {verdicts:?}"
    );
    assert!(
        verdicts.detected > 0 && verdicts.not_detected > 0,
        "the verdict comparison must cover detected and undetected runs: {verdicts:?}"
    );
}

/// The tiny scenario at 100 % load with a `+1000 %` fuel actuator bias (`[[faults]]`) and the
/// Table-2 search for `M_f` up to 1000 %.
fn surge_scenario() -> String {
    let source = edit(TINY, "loads_pct = [75.0]", "loads_pct = [100.0]");
    let source = edit(&source, r#"signals = ["p_ot"]"#, r#"signals = ["m_f"]"#);
    let source = edit(&source, "max_pct = 100.0", "max_pct = 1000.0");
    let source = edit(
        &source,
        "name = \"alpha_actuator\"\nkind = \"actuator_bias\"\nsignal = \"alpha\"\nload_pct = 75.0\nsize_pct = 2.0",
        "name = \"fuel_surge\"\nkind = \"actuator_bias\"\nsignal = \"m_f\"\nload_pct = 100.0\nsize_pct = 1000.0",
    );
    edit(
        &source,
        "figures = true\nfigure_fault = \"alpha_actuator\"",
        "figures = false",
    )
}

fn read_json(path: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// An extreme actuator fault (fuel +1000 % at base load surges the plant) ends every seed of its
/// run as a recorded failure (`failed` = S in faults.csv and summary.json), not a crash; the
/// Table-2 search for `M_f` stops at the largest scan size the plant survives (checked against
/// the plant: that size simulates, the next scan size is unphysical), reported per load in
/// `table2_detail` and in the table2.md notes.
#[test]
fn extreme_actuator_fault_is_a_recorded_failure_and_caps_the_search() {
    let dir = tempfile::tempdir().unwrap();
    let source = surge_scenario();
    let scenario = write_scenario(dir.path(), "surge.toml", &source);
    let out = dir.path().join("out");
    let output = run_scenario(&scenario, &out, &[]);
    assert_success(&output);
    let scn = parse("surge.toml", &source).unwrap();
    let seeds = scn.test.seeds;

    // faults.csv: every design, every seed failed.
    let mut reader = csv::Reader::from_path(out.join("faults.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), Design::ALL.len());
    for row in &rows {
        assert_eq!(&row[col("fault")], "fuel_surge");
        assert_eq!(row[col("runs")].parse::<usize>().unwrap(), seeds);
        assert_eq!(
            row[col("failed")].parse::<usize>().unwrap(),
            seeds,
            "{row:?}"
        );
        assert_eq!(row[col("detected")].parse::<usize>().unwrap(), 0);
    }
    let summary = read_json(&out.join("summary.json"));
    for design in Design::ALL {
        let stats = &summary["faults"][0]["per_design"][design.name()];
        assert_eq!(stats["failed"].as_u64(), Some(seeds as u64), "{stats}");
    }

    // Table 2: the M_f search is capped at the largest physical scan size.
    let mdf = scn.mdf.as_ref().unwrap();
    let config = MdfConfig {
        min_size_pct: mdf.min_pct,
        max_size_pct: mdf.max_pct,
        n_scan_points: mdf.scan_points,
        rel_tol: mdf.bisection_rel_tol,
        required_fraction: mdf.detection_fraction,
        ..MdfConfig::standard(seeds)
    };
    let sizes = scan_sizes(&config).unwrap();
    let caps: Vec<f64> = Design::ALL
        .iter()
        .map(|d| {
            let detail = &summary["table2_detail"][d.name()]["m_f"];
            let per_load = &detail["per_load"][0]["positive"];
            let cap = per_load["cap"]["size_pct"].as_f64().unwrap();
            assert_eq!(
                per_load["cap"]["cause"]["cause"], "unphysical",
                "{per_load}"
            );
            // The search ended: a bounded number of runs, and an answer at or below the cap.
            let runs = per_load["runs"].as_u64().unwrap();
            let bound = (config.n_scan_points + config.max_bisections) * seeds;
            assert!(runs > 0 && runs <= bound as u64, "{per_load}");
            if let Some(size) = detail["mdf_pct"].as_f64() {
                assert!(size <= cap * (1.0 + 1e-12), "{detail}");
            } else {
                assert_eq!(per_load["answer"]["answer"], "not_detected", "{per_load}");
            }
            cap
        })
        .collect();
    let cap = caps[0];
    assert!(
        caps.iter().all(|c| c.to_bits() == cap.to_bits()),
        "{caps:?}"
    );
    assert!(cap < mdf.max_pct, "the cap {cap} was not lowered");
    // The cap is the bisected boundary: the plant survives it and fails at `failed_pct`, less than
    // the bisection tolerance above it.
    let cause =
        &summary["table2_detail"]["classical"]["m_f"]["per_load"][0]["positive"]["cap"]["cause"];
    let failed = cause["failed_pct"].as_f64().unwrap();
    assert!(
        failed > cap && failed - cap <= config.rel_tol * failed,
        "{cap} {failed}"
    );
    assert!(sizes.iter().any(|s| *s > cap), "{sizes:?}");
    let fx = Fixture::new(&source);
    fx.trajectory(&[fx.fault(SignalFaultKind::ActuatorBias, Signal::MFuel, cap)])
        .unwrap_or_else(|err| panic!("the plant does not survive the cap {cap} %: {err}"));
    let err = fx
        .trajectory(&[fx.fault(SignalFaultKind::ActuatorBias, Signal::MFuel, failed)])
        .expect_err("the size above the cap is physical");
    assert!(
        matches!(err, TurbineError::Unphysical { .. }),
        "{failed} %: {err}"
    );
    // A note names the surge interval exactly where a search ended at it without detection.
    let md = std::fs::read_to_string(out.join("table2.md")).unwrap();
    let capped = Design::ALL.iter().any(|d| {
        summary["table2_detail"][d.name()]["m_f"]["per_load"][0]["positive"]["answer"]["answer"]
            == "not_detected"
    });
    assert_eq!(
        md.contains("- M_f, positive sign: a larger bias drives the plant out of its physical domain (surge)"),
        capped,
        "table2.md:\n{md}"
    );
    let detail = std::fs::read_to_string(out.join("table2_detail.csv")).unwrap();
    assert!(
        detail
            .lines()
            .any(|l| l.starts_with("classical,m_f,100,1,") && l.contains(",surge,")),
        "{detail}"
    );
    eprintln!(
        "surge: {seeds}/{seeds} seeds failed per design; M_f search capped at {cap} % (surge at {failed} %)"
    );
}

/// A search that reaches its cap (`[mdf].max_pct = 0.001` %, far below the p_ot MDF) answers
/// "not detected up to 0.001 %" after a bounded number of runs, in table2.md and summary.json.
#[test]
fn search_reaching_its_cap_reports_not_detected() {
    let dir = tempfile::tempdir().unwrap();
    let source = edit(TINY, "max_pct = 100.0", "min_pct = 0.0001\nmax_pct = 0.001");
    let source = edit(&source, "scan_points = 7", "scan_points = 3");
    let scenario = write_scenario(dir.path(), "cap.toml", &source);
    let out = dir.path().join("out");
    assert_success(&run_scenario(&scenario, &out, &[]));
    let summary = read_json(&out.join("summary.json"));
    for design in Design::ALL {
        let detail = &summary["table2_detail"][design.name()]["p_ot"];
        assert_eq!(detail["mdf_pct"], Value::Null, "{detail}");
        assert_eq!(summary["table2"][design.name()]["p_ot"], Value::Null);
        let per_load = &detail["per_load"][0]["positive"];
        assert_eq!(per_load["answer"]["answer"], "not_detected", "{per_load}");
        assert_eq!(per_load["cap"]["size_pct"].as_f64(), Some(0.001));
        assert_eq!(per_load["cap"]["cause"]["cause"], "search_limit");
        let runs = per_load["runs"].as_u64().unwrap();
        assert!((1..=3 * 20).contains(&runs), "{per_load}");
    }
    let md = std::fs::read_to_string(out.join("table2.md")).unwrap();
    assert!(
        md.matches("(not detected; search limit)").count() >= Design::ALL.len(),
        "table2.md:\n{md}"
    );
}

/// Runs a scenario whose identification must fail and returns the error line; checks exit code 1,
/// one line on stderr and nothing left in the output directory.
fn failed_identification(name: &str, source: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write_scenario(dir.path(), name, source);
    let out = dir.path().join("out");
    let output = run_scenario(&scenario, &out, &[]);
    let line = assert_one_line_failure(&output);
    assert!(output.stdout.is_empty(), "a failed run printed results");
    if out.exists() {
        assert!(
            snapshot(&out, None).is_empty(),
            "files left in {}",
            out.display()
        );
        assert!(entries_with_prefix(&out, STAGING_PREFIX).is_empty());
    }
    line
}

/// Identification failures name the signal, the stage and the cause, with exit code 1 and one
/// stderr line: without excitation and input noise a single-load record has a constant input (the
/// normalisation names it); over three loads the inputs follow the schedule, so their lagged
/// columns are collinear (the rank test names the output, now by name, and the column).
#[test]
fn failed_identification_names_the_signal_and_cause() {
    let no_excitation = edit(TINY, r#"excitation = "prbs""#, r#"excitation = "none""#);
    let no_excitation = edit(
        &no_excitation,
        "[programme]",
        "[noise.sigma]\nalpha = 0.0\nm_f = 0.0\n\n[programme]",
    );
    let single_load = edit(
        &no_excitation,
        "[records.identification]\nloads_pct = [100.0, 75.0, 50.0]",
        "[records.identification]\nloads_pct = [75.0]",
    );
    let line = failed_identification("single.toml", &single_load);
    for needed in ["identification", "alpha", "is constant"] {
        assert!(line.contains(needed), "`{needed}` missing from: {line}");
    }
    let line = failed_identification("three.toml", &no_excitation);
    for needed in [
        "identifying the regional ARMAX model",
        "output 0 is p_ic",
        "rank-deficient regressor for output 0",
        "because",
    ] {
        assert!(line.contains(needed), "`{needed}` missing from: {line}");
    }
    eprintln!("identification failures: {line}");
}
