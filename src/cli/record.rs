//! `--record`, `--connect` and `--record-every`, shared by `run` and `tui`, and the fixed
//! timestamp that makes recordings reproducible.

use crate::recording::{DEFAULT_EVERY, RecordOptions, Recorder};
use crate::scenario::Scenario;
use std::path::PathBuf;

/// A recording's file is at most this many bytes per recorded value (every bit noisy; the
/// row's id, time and offset shared by its values), as measured on the paper cycle.
const WORST_BYTES_PER_VALUE: f64 = 8.8;
/// Above this many bytes a recording's size is pointed out: a file of about 500 MB did not open
/// in the web viewer within 12 minutes.
const LARGE_FILE_BYTES: f64 = 200e6;

/// `--record` / `--connect` / `--record-every`, shared by `run` and `tui`.
#[derive(Debug, Clone, clap::Args)]
pub(super) struct RecordArgs {
    /// Record the run to this Rerun .rrd file (open it with `rerun FILE.rrd`).
    #[arg(long, value_name = "FILE.rrd")]
    pub(super) record: Option<PathBuf>,
    /// Stream to a running Rerun viewer (default rerun+http://127.0.0.1:9876/proxy), instead of
    /// or as well as --record.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
    pub(super) connect: Option<String>,
    /// Record the signals every N control periods (default 10: 1 kHz at 10 kHz).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_EVERY, value_parser = clap::value_parser!(u64).range(1..=crate::scenario::MAX_EVERY))]
    pub(super) record_every: u64,
}

impl RecordArgs {
    /// No recording.
    pub(super) fn none() -> Self {
        Self { record: None, connect: None, record_every: DEFAULT_EVERY }
    }

    /// The recording asked for, started, or `None` when none was.
    pub(super) fn start(&self, sc: &Scenario) -> Result<Option<Recorder>, Box<dyn std::error::Error>> {
        let opts = RecordOptions {
            file: self.record.clone(),
            connect: self.connect.clone(),
            every: self.record_every,
            start_time_s: None,
        };
        if !opts.enabled() {
            return Ok(None);
        }
        let opts = RecordOptions { start_time_s: source_date_epoch()?, ..opts };
        Ok(Some(Recorder::start(&opts, &sc.name, &sc.config.faults, &sc.config.actions)?))
    }

    /// A note for a file recording of `duration_s` (s) at control period `ts` (s) that may be
    /// large, with the rate that would keep it small; `None` when it is not.
    pub(super) fn size_note(&self, duration_s: f64, ts: f64) -> Option<String> {
        let path = self.record.as_deref()?;
        let rows = duration_s / (ts * self.record_every as f64);
        let bytes = rows * crate::twin::signals::recorded().count() as f64 * WORST_BYTES_PER_VALUE;
        if bytes <= LARGE_FILE_BYTES {
            return None;
        }
        // The smallest power of ten that keeps the file under the limit.
        let mut every = self.record_every;
        while every < crate::scenario::MAX_EVERY
            && bytes * self.record_every as f64 / every as f64 > LARGE_FILE_BYTES
        {
            every *= 10;
        }
        let every = every.min(crate::scenario::MAX_EVERY);
        Some(format!(
            "note: {} will hold {:.0} s of signals at {} Hz, up to {:.0} MB (a third of that with \
             noise-free sensors), which viewers open slowly; --record-every {every} records them at {} Hz \
             (the health and event logs are unchanged)",
            path.display(),
            duration_s,
            super::out::short(1.0 / (ts * self.record_every as f64)),
            bytes / 1e6,
            super::out::short(1.0 / (ts * every as f64)),
        ))
    }
}

/// `SOURCE_DATE_EPOCH` (whole seconds since the Unix epoch), the reproducible-builds
/// convention for a fixed timestamp: recordings made with it are equal run to run.
fn source_date_epoch() -> Result<Option<i64>, String> {
    let Some(v) = std::env::var_os("SOURCE_DATE_EPOCH") else { return Ok(None) };
    let text = v.to_string_lossy();
    match text.trim().parse::<i64>() {
        Ok(s) if (0..=253_402_300_799).contains(&s) => Ok(Some(s)),
        _ => Err(format!(
            "SOURCE_DATE_EPOCH = \"{}\" is not whole seconds since 1970-01-01 (allowed range 0 to 253402300799, \
             the end of year 9999)",
            crate::scenario::error::printable(&text)
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(every: u64) -> RecordArgs {
        RecordArgs { record: Some("r.rrd".into()), connect: None, record_every: every }
    }

    #[test]
    fn a_long_recording_is_pointed_out_with_the_rate_that_keeps_it_small() {
        // An hour at 1 kHz: 3.6e6 rows of 19 values at up to 8.8 bytes, 602 MB.
        let note = args(10).size_note(3600.0, 1e-4).expect("a note");
        assert!(note.contains("3600 s of signals at 1000 Hz, up to 602 MB"), "{note}");
        assert!(note.contains("--record-every 100 records them at 100 Hz"), "{note}");
        // 20 minutes at 1 kHz is 201 MB, 19 minutes 191 MB.
        assert!(args(10).size_note(1200.0, 1e-4).is_some());
        assert!(args(10).size_note(1140.0, 1e-4).is_none());
        // The paper's 20 s cycle at the full 10 kHz, and nothing recorded to a file.
        assert!(args(1).size_note(20.0, 1e-4).is_none());
        let viewer_only = RecordArgs { record: None, ..args(1) };
        assert!(viewer_only.size_note(36_000.0, 1e-4).is_none());
    }
}
