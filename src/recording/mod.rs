//! Recording runs and dashboard sessions as Rerun traces: a `.rrd` file, a live viewer, or both.
//!
//! Entity layout (timeline `sim_time`, simulated seconds; no wall-clock `log_time`):
//! `motor/current/iq`, `motor/current/id`, `motor/current/abc` (ia, ib, ic), `motor/speed/demand`,
//! `motor/speed/actual` (rpm), `ballscrew/friction_torque`, `ballscrew/load_torque` (N m),
//! `ballscrew/position` (m), `health/votes` (Healthy, Degrading, Faulty shares), `health/class`,
//! `faults` and `alarms` (text logs). The file is written under a temporary name and renamed into
//! place when the stream is closed, which also happens while unwinding from a panic.

use crate::analysis::alarms::{AlarmFlags, AlarmKind};
use crate::health::class::HealthClass;
use crate::health::monitor::{ClassSet, DETECTORS, Detector, MonitorState, Verdict};
use crate::health::stream::LiveState;
use crate::twin::Sample;
use crate::twin::actions::{Action, TimedAction};
use crate::twin::faults::Fault;
use rerun::blueprint::{Blueprint, Horizontal, TextLogView, TimeSeriesView, Vertical};
use rerun::{RecordingStream, RecordingStreamBuilder, Scalars, SeriesLines, TextLog, TextLogLevel};
use std::path::{Path, PathBuf};

/// Timeline of every entity, simulated seconds.
pub const TIMELINE: &str = "sim_time";
/// How long closing waits for pending data to reach its sinks.
const FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);
/// Where `--connect` without an address streams to.
pub const DEFAULT_VIEWER: &str = "rerun+http://127.0.0.1:9876/proxy";
/// Default decimation: one row of the signals every this many control periods (1 kHz at 10 kHz).
pub const DEFAULT_EVERY: u64 = 10;
/// Vote shares are logged every this many control periods (10 Hz at 10 kHz), as the live
/// classifier updates.
const VOTES_EVERY: u64 = 1000;

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecordOptions {
    /// `.rrd` file to write.
    pub file: Option<PathBuf>,
    /// Viewer to stream to (`rerun+http://127.0.0.1:9876/proxy` if empty).
    pub connect: Option<String>,
    /// Signal decimation, control periods.
    pub every: u64,
}

impl RecordOptions {
    /// Whether anything is to be recorded.
    pub fn enabled(&self) -> bool {
        self.file.is_some() || self.connect.is_some()
    }
}

/// A recording that could not be started or finished.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// Opening the file or the connection failed.
    #[error("cannot record to {target}: {message}")]
    Start {
        /// File or address.
        target: String,
        /// Why.
        message: String,
    },
    /// Flushing or renaming at the end failed.
    #[error("recording to {path} failed at the end: {message}")]
    Finish {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
}

/// An open recording.
pub struct Recorder {
    rec: Option<RecordingStream>,
    /// (temporary file, final file).
    files: Option<(PathBuf, PathBuf)>,
    every: u64,
    count: u64,
    class: Option<Option<HealthClass>>,
    alarms: AlarmFlags,
    verdict: Option<ClassSet>,
    detectors: [bool; DETECTORS],
    monitor_count: u64,
}

/// Sets the timeline to `t_s` on first use only, so that a sample that logs nothing costs no
/// time-setting call and everything one call logs shares one time.
struct Stamp {
    t_s: f64,
    set: bool,
}

impl Stamp {
    fn at(&mut self, rec: &RecordingStream) {
        if !self.set {
            rec.set_duration_secs(TIMELINE, self.t_s);
            self.set = true;
        }
    }
}

const COLOURS: [[u8; 3]; 3] = [[31, 119, 180], [214, 39, 40], [44, 160, 44]];

/// The layout the file opens on: currents, speed and screw above, health and logs below.
pub fn blueprint() -> Blueprint {
    let ts = |name: &str, paths: &[&str]| {
        TimeSeriesView::new(name).with_contents(paths.iter().map(|p| format!("{p}/**")))
    };
    Blueprint::new(Vertical::new([
        Horizontal::new([
            ts("Iq, Id and iq* (A)", &["motor/current/iq", "motor/current/id", "motor/current/iq_ref"])
                .into(),
            ts("Phase currents (A)", &["motor/current/abc"]).into(),
            ts("Voltages (V)", &["motor/voltage"]).into(),
        ])
        .into(),
        Horizontal::new([
            ts("Speed (rpm)", &["motor/speed"]).into(),
            ts("Ballscrew torques (N m)", &["ballscrew/friction_torque", "ballscrew/load_torque"]).into(),
            ts("Nut position (m)", &["ballscrew/position"]).into(),
            ts("Motor torques (N m)", &["motor/torque"]).into(),
            ts("Power (W)", &["motor/power"]).into(),
        ])
        .into(),
        Horizontal::new([
            ts("Health votes and residual z", &["health/votes", "health/residual_z"]).into(),
            TextLogView::new("Events")
                .with_contents(["health/verdict", "health/detectors", "health/class", "faults", "alarms"])
                .into(),
        ])
        .into(),
    ]))
}

/// Checks that something listens at the viewer address `url` (`rerun+http://HOST:PORT/...`):
/// the SDK would otherwise buffer, then block logging, for a viewer that is not there.
fn probe_viewer(url: &str) -> Result<(), String> {
    use std::net::ToSocketAddrs;
    let rest = url.split_once("://").map_or(url, |(_, r)| r);
    let host_port = rest.split('/').next().unwrap_or(rest);
    let addrs: Vec<_> =
        host_port.to_socket_addrs().map_err(|e| format!("not a host:port address ({e})"))?.collect();
    for a in &addrs {
        if std::net::TcpStream::connect_timeout(a, std::time::Duration::from_secs(1)).is_ok() {
            return Ok(());
        }
    }
    Err("no Rerun viewer is listening there (start one with `rerun`)".to_string())
}

fn temp_path(target: &Path) -> PathBuf {
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    target.with_file_name(format!(".{name}.part-{}", std::process::id()))
}

impl Recorder {
    /// Starts a recording named `name`; the scheduled `faults` and `actions` are logged at their
    /// times in `faults` straight away.
    pub fn start(
        opts: &RecordOptions,
        name: &str,
        faults: &[Fault],
        actions: &[TimedAction],
    ) -> Result<Self, RecordError> {
        let start_err = |target: &str, e: &dyn std::fmt::Display| RecordError::Start {
            target: target.to_string(),
            message: e.to_string(),
        };
        let builder = RecordingStreamBuilder::new("ema-twin")
            .recording_name(name)
            .with_blueprint(blueprint())
            // The content depends on the scenario only: no wall-clock start time.
            .send_properties(false);
        let files = opts.file.as_ref().map(|f| (temp_path(f), f.clone()));
        let viewer = |url: &String| if url.is_empty() { DEFAULT_VIEWER.to_string() } else { url.clone() };
        if let Some(url) = &opts.connect {
            let url = viewer(url);
            probe_viewer(&url).map_err(|e| start_err(&url, &e))?;
        }
        let file_err = |e: &dyn std::fmt::Display| match &opts.file {
            Some(f) => start_err(&f.display().to_string(), e),
            None => start_err("nowhere", e),
        };
        let rec = match (&files, &opts.connect) {
            (Some((tmp, _)), None) => builder.save(tmp).map_err(|e| file_err(&e))?,
            (None, Some(url)) => {
                let url = viewer(url);
                builder.connect_grpc_opts(url.clone()).map_err(|e| start_err(&url, &e))?
            }
            (Some((tmp, _)), Some(url)) => {
                let url = viewer(url);
                let file = rerun::sink::FileSink::new(tmp).map_err(|e| file_err(&e))?;
                let grpc = rerun::sink::GrpcSink::new(url.parse().map_err(|e| start_err(&url, &e))?);
                builder.set_sinks((file, grpc)).map_err(|e| start_err(&url, &e))?
            }
            (None, None) => return Err(start_err("nowhere", &"neither --record nor --connect given")),
        };
        rec.set_log_time_enabled(false);
        let mut r = Self {
            rec: Some(rec),
            files,
            every: opts.every.max(1),
            count: 0,
            class: None,
            alarms: [false; crate::analysis::alarms::ALARMS],
            verdict: None,
            detectors: [false; DETECTORS],
            monitor_count: 0,
        };
        r.styles();
        for f in faults {
            let duration_s = f.until_s.map(|u| u - f.at_s);
            r.event(f.at_s, &Action::Inject { kind: f.kind, ramp_s: f.ramp_s, duration_s }.describe());
        }
        for a in actions {
            r.event(a.at_s, &a.action.describe());
        }
        Ok(r)
    }

    fn rec(&self) -> &RecordingStream {
        self.rec.as_ref().expect("open until finished")
    }

    fn styles(&self) {
        let rec = self.rec();
        let style = |path: &str, names: &[&str], colours: &[[u8; 3]]| {
            let s = SeriesLines::new().with_names(names.iter().copied()).with_colors(colours.iter().copied());
            // Styles are static; a failure here only loses colours, so it is not fatal.
            let _ = rec.log_static(path, &s);
        };
        style("motor/current/iq", &["iq"], &[COLOURS[0]]);
        style("motor/current/id", &["id"], &[COLOURS[1]]);
        style("motor/current/abc", &["ia", "ib", "ic"], &COLOURS);
        style("motor/speed/demand", &["demand"], &[[128, 128, 128]]);
        style("motor/speed/actual", &["actual"], &[COLOURS[2]]);
        style("ballscrew/friction_torque", &["friction"], &[COLOURS[0]]);
        style("ballscrew/load_torque", &["load"], &[COLOURS[1]]);
        style("ballscrew/position", &["position"], &[COLOURS[2]]);
        style("motor/voltage/dq", &["vd", "vq"], &[COLOURS[0], COLOURS[1]]);
        style("motor/current/iq_ref", &["iq*"], &[[128, 128, 128]]);
        style("motor/torque", &["electromagnetic", "motor viscous"], &[COLOURS[0], COLOURS[1]]);
        style("motor/power", &["input", "copper loss", "mechanical"], &COLOURS);
        style(
            "health/votes",
            &["Healthy", "Degrading", "Faulty"],
            &[[46, 139, 87], [230, 145, 30], [200, 40, 40]],
        );
    }

    /// Logs a fault injection or clearing at simulated time `t_s`.
    pub fn event(&mut self, t_s: f64, text: &str) {
        let rec = self.rec();
        rec.set_duration_secs(TIMELINE, t_s);
        let _ = rec.log("faults", &TextLog::new(text).with_level(TextLogLevel::WARN));
    }

    /// Takes one sample at display time `t_s` (s) with its alarms and, if known, the live health.
    pub fn sample(&mut self, t_s: f64, s: &Sample, alarms: &AlarmFlags, health: Option<&LiveState>) {
        let n = self.count;
        self.count += 1;
        let rec = self.rec.as_ref().expect("open until finished");
        let mut stamp = Stamp { t_s, set: false };
        let mut at = |rec: &RecordingStream| stamp.at(rec);
        // Events exactly when they happen.
        for (k, &up) in alarms.iter().enumerate() {
            if up != self.alarms[k] {
                at(rec);
                let (text, level) =
                    if up { ("raised", TextLogLevel::ERROR) } else { ("cleared", TextLogLevel::INFO) };
                let _ = rec.log(
                    "alarms",
                    &TextLog::new(format!("{} {text}", AlarmKind::ALL[k].label())).with_level(level),
                );
            }
        }
        self.alarms = *alarms;
        if let Some(h) = health {
            let class = h.class();
            if self.class != Some(class) {
                at(rec);
                let (text, level) = match class {
                    Some(HealthClass::Healthy) => ("Healthy", TextLogLevel::INFO),
                    Some(HealthClass::Degrading) => ("Degrading", TextLogLevel::WARN),
                    Some(HealthClass::Faulty) => ("Faulty", TextLogLevel::ERROR),
                    None => ("no class (not steady)", TextLogLevel::DEBUG),
                };
                let _ = rec.log("health/class", &TextLog::new(text).with_level(level));
                self.class = Some(class);
            }
            if n.is_multiple_of(VOTES_EVERY)
                && let Some(p) = h.prediction
            {
                at(rec);
                let _ = rec.log("health/votes", &Scalars::new(p.shares()));
            }
        }
        if !n.is_multiple_of(self.every) {
            return;
        }
        at(rec);
        let rpm = 30.0 / std::f64::consts::PI;
        let abc = s.phase_currents();
        let _ = rec.log("motor/current/iq", &Scalars::single(s.i_dq_meas.y));
        let _ = rec.log("motor/current/id", &Scalars::single(s.i_dq_meas.x));
        let _ = rec.log("motor/current/abc", &Scalars::new([abc.x, abc.y, abc.z]));
        let _ = rec.log("motor/speed/demand", &Scalars::single(s.speed_ref_rad_s * rpm));
        let _ = rec.log("motor/speed/actual", &Scalars::single(s.speed_rad_s * rpm));
        let _ = rec.log("ballscrew/friction_torque", &Scalars::single(s.friction_torque_nm));
        let _ = rec.log("ballscrew/load_torque", &Scalars::single(s.load_torque_nm));
        let _ = rec.log("ballscrew/position", &Scalars::single(s.position_m));
        let _ = rec.log("motor/voltage/dq", &Scalars::new([s.v_dq.x, s.v_dq.y]));
        let _ = rec.log("motor/current/iq_ref", &Scalars::single(s.iq_ref_a));
        let _ = rec.log("motor/torque", &Scalars::new([s.torque_nm, s.motor_viscous_nm]));
        let _ = rec.log("motor/power", &Scalars::new([s.input_power_w, s.copper_loss_w, s.mech_power_w]));
    }

    /// Takes the health monitor's state and the fused verdict at display time `t_s` (s): the
    /// verdict and detector changes as text when they happen, the residual's z at 10 Hz.
    pub fn monitor(&mut self, t_s: f64, st: &MonitorState, v: &Verdict) {
        let n = self.monitor_count;
        self.monitor_count += 1;
        let rec = self.rec.as_ref().expect("open until finished");
        let mut stamp = Stamp { t_s, set: false };
        let mut at = |rec: &RecordingStream| stamp.at(rec);
        if self.verdict != Some(v.classes) {
            at(rec);
            let level = match v.classes.worst() {
                Some(HealthClass::Healthy) => TextLogLevel::INFO,
                Some(HealthClass::Degrading) => TextLogLevel::WARN,
                Some(HealthClass::Faulty) => TextLogLevel::ERROR,
                None => TextLogLevel::DEBUG,
            };
            let text = format!("{}: {}", v.classes.label(), v.reason.text());
            let _ = rec.log("health/verdict", &TextLog::new(text).with_level(level));
            self.verdict = Some(v.classes);
        }
        for (k, &up) in st.detectors.iter().enumerate() {
            if up != self.detectors[k] {
                at(rec);
                let (text, level) =
                    if up { ("raised", TextLogLevel::WARN) } else { ("cleared", TextLogLevel::INFO) };
                let msg = format!("detector {} {text}", Detector::ALL[k].name());
                let _ = rec.log("health/detectors", &TextLog::new(msg).with_level(level));
            }
        }
        self.detectors = st.detectors;
        if n.is_multiple_of(VOTES_EVERY)
            && let Some(z) = st.z
        {
            at(rec);
            let _ = rec.log("health/residual_z", &Scalars::single(z));
        }
    }

    /// Flushes, closes the stream (which writes the file's footer) and renames the file into
    /// place; returns the file's path, if any.
    pub fn finish(mut self) -> Result<Option<PathBuf>, RecordError> {
        self.close()
    }

    fn close(&mut self) -> Result<Option<PathBuf>, RecordError> {
        let Some(rec) = self.rec.take() else { return Ok(None) };
        // Bounded: an unreachable viewer must not hang the end of a run.
        let flushed = rec.flush_with_timeout(FLUSH_TIMEOUT);
        // Dropping the last handle ends the stream and writes the footer.
        drop(rec);
        let Some((tmp, path)) = self.files.take() else { return Ok(None) };
        let fail = |message: String| RecordError::Finish { path: path.display().to_string(), message };
        flushed.map_err(|e| fail(e.to_string()))?;
        std::fs::rename(&tmp, &path).map_err(|e| fail(e.to_string()))?;
        Ok(Some(path))
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // On early returns and panics the recording is still closed and kept.
        let _ = self.close();
    }
}
