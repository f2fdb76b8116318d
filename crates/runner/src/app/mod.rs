//! The commands of the `gtfdd` binary as library functions: `run`, `check`, `simulate`, `params`,
//! plus the error and panic reporting of the command line. This is the one layer that reads the
//! inputs, drives the pipeline, renders and writes the outputs, and talks to the terminal.

pub mod console;
pub mod shard;

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use turbine::{PlantSpec, Record, ResolvedFault, SignalMeans};

use self::console::Console;
use crate::output::{Staging, stage_all, write_atomic};
use crate::plant::PlantSetup;
use crate::scenario::{self, FaultRun, Scenario};
use crate::seeds::{Stream, derive};
use crate::{faults, pipeline, report};

/// Installs a panic hook that turns an unexpected panic into one bug-report line on stderr instead
/// of Rust's panic message (a panic is always a bug of gtfdd, never a user error).
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let message = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown cause".to_owned());
        let location = info
            .location()
            .map_or_else(String::new, |l| format!(" at {}:{}", l.file(), l.line()));
        eprintln!(
            "gtfdd: internal error (a bug, please report it): {}{location}",
            message.replace('\n', " ")
        );
    }));
}

/// An error chain as one line: `outer: inner: cause`.
#[must_use]
pub fn one_line(err: &anyhow::Error) -> String {
    format!("{err:#}").replace('\n', " ")
}

/// Loads and validates a scenario file.
pub fn load(path: &Path) -> anyhow::Result<Scenario> {
    Ok(scenario::load(path)?)
}

/// `gtfdd check`: validates a scenario and describes what it would run.
pub fn check(path: &Path) -> anyhow::Result<String> {
    let scn = load(path)?;
    let mut text = format!("{}: scenario `{}` is valid", path.display(), scn.name);
    let _ = write!(
        text,
        "\n  identification record: {} samples; validation record: {} samples",
        scn.identification_record.n_samples(),
        scn.validation_record.n_samples()
    );
    let _ = write!(
        text,
        "\n  test records: {} loads x {} samples, {} seeds; calibration: {} seeds; false-alarm check: {} seeds",
        scn.test.loads_pct.len(),
        scn.test.n_samples(),
        scn.test.seeds,
        scn.calibration.seeds,
        scn.test.false_alarm_seeds
    );
    if let Some(mdf) = &scn.mdf {
        let names: Vec<&str> = mdf.signals.iter().map(|s| s.name()).collect();
        let _ = write!(text, "\n  Table 2 over {}", names.join(", "));
    }
    if let Some(scales) = &scn.regimes {
        let _ = write!(text, "\n  regime study at noise scales {scales:?}");
    }
    let _ = write!(text, "\n  explicit faults: {}", scn.faults.len());
    Ok(text)
}

/// `gtfdd run`: runs a scenario and writes its outputs into `out_dir` (all-or-nothing).
pub fn run(path: &Path, out_dir: &Path, progress: bool) -> anyhow::Result<()> {
    let scn = load(path)?;
    let started = Instant::now();
    let console = Console::new(progress);
    // The staging directory exists while the run computes: an unwritable output directory fails
    // before the run, and a killed run leaves it for the next run to remove.
    let staging = Staging::new(out_dir)?;
    let results = pipeline::run(&scn, &console)?;
    write_results(&scn, path, &results, staging, &console, started)
}

/// Renders `results` and writes every output file through `staging` (all-or-nothing), then prints
/// the console summary. `started` is when the computation began (for the timing object).
pub fn write_results(
    scn: &Scenario,
    path: &Path,
    results: &crate::results::RunResults,
    mut staging: Staging,
    console: &Console,
    started: Instant,
) -> anyhow::Result<()> {
    let total_secs = started.elapsed().as_secs_f64();
    let report_start = Instant::now();
    let out_dir = staging.out_dir().to_path_buf();
    let artifacts = report::render(scn, path, results, total_secs)?;
    stage_all(&mut staging, &artifacts)?;
    let written = staging.commit()?;
    pipeline::Progress::note(
        console,
        &format!(
            "wrote {} files to {} in {:.1} s (reports {:.1} s)",
            written.len(),
            out_dir.display(),
            started.elapsed().as_secs_f64(),
            report_start.elapsed().as_secs_f64()
        ),
    );
    println!("{}", report::console_summary(scn, results));
    Ok(())
}

/// Which record `gtfdd simulate` exports.
#[derive(Debug, Clone)]
pub enum RecordChoice {
    /// The identification record.
    Identification,
    /// The validation record.
    Validation,
    /// A test record, optionally with one of the scenario's faults.
    Test {
        /// Name of the `[[faults]]` entry.
        fault: Option<String>,
        /// Test load, %.
        load_pct: Option<f64>,
    },
}

/// `gtfdd simulate`: simulates one record (noise seed `seed_idx`) and writes it as CSV.
pub fn simulate_csv(
    path: &Path,
    csv_path: &Path,
    which: &RecordChoice,
    seed_idx: u64,
) -> anyhow::Result<()> {
    let scn = load(path)?;
    let setup = PlantSetup::new(&scn)?;
    let sigmas = setup.noise(&scn.noise, 1.0)?;
    let (record, names) = match which {
        RecordChoice::Identification | RecordChoice::Validation => {
            let (programme_cfg, excitation, noise) =
                if matches!(which, RecordChoice::Identification) {
                    (
                        &scn.identification_record,
                        Stream::IdentExcitation,
                        Stream::IdentNoise,
                    )
                } else {
                    (
                        &scn.validation_record,
                        Stream::ValExcitation,
                        Stream::ValNoise,
                    )
                };
            let programme = setup.programme(programme_cfg, derive(scn.seed, excitation, &[]))?;
            let record = turbine::simulate(
                &setup.plant,
                &programme,
                &setup.disturbances,
                &[],
                &sigmas,
                derive(scn.seed, noise, &[seed_idx]),
                &setup.settings,
            )
            .context("simulating the record")?;
            (record, Vec::new())
        }
        RecordChoice::Test { fault, load_pct } => {
            let fault_run: Option<&FaultRun> = match fault {
                None => None,
                Some(name) => Some(scn.faults.iter().find(|f| &f.name == name).with_context(
                    || {
                        let known: Vec<&str> = scn.faults.iter().map(|f| f.name.as_str()).collect();
                        format!(
                            "the scenario has no fault named `{name}` (known: {})",
                            known.join(", ")
                        )
                    },
                )?),
            };
            let load = load_pct
                .or(fault_run.map(|f| f.load_pct))
                .unwrap_or_else(|| scn.test.loads_pct.first().copied().unwrap_or(100.0));
            if !(20.0..=100.0).contains(&load) {
                anyhow::bail!("--load-pct must lie in [20, 100], got {load}");
            }
            let means = reference_means(&scn, &setup)?;
            let resolved: Vec<ResolvedFault> = match fault_run {
                None => Vec::new(),
                Some(run) => {
                    let size = faults::sizes(run).first().copied().unwrap_or_default();
                    let start = scn.test.transient_secs;
                    vec![faults::resolve(
                        run,
                        size,
                        start + run.onset_secs,
                        run.end_secs.map(|e| start + e),
                        &means,
                    )?]
                }
            };
            let duration = scn.test.n_samples() as f64 * scenario::SAMPLE_SECS;
            let programme = setup.steady_programme(
                load,
                duration,
                derive(scn.seed, Stream::TestExcitation, &[0]),
            )?;
            let record = turbine::simulate(
                &setup.plant,
                &programme,
                &setup.disturbances,
                &resolved,
                &sigmas,
                derive(scn.seed, Stream::TestNoise, &[0, seed_idx]),
                &setup.settings,
            )
            .context("simulating the test record")?;
            (
                record,
                fault_run.map(|f| vec![f.name.clone()]).unwrap_or_default(),
            )
        }
    };
    write_atomic(csv_path, &record_csv(&record, &names)?)
        .with_context(|| format!("writing {}", csv_path.display()))
}

/// The means that "% of the signal mean" refers to (see [`pipeline::records::reference_means`]).
pub fn reference_means(scn: &Scenario, setup: &PlantSetup) -> anyhow::Result<SignalMeans> {
    pipeline::records::reference_means(scn, setup)
}

fn record_csv(record: &Record, fault_names: &[String]) -> anyhow::Result<Vec<u8>> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["time_secs".to_owned(), "load_pct".to_owned()];
    for name in turbine::INPUT_NAMES {
        header.push(format!("{name}_cmd"));
    }
    for name in turbine::INPUT_NAMES {
        header.push(format!("{name}_meas"));
    }
    for name in turbine::OUTPUT_NAMES {
        header.push(format!("{name}_true"));
    }
    for name in turbine::OUTPUT_NAMES {
        header.push(format!("{name}_meas"));
    }
    for name in fault_names {
        header.push(format!("fault_{name}"));
    }
    writer.write_record(&header)?;
    for k in 0..record.time_secs.len() {
        let mut row = vec![
            record.time_secs[k].to_string(),
            (100.0 * record.load_pu[k]).to_string(),
        ];
        row.extend(record.commanded_inputs.iter().map(|col| col[k].to_string()));
        row.extend(record.measured_inputs.iter().map(|col| col[k].to_string()));
        row.extend(record.true_outputs.iter().map(|col| col[k].to_string()));
        row.extend(record.measured_outputs.iter().map(|col| col[k].to_string()));
        row.extend(
            record
                .fault_active
                .iter()
                .map(|col| u8::from(col[k]).to_string()),
        );
        writer.write_record(&row)?;
    }
    writer
        .into_inner()
        .map_err(|err| anyhow::anyhow!("formatting the CSV: {err}"))
}

/// `gtfdd params`: the plant parameters, their units, defaults and meaning.
#[must_use]
pub fn params_table() -> String {
    let mut text = format!(
        "{:<28} {:>14} {:<12} {}\n",
        "name", "default", "unit", "meaning"
    );
    for info in PlantSpec::names() {
        let _ = writeln!(
            text,
            "{:<28} {:>14.6e} {:<12} {}",
            info.name, info.default, info.unit, info.doc
        );
    }
    text
}
