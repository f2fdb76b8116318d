//! `gtfdd`: run, check and simulate gas-turbine fault-detection scenarios.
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
    /// Simulate one record of a scenario and export it as CSV.
    Simulate {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// Output CSV file.
        #[arg(long)]
        csv: PathBuf,
        /// Which record.
        #[arg(long, value_enum, default_value_t = RecordArg::Identification)]
        record: RecordArg,
        /// For `--record test`: the `[[faults]]` entry to inject (fault-free without it).
        #[arg(long)]
        fault: Option<String>,
        /// For `--record test`: the test load in % (default: the fault's, or the first test load).
        #[arg(long)]
        load_pct: Option<f64>,
        /// Noise seed index.
        #[arg(long, default_value_t = 0)]
        seed_idx: u64,
    },
    /// List the plant parameters that `[plant.params]` can override.
    Params,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum RecordArg {
    /// The identification record.
    Identification,
    /// The validation record.
    Validation,
    /// A test record (steady load, optionally with a fault).
    Test,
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
                "a command is required: run, merge, check, simulate or params".to_owned()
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
            fault,
            load_pct,
            seed_idx,
        } => {
            let which = match record {
                RecordArg::Identification => runner::app::RecordChoice::Identification,
                RecordArg::Validation => runner::app::RecordChoice::Validation,
                RecordArg::Test => runner::app::RecordChoice::Test { fault, load_pct },
            };
            runner::app::simulate_csv(&scenario, &csv, &which, seed_idx)
        }
        Command::Params => {
            print!("{}", runner::app::params_table());
            Ok(())
        }
    }
}
