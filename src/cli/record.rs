//! `--record`, `--connect` and `--record-every`, shared by `run` and `tui`, and the fixed
//! timestamp that makes recordings reproducible.

use crate::recording::{DEFAULT_EVERY, RecordOptions, Recorder};
use crate::scenario::Scenario;
use std::path::PathBuf;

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
