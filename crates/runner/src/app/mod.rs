//! The commands of the `gtfdd` binary as library functions: `run`, `check`, `simulate`, `params`,
//! `view`, the measured-data commands `identify`, `diagnose` and `validate`, plus the error and
//! panic reporting of the command line. This is the one layer that reads the
//! inputs, drives the pipeline, renders and writes the outputs, and talks to the terminal.

pub mod console;
pub mod measured;
pub mod shard;
pub mod simulate;
pub mod view;

pub use self::measured::{diagnose, identify, validate};
pub use self::simulate::{RecordKind, RecordRequest, Simulator, simulate_csv};

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use turbine::{PlantSpec, SignalMeans};

use self::console::Console;
use crate::output::{Staging, stage_all};
use crate::plant::PlantSetup;
use crate::scenario::{self, Scenario};
use crate::{pipeline, report};

pub use self::view::{ViewOptions, view};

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
        "\n  test records: {} loads x at least {} samples (a slow observer lengthens the transient, method.md §5), \
         {} seeds; calibration: {} seeds; false-alarm check: {} seeds",
        scn.test.loads_pct.len(),
        scenario::limits::window_samples(&scn.test),
        scn.test.seeds,
        scn.calibration.seeds,
        scn.test.false_alarm_seeds
    );
    if let Some(mdf) = &scn.mdf {
        let names: Vec<&str> = mdf.signals.iter().map(|s| s.name()).collect();
        let _ = write!(text, "\n  Table 2 over {}", names.join(", "));
    }
    if let Some(regimes) = &scn.regimes {
        let _ = write!(
            text,
            "\n  regime study: noise scales {:?} x process scales {:?} ({} runs of the protocol with the main one)",
            regimes.noise_scales,
            regimes.process_scales,
            crate::scenario::plan::plan(&scn).len()
        );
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

/// The means that "% of the signal mean" refers to (see [`pipeline::records::reference_means`]).
pub fn reference_means(scn: &Scenario, setup: &PlantSetup) -> anyhow::Result<SignalMeans> {
    pipeline::records::reference_means(scn, setup)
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
