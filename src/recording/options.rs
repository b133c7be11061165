//! What a recording is asked for, and how starting or finishing one fails.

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
