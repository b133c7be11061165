//! The command line. With no command, the dashboard on the built-in default scenario.

/// A line on stderr that never ends the process: `eprintln!` panics when stderr is full or
/// gone, and a message about a run must not cost the run.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod analyse;
mod batch;
mod bench;
mod check;
mod classify;
mod dataset;
mod exit;
mod figures;
mod fit;
mod import;
mod input;
mod merge;
mod monitor;
mod out;
mod plots;
mod progress;
mod record;
mod render;
mod reproduce;
mod run;
mod stop;
mod table_files;
mod threads;
pub mod trace;
mod tui;
mod validate;

use clap::{Parser, Subcommand};
use exit::watched;
use record::RecordArgs;
use std::process::ExitCode;

/// Digital twin of an aircraft electromechanical actuator (PMSM + FOC + ballscrew friction).
#[derive(Debug, Parser)]
#[command(name = "ema-twin", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// The operator's dashboard: the twin in real time with fault injection and live health.
    Tui(tui::TuiArgs),
    /// Run a scenario headless, as fast as the machine allows, and print its summary.
    Run(run::RunArgs),
    /// Run every scenario that states expectations (folders recursively, in parallel) and report
    /// which held; exits 1 if any failed.
    Check(check::CheckArgs),
    /// Run every cell of the paper's Tables 4-10 and compare with the published values.
    Reproduce(reproduce::ReproduceArgs),
    /// Generate the health-state dataset of the paper's Table 3 (parallel, deterministic), or
    /// one shard of it; `dataset merge` joins shards.
    #[command(args_conflicts_with_subcommands = true)]
    Dataset(dataset::DatasetArgs),
    /// Cross-validate k-NN on a dataset (paper protocol and improved), or classify the paper's queries.
    Classify(classify::ClassifyArgs),
    /// Write the paper's result figures (12, 14, 15, 19, 20, 21, 22) as SVG, each with its data as CSV.
    Figures(figures::FiguresArgs),
    /// Analyse a recorded or measured trace CSV (e.g. `run --csv` output) with the health pipeline: verdict over time, detectors, residuals, identified friction.
    Analyse(analyse::AnalyseArgs),
    /// Fit a unit's nominal model to its healthy trace CSVs (docs/real-data.md), for `analyse --nominal`.
    Fit(fit::FitArgs),
    /// Convert a rig's published data into one trace CSV per cycle, with an index of their metadata.
    Import(import::ImportArgs),
    /// The real-data benchmark: fit on healthy tests, judge held-out and faulty cycles, diagnose the fault family (docs/real-data.md).
    Validate(validate::ValidateArgs),
    /// Measure the model-based health monitor: false alarms over the realistic healthy units, detection delays and verdicts over a grid of faults (docs/health.md).
    Monitor(monitor::MonitorArgs),
    /// Time the paper's 3000 rpm, 20 s cycle on one core.
    Bench(bench::BenchArgs),
}

/// Runs the command line; the binary's `main`.
pub fn main() -> ExitCode {
    if let Err(e) = threads::check_env() {
        say!("error: {e}");
        return ExitCode::from(2);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        None => tui::cmd_tui(None, None, false, false, false, None, &RecordArgs::none()),
        // These three handle signals themselves (a run closes its outputs, the dashboard its
        // terminal); the rest are watched.
        Some(Command::Tui(a)) => a.exec(),
        Some(Command::Run(a)) => a.exec(),
        Some(Command::Check(a)) => a.exec(),
        Some(Command::Reproduce(a)) => watched(|| a.exec()),
        Some(Command::Bench(a)) => watched(|| a.exec()),
        Some(Command::Analyse(a)) => watched(|| a.exec()),
        Some(Command::Fit(a)) => watched(|| a.exec()),
        Some(Command::Import(a)) => watched(|| a.exec()),
        Some(Command::Validate(a)) => watched(|| a.exec()),
        Some(Command::Monitor(a)) => watched(|| a.exec()),
        Some(Command::Figures(a)) => watched(|| a.exec()),
        Some(Command::Dataset(a)) => watched(|| a.exec()),
        Some(Command::Classify(a)) => watched(|| classify::cmd_classify(&a)),
    };
    exit::status(result)
}
