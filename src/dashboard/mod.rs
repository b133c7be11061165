//! The operator's dashboard: a real-time terminal UI over the twin (ratatui + crossterm).
//!
//! State and update live in [`app`] and are tested without a terminal; [`view`] draws them;
//! this module owns the terminal, the clock and the signals. The twin advances in batches
//! between frames, paced by the wall clock with a bounded catch-up, so drawing never slows it.

pub mod alarms;
pub mod app;
pub mod command;
pub mod history;
pub mod injections;
pub mod keys;
pub mod log;
pub mod picker;
pub mod shown;
pub mod snapshot;
pub mod view;

use app::{App, Stats};
use command::Command;
use ratatui::crossterm::event::{self, DisableBracketedPaste, EnableBracketedPaste, Event, KeyEventKind};
use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

/// Target frame period (30 frames per second).
pub const FRAME: Duration = Duration::from_micros(33_333);
/// At most this much wall time is caught up after a stall, s.
const MAX_CATCH_UP_S: f64 = 0.25;
/// As fast as possible, the twin gets this share of each frame.
const MAX_PACE_BUDGET: f64 = 0.8;

/// Frame and step rates of a `--bench-frames` run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FrameReport {
    /// Frames drawn.
    pub frames: u64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Frames per second.
    pub fps: f64,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
    /// Share of one core the loop kept busy (not waiting for input or the next frame), 0-1.
    pub busy_fraction: f64,
    /// The session was ended by SIGINT, SIGTERM or SIGHUP, not by the operator.
    pub interrupted: bool,
}

/// Runs the dashboard until the operator quits, `stop` is raised (the caller's signal
/// handlers set it) or `frames` frames have been drawn; the terminal is restored on every exit
/// path, panics included.
pub fn run(app: &mut App, frames: Option<u64>, stop: &AtomicBool) -> io::Result<FrameReport> {
    let jobs = JobControl::install()?;
    // try_init installs a panic hook that restores the terminal before the panic message.
    let mut terminal = ratatui::try_init()?;
    let result = ratatui::crossterm::execute!(io::stdout(), EnableBracketedPaste)
        .and_then(|()| event_loop(&mut terminal, app, stop, frames, &jobs));
    let _ = ratatui::crossterm::execute!(io::stdout(), DisableBracketedPaste);
    let restored = ratatui::try_restore();
    if restored.is_err() {
        // The terminal is gone (a closed window, a killed tmux): the Terminal's drop would try
        // to show the cursor on it and report the failure with a print that panics.
        std::mem::forget(terminal);
    }
    restored?;
    result
}

/// Job control. In raw mode Ctrl-Z is a key, not a signal, and a SIGTSTP from elsewhere
/// (`kill -TSTP`) would stop the process with the terminal still raw. Both suspend the
/// dashboard here, with the terminal restored first. A SIGCONT after any stop, SIGSTOP
/// included, brings raw mode and the whole screen back.
struct JobControl {
    stop_asked: Arc<AtomicBool>,
    continued: Arc<AtomicBool>,
    /// Set when the terminal was taken back, until the frame loop has seen it.
    came_back: AtomicBool,
    ids: [signal_hook::SigId; 2],
}

impl JobControl {
    fn install() -> io::Result<Self> {
        use signal_hook::consts::{SIGCONT, SIGTSTP};
        let (stop_asked, continued) = (Arc::new(AtomicBool::new(false)), Arc::new(AtomicBool::new(false)));
        let a = signal_hook::flag::register(SIGTSTP, Arc::clone(&stop_asked))?;
        let b = signal_hook::flag::register(SIGCONT, Arc::clone(&continued)).inspect_err(|_| {
            signal_hook::low_level::unregister(a);
        })?;
        Ok(Self { stop_asked, continued, came_back: AtomicBool::new(false), ids: [a, b] })
    }

    /// Restores the terminal, stops the process until it is continued, then takes the
    /// terminal back.
    fn suspend(&self, terminal: &mut ratatui::DefaultTerminal) -> io::Result<()> {
        let _ = ratatui::crossterm::execute!(io::stdout(), DisableBracketedPaste);
        ratatui::try_restore()?;
        signal_hook::low_level::emulate_default_handler(signal_hook::consts::SIGTSTP)?;
        self.resume(terminal)
    }

    /// Raw mode, the alternate screen and bracketed paste again, and a full redraw.
    fn resume(&self, terminal: &mut ratatui::DefaultTerminal) -> io::Result<()> {
        use ratatui::crossterm::terminal::{EnterAlternateScreen, enable_raw_mode};
        self.continued.store(false, Ordering::Relaxed);
        self.came_back.store(true, Ordering::Relaxed);
        enable_raw_mode()?;
        ratatui::crossterm::execute!(io::stdout(), EnterAlternateScreen, EnableBracketedPaste)?;
        // Not `clear`, which asks the terminal for the cursor position: the input thread would
        // take the answer. A resize to the present size clears and redraws everything.
        let size = terminal.size()?;
        terminal.resize(ratatui::layout::Rect::new(0, 0, size.width, size.height))
    }

    /// Whether the process came back from a stop since the last call.
    fn take_came_back(&self) -> bool {
        self.came_back.swap(false, Ordering::Relaxed)
    }

    /// Acts on a stop or continue signal that arrived since the last call.
    fn poll(&self, terminal: &mut ratatui::DefaultTerminal) -> io::Result<()> {
        if self.stop_asked.swap(false, Ordering::Relaxed) {
            self.suspend(terminal)
        } else if self.continued.load(Ordering::Relaxed) {
            self.resume(terminal)
        } else {
            Ok(())
        }
    }
}

impl Drop for JobControl {
    /// Once the dashboard is gone, Ctrl-Z and SIGTSTP stop the process as they always do.
    fn drop(&mut self) {
        for id in self.ids {
            signal_hook::low_level::unregister(id);
        }
    }
}

/// Reads terminal events on a thread of its own and hands them over a channel (`None` once
/// input ends or the terminal fails). The frame loop then never waits inside the terminal
/// library: when the terminal goes away under it, crossterm's poll may never return
/// (crossterm's own bug 793), and the loop must still see its stop flag and end.
fn spawn_input() -> io::Result<Receiver<Option<Event>>> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new().name("input".into()).spawn(move || {
        loop {
            match event::read() {
                Ok(e) => {
                    if tx.send(Some(e)).is_err() {
                        return;
                    }
                }
                Err(_) => {
                    let _ = tx.send(None);
                    return;
                }
            }
        }
    })?;
    Ok(rx)
}

fn event_loop(
    terminal: &mut ratatui::DefaultTerminal,
    app: &mut App,
    stop: &AtomicBool,
    frames: Option<u64>,
    jobs: &JobControl,
) -> io::Result<FrameReport> {
    let start = Instant::now();
    let sim_start = app.sim_time_s();
    let mut last = Instant::now();
    // Frames fall due on a fixed cadence, so that time spent drawing does not slow the rate.
    let mut next_frame = Instant::now();
    let mut drawn = 0u64;
    let mut idle = Duration::ZERO;
    let (mut window_t, mut window_frames, mut window_sim) = (Instant::now(), 0u32, app.sim_time_s());
    let input = spawn_input()?;
    let mut input_gone = false;
    while !app.quitting() && !stop.load(Ordering::Relaxed) && frames.is_none_or(|n| drawn < n) {
        if jobs.take_came_back() {
            // The time stopped is neither simulated nor counted against the achieved factor.
            (last, next_frame) = (Instant::now(), Instant::now());
            (window_t, window_frames, window_sim) = (Instant::now(), 0, app.sim_time_s());
        }
        let now = Instant::now();
        let wall = (now - last).min(Duration::from_secs_f64(MAX_CATCH_UP_S));
        last = now;
        let sim = app.sim_step_for(wall);
        if sim.is_infinite() {
            app.advance_for(FRAME.mul_f64(MAX_PACE_BUDGET));
        } else if sim > 0.0 {
            app.advance(sim);
        }
        let frame = terminal.draw(|f| view::draw(f, app))?;
        // Keys act on what is shown: nothing is shown while the terminal is too small.
        let too_small = frame.area.width < view::MIN_SIZE.0 || frame.area.height < view::MIN_SIZE.1;
        if app.take_snapshot_request() {
            app.save_snapshot(&view::buffer_text(frame.buffer));
        }
        if app.take_bell() {
            use std::io::Write;
            let mut out = io::stdout();
            out.write_all(b"\x07")?;
            out.flush()?;
        }
        drawn += 1;
        window_frames += 1;
        if window_t.elapsed() >= Duration::from_secs(1) {
            let dt = window_t.elapsed().as_secs_f64();
            app.stats = Stats {
                fps: f64::from(window_frames) / dt,
                realtime_factor: (app.sim_time_s() - window_sim) / dt,
            };
            (window_t, window_frames, window_sim) = (Instant::now(), 0, app.sim_time_s());
        }
        // Wait for input until the next frame is due; after a stall, start the cadence afresh.
        next_frame += FRAME;
        if next_frame < Instant::now() {
            next_frame = Instant::now();
        }
        let deadline = next_frame;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let t0 = Instant::now();
            let got = input.recv_timeout(left);
            idle += t0.elapsed();
            match got {
                Ok(Some(Event::Key(k))) if k.kind != KeyEventKind::Release => {
                    match keys::command(k, app.key_mode(too_small)) {
                        Some(Command::Suspend) => {
                            jobs.suspend(terminal)?;
                            // The screen is redrawn whole, now.
                            break;
                        }
                        Some(cmd) => app.handle(cmd),
                        None => {}
                    }
                }
                // Bracketed paste delivers pasted text whole: it is never typed as commands.
                Ok(Some(Event::Paste(text))) => app.pasted(text.chars().count()),
                // Resizes are picked up by the next draw.
                Ok(Some(_)) => {}
                Err(RecvTimeoutError::Timeout) => break,
                // End of input or an unusable terminal: the session is over.
                Ok(None) | Err(RecvTimeoutError::Disconnected) => {
                    input_gone = true;
                    break;
                }
            }
            if app.quitting() || Instant::now() >= deadline || stop.load(Ordering::Relaxed) {
                break;
            }
        }
        jobs.poll(terminal)?;
        if input_gone {
            break;
        }
    }
    let wall_s = start.elapsed().as_secs_f64();
    Ok(FrameReport {
        frames: drawn,
        wall_s,
        fps: drawn as f64 / wall_s,
        realtime_factor: (app.sim_time_s() - sim_start) / wall_s,
        busy_fraction: 1.0 - idle.as_secs_f64() / wall_s,
        interrupted: stop.load(Ordering::Relaxed),
    })
}
