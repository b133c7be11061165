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
mod atomic;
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

use crate::health::classify::dataset::{Design, Measurement};
use crate::units::{fraction_to_pct, pct_to_fraction};
use clap::{Parser, Subcommand};
use exit::watched;
use record::RecordArgs;
use std::path::PathBuf;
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
    Tui {
        /// Scenario file (TOML); the built-in default scenario if omitted.
        scenario: Option<PathBuf>,
        /// Draw this many frames, then quit and print frame and step rates (a benchmark).
        #[arg(long, value_name = "N")]
        bench_frames: Option<u64>,
        /// Start as fast as possible instead of in real time.
        #[arg(long)]
        max: bool,
        /// Start with cycles running back to back (extend, retract, ...).
        #[arg(long)]
        continuous: bool,
        /// Ring the terminal bell when an alarm rises.
        #[arg(long)]
        bell: bool,
        /// Judge the twin against this fitted unit model too (from `ema-twin fit` on Iq traces).
        #[arg(long, value_name = "UNIT.toml")]
        nominal: Option<PathBuf>,
        #[command(flatten)]
        rec: RecordArgs,
    },
    /// Run a scenario headless, as fast as the machine allows, and print its summary.
    Run {
        /// Scenario file (TOML); the built-in default scenario if omitted.
        scenario: Option<PathBuf>,
        /// Write the time series to this CSV file (atomically).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// One CSV row every N control periods (overrides the scenario's output.csv_every).
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=crate::scenario::MAX_EVERY))]
        every: Option<u64>,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        rec: RecordArgs,
    },
    /// Run every scenario that states expectations (folders recursively, in parallel) and report
    /// which held; exits 1 if any failed.
    Check {
        /// Scenario files or folders (default: scenarios/).
        paths: Vec<PathBuf>,
        /// Also write the results as JUnit XML to this file (atomically).
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
        /// Worker threads (0 = one per core; at most 256).
        #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=256))]
        jobs: u16,
        /// List every expectation, not only the failed ones.
        #[arg(long, short)]
        verbose: bool,
    },
    /// Run every cell of the paper's Tables 4-10 and compare with the published values.
    Reproduce {
        /// Print the comparison as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Generate the health-state dataset of the paper's Table 3 (parallel, deterministic), or
    /// one shard of it; `dataset merge` joins shards.
    #[command(args_conflicts_with_subcommands = true)]
    Dataset {
        #[command(subcommand)]
        action: Option<DatasetAction>,
        /// Output CSV (written atomically).
        #[arg(long, default_value = "dataset.csv")]
        out: PathBuf,
        /// Write only shard K of M (0-based: 0/4 is the first of four): its contiguous range of
        /// the rows, the same bytes as in the whole file, and a manifest beside it
        /// (OUT.manifest.json) for `dataset merge`.
        #[arg(long, value_name = "K/M", value_parser = parse_shard)]
        shard: Option<crate::health::classify::dataset::Shard>,
        /// Number of runs.
        #[arg(long, default_value_t = crate::health::classify::dataset::DEFAULT_RUNS, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1_000_000))]
        runs: usize,
        /// Seed of the condition draws.
        #[arg(long, default_value_t = crate::health::classify::dataset::DEFAULT_SEED)]
        seed: u64,
        /// Worker threads (0 = one per core; at most 256).
        #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=256))]
        jobs: u16,
        /// Demand speeds: the paper's three, or drawn over the 250-3000 rpm envelope.
        #[arg(long, value_enum, default_value_t = SpeedsArg::Paper)]
        speeds: SpeedsArg,
        /// Measure with ideal, noise-free sensors instead of a servo drive's (docs/dataset.md).
        #[arg(long)]
        ideal: bool,
        /// Unit-to-unit spread of every friction coefficient, +- percent of nominal (0-50).
        #[arg(long, default_value_t = fraction_to_pct(crate::health::classify::dataset::UNIT_SPREAD), value_parser = parse_unit_spread)]
        unit_spread_pct: f64,
    },
    /// Cross-validate k-NN on a dataset (paper protocol and improved), or classify the paper's queries.
    Classify {
        /// Dataset CSV (default: the shipped assets/dataset.csv).
        #[arg(long)]
        data: Option<PathBuf>,
        /// Neighbourhood size.
        #[arg(long, default_value_t = 1, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
        k: usize,
        /// Neighbourhood size of the improved protocol (31: what nested cross-validation chooses most on the shipped design; `--nested` chooses it per fold).
        #[arg(long, default_value_t = 31, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
        k_improved: usize,
        /// Cross-validation folds.
        #[arg(long, default_value_t = 10)]
        folds: usize,
        /// Fold seeds: accuracy is the mean and standard deviation over seeds 1 to N.
        #[arg(long, default_value_t = 20, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
        seeds: usize,
        /// How a tied vote is broken.
        #[arg(long, value_enum, default_value_t = TieArg::Smallest)]
        tie: TieArg,
        /// Classify the paper's Table 11 queries for k = 1, 2, 3, 5, 10 instead.
        #[arg(long)]
        queries: bool,
        /// Write each protocol's confusion matrix and the Figure 21 scatter as SVG into this folder.
        #[arg(long, value_name = "DIR")]
        plots: Option<PathBuf>,
        /// Also cross-validate a random forest on each protocol's features, on the same folds.
        #[arg(long)]
        forest: bool,
        /// Also cross-validate the improved protocol with its k chosen in each fold by an inner
        /// 5-fold cross-validation on the training rows (k in 1, 3, 5, 7, 9, 11, 15, 21).
        #[arg(long)]
        nested: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Write the paper's result figures (12, 14, 15, 19, 20, 21, 22) as SVG, each with its data as CSV.
    Figures {
        /// Output folder (created if missing).
        dir: PathBuf,
    },
    /// Analyse a recorded or measured trace CSV (e.g. `run --csv` output) with the health pipeline: verdict over time, detectors, residuals, identified friction.
    Analyse {
        /// Trace CSV: time_s; iq_a (or ia_a, ib_a with theta_e_rad) or current_a; speed_meas_rpm or speed_rpm, or position_m; optionally speed_demand_rpm or position_demand_m, axial_load_n, current_limited (docs/traces.md). Several with --batch.
        #[arg(required = true, num_args = 1..)]
        traces: Vec<PathBuf>,
        /// Analyse every trace given, in parallel, one result row each, to --out (CSV, or Parquet for a .parquet name).
        #[arg(long, requires = "out", conflicts_with_all = ["nominal", "json"])]
        batch: bool,
        /// The results of --batch.
        #[arg(long, value_name = "FILE", requires = "batch")]
        out: Option<PathBuf>,
        /// Worker threads of --batch (0 = one per core; at most 256).
        #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=256))]
        jobs: u16,
        /// Take the nominal parameters from this scenario file (default: the built-in ones).
        #[arg(long, value_name = "FILE", conflicts_with = "nominal")]
        scenario: Option<PathBuf>,
        /// Judge against this fitted unit model (from `ema-twin fit`) instead of the paper actuator's.
        #[arg(long, value_name = "UNIT.toml")]
        nominal: Option<PathBuf>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Fit a unit's nominal model to its healthy trace CSVs (docs/real-data.md), for `analyse --nominal`.
    Fit {
        /// Healthy traces of one unit (the format of `analyse`).
        #[arg(required = true)]
        traces: Vec<PathBuf>,
        /// The unit model to write (TOML).
        #[arg(long, value_name = "UNIT.toml")]
        out: PathBuf,
        /// Print the fit as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Convert a rig's published data into one trace CSV per cycle, with an index of their metadata.
    Import {
        /// The data's format.
        #[arg(value_enum)]
        format: ImportFormat,
        /// Folder holding the rig's files (for cranfield: normal.csv, spalling1.csv, ...).
        dir: PathBuf,
        /// Folder to write the traces and index.csv into (created; must not hold them already).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// The real-data benchmark: fit on healthy tests, judge held-out and faulty cycles, diagnose the fault family (docs/real-data.md).
    Validate {
        /// The data's format.
        #[arg(value_enum)]
        format: ImportFormat,
        /// Folder holding the rig's files.
        dir: PathBuf,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Measure the model-based health monitor: false alarms over the realistic healthy units, detection delays and verdicts over a grid of faults (docs/health.md).
    Monitor {
        /// Dataset runs whose healthy units are tried (a third of them are healthy).
        #[arg(long, default_value_t = 300, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(3..=100000))]
        runs: usize,
        /// Dataset seed.
        #[arg(long, default_value_t = crate::health::classify::dataset::DEFAULT_SEED)]
        seed: u64,
        /// Print one JSON object with every trial.
        #[arg(long)]
        json: bool,
    },
    /// Time the paper's 3000 rpm, 20 s cycle on one core.
    Bench {
        /// Runs to time; the fastest is reported.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
        repeat: u32,
        /// Print the result as one JSON object.
        #[arg(long)]
        json: bool,
    },
}

/// A rig's published data format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ImportFormat {
    /// The Cranfield linear-actuator rig (CORD record 5097649, per-state CSV tables).
    Cranfield,
}

/// What `dataset` does besides generating.
#[derive(Debug, Subcommand)]
enum DatasetAction {
    /// Join shards written by `dataset --shard` into the whole dataset, after checking that
    /// their manifests agree and cover every run once.
    Merge {
        /// The shards' CSV files, each with its manifest beside it, in any order.
        #[arg(required = true, num_args = 1..)]
        parts: Vec<PathBuf>,
        /// Output CSV (written atomically, with its manifest).
        #[arg(long)]
        out: PathBuf,
    },
}

/// `--shard` of `dataset`.
fn parse_shard(text: &str) -> Result<crate::health::classify::dataset::Shard, String> {
    crate::health::classify::dataset::Shard::parse(text)
}

/// `--speeds` of `dataset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SpeedsArg {
    /// The paper's 500, 1500 and 3000 rpm.
    Paper,
    /// Drawn over the 250-3000 rpm envelope.
    Envelope,
}

impl From<SpeedsArg> for crate::health::classify::dataset::Speeds {
    fn from(a: SpeedsArg) -> Self {
        match a {
            SpeedsArg::Paper => Self::Paper,
            SpeedsArg::Envelope => Self::Envelope,
        }
    }
}

/// `--unit-spread-pct` of `dataset`: a finite percentage within 0 to
/// [`MAX_UNIT_SPREAD`](crate::health::classify::dataset::MAX_UNIT_SPREAD).
fn parse_unit_spread(s: &str) -> Result<f64, String> {
    let max = fraction_to_pct(crate::health::classify::dataset::MAX_UNIT_SPREAD);
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number (allowed: 0 to {max} %)"))?;
    if !(0.0..=max).contains(&v) {
        return Err(format!("{v} % is outside the allowed 0 to {max} %"));
    }
    Ok(v)
}

/// `--tie` of `classify`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum TieArg {
    /// MATLAB's default: the tied class whose name sorts first.
    Smallest,
    /// The tied class of the nearest neighbour.
    Nearest,
}

impl From<TieArg> for crate::health::classify::knn::TieRule {
    fn from(a: TieArg) -> Self {
        match a {
            TieArg::Smallest => Self::Smallest,
            TieArg::Nearest => Self::Nearest,
        }
    }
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
        Some(Command::Tui { scenario, bench_frames, max, continuous, bell, nominal, rec }) => {
            tui::cmd_tui(scenario, bench_frames, max, continuous, bell, nominal, &rec)
        }
        Some(Command::Run { scenario, csv, every, json, rec }) => {
            run::cmd_run(scenario, csv, every, json, &rec)
        }
        Some(Command::Check { paths, junit, jobs, verbose }) => {
            check::cmd_check(&paths, junit.as_deref(), usize::from(jobs), verbose)
        }
        Some(Command::Reproduce { json }) => watched(|| reproduce::cmd_reproduce(json)),
        Some(Command::Bench { repeat, json }) => watched(|| bench::cmd_bench(repeat, json)),
        Some(Command::Analyse { traces, batch, out, jobs, scenario, nominal, json }) => {
            watched(|| match (batch, out) {
                (true, Some(out)) => batch::cmd_batch(&traces, scenario.as_deref(), &out, usize::from(jobs)),
                _ => match traces.as_slice() {
                    [trace] => analyse::cmd_analyse(trace, scenario.as_deref(), nominal.as_deref(), json),
                    _ => Err(format!(
                        "{} traces given: analyse takes one, or many with --batch --out FILE",
                        traces.len()
                    )
                    .into()),
                },
            })
        }
        Some(Command::Fit { traces, out, json }) => watched(|| fit::cmd_fit(&traces, &out, json)),
        Some(Command::Import { format: ImportFormat::Cranfield, dir, out }) => {
            watched(|| import::cmd_import_cranfield(&dir, &out))
        }
        Some(Command::Validate { format: ImportFormat::Cranfield, dir, json }) => {
            watched(|| validate::cmd_validate_cranfield(&dir, json))
        }
        Some(Command::Monitor { runs, seed, json }) => watched(|| monitor::cmd_monitor(runs, seed, json)),
        Some(Command::Figures { dir }) => watched(|| figures::cmd_figures(&dir)),
        Some(Command::Dataset { action: Some(DatasetAction::Merge { parts, out }), .. }) => {
            watched(|| merge::cmd_merge(&parts, &out))
        }
        Some(Command::Dataset {
            action: None,
            out,
            shard,
            runs,
            seed,
            jobs,
            speeds,
            ideal,
            unit_spread_pct,
        }) => watched(|| {
            let measurement = if ideal { Measurement::Ideal } else { Measurement::Realistic };
            let unit_spread = pct_to_fraction(unit_spread_pct);
            let design = Design { runs, seed, speeds: speeds.into(), measurement, unit_spread };
            dataset::cmd_dataset(&out, &design, usize::from(jobs), shard)
        }),
        Some(Command::Classify {
            data,
            k,
            k_improved,
            folds,
            seeds,
            tie,
            queries,
            plots,
            forest,
            nested,
            json,
        }) => watched(|| {
            classify::cmd_classify(&classify::ClassifyArgs {
                data,
                k,
                k_improved,
                folds,
                seeds,
                tie: tie.into(),
                queries,
                plots,
                forest,
                nested,
                json,
            })
        }),
    };
    exit::status(result)
}
