//! The dashboard's state: everything an operator can see, without a terminal, so that it is
//! tested directly; `app/update.rs` is how commands and time change it. The twin runs in a session
//! whose output, [`Shown`], keeps what the screen shows of it.

mod update;

use super::command::ProfileChoice;
use super::history::{History, SessionTrend};
use super::picker::Picker;
use super::shown::Shown;
use crate::health::classify::dataset::Row;
use crate::health::classify::stream::LiveState;
use crate::health::monitor::detectors::MonitorState;
use crate::health::monitor::pipeline::HealthPipeline;
use crate::health::monitor::verdict::{ClassSet, Verdict};
use crate::health::unit::model::UnitModel;
use crate::health::unit::monitor::{UnitLive, UnitMonitor};
use crate::model::profile::paper_cycle;
use crate::recording::{Closed, RecordError, Recorder};
use crate::scenario::Scenario;
use crate::session::Session;
use crate::twin::actions::FaultFamily;
use crate::twin::alarms::AlarmKind;
use crate::twin::run::Runner;
use crate::twin::{Sample, Twin};
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Speed multipliers the operator steps through.
pub const SPEEDS: [f64; 10] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0];
/// Index of 1x in [`SPEEDS`].
const REAL_TIME: usize = 3;
/// Fault markers kept for the charts (older ones have scrolled off them anyway).
const MARKERS: usize = 64;
/// A single step advances this much simulated time, s.
pub const SINGLE_STEP_S: f64 = 0.01;

/// How fast simulated time runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pace {
    /// A multiple of real time, index into [`SPEEDS`].
    Times(usize),
    /// As fast as the machine allows.
    Max,
}

/// Rates the run loop measures and the status bar shows.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// Frames drawn per second (wall clock).
    pub fps: f64,
    /// Simulated seconds per wall second.
    pub realtime_factor: f64,
}

/// The dashboard's state.
pub struct App {
    scenario: Scenario,
    twin: Twin,
    /// The drive's alarms, kept across cycles.
    runner: Runner,
    /// The health pipeline and what the screen keeps of the run.
    session: Session<Shown>,
    /// The pipeline as it starts, for restarts.
    fresh_health: HealthPipeline,
    profile: ProfileChoice,
    cycle: u32,
    direction: f64,
    continuous: bool,
    time_offset_s: f64,
    paused: bool,
    pace: Pace,
    last_pace: usize,
    help: bool,
    /// The event log fills the screen.
    log_full: bool,
    quit: bool,
    /// Operator actions on the time axis of the charts: (session time s, an injection).
    markers: VecDeque<(f64, bool)>,
    last_family: Option<FaultFamily>,
    step_debt: f64,
    /// Loop measurements, shown in the status bar.
    pub stats: Stats,
    /// Recording state for the status bar.
    pub recording: Option<String>,
    /// A snapshot was asked for: the frame loop writes it after the next frame.
    snapshot_due: bool,
    /// Where snapshots and recordings started from the keyboard go.
    output_dir: PathBuf,
    /// The open scenario picker.
    picker: Option<Picker>,
    /// Where the picker looks for scenarios.
    scenario_dir: PathBuf,
    /// The live classifier's training rows, for a scenario loaded later.
    training: Vec<Row>,
    /// A fitted unit model judging the twin too, and where it came from.
    unit_model: Option<(UnitModel, String)>,
}

impl App {
    /// A dashboard on `scenario`, classifying with a model trained on `training`.
    pub fn new(scenario: Scenario, training: &[Row]) -> Self {
        let twin = Twin::new(scenario.config.clone());
        let ts = twin.sample_time_s();
        let health = HealthPipeline::new(twin.params(), ts, training);
        let runner = Runner::new(&twin.params().drive);
        let mut app = Self {
            scenario,
            twin,
            runner,
            session: Session::new(Some(health.clone()), Shown::default()),
            fresh_health: health,
            profile: ProfileChoice::Scenario,
            cycle: 1,
            direction: 1.0,
            continuous: false,
            time_offset_s: 0.0,
            paused: false,
            pace: Pace::Times(REAL_TIME),
            last_pace: REAL_TIME,
            help: false,
            log_full: false,
            quit: false,
            markers: VecDeque::with_capacity(MARKERS),
            last_family: None,
            step_debt: 0.0,
            stats: Stats::default(),
            recording: None,
            snapshot_due: false,
            output_dir: PathBuf::from("."),
            picker: None,
            scenario_dir: PathBuf::from("scenarios"),
            training: training.to_vec(),
            unit_model: None,
        };
        let name = app.scenario.name.clone();
        app.log(format!("scenario {name}, cycle 1 (extend)"));
        app
    }

    /// Judges the twin against the fitted unit model `model` (from `label`, a file name) too,
    /// from the next restart and now; refused when the twin cannot feed it.
    pub fn set_unit_model(&mut self, model: UnitModel, label: String) -> Result<(), String> {
        let live = UnitLive::new(model.clone(), self.twin.sample_time_s())?;
        self.session.outputs.unit = Some(live);
        self.log(format!("unit model {label} judges the twin beside the paper actuator's model"));
        self.unit_model = Some((model, label));
        Ok(())
    }

    /// A fresh judge for the unit model, if one is loaded (at a restart).
    fn fresh_unit(&self) -> Option<UnitLive> {
        let (m, _) = self.unit_model.as_ref()?;
        UnitLive::new(m.clone(), self.twin.sample_time_s()).ok()
    }

    /// The unit model's judge and the model's file, if one is loaded.
    pub fn unit(&self) -> Option<(&UnitMonitor, &str)> {
        let live = self.session.outputs.unit.as_ref()?;
        Some((live.monitor(), self.unit_model.as_ref().map_or("", |(_, l)| l.as_str())))
    }

    /// What the screen keeps of the run.
    fn shown(&self) -> &Shown {
        &self.session.outputs
    }

    /// The health pipeline (the session always runs one; the fresh one stands in otherwise).
    fn pipeline(&self) -> &HealthPipeline {
        self.session.health().unwrap_or(&self.fresh_health)
    }

    /// Simulated time since the dashboard started, s (cycles added up).
    pub fn sim_time_s(&self) -> f64 {
        self.time_offset_s + self.twin.time_s()
    }
    /// Time within the current cycle, s.
    pub fn cycle_time_s(&self) -> f64 {
        self.twin.time_s()
    }
    /// Cycle number, from 1.
    pub fn cycle(&self) -> u32 {
        self.cycle
    }
    /// Extending (true) or retracting.
    pub fn extending(&self) -> bool {
        self.direction > 0.0
    }
    /// Cycles run back to back.
    pub fn continuous(&self) -> bool {
        self.continuous
    }
    /// Paused.
    pub fn paused(&self) -> bool {
        self.paused
    }
    /// Speed setting.
    pub fn pace(&self) -> Pace {
        self.pace
    }
    /// The profile in use.
    pub fn profile(&self) -> ProfileChoice {
        self.profile
    }
    /// Help overlay shown.
    pub fn help(&self) -> bool {
        self.help
    }

    /// The event log fills the screen.
    pub fn log_full(&self) -> bool {
        self.log_full
    }

    /// The table keys are looked up in, given whether the terminal is too small to draw on.
    pub fn key_mode(&self, too_small: bool) -> super::keys::Mode {
        super::keys::Mode::of(too_small, self.picker.is_some(), self.help, self.log_full)
    }

    /// The live histories (what the charts show unless an alarm froze them).
    pub fn history(&self) -> &History {
        &self.shown().history
    }

    /// The histories the charts show: frozen by an alarm, or live.
    pub fn plots(&self) -> &History {
        self.shown().frozen.as_ref().map_or(&self.shown().history, |(_, h)| h)
    }

    /// When an alarm froze the plots, s (session time), if they are frozen.
    pub fn frozen_at_s(&self) -> Option<f64> {
        self.shown().frozen.as_ref().map(|(t, _)| *t)
    }

    /// Whether the plots freeze on the next alarm.
    pub fn freeze_armed(&self) -> bool {
        self.shown().freeze_on_alarm
    }

    /// Rings the terminal bell when an alarm rises (`on`), or not.
    pub fn set_bell(&mut self, on: bool) {
        self.session.outputs.bell = on;
    }

    /// Whether an alarm rose, with the bell on, since the bell last rang.
    pub fn bell_due(&self) -> bool {
        self.shown().bell_due
    }

    /// Whether an alarm rose, with the bell on, since the last call: the frame loop rings it.
    pub fn take_bell(&mut self) -> bool {
        std::mem::take(&mut self.session.outputs.bell_due)
    }

    /// Takes a pending snapshot request: the frame loop then writes it.
    pub fn take_snapshot_request(&mut self) -> bool {
        std::mem::take(&mut self.snapshot_due)
    }

    /// The plotted window as CSV ([`super::snapshot::csv`]).
    pub fn snapshot_csv(&self) -> String {
        super::snapshot::csv(self.plots())
    }

    /// Notes `text` in the event log (the frame loop's own events).
    pub fn note(&mut self, text: String) {
        self.log(text);
    }

    /// Writes the snapshot asked for, with `screen` (the frame as text) beside the plotted
    /// window, into the output folder, and logs the file name written or why none was.
    pub fn save_snapshot(&mut self, screen: &str) {
        let csv = self.snapshot_csv();
        let note = match super::snapshot::write(self.output_dir(), self.sim_time_s(), &csv, screen) {
            Ok((c, _)) => {
                let name = c.file_stem().unwrap_or_default().to_string_lossy().into_owned();
                format!("saved {name}.csv and .txt")
            }
            Err(e) => format!("snapshot not written: {e}"),
        };
        self.log(note);
    }
    /// The operator asked to leave.
    pub fn quitting(&self) -> bool {
        self.quit
    }
    /// The newest sample.
    pub fn last(&self) -> &Sample {
        &self.shown().last
    }
    /// The live classifier's state.
    pub fn health(&self) -> &LiveState {
        self.pipeline().live()
    }
    /// The model-based monitor's state.
    pub fn monitor(&self) -> &MonitorState {
        self.pipeline().monitor()
    }
    /// The live verdict: the monitor fused with the k-NN.
    pub fn verdict(&self) -> Verdict {
        self.pipeline().verdict()
    }
    /// The verdict over the whole session.
    pub fn session_trend(&self) -> &SessionTrend {
        &self.shown().session
    }

    /// Class history, oldest first.
    pub fn class_history(&self) -> impl Iterator<Item = &ClassSet> {
        self.shown().class_history.iter()
    }
    /// Event log, oldest first.
    pub fn events(&self) -> impl DoubleEndedIterator<Item = &String> {
        self.shown().log.iter()
    }
    /// Scenario name.
    pub fn scenario_name(&self) -> &str {
        &self.scenario.name
    }
    /// The twin (read-only).
    pub fn twin(&self) -> &Twin {
        &self.twin
    }
    /// The alarms up (as shown, held 0.2 s), and whether each was acknowledged.
    pub fn alarms_up(&self) -> impl Iterator<Item = (AlarmKind, bool)> + '_ {
        self.shown().alarms.up()
    }

    /// Whether alarm `k` is shown (up now or within the hold time).
    pub fn alarm(&self, k: AlarmKind) -> bool {
        self.shown().alarms.shown(k, self.sim_time_s())
    }
    /// The simulated-time step a frame should advance for `wall` of wall time, s (0 paused).
    pub fn sim_step_for(&self, wall: Duration) -> f64 {
        match (self.paused, self.pace) {
            (true, _) => 0.0,
            (false, Pace::Times(i)) => SPEEDS[i] * wall.as_secs_f64(),
            (false, Pace::Max) => f64::INFINITY,
        }
    }

    /// Records the session from now on with `recorder`, shown as `label` in the status bar.
    pub fn set_recorder(&mut self, recorder: Recorder, label: String) {
        self.session.outputs.recorder = Some(recorder);
        self.recording = Some(label);
    }

    /// The open scenario picker, if any.
    pub fn picker(&self) -> Option<&Picker> {
        self.picker.as_ref()
    }

    /// Sets where the scenario picker looks (`scenarios` in the working folder unless set).
    pub fn set_scenario_dir(&mut self, dir: PathBuf) {
        self.scenario_dir = dir;
    }

    /// Where snapshots and keyboard-started recordings are written (the working folder unless
    /// set).
    pub fn output_dir(&self) -> &Path {
        &self.output_dir
    }

    /// Sets where snapshots and keyboard-started recordings are written.
    pub fn set_output_dir(&mut self, dir: PathBuf) {
        self.output_dir = dir;
    }

    /// Closes the recording, if any; its file goes into place when the result is committed.
    pub fn finish_recording(&mut self) -> Result<Option<Closed>, RecordError> {
        self.recording = None;
        self.session.outputs.recorder.take().map(Recorder::finish).transpose()
    }

    fn log(&mut self, text: String) {
        let t = self.sim_time_s();
        self.session.outputs.log.push(t, text);
    }

    /// Lines the event log is scrolled back (0: following the newest).
    pub fn log_scroll(&self) -> usize {
        self.shown().log.scroll()
    }

    /// The operator's injections (`true`) and clearings, with their session times, s.
    pub fn markers(&self) -> impl Iterator<Item = &(f64, bool)> {
        self.markers.iter()
    }

    /// The profile in words.
    pub fn profile_label(&self) -> String {
        match self.profile {
            ProfileChoice::Scenario => "scenario profile".to_string(),
            ProfileChoice::Paper(rpm) => format!("paper cycle {rpm} rpm"),
        }
    }

    /// Length of the current cycle, s.
    pub fn cycle_end_s(&self) -> f64 {
        match self.profile {
            ProfileChoice::Scenario => self.scenario.duration_s,
            ProfileChoice::Paper(_) => paper_cycle::DURATION_S,
        }
    }
}
