//! The Rerun recorder: rows buffered per entity and sent as column chunks every [`MAX_ROWS`]
//! rows (and every simulated second with a viewer connected), so the chunks depend on the run
//! and the options alone, not on timing. The file is written under a temporary name and renamed
//! into place when the recording is closed and committed; a recording dropped without that (an
//! early return, a panic unwinding) is closed and committed by its `Drop`.

use super::buffer::{ScalarRows, StructRows, TextRows, nanos};
use super::layout::{
    self, RESIDUAL_Z, SIGNAL_VALUES, SIGNALS_ARCHETYPE, SIGNALS_COMPONENT, SIGNALS_ENTITY, TEXT_LOGS, VOTES,
};
use super::options::{DEFAULT_VIEWER, RecordError, RecordOptions, TIMELINE};
use crate::health::class::HealthClass;
use crate::health::monitor::{DETECTORS, Detector, MonitorState};
use crate::health::pipeline::HealthPipeline;
use crate::health::stream::LiveState;
use crate::health::verdict::{ClassSet, Verdict};
use crate::session::Context;
use crate::twin::Sample;
use crate::twin::actions::{Action, TimedAction};
use crate::twin::alarms::{ALARMS, AlarmFlags, AlarmKind};
use crate::twin::faults::Fault;
use crate::twin::run::Observer;
use re_sdk::{RecordingStream, RecordingStreamBuilder};
use re_sdk_types::archetypes::SeriesLines;
use re_sdk_types::components::TextLogLevel;
use std::path::{Path, PathBuf};

/// How long closing waits for pending data to reach its sinks.
const FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);
/// Vote shares and the residual are logged every this many control periods (10 Hz at 10 kHz),
/// as the live classifier updates.
const VOTES_EVERY: u64 = 1000;
/// With a viewer connected, buffered rows are sent every this much simulated time (ns): the
/// viewer lags by at most this.
const VIEWER_FLUSH_NS: i64 = 1_000_000_000;
/// Otherwise, and in any case, when this many signal rows are held (larger chunks carry less
/// per-chunk schema on disk).
pub const MAX_ROWS: usize = 4096;
/// A file recording: its stream and (temporary file, final file).
struct FileSink {
    rec: RecordingStream,
    tmp: PathBuf,
    path: PathBuf,
}

/// An open recording.
pub struct Recorder {
    file: Option<FileSink>,
    /// Viewer address and stream.
    viewer: Option<(String, RecordingStream)>,
    every: u64,
    count: u64,
    class: Option<Option<HealthClass>>,
    alarms: AlarmFlags,
    verdict: Option<ClassSet>,
    detectors: [bool; DETECTORS],
    monitor_count: u64,
    signals: StructRows,
    votes: ScalarRows,
    residual: ScalarRows,
    /// One per [`TEXT_LOGS`] entity.
    texts: [TextRows; TEXT_LOGS.len()],
    /// Simulated time of the last flush, ns.
    flushed_ns: i64,
    /// Simulated time between flushes, ns.
    flush_every_ns: i64,
}

/// Index of `faults` in [`TEXT_LOGS`], and so on.
const FAULT_LOG: usize = 0;
const ALARM_LOG: usize = 1;
const CLASS_LOG: usize = 2;
const VERDICT_LOG: usize = 3;
const DETECTOR_LOG: usize = 4;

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

/// The start time `secs` (s since the Unix epoch), or now, to the second.
fn start_time(secs: Option<i64>) -> re_sdk::time::Timestamp {
    let secs =
        secs.unwrap_or_else(|| re_sdk::time::Timestamp::now().nanos_since_epoch().div_euclid(1_000_000_000));
    re_sdk::time::Timestamp::from_nanos_since_epoch(secs.saturating_mul(1_000_000_000))
}

/// The display name of a recording of scenario `name` started at `started`.
pub fn recording_name(name: &str, started: re_sdk::time::Timestamp) -> String {
    format!("{name} {}", started.format_iso())
}

impl Recorder {
    /// Starts a recording of scenario `name`; the scheduled `faults` and `actions` are logged at
    /// their times in `faults`.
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
        if !opts.enabled() {
            return Err(start_err("nowhere", &"neither --record nor --connect given"));
        }
        let started = start_time(opts.start_time_s);
        // One recording id for the file and the viewer, so that both show the same recording.
        let id = re_sdk::external::re_log_types::RecordingId::random();
        let builder = || {
            RecordingStreamBuilder::new("ema-twin")
                .recording_id(id.clone())
                // `recording_id` turns the properties off; they carry the name and start time.
                .send_properties(true)
                .recording_name(recording_name(name, started))
                .recording_started(re_sdk::time::TimeInt::from(started))
                .with_blueprint(layout::blueprint())
                // An explicit --record or --connect is not overridden by RERUN=off.
                .enabled(true)
        };
        let viewer = match &opts.connect {
            Some(url) => {
                let url = if url.is_empty() { DEFAULT_VIEWER.to_string() } else { url.clone() };
                probe_viewer(&url).map_err(|e| start_err(&url, &e))?;
                let rec = builder().connect_grpc_opts(url.clone()).map_err(|e| start_err(&url, &e))?;
                Some((url, rec))
            }
            None => None,
        };
        let file = match &opts.file {
            Some(path) => {
                let tmp = temp_path(path);
                let rec = builder().save(&tmp).map_err(|e| start_err(&path.display().to_string(), &e))?;
                Some(FileSink { rec, tmp, path: path.clone() })
            }
            None => None,
        };
        let names: Vec<&str> = layout::fields().map(|f| f.name).collect();
        let mut r = Self {
            file,
            viewer,
            every: opts.every.max(1),
            count: 0,
            class: None,
            alarms: [false; ALARMS],
            verdict: None,
            detectors: [false; DETECTORS],
            monitor_count: 0,
            signals: StructRows::new(SIGNALS_ARCHETYPE, SIGNALS_COMPONENT, &names, MAX_ROWS),
            votes: ScalarRows::new(&[VOTES.names.len()], 64),
            residual: ScalarRows::new(&[RESIDUAL_Z.names.len()], 64),
            texts: Default::default(),
            flushed_ns: 0,
            flush_every_ns: if opts.connect.is_some() { VIEWER_FLUSH_NS } else { i64::MAX },
        };
        r.styles();
        r.schedule(0.0, faults, actions);
        Ok(r)
    }

    /// Logs scheduled `faults` and `actions` at their times, shifted by `offset_s` (s): a run's
    /// own at its start, a restarted cycle's at the restart.
    pub fn schedule(&mut self, offset_s: f64, faults: &[Fault], actions: &[TimedAction]) {
        for f in faults {
            let duration_s = f.until_s.map(|u| u - f.at_s);
            let kind = Action::Inject { kind: f.kind, ramp_s: f.ramp_s, duration_s };
            self.event(offset_s + f.at_s, &kind.describe());
        }
        for a in actions {
            self.event(offset_s + a.at_s, &a.action.describe());
        }
    }

    /// The open streams: the file's, then the viewer's.
    fn streams(&self) -> impl Iterator<Item = &RecordingStream> {
        self.file.iter().map(|f| &f.rec).chain(self.viewer.iter().map(|(_, r)| r))
    }

    /// Series names and colours of the health entities (static; the signals' are in the
    /// blueprint), sent ahead of all data: the stream's batcher then holds nothing that could
    /// land between two of the recorder's own chunks at a timing-dependent place.
    fn styles(&self) {
        for rec in self.streams() {
            for s in [&VOTES, &RESIDUAL_Z] {
                let lines = SeriesLines::new()
                    .with_names(s.names.iter().copied())
                    .with_colors(s.colours.iter().copied());
                // A failure here only loses colours, so it is not fatal.
                let _ = rec.log_static(s.path, &lines);
            }
            let _ = rec.flush_with_timeout(FLUSH_TIMEOUT);
        }
    }

    /// Logs a fault injection or clearing at simulated time `t_s`.
    pub fn event(&mut self, t_s: f64, text: &str) {
        self.texts[FAULT_LOG].push(nanos(t_s), text.to_string(), TextLogLevel::WARN);
    }

    /// Takes one sample at display time `t_s` (s) with its alarms and, if known, the live health.
    pub fn sample(&mut self, t_s: f64, s: &Sample, alarms: &AlarmFlags, health: Option<&LiveState>) {
        let n = self.count;
        self.count += 1;
        let t_ns = nanos(t_s);
        // Events exactly when they happen.
        for (k, &up) in alarms.iter().enumerate() {
            if up != self.alarms[k] {
                let (text, level) =
                    if up { ("raised", TextLogLevel::ERROR) } else { ("cleared", TextLogLevel::INFO) };
                let msg = format!("{} {text}", AlarmKind::ALL[k].label());
                self.texts[ALARM_LOG].push(t_ns, msg, level);
            }
        }
        self.alarms = *alarms;
        if let Some(h) = health {
            let class = h.class();
            if self.class != Some(class) {
                let (text, level) = match class {
                    Some(HealthClass::Healthy) => ("Healthy", TextLogLevel::INFO),
                    Some(HealthClass::Degrading) => ("Degrading", TextLogLevel::WARN),
                    Some(HealthClass::Faulty) => ("Faulty", TextLogLevel::ERROR),
                    None => ("no class (not steady)", TextLogLevel::DEBUG),
                };
                self.texts[CLASS_LOG].push(t_ns, text.to_string(), level);
                self.class = Some(class);
            }
            if n.is_multiple_of(VOTES_EVERY)
                && let Some(p) = h.prediction
            {
                self.votes.push(t_ns, &p.shares());
            }
        }
        if !n.is_multiple_of(self.every) {
            return;
        }
        let row: [f64; SIGNAL_VALUES] = layout::signal_values(s);
        self.signals.push(t_ns, &row);
        if self.signals.len() >= MAX_ROWS || t_ns.saturating_sub(self.flushed_ns) >= self.flush_every_ns {
            self.flushed_ns = t_ns;
            self.send_buffered();
        }
    }

    /// Takes the health monitor's state and the fused verdict at display time `t_s` (s): the
    /// verdict and detector changes as text when they happen, the residual's z at 10 Hz.
    pub fn monitor(&mut self, t_s: f64, st: &MonitorState, v: &Verdict) {
        let n = self.monitor_count;
        self.monitor_count += 1;
        let t_ns = nanos(t_s);
        if self.verdict != Some(v.classes) {
            let level = match v.classes.worst() {
                Some(HealthClass::Healthy) => TextLogLevel::INFO,
                Some(HealthClass::Degrading) => TextLogLevel::WARN,
                Some(HealthClass::Faulty) => TextLogLevel::ERROR,
                None => TextLogLevel::DEBUG,
            };
            let text = format!("{}: {}", v.classes.label(), v.reason.text());
            self.texts[VERDICT_LOG].push(t_ns, text, level);
            self.verdict = Some(v.classes);
        }
        for (k, &up) in st.detectors.iter().enumerate() {
            if up != self.detectors[k] {
                let (text, level) =
                    if up { ("raised", TextLogLevel::WARN) } else { ("cleared", TextLogLevel::INFO) };
                let msg = format!("detector {} {text}", Detector::ALL[k].name());
                self.texts[DETECTOR_LOG].push(t_ns, msg, level);
            }
        }
        self.detectors = st.detectors;
        if n.is_multiple_of(VOTES_EVERY)
            && let Some(z) = st.z
        {
            self.residual.push(t_ns, &[z]);
        }
    }

    /// Sends every buffered row, one chunk per entity, to every stream.
    fn send_buffered(&mut self) {
        let mut chunks = Vec::new();
        if !self.signals.is_empty() {
            chunks.push((SIGNALS_ENTITY, self.signals.take(TIMELINE)));
        }
        for (sig, rows) in [(&VOTES, &mut self.votes), (&RESIDUAL_Z, &mut self.residual)] {
            if !rows.is_empty() {
                chunks.extend(rows.take(TIMELINE).into_iter().map(|c| (sig.path, c)));
            }
        }
        for (path, rows) in TEXT_LOGS.iter().zip(&mut self.texts) {
            if !rows.is_empty() {
                chunks.push((path, rows.take(TIMELINE)));
            }
        }
        for (path, (time, cols)) in chunks {
            for rec in self.streams() {
                // Fails only for malformed columns, which the buffers cannot build.
                let _ = rec.send_columns(path, [time.clone()], cols.clone());
            }
        }
    }

    /// Sends what is buffered, flushes, closes the streams (which writes the file's footer) and
    /// returns the closed recording, whose file is renamed into place by [`Closed::commit`].
    pub fn finish(mut self) -> Result<Closed, RecordError> {
        self.close()
    }

    fn close(&mut self) -> Result<Closed, RecordError> {
        self.send_buffered();
        // Bounded: an unreachable viewer must not hang the end of a run. The viewer's failure
        // is reported, but it does not cost the file.
        let viewer_error = self.viewer.take().and_then(|(url, rec)| {
            let flushed = rec.flush_with_timeout(FLUSH_TIMEOUT);
            drop(rec);
            flushed.err().map(|e| format!("the viewer at {url} did not take all data: {e}"))
        });
        let Some(FileSink { rec, tmp, path }) = self.file.take() else {
            return Ok(Closed { pending: None, viewer_error });
        };
        let flushed = rec.flush_with_timeout(FLUSH_TIMEOUT);
        // Dropping the last handle ends the stream and writes the footer.
        drop(rec);
        let closed = Closed { pending: Some((tmp, path.clone())), viewer_error };
        match flushed {
            Ok(()) => Ok(closed),
            // `closed` removes the incomplete file when dropped here.
            Err(e) => Err(RecordError::Finish { path: path.display().to_string(), message: e.to_string() }),
        }
    }
}

impl Observer<Context> for Recorder {
    #[inline]
    fn observe(&mut self, s: &Sample, alarms: &AlarmFlags, ctx: &Context) {
        self.sample(ctx.t_s, s, alarms, ctx.health.as_ref().map(HealthPipeline::live));
        if let Some(h) = &ctx.health {
            self.monitor(ctx.t_s, h.monitor(), &h.verdict());
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        // On early returns and panics the recording is still closed and kept.
        if self.file.is_some() || self.viewer.is_some() {
            let _ = self.close().and_then(Closed::commit);
        }
    }
}

/// A closed recording whose file (complete, under its temporary name) is not yet in place:
/// [`Closed::commit`] renames it; dropping it uncommitted removes it, so that a command that
/// fails replaces none of its outputs.
#[must_use = "the file is removed unless committed"]
pub struct Closed {
    /// (temporary file, final file).
    pending: Option<(PathBuf, PathBuf)>,
    /// Why the viewer did not take all the data, if it did not.
    pub viewer_error: Option<String>,
}

impl Closed {
    /// Renames the file into place; returns its path, if there is a file.
    pub fn commit(mut self) -> Result<Option<PathBuf>, RecordError> {
        let Some((tmp, path)) = self.pending.take() else { return Ok(None) };
        match std::fs::rename(&tmp, &path) {
            Ok(()) => Ok(Some(path)),
            Err(e) => {
                let _ = std::fs::remove_file(&tmp);
                Err(RecordError::Finish { path: path.display().to_string(), message: e.to_string() })
            }
        }
    }
}

impl Drop for Closed {
    fn drop(&mut self) {
        if let Some((tmp, _)) = self.pending.take() {
            let _ = std::fs::remove_file(tmp);
        }
    }
}
