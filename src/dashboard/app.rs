//! The dashboard's state and its update: everything an operator can do and see, without a
//! terminal, so that it is tested directly.

use super::history::{History, Ring, SessionTrend};
use crate::analysis::alarms::{AlarmFlags, AlarmKind, AlarmMonitor};
use crate::health::class::HealthClass;
use crate::health::dataset::Row;
use crate::health::monitor::{MonitorState, Verdict};
use crate::health::pipeline::HealthPipeline;
use crate::health::stream::LiveState;
use crate::model::profile::{SpeedProfile, paper_cycle};
use crate::recording::{RecordError, Recorder};
use crate::scenario::Scenario;
use crate::twin::actions::{Action, FaultClass};
use crate::twin::faults::{Contact, Fault, FaultKind};
use crate::twin::{Sample, Twin, TwinConfig};
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// Speed multipliers the operator steps through.
pub const SPEEDS: [f64; 10] = [0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0];
/// Index of 1x in [`SPEEDS`].
const REAL_TIME: usize = 3;
/// Fault markers kept for the charts (older ones have scrolled off them anyway).
const MARKERS: usize = 64;
/// An alarm stays shown this long after it last fired, s (simulated).
const ALARM_HOLD_S: f64 = 0.2;
/// The class history strip takes one entry this often, s (simulated) ...
const CLASS_PERIOD_S: f64 = 0.5;
/// ... and keeps this many.
pub const CLASS_HISTORY: usize = 60;
/// Event-log length.
pub const EVENTS: usize = 200;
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

/// Which speed profile the cycles run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ProfileChoice {
    /// The scenario's own profile.
    Scenario,
    /// The paper's trapezoid at this demand speed, rpm.
    Paper(f64),
}

/// Everything the operator can ask for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Pause or resume.
    TogglePause,
    /// Advance [`SINGLE_STEP_S`] (while paused).
    Step,
    /// Next speed multiplier.
    Faster,
    /// Previous speed multiplier.
    Slower,
    /// As fast as possible, or back to the last multiplier.
    ToggleMax,
    /// Restart the current cycle from standstill with the scenario's faults and actions.
    Restart,
    /// Switch profile (restarts).
    Profile(ProfileChoice),
    /// Run cycles back to back, extend then retract.
    ToggleContinuous,
    /// An operator action on the twin (fault injection or clearing).
    Act(Action),
    /// One more step of jam at a contact; past full severity, a seizure.
    Jam(Contact),
    /// Clear the family of the last injected fault.
    ClearLast,
    /// Scroll the event log back (positive) or forward (negative) by that many lines.
    ScrollLog(i32),
    /// Back to the newest events.
    FollowLog,
    /// Acknowledge the alarms shown now: the banner stops calling for attention until a new
    /// one rises.
    Acknowledge,
    /// Arm or disarm freezing the plots when an alarm rises; release plots that are frozen.
    ToggleFreeze,
    /// Save the plotted window as CSV and the screen as text, named by the session time.
    Snapshot,
    /// Start recording to a new file named by the session time, or stop and save the recording.
    ToggleRecording,
    /// Open the scenario picker on the scenario folder.
    OpenPicker,
    /// Move the picker's selection by this many entries.
    PickerStep(i32),
    /// Load the picked scenario and start it.
    PickerChoose,
    /// Close the picker without loading.
    ClosePicker,
    /// Show or hide the help overlay.
    ToggleHelp,
    /// Leave.
    Quit,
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
    health: HealthPipeline,
    /// The pipeline as it starts, for restarts.
    fresh_health: HealthPipeline,
    alarms: AlarmMonitor,
    /// Plotted signals.
    pub history: History,
    profile: ProfileChoice,
    cycle: u32,
    direction: f64,
    continuous: bool,
    time_offset_s: f64,
    position_offset_m: f64,
    paused: bool,
    pace: Pace,
    last_pace: usize,
    help: bool,
    quit: bool,
    events: VecDeque<String>,
    /// Lines the event log is scrolled back from its newest (0 follows new events).
    log_scroll: usize,
    /// Operator actions on the time axis of the charts: (session time s, an injection).
    markers: VecDeque<(f64, bool)>,
    alarm_last_s: [f64; crate::analysis::alarms::ALARMS],
    alarm_was_up: AlarmFlags,
    /// Alarms the operator acknowledged while they were up.
    alarm_acked: AlarmFlags,
    /// Ring the terminal bell when an alarm rises.
    pub bell: bool,
    /// An alarm rose since the last frame, with the bell on: the frame loop rings it.
    pub bell_due: bool,
    /// When each shown alarm was raised, s (session time).
    alarm_raised_s: [f64; crate::analysis::alarms::ALARMS],
    class_history: Ring<Option<HealthClass>>,
    /// The worst class over the whole session.
    session: SessionTrend,
    next_class_s: f64,
    last: Sample,
    last_family: Option<FaultClass>,
    step_debt: f64,
    /// Loop measurements, shown in the status bar.
    pub stats: Stats,
    /// Recording state for the status bar.
    pub recording: Option<String>,
    recorder: Option<Recorder>,
    /// Freeze the plots when an alarm rises.
    freeze_on_alarm: bool,
    /// The plots as they were when an alarm froze them: (session time s, histories).
    frozen: Option<(f64, Box<History>)>,
    /// A snapshot was asked for: the frame loop writes it after the next frame.
    snapshot_due: bool,
    /// Where snapshots and recordings started from the keyboard go.
    output_dir: std::path::PathBuf,
    /// The open scenario picker.
    picker: Option<super::picker::Picker>,
    /// Where the picker looks for scenarios.
    scenario_dir: std::path::PathBuf,
    /// The live classifier's training rows, for a scenario loaded later.
    training: Vec<Row>,
}

impl App {
    /// A dashboard on `scenario`, classifying with a model trained on `training`.
    pub fn new(scenario: Scenario, training: &[Row]) -> Self {
        let twin = Twin::new(scenario.config.clone());
        let health = HealthPipeline::new(twin.params(), twin.sample_time_s(), training);
        let alarms = AlarmMonitor::new(twin.sample_time_s());
        let mut app = Self {
            scenario,
            twin,
            fresh_health: health.clone(),
            health,
            alarms,
            history: History::default(),
            profile: ProfileChoice::Scenario,
            cycle: 1,
            direction: 1.0,
            continuous: false,
            time_offset_s: 0.0,
            position_offset_m: 0.0,
            paused: false,
            pace: Pace::Times(REAL_TIME),
            last_pace: REAL_TIME,
            help: false,
            quit: false,
            events: VecDeque::with_capacity(EVENTS),
            markers: VecDeque::with_capacity(MARKERS),
            log_scroll: 0,
            alarm_last_s: [f64::NEG_INFINITY; crate::analysis::alarms::ALARMS],
            alarm_was_up: [false; crate::analysis::alarms::ALARMS],
            alarm_acked: [false; crate::analysis::alarms::ALARMS],
            bell: false,
            bell_due: false,
            alarm_raised_s: [0.0; crate::analysis::alarms::ALARMS],
            class_history: Ring::new(CLASS_HISTORY),
            session: SessionTrend::default(),
            next_class_s: 0.0,
            last: Sample::default(),
            last_family: None,
            step_debt: 0.0,
            stats: Stats::default(),
            recording: None,
            recorder: None,
            freeze_on_alarm: false,
            frozen: None,
            snapshot_due: false,
            output_dir: std::path::PathBuf::from("."),
            picker: None,
            scenario_dir: std::path::PathBuf::from("scenarios"),
            training: training.to_vec(),
        };
        let name = app.scenario.name.clone();
        app.log(format!("scenario {name}, cycle 1 (extend)"));
        app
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

    /// The histories the charts show: frozen by an alarm, or live.
    pub fn plots(&self) -> &History {
        self.frozen.as_ref().map_or(&self.history, |(_, h)| h)
    }

    /// When an alarm froze the plots, s (session time), if they are frozen.
    pub fn frozen_at_s(&self) -> Option<f64> {
        self.frozen.as_ref().map(|(t, _)| *t)
    }

    /// Whether the plots freeze on the next alarm.
    pub fn freeze_armed(&self) -> bool {
        self.freeze_on_alarm
    }

    /// Takes a pending snapshot request: the frame loop then writes it.
    pub fn take_snapshot_request(&mut self) -> bool {
        std::mem::take(&mut self.snapshot_due)
    }

    /// The plotted window as CSV: one row per trend point, every column named with its unit.
    pub fn snapshot_csv(&self) -> String {
        use std::fmt::Write;
        let h = self.plots();
        let mut out = String::from(
            "time_s,iq_a,id_a,speed_demand_rpm,speed_rpm,friction_torque_nm,load_torque_nm,position_mm\n",
        );
        let rows = h.iq.iter().zip(h.id.iter()).zip(h.speed_ref.iter()).zip(h.speed.iter());
        let rest = h.friction.iter().zip(h.load.iter()).zip(h.position.iter());
        for ((((iq, id), sr), sp), ((fr, ld), pos)) in rows.zip(rest) {
            let _ = writeln!(out, "{},{},{},{},{},{},{},{}", iq.0, iq.1, id.1, sr.1, sp.1, fr.1, ld.1, pos.1);
        }
        out
    }

    /// Notes `text` in the event log (the frame loop's own events, such as a written snapshot).
    pub fn note(&mut self, text: String) {
        self.log(text);
    }
    /// The operator asked to leave.
    pub fn quitting(&self) -> bool {
        self.quit
    }
    /// The newest sample.
    pub fn last(&self) -> &Sample {
        &self.last
    }
    /// The live classifier's state.
    pub fn health(&self) -> &LiveState {
        self.health.live()
    }
    /// The model-based monitor's state.
    pub fn monitor(&self) -> &MonitorState {
        self.health.monitor()
    }
    /// The live verdict: the monitor fused with the k-NN.
    pub fn verdict(&self) -> Verdict {
        self.health.verdict()
    }
    /// The worst class over the whole session.
    pub fn session_trend(&self) -> &SessionTrend {
        &self.session
    }

    /// Class history, oldest first.
    pub fn class_history(&self) -> impl Iterator<Item = &Option<HealthClass>> {
        self.class_history.iter()
    }
    /// Event log, oldest first.
    pub fn events(&self) -> impl DoubleEndedIterator<Item = &String> {
        self.events.iter()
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
        AlarmKind::ALL
            .into_iter()
            .filter(|k| self.alarm_was_up[k.index()])
            .map(|k| (k, self.alarm_acked[k.index()]))
    }

    /// Whether alarm `k` is shown (up now or within the hold time).
    pub fn alarm(&self, k: AlarmKind) -> bool {
        self.sim_time_s() - self.alarm_last_s[k as usize] <= ALARM_HOLD_S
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
        self.recorder = Some(recorder);
        self.recording = Some(label);
    }

    /// The open scenario picker, if any.
    pub fn picker(&self) -> Option<&super::picker::Picker> {
        self.picker.as_ref()
    }

    /// Sets where the scenario picker looks (`scenarios` in the working folder unless set).
    pub fn set_scenario_dir(&mut self, dir: std::path::PathBuf) {
        self.scenario_dir = dir;
    }

    /// Replaces the scenario with `sc` (read from `path`) and starts it afresh, with a health
    /// pipeline for its nominal parameters; the session's clock, log and recording go on.
    fn load_scenario(&mut self, sc: Scenario, path: &std::path::Path) {
        let ts = sc.config.params.drive.sample_time_s();
        self.fresh_health = HealthPipeline::new(&sc.config.params, ts, &self.training);
        self.alarms = AlarmMonitor::new(ts);
        self.scenario = sc;
        self.profile = ProfileChoice::Scenario;
        self.direction = 1.0;
        self.cycle = 1;
        self.paused = false;
        self.frozen = None;
        self.log(format!("loaded {} ({})", self.scenario.name, path.display()));
        self.restart(true);
    }

    /// Where snapshots and keyboard-started recordings are written (the working folder unless
    /// set).
    pub fn output_dir(&self) -> &std::path::Path {
        &self.output_dir
    }

    /// Sets where snapshots and keyboard-started recordings are written.
    pub fn set_output_dir(&mut self, dir: std::path::PathBuf) {
        self.output_dir = dir;
    }

    /// Stops and saves the recording, or starts one to `session-TTTT.TTTs.rrd` (session time; a
    /// taken name gets `-2`, `-3`, ...) with the faults in force logged at their times.
    fn toggle_recording(&mut self) {
        if self.recorder.is_some() {
            let label = self.recording.clone().unwrap_or_default();
            let text = match self
                .finish_recording()
                .and_then(|c| c.map(crate::recording::Closed::commit).transpose())
            {
                Ok(Some(Some(p))) => {
                    format!("recording saved: {}", p.file_name().unwrap_or_default().to_string_lossy())
                }
                Ok(_) => format!("recording to {label} stopped"),
                Err(e) => format!("recording failed: {e}"),
            };
            self.log(text);
            return;
        }
        let stem = format!("session-{:08.3}s", self.sim_time_s());
        let Some(name) = super::snapshot::free_stem(&self.output_dir, &stem, &["rrd"]) else {
            self.log(format!("recording not started: {stem}: every name is taken"));
            return;
        };
        let path = self.output_dir.join(format!("{name}.rrd"));
        let opts = crate::recording::RecordOptions {
            file: Some(path.clone()),
            every: crate::recording::DEFAULT_EVERY,
            ..Default::default()
        };
        let now = self.twin.time_s();
        let faults: Vec<_> =
            self.twin.faults().iter().filter(|f| f.until_s.is_none_or(|u| u > now)).copied().collect();
        match Recorder::start(&opts, &self.scenario.name, &[], &[]) {
            Ok(mut r) => {
                r.schedule(self.time_offset_s, &faults, &[]);
                let name = path.file_name().unwrap_or_default().to_string_lossy().into_owned();
                self.log(format!("recording to {name}"));
                self.set_recorder(r, name);
            }
            Err(e) => self.log(format!("recording not started: {e}")),
        }
    }

    /// Closes the recording, if any; its file goes into place when the result is committed.
    pub fn finish_recording(&mut self) -> Result<Option<crate::recording::Closed>, RecordError> {
        self.recording = None;
        self.recorder.take().map(Recorder::finish).transpose()
    }

    fn log(&mut self, text: String) {
        if self.events.len() == EVENTS {
            self.events.pop_front();
        }
        let t = self.sim_time_s();
        self.events.push_back(format!("{t:8.3} s  {text}"));
        // Scrolled back, the view stays on the lines being read.
        if self.log_scroll > 0 {
            self.log_scroll = (self.log_scroll + 1).min(self.events.len().saturating_sub(1));
        }
    }

    /// Lines the event log is scrolled back (0: following the newest).
    pub fn log_scroll(&self) -> usize {
        self.log_scroll
    }

    /// The operator's injections (`true`) and clearings, with their session times, s.
    pub fn markers(&self) -> impl Iterator<Item = &(f64, bool)> {
        self.markers.iter()
    }

    /// Pasted text (`chars` characters) arrived: it is ignored, and the log says so.
    pub fn pasted(&mut self, chars: usize) {
        self.log(format!("paste ignored ({chars} characters): keys act one at a time"));
    }

    /// Applies an operator command.
    pub fn handle(&mut self, cmd: Command) {
        match cmd {
            Command::TogglePause => {
                self.paused = !self.paused;
                let what = if self.paused { "paused" } else { "resumed" };
                self.log(what.to_string());
            }
            Command::Step => {
                self.paused = true;
                self.advance(SINGLE_STEP_S);
            }
            Command::Faster | Command::Slower => {
                let i = match self.pace {
                    Pace::Times(i) => i,
                    Pace::Max => self.last_pace,
                };
                let i =
                    if cmd == Command::Faster { (i + 1).min(SPEEDS.len() - 1) } else { i.saturating_sub(1) };
                self.pace = Pace::Times(i);
                self.last_pace = i;
            }
            Command::ToggleMax => {
                self.pace = match self.pace {
                    Pace::Max => Pace::Times(self.last_pace),
                    Pace::Times(i) => {
                        self.last_pace = i;
                        Pace::Max
                    }
                };
            }
            Command::Restart => {
                // A restart means "run it again": it resumes a run paused at the end of a cycle.
                self.paused = false;
                self.restart(true);
            }
            Command::Profile(p) => {
                self.profile = p;
                self.direction = 1.0;
                self.restart(true);
            }
            Command::ToggleContinuous => {
                self.continuous = !self.continuous;
                let what = if self.continuous { "on" } else { "off" };
                self.log(format!("continuous extend/retract cycles {what}"));
            }
            Command::Act(action) => self.act(&action),
            Command::Jam(contact) => {
                let action = self.jam_step(contact);
                self.act(&action);
            }
            Command::ClearLast => match self.last_family {
                Some(f) => self.act(&Action::Clear(Some(f))),
                None => self.log("nothing to clear".to_string()),
            },
            Command::ScrollLog(n) => {
                let max = self.events.len().saturating_sub(1);
                self.log_scroll = self.log_scroll.saturating_add_signed(n as isize).min(max);
            }
            Command::FollowLog => self.log_scroll = 0,
            Command::Acknowledge => {
                let up: Vec<&str> = AlarmKind::ALL
                    .iter()
                    .filter(|k| self.alarm_was_up[k.index()])
                    .map(|k| k.label())
                    .collect();
                if up.is_empty() {
                    self.log("no alarm to acknowledge".to_string());
                } else {
                    self.alarm_acked = self.alarm_was_up;
                    self.log(format!("acknowledged: {}", up.join(", ")));
                }
            }
            Command::ToggleFreeze => {
                if self.frozen.take().is_some() {
                    self.log("plots live again (freeze on alarm stays armed)".to_string());
                } else {
                    self.freeze_on_alarm = !self.freeze_on_alarm;
                    let what = if self.freeze_on_alarm { "armed" } else { "off" };
                    self.log(format!("freeze plots on alarm {what}"));
                }
            }
            Command::Snapshot => self.snapshot_due = true,
            Command::ToggleRecording => self.toggle_recording(),
            Command::OpenPicker => {
                let p = super::picker::Picker::scan(&self.scenario_dir);
                if p.entries.is_empty() {
                    self.log(format!("no scenario files under {}", self.scenario_dir.display()));
                } else {
                    self.picker = Some(p);
                }
            }
            Command::PickerStep(n) => {
                if let Some(p) = &mut self.picker {
                    p.step(n);
                }
            }
            Command::ClosePicker => self.picker = None,
            Command::PickerChoose => {
                if let Some(path) =
                    self.picker.take().and_then(|p| p.chosen().map(std::path::Path::to_path_buf))
                {
                    match Scenario::load(&path) {
                        Ok(sc) => self.load_scenario(sc, &path),
                        // The message names the file, line and field; the session goes on.
                        Err(e) => self.log(format!("not loaded: {e}")),
                    }
                }
            }
            Command::ToggleHelp => self.help = !self.help,
            Command::Quit => self.quit = true,
        }
    }

    fn act(&mut self, action: &Action) {
        let n = self.twin.apply(action);
        if self.markers.len() == MARKERS {
            self.markers.pop_front();
        }
        self.markers.push_back((self.sim_time_s(), matches!(action, Action::Inject { .. })));
        if let Action::Inject { kind, .. } = action {
            self.last_family = Some(FaultClass::of(kind));
        }
        let note = if matches!(action, Action::Clear(_)) { format!(" ({n} removed)") } else { String::new() };
        let text = format!("{}{note}", action.describe());
        let t = self.sim_time_s();
        if let Some(r) = &mut self.recorder {
            r.event(t, &text);
        }
        self.log(text);
    }

    /// The action one more press of a jam key asks for: a jam-onset step while the contact's
    /// severity is below 1, a seizure once it is there.
    fn jam_step(&self, contact: Contact) -> Action {
        // From the schedule, not the condition: keys pressed within one step all count.
        let t = self.twin.time_s();
        let (mut nut, mut screw) = (0.0, 0.0);
        for f in self.twin.faults() {
            if let FaultKind::Jam { contact: c, severity } = f.kind {
                let w = f.weight(t) * severity;
                nut += if c != Contact::Screw { w } else { 0.0 };
                screw += if c != Contact::Nut { w } else { 0.0 };
            }
        }
        let now = match contact {
            Contact::Nut => nut,
            Contact::Screw => screw,
            Contact::Both => f64::min(nut, screw),
        };
        if now >= 1.0 - 1e-9 { Action::step(FaultKind::Seizure) } else { super::keys::faults::jam(contact) }
    }

    fn profile_for_cycle(&self) -> (SpeedProfile, f64) {
        let base = match self.profile {
            ProfileChoice::Scenario => self.scenario.config.profile.clone(),
            ProfileChoice::Paper(rpm) => {
                let rad = std::f64::consts::PI / 30.0;
                SpeedProfile::trapezoid(
                    rpm * rad,
                    paper_cycle::START_S,
                    paper_cycle::ACCEL_RPM_PER_S * rad,
                    paper_cycle::DECEL_START_S,
                    paper_cycle::DURATION_S,
                )
                .expect("the paper cycle is valid")
            }
        };
        let end = match self.profile {
            ProfileChoice::Scenario => self.scenario.duration_s,
            ProfileChoice::Paper(_) => paper_cycle::DURATION_S,
        };
        if self.direction > 0.0 {
            return (base, end);
        }
        let reversed = base.points().iter().map(|&(t, w)| (t, -w)).collect();
        (SpeedProfile::new(reversed).expect("a negated profile is valid"), end)
    }

    /// Starts the cycle again: `fresh` restarts with the scenario's own faults and actions, else
    /// the next cycle of a continuous run carries the faults active now.
    fn restart(&mut self, fresh: bool) {
        let (profile, _) = self.profile_for_cycle();
        let now = self.twin.time_s();
        let carried: Vec<Fault> = self
            .twin
            .faults()
            .iter()
            .filter(|f| f.weight(now) > 0.0)
            .map(|f| Fault { at_s: 0.0, ramp_s: 0.0, until_s: None, ..*f })
            .collect();
        // The paper cycles are speed demands: they leave a position-controlled scenario's loop out.
        let position = match self.profile {
            ProfileChoice::Scenario => self.scenario.config.position.clone(),
            ProfileChoice::Paper(_) => None,
        };
        let cfg = if fresh {
            TwinConfig { profile, position, ..self.scenario.config.clone() }
        } else {
            TwinConfig {
                profile,
                position,
                faults: carried,
                actions: Vec::new(),
                ..self.scenario.config.clone()
            }
        };
        self.time_offset_s += now;
        // Continuous cycles carry the nut's travel over (extend, then retract back); a fresh
        // restart starts the stroke again, as the scenario does.
        let start_m = self.scenario.config.params.ballscrew.initial_position_m;
        self.position_offset_m =
            if fresh { 0.0 } else { self.position_offset_m + self.last.position_m - start_m };
        if let Some(r) = &mut self.recorder {
            r.schedule(self.time_offset_s, &cfg.faults, &cfg.actions);
        }
        self.twin = Twin::new(cfg);
        if fresh {
            self.health = self.fresh_health.clone();
        }
        self.step_debt = 0.0;
        let dir = if self.extending() { "extend" } else { "retract" };
        let what = if fresh { "restart" } else { "next cycle" };
        self.log(format!("{what}: cycle {} ({dir}), {}", self.cycle, self.profile_label()));
    }

    /// The profile in words.
    pub fn profile_label(&self) -> String {
        match self.profile {
            ProfileChoice::Scenario => "scenario profile".to_string(),
            ProfileChoice::Paper(rpm) => format!("paper cycle {rpm} rpm"),
        }
    }

    fn end_of_cycle(&mut self) {
        if self.continuous {
            self.cycle += 1;
            self.direction = -self.direction;
            self.restart(false);
        } else {
            self.paused = true;
            self.log("cycle done, paused: r again, l loop".to_string());
        }
    }

    /// One control period: step the twin and feed every consumer.
    #[inline]
    fn step_once(&mut self) {
        let s = self.twin.step();
        self.health.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y, s.current_limited);
        let t = self.time_offset_s + s.t_s;
        let flags = self.alarms.push(&s);
        for (k, up) in flags.into_iter().enumerate() {
            // The log follows the alarm as shown (held ALARM_HOLD_S after it last fired), so a
            // flag that flickers every period is one raise and one clear, not hundreds.
            if up {
                self.alarm_last_s[k] = t;
                if !self.alarm_was_up[k] {
                    self.alarm_was_up[k] = true;
                    self.alarm_acked[k] = false;
                    self.bell_due |= self.bell;
                    self.alarm_raised_s[k] = t;
                    self.log(format!("ALARM {} raised", AlarmKind::ALL[k].label()));
                    if self.freeze_on_alarm && self.frozen.is_none() {
                        // Up to this period: the sample that raised it is recorded below.
                        let mut plots = self.history.clone();
                        plots.record(t, &s, self.position_offset_m);
                        self.frozen = Some((t, Box::new(plots)));
                        self.log("plots frozen on the alarm (z releases)".to_string());
                    }
                }
            } else if self.alarm_was_up[k] && t - self.alarm_last_s[k] > ALARM_HOLD_S {
                self.alarm_was_up[k] = false;
                let lasted = self.alarm_last_s[k] - self.alarm_raised_s[k];
                self.log(format!("alarm {} cleared (up {lasted:.2} s)", AlarmKind::ALL[k].label()));
            }
        }
        self.history.record(t, &s, self.position_offset_m);
        if let Some(r) = &mut self.recorder {
            r.sample(t, &s, &flags, Some(self.health.live()));
            r.monitor(t, self.health.monitor(), &self.health.verdict());
        }
        if t >= self.next_class_s {
            self.next_class_s = t + CLASS_PERIOD_S;
            let worst = self.verdict().classes.worst();
            self.class_history.push(worst);
            self.session.push(worst);
        }
        self.last = s;
    }

    /// Advances `sim_s` of simulated time (whole control periods; the remainder is carried).
    /// Returns the control periods stepped.
    pub fn advance(&mut self, sim_s: f64) -> u64 {
        let ts = self.twin.sample_time_s();
        self.step_debt += sim_s / ts;
        let n = self.step_debt.floor().max(0.0) as u64;
        self.step_debt -= n as f64;
        for _ in 0..n {
            if self.twin.time_s() >= self.cycle_end_s() {
                self.end_of_cycle();
                if self.paused {
                    self.step_debt = 0.0;
                    return 0;
                }
            }
            self.step_once();
        }
        n
    }

    /// Steps as fast as possible until `budget` of wall time has passed; returns the periods.
    pub fn advance_for(&mut self, budget: Duration) -> u64 {
        let t0 = Instant::now();
        let chunk = 1000.0 * self.twin.sample_time_s();
        let mut n = 0;
        while t0.elapsed() < budget && !self.paused {
            n += self.advance(chunk);
        }
        n
    }

    /// Length of the current cycle, s.
    pub fn cycle_end_s(&self) -> f64 {
        match self.profile {
            ProfileChoice::Scenario => self.scenario.duration_s,
            ProfileChoice::Paper(_) => paper_cycle::DURATION_S,
        }
    }
}
