//! The command line. With no command, the dashboard on the built-in default scenario.

mod analyse;
mod atomic;
mod check;
mod classify;
mod monitor;
mod plots;
mod stop;
pub(crate) mod trace;

use crate::analysis::reproduce::{Reproduction, paper_cycle, reproduce};
use crate::analysis::summary::{Summary, run, run_until};
use crate::health::dataset::{Design, Measurement};
use crate::scenario::Scenario;
use crate::twin::Twin;
use clap::{Parser, Subcommand};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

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
    /// Generate the health-state dataset of the paper's Table 3 (parallel, deterministic).
    Dataset {
        /// Output CSV (written atomically).
        #[arg(long, default_value = "dataset.csv")]
        out: PathBuf,
        /// Number of runs.
        #[arg(long, default_value_t = crate::health::dataset::DEFAULT_RUNS, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1_000_000))]
        runs: usize,
        /// Seed of the condition draws.
        #[arg(long, default_value_t = crate::health::dataset::DEFAULT_SEED)]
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
        #[arg(long, default_value_t = crate::health::dataset::UNIT_SPREAD * 100.0, value_parser = parse_unit_spread)]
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
        /// Neighbourhood size of the improved protocol.
        #[arg(long, default_value_t = 5, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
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
        /// Trace CSV: time_s, iq_a (or ia_a, ib_a with theta_e_rad), speed_meas_rpm or speed_rpm, optionally speed_demand_rpm and current_limited (docs/health.md).
        trace: PathBuf,
        /// Take the nominal parameters from this scenario file (default: the built-in ones).
        #[arg(long, value_name = "FILE")]
        scenario: Option<PathBuf>,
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
        #[arg(long, default_value_t = crate::health::dataset::DEFAULT_SEED)]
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

/// `--speeds` of `dataset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum SpeedsArg {
    /// The paper's 500, 1500 and 3000 rpm.
    Paper,
    /// Drawn over the 250-3000 rpm envelope.
    Envelope,
}

impl From<SpeedsArg> for crate::health::dataset::Speeds {
    fn from(a: SpeedsArg) -> Self {
        match a {
            SpeedsArg::Paper => Self::Paper,
            SpeedsArg::Envelope => Self::Envelope,
        }
    }
}

/// `--unit-spread-pct` of `dataset`: a finite percentage within 0 to
/// [`MAX_UNIT_SPREAD`](crate::health::dataset::MAX_UNIT_SPREAD).
fn parse_unit_spread(s: &str) -> Result<f64, String> {
    let max = crate::health::dataset::MAX_UNIT_SPREAD * 100.0;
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

impl From<TieArg> for crate::health::knn::TieRule {
    fn from(a: TieArg) -> Self {
        match a {
            TieArg::Smallest => Self::Smallest,
            TieArg::Nearest => Self::Nearest,
        }
    }
}

/// Runs the command line; the binary's `main`.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        None => cmd_tui(None, None, false, false, false, &RecordArgs::none()),
        Some(Command::Tui { scenario, bench_frames, max, continuous, bell, rec }) => {
            cmd_tui(scenario, bench_frames, max, continuous, bell, &rec)
        }
        Some(Command::Run { scenario, csv, every, json, rec }) => cmd_run(scenario, csv, every, json, &rec),
        Some(Command::Check { paths, junit, jobs, verbose }) => {
            check::cmd_check(&paths, junit.as_deref(), usize::from(jobs), verbose)
        }
        Some(Command::Reproduce { json }) => watched(|| cmd_reproduce(json)),
        Some(Command::Bench { repeat, json }) => watched(|| cmd_bench(repeat, json)),
        Some(Command::Analyse { trace, scenario, json }) => {
            watched(|| analyse::cmd_analyse(&trace, scenario.as_deref(), json))
        }
        Some(Command::Monitor { runs, seed, json }) => watched(|| monitor::cmd_monitor(runs, seed, json)),
        Some(Command::Figures { dir }) => watched(|| classify::cmd_figures(&dir)),
        Some(Command::Dataset { out, runs, seed, jobs, speeds, ideal, unit_spread_pct }) => watched(|| {
            let measurement = if ideal { Measurement::Ideal } else { Measurement::Realistic };
            let unit_spread = unit_spread_pct / 100.0;
            let design = Design { runs, seed, speeds: speeds.into(), measurement, unit_spread };
            classify::cmd_dataset(&out, &design, usize::from(jobs))
        }),
        Some(Command::Classify { data, k, k_improved, folds, seeds, tie, queries, plots, forest, json }) => {
            watched(|| {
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
                    json,
                })
            })
        }
    };
    match result {
        Ok(code) => code,
        // A reader that closed the pipe early (`| head`) wanted no more: end quietly, with the
        // status a process killed by SIGPIPE would have.
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe) =>
        {
            ExitCode::from(128 + 13)
        }
        Err(e) => {
            // Not eprintln: with the terminal gone, a failed print must not become a panic.
            let _ = writeln!(std::io::stderr(), "error: {e}");
            ExitCode::from(2)
        }
    }
}

type CmdResult = Result<ExitCode, Box<dyn std::error::Error>>;

/// Runs a command that does not poll for signals under a watchdog, installed before it opens
/// any output: a signal removes its temporary files and ends it (docs/robustness.md).
fn watched(command: impl FnOnce() -> CmdResult) -> CmdResult {
    stop::Stop::install()?.watchdog();
    command()
}

/// `--record` / `--connect` / `--record-every`, shared by `run` and `tui`.
#[derive(Debug, Clone, clap::Args)]
struct RecordArgs {
    /// Record the run to this Rerun .rrd file (open it with `rerun FILE.rrd`).
    #[arg(long, value_name = "FILE.rrd")]
    record: Option<PathBuf>,
    /// Stream to a running Rerun viewer (default rerun+http://127.0.0.1:9876/proxy), instead of
    /// or as well as --record.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
    connect: Option<String>,
    /// Record the signals every N control periods (default 10: 1 kHz at 10 kHz).
    #[arg(long, value_name = "N", default_value_t = crate::recording::DEFAULT_EVERY, value_parser = clap::value_parser!(u64).range(1..=crate::scenario::MAX_EVERY))]
    record_every: u64,
}

impl RecordArgs {
    fn none() -> Self {
        Self { record: None, connect: None, record_every: crate::recording::DEFAULT_EVERY }
    }

    fn start(&self, sc: &Scenario) -> Result<Option<crate::recording::Recorder>, Box<dyn std::error::Error>> {
        let opts = crate::recording::RecordOptions {
            file: self.record.clone(),
            connect: self.connect.clone(),
            every: self.record_every,
            start_time_s: None,
        };
        if !opts.enabled() {
            return Ok(None);
        }
        let opts = crate::recording::RecordOptions { start_time_s: source_date_epoch()?, ..opts };
        Ok(Some(crate::recording::Recorder::start(&opts, &sc.name, &sc.config.faults, &sc.config.actions)?))
    }
}

/// `SOURCE_DATE_EPOCH` (whole seconds since the Unix epoch), the reproducible-builds
/// convention for a fixed timestamp: recordings made with it are equal run to run.
fn source_date_epoch() -> Result<Option<i64>, String> {
    let Some(v) = std::env::var_os("SOURCE_DATE_EPOCH") else { return Ok(None) };
    let text = v.to_string_lossy();
    match text.trim().parse::<i64>() {
        Ok(s) if (0..=253_402_300_799).contains(&s) => Ok(Some(s)),
        _ => Err(format!(
            "SOURCE_DATE_EPOCH = \"{}\" is not whole seconds since 1970-01-01 (allowed range 0 to 253402300799, \
             the end of year 9999)",
            crate::scenario::error::printable(&text)
        )),
    }
}

/// The scenario at `path`, or the built-in default.
fn load_scenario(path: Option<&std::path::Path>) -> Result<Scenario, crate::scenario::ScenarioError> {
    path.map_or_else(|| Ok(Scenario::builtin_default()), Scenario::load)
}

fn cmd_run(
    path: Option<PathBuf>,
    csv_path: Option<PathBuf>,
    every: Option<u64>,
    json: bool,
    rec: &RecordArgs,
) -> CmdResult {
    use crate::analysis::alarms::AlarmMonitor;
    // Before any output exists, so that a signal at any moment finds a handler.
    let stop = stop::Stop::install()?;
    let mut outputs: Vec<(&str, &std::path::Path)> = Vec::new();
    if let Some(c) = csv_path.as_deref() {
        outputs.push(("--csv", c));
    }
    if let Some(r) = rec.record.as_deref() {
        outputs.push(("--record", r));
    }
    atomic::check_outputs(path.as_deref().as_slice(), &outputs)?;
    let scenario = load_scenario(path.as_deref())?;
    let every = every.unwrap_or(scenario.output.csv_every);
    let mut twin = Twin::new(scenario.config.clone());
    let mut writer = csv_path.as_deref().map(trace::TraceCsv::create).transpose()?;
    let mut recorder = rec.start(&scenario)?;
    // The health pipeline of the dashboard (k-NN and monitor against the scenario's nominal
    // parameters); the recording carries it and the alarms, as the dashboard shows them.
    let training = crate::health::dataset::envelope_dataset();
    let mut health =
        crate::health::pipeline::HealthPipeline::new(twin.params(), twin.sample_time_s(), &training);
    let mut report = crate::health::monitor::MonitorReport::default();
    let mut alarms = AlarmMonitor::new(twin.sample_time_s());
    // Friction identified from what the drive measures, as the health layer does.
    let p = twin.params();
    let mut features = crate::health::features::FeatureExtractor::new(
        scenario.windows,
        twin.sample_time_s(),
        p.motor.torque_constant_nm_per_a(),
        crate::model::mechanics::total_inertia_kg_m2(&p.motor, &p.ballscrew),
    );
    let summary = run_until(&mut twin, scenario.duration_s, scenario.windows, stop.flag(), |s| {
        features.push(s.t_s, s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y);
        health.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y, s.current_limited);
        let verdict = health.verdict();
        report.push(s.t_s, health.monitor(), &verdict);
        if let Some(w) = &mut writer {
            w.row(s, every);
        }
        if let Some(r) = &mut recorder {
            let flags = alarms.push(s);
            r.sample(s.t_s, s, &flags, Some(health.live()));
            r.monitor(s.t_s, health.monitor(), &verdict);
        }
    });
    let interrupted = stop.raised();
    // Closed even when interrupted (the file holds every row logged up to here), but put in
    // place only once nothing else can fail: a run that fails replaces none of its outputs.
    let closed = recorder.map(crate::recording::Recorder::finish).transpose()?;
    let viewer_error = closed.as_ref().and_then(|c| c.viewer_error.clone());
    let commit_recording =
        |closed: Option<crate::recording::Closed>| -> Result<(), Box<dyn std::error::Error>> {
            if let Some(p) = closed.map(crate::recording::Closed::commit).transpose()?.flatten() {
                eprintln!("recorded {} s to {}", short_secs(summary.duration_s), p.display());
            }
            if let Some(e) = &viewer_error {
                eprintln!("ema-twin: {e}");
            }
            Ok(())
        };
    if interrupted {
        commit_recording(closed)?;
        // A partial run is not the scenario's time series: the CSV is not written.
        eprintln!(
            "interrupted at {:.3} s of {:.3} s; no CSV written",
            summary.duration_s, scenario.duration_s
        );
        return Ok(stop.exit_code());
    }
    if let Some(w) = writer {
        w.commit()?;
    }
    commit_recording(closed)?;
    let id = features.finish().identification(crate::health::identify::reference_viscous_nm_s_per_rad());
    let mut out = std::io::stdout().lock();
    if json {
        let mut v = serde_json::to_value(&summary)?;
        v["scenario"] = serde_json::Value::String(scenario.name.clone());
        v["identification"] = serde_json::to_value(id)?;
        v["health"] = report.to_json(&health.verdict());
        writeln!(out, "{v}")?;
    } else {
        print_summary(&mut out, &scenario, &summary)?;
        print_identification(&mut out, &id)?;
        print_monitor(&mut out, &report, &health.verdict())?;
    }
    // The viewer's failure was reported with the recording; the status says a requested output
    // was not delivered.
    Ok(if viewer_error.is_some() { ExitCode::FAILURE } else { ExitCode::SUCCESS })
}

/// Seconds `t` in short form: to the millisecond, trailing zeros dropped (20, 0.614).
fn short_secs(t: f64) -> String {
    let s = format!("{t:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn print_monitor(
    out: &mut impl Write,
    r: &crate::health::monitor::MonitorReport,
    v: &crate::health::monitor::Verdict,
) -> std::io::Result<()> {
    analyse::print_verdict(out, v)?;
    let dash = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("-".to_string(), f);
    writeln!(
        out,
        "monitor             residual {} (z {}), eta~ {}, jam~ {}",
        dash(r.last.residual_a, &|x| format!("{x:+.3} A")),
        dash(r.last.z, &|x| format!("{x:.1}")),
        dash(r.last.efficiency_eq_pct, &|x| format!("{x:.0} %")),
        dash(r.last.jam_severity, &|x| format!("{x:.2}")),
    )?;
    analyse::print_detectors(out, r)
}

fn print_identification(
    out: &mut impl Write,
    id: &crate::health::features::Identification,
) -> std::io::Result<()> {
    match (id.friction, id.friction_reason) {
        (Some(f), _) => writeln!(
            out,
            "identified friction Coulomb {:.3} N m, viscous {:.5} N m s/rad, Stribeck {:.3} N m; Coulomb fraction {:.3}",
            f.coulomb_nm,
            f.viscous_nm_s_per_rad,
            f.stribeck_nm,
            f.coulomb_fraction()
        )?,
        (None, why) => {
            writeln!(out, "identified friction -  ({})", why.map(|w| w.to_string()).unwrap_or_default())?
        }
    }
    match (id.efficiency_est_pct, id.efficiency_reason) {
        (Some(e), _) => writeln!(out, "implied efficiency  {e:.1} % (efficiency / load factor)"),
        (None, why) => {
            writeln!(out, "implied efficiency  -  ({})", why.map(|w| w.to_string()).unwrap_or_default())
        }
    }
}

fn print_summary(out: &mut impl Write, sc: &Scenario, s: &Summary) -> std::io::Result<()> {
    writeln!(out, "scenario            {} ({})", sc.name, sc.file.display())?;
    if !sc.description.is_empty() {
        writeln!(out, "                    {}", sc.description)?;
    }
    let (a, b) = s.windows.steady_s;
    writeln!(out, "peak Iq, steady     {:.3} A   ({a:.2}-{b:.2} s)", s.peak_iq_steady_a)?;
    let (a, b) = s.windows.start_s;
    writeln!(out, "peak Iq, start-up   {:.3} A   ({a:.2}-{b:.2} s)", s.peak_iq_start_a)?;
    writeln!(out, "peak phase current  {:.3} A", s.peak_phase_current_a)?;
    writeln!(out, "final speed         {:.1} rpm", s.final_speed_rpm)?;
    writeln!(out, "max tracking error  {:.2} rpm (steady window)", s.max_tracking_error_rpm)?;
    writeln!(out, "simulated           {:.3} s in {} control periods", s.duration_s, s.steps)?;
    if s.alarms.is_empty() {
        writeln!(out, "alarms              none")?;
    }
    for a in &s.alarms {
        let name =
            serde_json::to_value(a.kind).ok().and_then(|v| v.as_str().map(str::to_owned)).unwrap_or_default();
        writeln!(
            out,
            "alarm               {name}: first at {:.4} s, {:.4} s in all",
            a.first_s, a.duration_s
        )?;
    }
    Ok(())
}

fn cmd_reproduce(json: bool) -> CmdResult {
    let interactive = !json && std::io::IsTerminal::is_terminal(&std::io::stderr());
    let r = reproduce(|done, total| {
        if interactive {
            eprint!("\rrunning paper cases {done}/{total}");
            if done == total {
                eprintln!();
            }
        }
    });
    let mut out = std::io::stdout().lock();
    if json {
        writeln!(out, "{}", serde_json::to_string(&r)?)?;
    } else {
        print_reproduction(&mut out, &r)?;
    }
    Ok(if r.pass { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn print_reproduction(out: &mut impl Write, r: &Reproduction) -> std::io::Result<()> {
    writeln!(
        out,
        "table case   rpm  bn/bs deg  eff %  condition    paper A   twin A  error %  tol %  result"
    )?;
    for c in &r.cells {
        let cond = match (&c.jam, c.load_factor != 1.0) {
            (Some(j), _) => format!("jam {j}"),
            (None, true) => format!("load x{}", c.load_factor),
            (None, false) => "-".to_string(),
        };
        writeln!(
            out,
            "{:>5} {:>4} {:>5} {:>5}/{:<4} {:>5} {:<14} {:>7.2} {:>8.3} {:>+8.2} {:>6.1}  {}",
            c.table,
            c.case,
            c.rpm,
            c.bn_deg,
            c.bs_deg,
            c.efficiency_pct,
            cond,
            c.paper,
            c.twin,
            c.error_pct,
            c.tolerance_pct,
            if c.pass { "pass" } else { "FAIL" }
        )?;
    }
    let worst = r.cells.iter().filter(|c| c.table != 9).map(|c| c.error_pct.abs()).fold(0.0, f64::max);
    let passed = r.cells.iter().filter(|c| c.pass).count();
    writeln!(
        out,
        "Table 9 order both > ball-screw > ball-nut: {}",
        if r.table9_order { "kept" } else { "BROKEN" }
    )?;
    writeln!(out, "largest |error| outside Table 9: {worst:.2} %")?;
    writeln!(out, "{passed} of {} cells pass: {}", r.cells.len(), if r.pass { "PASS" } else { "FAIL" })
}

/// Fastest of `repeat` runs of the paper's 3000 rpm cycle, optionally with the health
/// monitor fed every sample: (wall s, control steps, simulated s).
fn time_cycle(repeat: u32, with_monitor: bool) -> (f64, u64, f64) {
    let mut best = f64::INFINITY;
    let (mut steps, mut sim_s) = (0, 0.0);
    for _ in 0..repeat {
        let (config, duration, windows) = paper_cycle(3000.0);
        let mut twin = Twin::new(config);
        let mut monitor = crate::health::monitor::HealthMonitor::new(twin.params(), twin.sample_time_s());
        let t0 = Instant::now();
        let s = if with_monitor {
            run(&mut twin, duration, windows, |x| {
                monitor.push(x.speed_ref_rad_s, x.speed_meas_rad_s, x.i_dq_meas.y, x.current_limited)
            })
        } else {
            run(&mut twin, duration, windows, |_| {})
        };
        best = best.min(t0.elapsed().as_secs_f64());
        (steps, sim_s) = (s.steps, s.duration_s);
        std::hint::black_box((s, monitor.state()));
    }
    (best, steps, sim_s)
}

fn cmd_bench(repeat: u32, json: bool) -> CmdResult {
    let (best, steps, sim_s) = time_cycle(repeat, false);
    let (best_m, _, _) = time_cycle(repeat, true);
    let sps = steps as f64 / best;
    let sps_m = steps as f64 / best_m;
    let rtf = sim_s / best;
    let mut out = std::io::stdout().lock();
    if json {
        let v = serde_json::json!({
            "case": "paper cycle, 3000 rpm, 20 s, 10 kHz control",
            "steps": steps, "wall_s": best, "steps_per_second": sps, "realtime_factor": rtf, "repeat": repeat,
            "with_monitor": { "wall_s": best_m, "steps_per_second": sps_m, "realtime_factor": sim_s / best_m },
        });
        writeln!(out, "{v}")?;
    } else {
        writeln!(out, "paper cycle 3000 rpm, {sim_s} s simulated, {steps} control periods")?;
        writeln!(out, "fastest of {repeat}: {:.2} ms wall", best * 1e3)?;
        writeln!(out, "{:.2} million control steps per second, {:.0}x real time (one core)", sps / 1e6, rtf)?;
        writeln!(
            out,
            "with the health monitor: {:.2} ms wall, {:.2} million steps per second, {:.0}x real time",
            best_m * 1e3,
            sps_m / 1e6,
            sim_s / best_m
        )?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The dashboard of a build without it: the default command runs headless, `tui` says why not.
#[cfg(not(feature = "dashboard"))]
fn cmd_tui(
    path: Option<PathBuf>,
    bench_frames: Option<u64>,
    _max: bool,
    _continuous: bool,
    _bell: bool,
    rec: &RecordArgs,
) -> CmdResult {
    if path.is_none() && bench_frames.is_none() {
        eprintln!("ema-twin: built without the dashboard; running the default scenario headless instead");
        return cmd_run(None, None, None, false, rec);
    }
    Err("this ema-twin was built without the dashboard (cargo feature `dashboard`); build it with the \
         default features, or use `ema-twin run SCENARIO` for a headless run"
        .into())
}

#[cfg(feature = "dashboard")]
fn cmd_tui(
    path: Option<PathBuf>,
    bench_frames: Option<u64>,
    max: bool,
    continuous: bool,
    bell: bool,
    rec: &RecordArgs,
) -> CmdResult {
    use std::io::IsTerminal;
    let scenario = load_scenario(path.as_deref())?;
    if !std::io::stdout().is_terminal() || !std::io::stdin().is_terminal() {
        if path.is_none() && bench_frames.is_none() {
            eprintln!(
                "ema-twin: not a terminal, so no dashboard; running the default scenario headless instead"
            );
            return cmd_run(None, None, None, false, rec);
        }
        return Err("the dashboard needs a terminal (use `ema-twin run SCENARIO` for a headless run)".into());
    }
    let stop = stop::Stop::install()?;
    if let Some(r) = rec.record.as_deref() {
        atomic::check_outputs(path.as_deref().as_slice(), &[("--record", r)])?;
    }
    let recorder = rec.start(&scenario)?;
    let mut app = crate::dashboard::app::App::new(scenario, &crate::health::dataset::envelope_dataset());
    if let Some(r) = recorder {
        let label = rec.record.as_ref().map_or("viewer".to_string(), |p| p.display().to_string());
        app.set_recorder(r, label);
    }
    if max {
        app.handle(crate::dashboard::app::Command::ToggleMax);
    }
    if continuous {
        app.handle(crate::dashboard::app::Command::ToggleContinuous);
    }
    app.bell = bell;
    // A terminal that vanished under the dashboard makes even its restoration fail, and
    // ratatui reports that with a print that panics on the dead terminal: the panic is caught
    // so that the recording is still closed and renamed into place.
    let report = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        crate::dashboard::run(&mut app, bench_frames, stop.flag())
    }));
    // The recording is closed and put in place whatever ended the loop, before any error is
    // reported: a session's recording is kept even when the terminal died under it.
    let closed = app.finish_recording();
    let viewer_error = closed.as_ref().ok().and_then(Option::as_ref).and_then(|c| c.viewer_error.clone());
    let committed = closed.and_then(|c| c.map(crate::recording::Closed::commit).transpose());
    let report = match report {
        Ok(r) => r?,
        Err(_) => return Err("the terminal failed under the dashboard".into()),
    };
    if let Some(e) = &viewer_error {
        let _ = writeln!(std::io::stderr(), "ema-twin: {e}");
    }
    if let Some(p) = committed?.flatten() {
        let t = short_secs(app.sim_time_s());
        let _ = writeln!(std::io::stderr(), "recorded {t} s to {}", p.display());
    }
    if bench_frames.is_some() {
        writeln!(
            std::io::stdout(),
            "{} frames in {:.2} s: {:.1} fps, {:.1}x real time, loop busy {:.1} % of one core",
            report.frames,
            report.wall_s,
            report.fps,
            report.realtime_factor,
            100.0 * report.busy_fraction
        )?;
    }
    // Ended by a signal, not by the operator: the status says which, as `run` and `check` do.
    Ok(if report.interrupted {
        stop.exit_code()
    } else if viewer_error.is_some() {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}
