//! The loader's work estimate against the work a run does (issue 11): `scenario::limits::Work`
//! counts the plant samples a scenario will simulate, per control mode, `gtfdd check` refuses a
//! scenario whose count exceeds `MAX_PLANT_SAMPLES`, and the pipeline checks again with each
//! cell's record length once its observers are designed. For the limit to mean what it says, the
//! estimate at the cell's record length (`limits::cell_work`) must be what the pipeline then
//! simulates (counted by `PlantSetup`, per timed stage): within 10 % for every stage without a
//! search, and an upper bound for the minimal detectable fault searches (their length depends on
//! where the answer lies). On small scenarios in open and closed loop, with actuator searches
//! (both signs, the physical boundary), explicit fault runs, a regime study, process
//! disturbances, and the isolation and detection studies.

mod common;

use common::{TINY, edit};
use runner::pipeline::{self, Context, Silent};
use runner::results::Layout;
use runner::results::StageTime;
use runner::scenario::limits::{Stage, Work, cell_work};
use runner::scenario::parse;

/// Largest relative difference between the estimate and the count.
const REL_TOL: f64 = 0.10;

/// The tiny protocol with an actuator in the Table-2 search.
fn with_actuator(source: &str) -> String {
    edit(
        source,
        "signals = [\"p_ot\"]",
        "signals = [\"p_ot\", \"alpha\"]",
    )
}

/// The pipeline's stages (timing names) that simulate what `stage` counts.
fn simulated_in(stage: Stage) -> &'static [&'static str] {
    match stage {
        Stage::SignalMeans => &["plant and signal means"],
        Stage::Records => &["identification"],
        Stage::Trajectories => &["test and calibration trajectories"],
        // One timed stage holds both.
        Stage::Calibration | Stage::FalseAlarms => &["thresholds and false alarms"],
        Stage::Table2 => &["table 2", "table 2 recordings"],
        Stage::FaultRuns => &["fault runs"],
        Stage::Isolation => &["isolation:"],
        Stage::Detection => &["detection:"],
    }
}

/// The plant samples of the timed stages whose names start with one of `prefixes`.
fn counted(timings: &[StageTime], prefixes: &[&str]) -> u64 {
    timings
        .iter()
        .filter(|t| prefixes.iter().any(|p| t.stage.starts_with(p)))
        .map(|t| t.plant_samples)
        .sum()
}

/// Runs `source` and compares, cell by cell and stage by stage, the estimate at the cell's
/// record length with the count: within `REL_TOL` for the stages without a search, at most the
/// bound for the searches. Returns the whole run's a-priori estimate and its count.
fn check(label: &str, source: &str) -> (u128, u64) {
    let scn = parse("work.toml", source).unwrap_or_else(|err| panic!("{label}: {err:#}"));
    let results = pipeline::run(&scn, &Silent).unwrap_or_else(|err| panic!("{label}: {err:#}"));
    let plan = pipeline::plan(&scn);
    let mut report = Vec::new();
    let mut failures = Vec::new();
    for (cell, result) in plan.iter().zip(&results.cells) {
        let mut stages = cell_work(&scn, cell, result.layout.n_samples);
        // Calibration and false alarms are timed as one stage.
        let merged = stages
            .iter()
            .filter(|(s, _)| matches!(s, Stage::Calibration | Stage::FalseAlarms))
            .map(|(_, x)| x.plant)
            .sum::<u128>();
        stages.retain(|(s, _)| *s != Stage::FalseAlarms);
        for (stage, samples) in &stages {
            let estimated = if *stage == Stage::Calibration {
                merged
            } else {
                samples.plant
            };
            let simulated = u128::from(counted(&result.timings, simulated_in(*stage)));
            report.push(format!(
                "noise x{} process x{}, {}: estimated {estimated}, simulated {simulated}",
                cell.noise_scale,
                cell.process_scale,
                stage.name()
            ));
            let ok = if stage.is_bound() {
                simulated <= estimated
            } else {
                (estimated as f64 - simulated as f64).abs() <= REL_TOL * simulated as f64
            };
            if !ok {
                failures.push(report.last().cloned().unwrap_or_default());
            }
        }
        // Every sample of the cell is in one of the counted stages.
        let in_stages: u64 = result.timings.iter().map(|t| t.plant_samples).sum();
        assert_eq!(in_stages, result.plant_samples, "{label}: uncounted stage");
    }
    let shared = counted(&results.timings, simulated_in(Stage::SignalMeans));
    let work = Work::of(&scn);
    let means = work
        .stages
        .iter()
        .find(|(s, _)| *s == Stage::SignalMeans)
        .map_or(0, |(_, x)| x.plant);
    assert_eq!(u128::from(shared), means, "{label}: the signal means");
    // `cargo test --test work -- --nocapture` shows every stage.
    eprintln!("{label}:\n{}", report.join("\n"));
    assert!(
        failures.is_empty(),
        "{label}: {}\nevery stage:\n{}",
        failures.join("\n"),
        report.join("\n")
    );
    (work.plant_samples(), results.plant_samples)
}

#[test]
fn open_loop_estimate_is_the_simulated_work() {
    let source = with_actuator(TINY);
    let (estimated, simulated) = check("open loop", &source);
    // The per-cell stages scale with the cells: a regime study of two more noise scales.
    let regimes = edit(
        &source,
        "[[faults]]",
        "[regimes]\nnoise_scales = [0.5, 1.0, 2.0]\n\n[[faults]]",
    );
    let (estimated_3, simulated_3) = check("open loop, three noise scales", &regimes);
    assert!(estimated_3 > estimated && simulated_3 > simulated);
}

#[test]
fn closed_loop_estimate_is_the_simulated_work() {
    let closed = edit(
        &with_actuator(TINY),
        "control = \"open_loop\"",
        "control = \"closed_loop\"",
    );
    let (_, simulated) = check("closed loop", &closed);
    // Closed loop simulates every seed: far more than the open loop's trajectories.
    let (_, open) = check("open loop", &with_actuator(TINY));
    assert!(simulated > 5 * open, "closed {simulated} vs open {open}");
}

#[test]
fn process_disturbances_make_every_seed_a_plant_run() {
    let source = edit(
        &with_actuator(TINY),
        "[[faults]]",
        "[regimes]\nnoise_scales = [1.0]\nprocess_scales = [0.0, 1.0]\n\n[[faults]]",
    );
    check("open loop with a process-disturbance cell", &source);
}

#[test]
fn isolation_and_detection_studies_are_counted() {
    // The signature scheme's firing thresholds need 80 calibration records at P_fa = 0.05.
    let more_seeds = edit(
        &with_actuator(TINY),
        "seeds = 60\nexcitation_realisations",
        "seeds = 80\nexcitation_realisations",
    );
    let source = edit(
        &more_seeds,
        "[[faults]]",
        "[isolation]\nsize_multiples = [2.0]\nwindow_secs = 10.0\n\n\
         [detection]\nfar_hours = 0.2\n\n[[faults]]",
    );
    let scn = parse("work.toml", &source).unwrap();
    let work = Work::of(&scn);
    for stage in [Stage::Isolation, Stage::Detection] {
        assert!(
            work.stages
                .iter()
                .any(|(s, samples)| *s == stage && samples.plant > 0),
            "{} not counted",
            stage.name()
        );
    }
    check("open loop with isolation and detection", &source);
}

#[test]
fn the_pipeline_refuses_a_cell_whose_records_outgrow_the_limit() {
    let scn = parse("work.toml", &with_actuator(TINY)).unwrap();
    let ctx = Context::new(&scn).unwrap();
    let plan = pipeline::plan(&scn);
    let main = plan.iter().find(|c| c.main).unwrap();
    let layout = |n_samples: usize| Layout {
        t0_idx: n_samples - 400,
        onset_idx: n_samples - 200,
        horizon_samples: 200,
        n_samples,
    };
    // The file's own length fits; a transient lengthened to 3 x 10^7 samples does not.
    pipeline::within_plant_budget(&ctx, main, &layout(500)).unwrap();
    let err = pipeline::within_plant_budget(&ctx, main, &layout(30_000_000)).unwrap_err();
    let message = format!("{err:#}");
    for fragment in [
        "the test records have 30000000 samples (the file's 500 with its own transient)",
        "above the limit of 2000000000",
    ] {
        assert!(message.contains(fragment), "{message}");
    }
}
