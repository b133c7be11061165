//! The dashboard's update: what each command does to the state, and how simulated time moves
//! it on, cycle by cycle, through the session's run loop.

use super::{App, MARKERS, Pace, SINGLE_STEP_S, SPEEDS};
use crate::dashboard::command::{Command, ProfileChoice};
use crate::dashboard::injections;
use crate::dashboard::picker::Picker;
use crate::health::monitor::pipeline::HealthPipeline;
use crate::model::profile::SpeedProfile;
use crate::recording::{Closed, RecordOptions, Recorder};
use crate::scenario::Scenario;
use crate::twin::actions::{Action, FaultFamily};
use crate::twin::faults::Fault;
use crate::twin::run::Runner;
use crate::twin::{Twin, TwinConfig};
use crate::units::rpm_to_rad_s;
use std::path::Path;
use std::time::{Duration, Instant};

impl App {
    /// Replaces the scenario with `sc` (read from `path`) and starts it afresh, with a health
    /// pipeline for its nominal parameters; the session's clock, log and recording go on.
    fn load_scenario(&mut self, sc: Scenario, path: &Path) {
        let ts = sc.config.params.drive.sample_time_s();
        self.fresh_health = HealthPipeline::new(&sc.config.params, ts, &self.training);
        self.runner = Runner::new(&sc.config.params.drive);
        self.scenario = sc;
        self.profile = ProfileChoice::Scenario;
        self.direction = 1.0;
        self.cycle = 1;
        self.paused = false;
        self.session.outputs.frozen = None;
        self.log(format!("loaded {} ({})", self.scenario.name, path.display()));
        self.restart(true);
    }

    /// Stops and saves the recording, or starts one to `session-TTTT.TTTs.rrd` (session time; a
    /// taken name gets `-2`, `-3`, ...) with the faults in force logged at their times.
    fn toggle_recording(&mut self) {
        if self.session.outputs.recorder.is_some() {
            let label = self.recording.clone().unwrap_or_default();
            let text = match self.finish_recording().and_then(|c| c.map(Closed::commit).transpose()) {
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
        let Some(name) = crate::dashboard::snapshot::free_stem(&self.output_dir, &stem, &["rrd"]) else {
            self.log(format!("recording not started: {stem}: every name is taken"));
            return;
        };
        let path = self.output_dir.join(format!("{name}.rrd"));
        let opts = RecordOptions {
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
                let kind = self.twin.jam_step(contact, injections::JAM_STEP);
                self.act(&Action::step(kind));
            }
            Command::ClearLast => match self.last_family {
                Some(f) => self.act(&Action::Clear(Some(f))),
                None => self.log("nothing to clear".to_string()),
            },
            Command::ScrollLog(n) => self.session.outputs.log.scroll_by(n),
            Command::FollowLog => self.session.outputs.log.follow(),
            Command::Acknowledge => {
                let up = self.session.outputs.alarms.acknowledge();
                if up.is_empty() {
                    self.log("no alarm to acknowledge".to_string());
                } else {
                    self.log(format!("acknowledged: {}", up.join(", ")));
                }
            }
            Command::ToggleFreeze => {
                let live = &mut self.session.outputs;
                if live.frozen.take().is_some() {
                    self.log("plots live again (freeze on alarm stays armed)".to_string());
                } else {
                    live.freeze_on_alarm = !live.freeze_on_alarm;
                    let what = if live.freeze_on_alarm { "armed" } else { "off" };
                    self.log(format!("freeze plots on alarm {what}"));
                }
            }
            Command::Snapshot => self.snapshot_due = true,
            Command::ToggleRecording => self.toggle_recording(),
            Command::OpenPicker => {
                let p = Picker::scan(&self.scenario_dir);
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
                if let Some(path) = self.picker.take().and_then(|p| p.chosen().map(Path::to_path_buf)) {
                    match Scenario::load(&path) {
                        Ok(sc) => self.load_scenario(sc, &path),
                        // The message names the file, line and field; the session goes on.
                        Err(e) => self.log(format!("not loaded: {e}")),
                    }
                }
            }
            Command::ToggleHelp => self.help = !self.help,
            Command::ToggleLog => self.log_full = !self.log_full,
            Command::Quit => self.quit = true,
            // The terminal is the event loop's: it suspends before the state sees the key.
            Command::Suspend => {}
        }
    }

    fn act(&mut self, action: &Action) {
        let n = self.twin.apply(action);
        if self.markers.len() == MARKERS {
            self.markers.pop_front();
        }
        self.markers.push_back((self.sim_time_s(), matches!(action, Action::Inject { .. })));
        if let Action::Inject { kind, .. } = action {
            self.last_family = Some(FaultFamily::of(kind));
        }
        let note = if matches!(action, Action::Clear(_)) { format!(" ({n} removed)") } else { String::new() };
        let text = format!("{}{note}", action.describe());
        let t = self.sim_time_s();
        if let Some(r) = &mut self.session.outputs.recorder {
            r.event(t, &text);
        }
        self.log(text);
    }

    fn profile_for_cycle(&self) -> SpeedProfile {
        let base = match self.profile {
            ProfileChoice::Scenario => self.scenario.config.profile.clone(),
            ProfileChoice::Paper(rpm) => SpeedProfile::paper_cycle(rpm_to_rad_s(rpm)),
        };
        if self.direction > 0.0 {
            return base;
        }
        let reversed = base.points().iter().map(|&(t, w)| (t, -w)).collect();
        SpeedProfile::new(reversed).expect("a negated profile is valid")
    }

    /// Starts the cycle again: `fresh` restarts with the scenario's own faults and actions, else
    /// the next cycle of a continuous run carries the faults active now.
    fn restart(&mut self, fresh: bool) {
        let profile = self.profile_for_cycle();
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
        self.session.set_offset(self.time_offset_s);
        // Continuous cycles carry the nut's travel over (extend, then retract back); a fresh
        // restart starts the stroke again, as the scenario does.
        let start_m = self.scenario.config.params.ballscrew.initial_position_m;
        let live = &mut self.session.outputs;
        live.position_offset_m =
            if fresh { 0.0 } else { live.position_offset_m + live.last.position_m - start_m };
        if let Some(r) = &mut live.recorder {
            r.schedule(self.time_offset_s, &cfg.faults, &cfg.actions);
        }
        self.twin = Twin::new(cfg);
        if fresh {
            self.session.set_health(Some(self.fresh_health.clone()));
            self.session.outputs.unit = self.fresh_unit();
        }
        self.step_debt = 0.0;
        let dir = if self.extending() { "extend" } else { "retract" };
        let what = if fresh { "restart" } else { "next cycle" };
        self.log(format!("{what}: cycle {} ({dir}), {}", self.cycle, self.profile_label()));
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

    /// Advances `sim_s` of simulated time (whole control periods; the remainder is carried).
    /// Returns the control periods stepped.
    pub fn advance(&mut self, sim_s: f64) -> u64 {
        let ts = self.twin.sample_time_s();
        self.step_debt += sim_s / ts;
        let n = self.step_debt.floor().max(0.0) as u64;
        self.step_debt -= n as f64;
        let mut left = n;
        while left > 0 {
            if self.twin.time_s() >= self.cycle_end_s() {
                self.end_of_cycle();
                if self.paused {
                    self.step_debt = 0.0;
                    return 0;
                }
            }
            let periods = left.min(self.twin.periods_before(self.cycle_end_s()));
            self.runner.run(&mut self.twin, periods, None, &mut self.session);
            left -= periods;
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
}
