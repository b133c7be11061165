//! `ema-twin tui`, the default command: the operator's dashboard on a terminal, or the default
//! scenario headless where there is none (or the build has no dashboard).

use super::exit::CmdResult;
use super::record::RecordArgs;
use std::path::PathBuf;

/// The arguments of `ema-twin tui`.
#[derive(Debug, clap::Args)]
pub(super) struct TuiArgs {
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
}

impl TuiArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        cmd_tui(
            self.scenario,
            self.bench_frames,
            self.max,
            self.continuous,
            self.bell,
            self.nominal,
            &self.rec,
        )
    }
}

/// The dashboard of a build without it: the default command runs headless, `tui` says why not.
#[cfg(not(feature = "dashboard"))]
pub(super) fn cmd_tui(
    path: Option<PathBuf>,
    bench_frames: Option<u64>,
    _max: bool,
    _continuous: bool,
    _bell: bool,
    _nominal: Option<PathBuf>,
    rec: &RecordArgs,
) -> CmdResult {
    if path.is_none() && bench_frames.is_none() {
        say!("ema-twin: built without the dashboard; running the default scenario headless instead");
        return super::run::cmd_run(None, None, None, false, rec);
    }
    Err("this ema-twin was built without the dashboard (cargo feature `dashboard`); build it with the \
         default features, or use `ema-twin run SCENARIO` for a headless run"
        .into())
}

#[cfg(feature = "dashboard")]
pub(super) fn cmd_tui(
    path: Option<PathBuf>,
    bench_frames: Option<u64>,
    max: bool,
    continuous: bool,
    bell: bool,
    nominal: Option<PathBuf>,
    rec: &RecordArgs,
) -> CmdResult {
    use std::io::{IsTerminal, Write};
    use std::process::ExitCode;
    let scenario = crate::scenario::Scenario::load_or_builtin(path.as_deref())?;
    let unit = nominal.as_deref().map(crate::health::unit::model::UnitModel::load).transpose()?;
    if !std::io::stdout().is_terminal() || !std::io::stdin().is_terminal() {
        if path.is_none() && bench_frames.is_none() {
            say!("ema-twin: not a terminal, so no dashboard; running the default scenario headless instead");
            return super::run::cmd_run(None, None, None, false, rec);
        }
        return Err("the dashboard needs a terminal (use `ema-twin run SCENARIO` for a headless run)".into());
    }
    let stop = super::stop::Stop::install()?;
    if let Some(r) = rec.record.as_deref() {
        crate::atomic::check_outputs(path.as_deref().as_slice(), &[("--record", r)])?;
    }
    let recorder = rec.start(&scenario)?;
    let mut app =
        crate::dashboard::app::App::new(scenario, &crate::health::classify::dataset::envelope_dataset());
    if let (Some(m), Some(p)) = (unit, nominal.as_deref()) {
        app.set_unit_model(m, p.display().to_string())
            .map_err(|e| format!("--nominal {}: {e}", p.display()))?;
    }
    if let Some(r) = recorder {
        let label = rec.record.as_ref().map_or("viewer".to_string(), |p| p.display().to_string());
        app.set_recorder(r, label);
    }
    if max {
        app.handle(crate::dashboard::command::Command::ToggleMax);
    }
    if continuous {
        app.handle(crate::dashboard::command::Command::ToggleContinuous);
    }
    app.set_bell(bell);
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
        let t = super::out::short(app.sim_time_s());
        let _ = writeln!(std::io::stderr(), "recorded {t} s to {}", p.display());
    }
    if bench_frames.is_some() {
        writeln!(
            super::out::stdout(),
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
