//! `ema-twin bench`: the paper's 3000 rpm cycle timed on one core, with and without the health
//! monitor.

use super::exit::CmdResult;
use crate::analysis::summary::run;
use crate::health::monitor::detectors::HealthMonitor;
use crate::twin::Twin;
use crate::twin::paper::paper_cycle;
use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

/// The arguments of `ema-twin bench`.
#[derive(Debug, clap::Args)]
pub(super) struct BenchArgs {
    /// Runs to time; the fastest is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    repeat: u32,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
}

impl BenchArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        cmd_bench(self.repeat, self.json)
    }
}

/// Fastest of `repeat` runs of the paper's 3000 rpm cycle, optionally with the health
/// monitor fed every sample: (wall s, control steps, simulated s).
fn time_cycle(repeat: u32, with_monitor: bool) -> (f64, u64, f64) {
    let mut best = f64::INFINITY;
    let (mut steps, mut sim_s) = (0, 0.0);
    for _ in 0..repeat {
        let (config, duration, windows) = paper_cycle(3000.0);
        let mut twin = Twin::new(config);
        let mut monitor = HealthMonitor::new(twin.params(), twin.sample_time_s());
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

/// The fastest of a bench's repetitions.
#[derive(Debug, serde::Serialize)]
struct Timing {
    /// Wall time of the cycle, s.
    wall_s: f64,
    /// Control steps per second of wall time.
    steps_per_second: f64,
    /// Simulated time per wall time.
    realtime_factor: f64,
}

/// What `bench --json` says.
#[derive(Debug, serde::Serialize)]
struct BenchReport {
    /// The case timed.
    case: &'static str,
    /// Control periods in the case.
    steps: u64,
    /// Repetitions, the fastest taken.
    repeat: u32,
    /// The twin alone.
    #[serde(flatten)]
    timing: Timing,
    /// With the health monitor fed every sample.
    with_monitor: Timing,
}

/// `ema-twin bench`.
pub(super) fn cmd_bench(repeat: u32, json: bool) -> CmdResult {
    let (best, steps, sim_s) = time_cycle(repeat, false);
    let (best_m, _, _) = time_cycle(repeat, true);
    let sps = steps as f64 / best;
    let sps_m = steps as f64 / best_m;
    let rtf = sim_s / best;
    let mut out = super::out::stdout();
    if json {
        let with_monitor =
            Timing { wall_s: best_m, steps_per_second: sps_m, realtime_factor: sim_s / best_m };
        let result = BenchReport {
            case: "paper cycle, 3000 rpm, 20 s, 10 kHz control",
            steps,
            repeat,
            timing: Timing { wall_s: best, steps_per_second: sps, realtime_factor: rtf },
            with_monitor,
        };
        super::out::json_line(&mut out, &result)?;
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
