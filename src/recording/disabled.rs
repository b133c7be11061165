//! The recorder of a build without Rerun (the `recording` feature off): the recorder's API, and
//! asking for a recording is an error that says how to get one. No value of [`Recorder`] can
//! exist, so none of its methods can run.

use super::options::{RecordError, RecordOptions};
use crate::health::classify::stream::LiveState;
use crate::health::monitor::detectors::MonitorState;
use crate::health::monitor::verdict::Verdict;
use crate::session::Context;
use crate::twin::Sample;
use crate::twin::actions::TimedAction;
use crate::twin::alarms::AlarmFlags;
use crate::twin::faults::Fault;
use crate::twin::run::Observer;
use std::path::PathBuf;

/// A recording, which this build cannot make.
pub enum Recorder {}

impl Recorder {
    /// Refuses: this build records nothing.
    pub fn start(
        opts: &RecordOptions,
        _name: &str,
        _faults: &[Fault],
        _actions: &[TimedAction],
    ) -> Result<Self, RecordError> {
        let target = match (&opts.file, &opts.connect) {
            (Some(f), _) => f.display().to_string(),
            (None, Some(url)) => url.clone(),
            (None, None) => "nowhere".to_string(),
        };
        Err(RecordError::Start {
            target,
            message: "this ema-twin was built without Rerun recording (cargo feature `recording`); \
                      build it with the default features"
                .to_string(),
        })
    }

    /// Never runs.
    pub fn schedule(&mut self, _offset_s: f64, _faults: &[Fault], _actions: &[TimedAction]) {
        match *self {}
    }

    /// Never runs.
    pub fn event(&mut self, _t_s: f64, _text: &str) {
        match *self {}
    }

    /// Never runs.
    pub fn sample(&mut self, _t_s: f64, _s: &Sample, _alarms: &AlarmFlags, _health: Option<&LiveState>) {
        match *self {}
    }

    /// Never runs.
    pub fn monitor(&mut self, _t_s: f64, _st: &MonitorState, _v: &Verdict) {
        match *self {}
    }

    /// Never runs.
    pub fn finish(self) -> Result<Closed, RecordError> {
        match self {}
    }
}

impl Observer<Context> for Recorder {
    fn observe(&mut self, _: &Sample, _: &AlarmFlags, _: &Context) {
        match *self {}
    }
}

/// A closed recording, which this build cannot have.
pub struct Closed {
    /// Why the viewer did not take all the data, if it did not.
    pub viewer_error: Option<String>,
    never: std::convert::Infallible,
}

impl Closed {
    /// Never runs.
    pub fn commit(self) -> Result<Option<PathBuf>, RecordError> {
        match self.never {}
    }
}
