//! `gtfdd`: run, check and simulate gas-turbine fault-detection scenarios, and identify,
//! diagnose and validate models on measured CSV records.
//!
//! A thin command-line shell over the `runner` library: it parses the arguments, calls the library
//! and turns any error into one line on stderr and a non-zero exit code.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

/// Robust model-based fault detection for an industrial gas turbine: scenario runner.
#[derive(Debug, Parser)]
#[command(name = "gtfdd", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run a scenario and write its tables, figures, JSON and recordings.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output directory.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Hide the progress bars.
        #[arg(long)]
        quiet: bool,
        /// Run only shard K of N (e.g. `--shard 2/8`) and write its part file into `--out`;
        /// `gtfdd merge` joins the parts.
        #[arg(long, value_name = "K/N")]
        shard: Option<runner::app::shard::Shard>,
    },
    /// Merge the part files of a sharded run into exactly the outputs of an unsharded run.
    Merge {
        /// Part files, or directories holding them (`*.gtfdd-part`).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        /// Hide the progress notes.
        #[arg(long)]
        quiet: bool,
    },
    /// Validate a scenario file without running it.
    Check {
        /// The scenario file (TOML).
        scenario: PathBuf,
    },
    /// Simulate one record a run of the scenario uses and export it as CSV.
    ///
    /// The record is the run's own: the same excitation and noise streams, the same test layout
    /// (the transient lengthened to the slowest observer, so the model is identified first for
    /// steady records) and the same fault placement. Options that do not apply to the chosen
    /// record are refused. The CSV has `time_secs`, `load_pct`, `<input>_cmd`, `<input>_meas`,
    /// `<output>_true`, `<output>_meas` and, per fault, `fault_<name>`: the value the fault adds
    /// to its signal at each sample (SI units, 0 where inactive).
    Simulate {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output CSV file.
        #[arg(long)]
        csv: PathBuf,
        /// Which record of the run.
        #[arg(long, value_enum, default_value_t = RecordArg::Identification)]
        record: RecordArg,
        /// Steady records: the test load in % (one of records.test.loads_pct; default: the
        /// fault's load, or the first test load).
        #[arg(long)]
        load_pct: Option<f64>,
        /// Steady records: the seed index (calibration, test or false-alarm seed k; default 0).
        #[arg(long)]
        seed_idx: Option<usize>,
        /// Test records: the `[[faults]]` entry to inject (fault-free without it).
        #[arg(long)]
        fault: Option<String>,
        /// With --fault: which of its sizes (0-based; default 0).
        #[arg(long)]
        size_idx: Option<usize>,
        /// The run's cell, noise axis: 1 (default) or one of the [regimes] noise scales.
        #[arg(long)]
        noise_scale: Option<f64>,
        /// The run's cell, process axis: [plant.process_noise].scale (default) or one of the
        /// [regimes] process scales.
        #[arg(long)]
        process_scale: Option<f64>,
    },
    /// List the plant parameters that `[plant.params]` can override.
    Params,
    /// Open a recording (`.rrd`) in the Rerun viewer found on PATH (version 0.36).
    View {
        /// The recording.
        file: PathBuf,
        /// Serve the web viewer and open it in the browser instead of the native viewer.
        #[arg(long)]
        web: bool,
        /// Open the file even if the viewer's minor version is not the recordings' one.
        #[arg(long)]
        any_version: bool,
    },
    /// Identify a model, design the residual generators, calibrate thresholds and the fault
    /// isolator from measured fault-free CSV records, and write the model file.
    ///
    /// Thresholds are calibrated on held-out fault-free data: the --holdout files, or the last
    /// `calibration.holdout_fraction` of every --data record (COLUMNS.toml `[calibration]`:
    /// disjoint windows, or a moving-block bootstrap of the residuals). The `glr` isolator (a bias
    /// on each input and output) is calibrated on the same data (COLUMNS.toml `[isolation]`).
    /// A record written by `gtfdd simulate --csv` needs no --columns.
    Identify {
        /// A fault-free CSV record to identify from (repeat for several; joined in order).
        #[arg(long = "data", required = true)]
        data: Vec<PathBuf>,
        /// A fault-free CSV record held out for validation and threshold calibration (repeat for
        /// several).
        #[arg(long = "holdout")]
        holdout: Vec<PathBuf>,
        /// The column mapping and settings (COLUMNS.toml).
        #[arg(long)]
        columns: Option<PathBuf>,
        /// The model file to write.
        #[arg(long, default_value = "model.json")]
        out: PathBuf,
    },
    /// Diagnose a CSV record with a model: residuals, alarms with the isolated fault and its size,
    /// figures, a Rerun recording and a one-line verdict. Exit code 0 whether or not a fault is
    /// found.
    Diagnose {
        #[command(flatten)]
        inputs: ModelAndData,
        /// Output directory (residuals.csv, alarms.csv, summary.json, figures/, diagnose.rrd).
        #[arg(long)]
        out: PathBuf,
        /// Skip residuals.csv (the residuals of every sample; most of the time and the disk of a
        /// long record). Alarms, summary, figures and recording are unchanged.
        #[arg(long)]
        no_residuals: bool,
        /// Skip the PNG figures.
        #[arg(long)]
        no_figures: bool,
        /// Skip the Rerun recording.
        #[arg(long)]
        no_recording: bool,
    },
    /// Validate a model on a CSV record: one-step and simulation fit per output and region, and
    /// the whiteness of the one-step errors, as `gtfdd run` reports them.
    Validate {
        #[command(flatten)]
        inputs: ModelAndData,
        /// Also write the validation as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
    },
}

/// The inputs of `diagnose` and `validate`.
#[derive(Debug, clap::Args)]
struct ModelAndData {
    /// The model file (written by `gtfdd identify` or `gtfdd run` as models.json).
    #[arg(long)]
    model: PathBuf,
    /// The CSV record.
    #[arg(long)]
    data: PathBuf,
    /// The column mapping (default: the columns the model was identified from).
    #[arg(long)]
    columns: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum RecordArg {
    /// The identification record.
    Identification,
    /// The validation record (Table 1).
    Validation,
    /// Calibration seed k at a test load (thresholds).
    Calibration,
    /// Test seed k at a test load, fault-free or with a named fault.
    Test,
    /// False-alarm seed k at a test load.
    FalseAlarm,
}

fn main() -> ExitCode {
    runner::app::install_panic_hook();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            use clap::error::ErrorKind;
            if matches!(
                err.kind(),
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion
            ) {
                // Help and version go to stdout.
                let _ = err.print();
                return ExitCode::SUCCESS;
            }
            // A usage error as one line on stderr: the message up to its first blank line.
            let text = err.to_string();
            let cause: Vec<&str> = text
                .lines()
                .take_while(|line| !line.trim().is_empty())
                .map(|line| line.trim().trim_start_matches("error: "))
                .collect();
            let cause = if err.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                "a command is required: run, merge, check, simulate, params, view, identify, diagnose or validate"
                    .to_owned()
            } else {
                cause.join(" ")
            };
            eprintln!("gtfdd: {cause} (see `gtfdd --help`)");
            return ExitCode::from(2);
        }
    };
    match execute(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("gtfdd: {}", runner::app::one_line(&err));
            ExitCode::FAILURE
        }
    }
}

fn execute(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Run {
            scenario,
            out,
            quiet,
            shard: None,
        } => runner::app::run(&scenario, &out, !quiet),
        Command::Run {
            scenario,
            out,
            quiet,
            shard: Some(shard),
        } => runner::app::shard::run_shard(&scenario, shard, &out, !quiet).map(|_| ()),
        Command::Merge { parts, out, quiet } => runner::app::shard::merge(&parts, &out, !quiet),
        Command::Check { scenario } => {
            let summary = runner::app::check(&scenario)?;
            println!("{summary}");
            Ok(())
        }
        Command::Simulate {
            scenario,
            csv,
            record,
            load_pct,
            seed_idx,
            fault,
            size_idx,
            noise_scale,
            process_scale,
        } => {
            use runner::app::RecordKind;
            let kind = match record {
                RecordArg::Identification => RecordKind::Identification,
                RecordArg::Validation => RecordKind::Validation,
                RecordArg::Calibration => RecordKind::Calibration,
                RecordArg::Test => RecordKind::Test,
                RecordArg::FalseAlarm => RecordKind::FalseAlarm,
            };
            let request = runner::app::RecordRequest {
                kind: Some(kind),
                load_pct,
                seed_idx,
                fault,
                size_idx,
                noise_scale,
                process_scale,
            };
            runner::app::simulate_csv(&scenario, &csv, &request)
        }
        Command::Identify {
            data,
            holdout,
            columns,
            out,
        } => {
            println!(
                "{}",
                runner::app::identify(&data, &holdout, columns.as_deref(), &out)?
            );
            Ok(())
        }
        Command::Diagnose {
            inputs:
                ModelAndData {
                    model,
                    data,
                    columns,
                },
            out,
            no_residuals,
            no_figures,
            no_recording,
        } => {
            let outputs = runner::measured::diagnose::DiagnoseOutputs {
                residuals: !no_residuals,
                figures: !no_figures,
                recording: !no_recording,
            };
            println!(
                "{}",
                runner::app::diagnose(&model, &data, columns.as_deref(), &out, outputs)?
            );
            Ok(())
        }
        Command::Validate {
            inputs:
                ModelAndData {
                    model,
                    data,
                    columns,
                },
            json,
        } => {
            print!(
                "{}",
                runner::app::validate(&model, &data, columns.as_deref(), json.as_deref())?
            );
            Ok(())
        }
        Command::Params => {
            print!("{}", runner::app::params_table());
            Ok(())
        }
        Command::View {
            file,
            web,
            any_version,
        } => runner::app::view(&file, runner::app::ViewOptions { web, any_version }),
    }
}
