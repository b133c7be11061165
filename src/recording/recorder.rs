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
use super::part::Part;
use super::viewer::{self, ViewerLink};
use crate::health::classify::stream::LiveState;
use crate::health::features::class::HealthClass;
use crate::health::monitor::detectors::{DETECTORS, Detector, MonitorState};
use crate::health::monitor::pipeline::HealthPipeline;
use crate::health::monitor::verdict::{ClassSet, Verdict};
use crate::session::Context;
use crate::twin::Sample;
use crate::twin::actions::{Action, TimedAction};
use crate::twin::alarm_hold::{AlarmHold, Change};
use crate::twin::alarms::AlarmFlags;
use crate::twin::faults::Fault;
use crate::twin::run::Observer;
use re_sdk::{RecordingStream, RecordingStreamBuilder};
use re_sdk_types::archetypes::SeriesLines;
use re_sdk_types::components::TextLogLevel;
use std::path::PathBuf;

/// How long closing waits for pending data to reach its sinks.
const FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);
/// How long the viewer's thread tries to flush, within [`FLUSH_TIMEOUT`]: the rest is for its
/// stream to close.
const VIEWER_FLUSH: std::time::Duration = std::time::Duration::from_secs(4);
/// Vote shares and the residual are logged every this many control periods (10 Hz at 10 kHz),
/// as the live classifier updates.
const VOTES_EVERY: u64 = 1000;
/// With a viewer connected, buffered rows are sent every this much simulated time (ns): the
/// viewer lags by at most this.
const VIEWER_FLUSH_NS: i64 = 1_000_000_000;
/// Otherwise, and in any case, when this many signal rows are held (larger chunks carry less
/// per-chunk schema on disk).
pub const MAX_ROWS: usize = 4096;
/// The file's stream is flushed after every this many signal chunks. The SDK's writer thread
/// queues up to 1024 messages, which at full rate (`--record-every 1`, noisy sensors, a writer
/// slower than the twin) grew the process by about 100 MB per simulated quarter hour; waiting
/// for it here holds the backlog to about this many chunks of 0.6 MB.
const FILE_BACKLOG: u32 = 16;
/// A file recording: its stream and where its file is written.
struct FileSink {
    rec: RecordingStream,
    part: Part,
    /// Signal chunks sent since the last flush.
    unflushed: u32,
}

/// An open recording.
pub struct Recorder {
    file: Option<FileSink>,
    /// The live viewer's stream, on its own thread.
    viewer: Option<ViewerLink>,
    every: u64,
    count: u64,
    class: Option<Option<HealthClass>>,
    /// The alarms as held, for their log.
    alarms: AlarmHold,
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
                viewer::probe(&url).map_err(|e| start_err(&url, &e))?;
                let rec = builder().connect_grpc_opts(url.clone()).map_err(|e| start_err(&url, &e))?;
                Some(ViewerLink::spawn(url.clone(), rec, VIEWER_FLUSH).map_err(|e| start_err(&url, &e))?)
            }
            None => None,
        };
        let file = match &opts.file {
            Some(path) => {
                let target = path.display().to_string();
                let part = Part::create(path).map_err(|e| start_err(&target, &e))?;
                // On an error the folder goes with `part`: nothing is left.
                let rec = builder()
                    .save(part.file())
                    .map_err(|e| start_err(&target, &part.why_unwritten(&e.to_string())))?;
                Some(FileSink { rec, part, unflushed: 0 })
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
            alarms: AlarmHold::default(),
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

    /// Series names and colours of the health entities (static; the signals' are in the
    /// blueprint), sent ahead of all data: the stream's batcher then holds nothing that could
    /// land between two of the recorder's own chunks at a timing-dependent place.
    fn styles(&mut self) {
        let styles = |rec: &RecordingStream| {
            for s in [&VOTES, &RESIDUAL_Z] {
                let lines = SeriesLines::new()
                    .with_names(s.names.iter().copied())
                    .with_colors(s.colours.iter().copied());
                // A failure here only loses colours, so it is not fatal.
                let _ = rec.log_static(s.path, &lines);
            }
            let _ = rec.flush_with_timeout(FLUSH_TIMEOUT);
        };
        if let Some(f) = &self.file {
            styles(&f.rec);
        }
        if let Some(v) = &mut self.viewer {
            v.send(styles);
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
        // Held as on the dashboard: a flag flickering at the edge of the current limit is one
        // raise, when it first fired, and one clear, once it has been quiet for the hold.
        let log = &mut self.texts[ALARM_LOG];
        self.alarms.update(t_s, alarms, |c| match c {
            Change::Raised(k) => log.push(t_ns, format!("{} raised", k.label()), TextLogLevel::ERROR),
            Change::Cleared(k, lasted) => {
                log.push(t_ns, format!("{} cleared (up {lasted:.2} s)", k.label()), TextLogLevel::INFO)
            }
        });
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
        let signal_chunk = chunks.first().is_some_and(|(p, _)| *p == SIGNALS_ENTITY);
        for (path, (time, cols)) in chunks {
            // Fails only for malformed columns, which the buffers cannot build.
            if let Some(v) = &mut self.viewer {
                let (time, cols) = (time.clone(), cols.clone());
                v.send(move |rec| {
                    let _ = rec.send_columns(path, [time], cols);
                });
            }
            if let Some(f) = &self.file {
                let _ = f.rec.send_columns(path, [time], cols);
            }
        }
        if let Some(f) = &mut self.file
            && signal_chunk
        {
            f.unflushed += 1;
            if f.unflushed >= FILE_BACKLOG {
                f.unflushed = 0;
                // A writer that has stopped (a full disk) fails at once and is reported at
                // the close; a slow one holds the run here for at most the timeout.
                let _ = f.rec.flush_with_timeout(FLUSH_TIMEOUT);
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
        let viewer_error = self.viewer.take().and_then(|v| v.close(FLUSH_TIMEOUT));
        let Some(FileSink { rec, part, .. }) = self.file.take() else {
            return Ok(Closed { pending: None, viewer_error });
        };
        let flushed = rec.flush_with_timeout(FLUSH_TIMEOUT);
        // Dropping the last handle ends the stream and writes the footer.
        drop(rec);
        let checked =
            flushed.map_err(|e| part.why_unwritten(&e.to_string())).and_then(|()| part.check_complete());
        let path = part.target().display().to_string();
        match checked {
            Ok(()) => Ok(Closed { pending: Some(part), viewer_error }),
            // The incomplete file goes with `part`.
            Err(message) => Err(RecordError::Finish { path, message }),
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

/// A closed recording whose file (complete, in its private folder) is not yet in place:
/// [`Closed::commit`] renames it; dropping it uncommitted removes it, so that a command that
/// fails replaces none of its outputs.
#[must_use = "the file is removed unless committed"]
pub struct Closed {
    pending: Option<Part>,
    /// Why the viewer did not take all the data, if it did not.
    pub viewer_error: Option<String>,
}

impl Closed {
    /// Renames the file into place; returns its path, if there is a file.
    pub fn commit(mut self) -> Result<Option<PathBuf>, RecordError> {
        let Some(part) = self.pending.take() else { return Ok(None) };
        let path = part.target().display().to_string();
        part.commit().map(Some).map_err(|e| RecordError::Finish { path, message: e.to_string() })
    }
}
