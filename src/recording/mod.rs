//! Recording runs and dashboard sessions as Rerun traces: a `.rrd` file, a live viewer, or both.
//!
//! The options and errors live here; the recorder is Rerun's ([`layout`] says what a file
//! holds, docs/recording.md how it is written) when the `recording` feature is on, and a
//! recorder that refuses to start, saying how to get one, when it is off.

#[cfg(feature = "recording")]
mod buffer;
#[cfg(not(feature = "recording"))]
mod disabled;
#[cfg(feature = "recording")]
pub mod layout;
#[cfg(feature = "recording")]
mod recorder;

#[cfg(not(feature = "recording"))]
pub use disabled::{Closed, Recorder};
#[cfg(feature = "recording")]
pub use recorder::{Closed, MAX_ROWS, Recorder, recording_name};
use std::path::PathBuf;

/// Timeline of every entity, simulated seconds.
pub const TIMELINE: &str = "sim_time";
/// Where `--connect` without an address streams to.
pub const DEFAULT_VIEWER: &str = "rerun+http://127.0.0.1:9876/proxy";
/// Default decimation: one row of the signals every this many control periods (1 kHz at 10 kHz).
pub const DEFAULT_EVERY: u64 = 10;

/// Where a recording goes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RecordOptions {
    /// `.rrd` file to write.
    pub file: Option<PathBuf>,
    /// Viewer to stream to (`rerun+http://127.0.0.1:9876/proxy` if empty).
    pub connect: Option<String>,
    /// Signal decimation, control periods.
    pub every: u64,
    /// The recording's start time, s since the Unix epoch (now if `None`): fixed, two
    /// recordings of one scenario are equal.
    pub start_time_s: Option<i64>,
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
