//! Trace CSV files: the time series `run --csv` writes (a column per CSV signal of the twin's
//! signal table, in its order and file units), and trace files opened for `analyse` and `fit`,
//! and analysed (`analyse`, one trace or a batch).

use super::input::{LineLimit, open_regular};
use crate::atomic::{AtomicFile, with_path};
use crate::health::reports::trace_report::TraceReport;
use crate::health::traces::analyser::TraceAnalyser;
use crate::health::traces::layout::TraceError;
use crate::health::unit::model::UnitModel;
use crate::health::unit::monitor::UnitAnalyser;
use crate::twin::Sample;
use crate::twin::alarms::AlarmFlags;
use crate::twin::run::Observer;
use crate::twin::signals::{self, TIME};
use std::io::Write;
use std::path::Path;

/// The header line: the time, then every CSV signal.
pub fn header() -> String {
    std::iter::once(TIME).chain(signals::csv_columns().map(|s| s.name)).collect::<Vec<_>>().join(",")
}

/// A trace CSV being written.
pub struct TraceCsv {
    file: AtomicFile,
    every: u64,
    count: u64,
    /// Decimals of the time column ([`signals::time_decimals`]).
    time_decimals: usize,
    error: Option<std::io::Error>,
}

impl TraceCsv {
    /// Starts a CSV that will become `target`, taking one sample in `every` of a twin sampled
    /// every `sample_time_s` (s).
    pub fn create(target: &Path, every: u64, sample_time_s: f64) -> Result<Self, std::io::Error> {
        let mut file = AtomicFile::create(target)?;
        writeln!(file, "{}", header()).map_err(|e| with_path(e, target))?;
        let time_decimals = signals::time_decimals(sample_time_s * every as f64);
        Ok(Self { file, every, count: 0, time_decimals, error: None })
    }

    /// Writes `s` if it is the first of its group of `every` samples; the first error is kept
    /// and reported by [`commit`](Self::commit).
    pub fn row(&mut self, s: &Sample) {
        let keep = self.count.is_multiple_of(self.every);
        self.count += 1;
        if !keep || self.error.is_some() {
            return;
        }
        let mut r = write!(self.file, "{:.*}", self.time_decimals, s.t_s);
        for sig in signals::csv_columns() {
            let decimals = sig.csv_decimals.unwrap_or_default();
            r = r.and_then(|()| write!(self.file, ",{:.decimals$}", sig.file_value(s)));
        }
        if let Err(e) = r.and_then(|()| writeln!(self.file)) {
            self.error = Some(e);
        }
    }

    /// Renames the file into place, or reports the first write error (and leaves nothing).
    pub fn commit(self) -> Result<(), std::io::Error> {
        if let Some(e) = self.error {
            return Err(with_path(e, self.file.target()));
        }
        self.file.commit()
    }
}

impl<C: ?Sized> Observer<C> for TraceCsv {
    #[inline]
    fn observe(&mut self, s: &Sample, _: &AlarmFlags, _: &C) {
        self.row(s);
    }
}

/// A trace CSV opened for reading: its reader and trimmed header.
pub struct TraceFile {
    reader: csv::Reader<std::io::BufReader<LineLimit<std::fs::File>>>,
    /// Column names.
    pub header: Vec<String>,
}

impl TraceFile {
    /// Opens `path`, refusing anything but a regular file.
    pub fn open(path: &Path) -> Result<Self, String> {
        let shown = path.display();
        let file = open_regular(path, "a trace CSV")?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .from_reader(std::io::BufReader::new(file));
        let header: Vec<String> = reader
            .headers()
            .map_err(|e| format!("{shown}: cannot read the header: {e}"))?
            .iter()
            .map(|h| h.trim_start_matches('\u{feff}').to_string())
            .collect();
        Ok(Self { reader, header })
    }

    /// Feeds every row to `push` with its line; errors name `path`.
    pub fn rows(
        &mut self,
        path: &Path,
        mut push: impl FnMut(u64, &csv::StringRecord) -> Result<(), TraceError>,
    ) -> Result<(), String> {
        let shown = path.display();
        let mut record = csv::StringRecord::new();
        loop {
            match self.reader.read_record(&mut record) {
                Ok(false) => return Ok(()),
                Ok(true) => {
                    let line = record.position().map_or(0, |p| p.line());
                    push(line, &record).map_err(|e| format!("{shown}: {e}"))?;
                }
                Err(e) => {
                    let line = e.position().map_or(String::new(), |p| format!("line {}: ", p.line()));
                    return Err(format!("{shown}: {line}not a CSV row ({e})"));
                }
            }
        }
    }
}

/// Every row of the trace at `path` through the analyser `make` builds from its header;
/// errors name the file.
fn feed<A>(
    path: &Path,
    make: impl FnOnce(&[String]) -> Result<A, TraceError>,
    mut push: impl FnMut(&mut A, u64, &csv::StringRecord) -> Result<(), TraceError>,
) -> Result<A, String> {
    let mut file = TraceFile::open(path)?;
    let mut a = make(&file.header).map_err(|e| format!("{}: {e}", path.display()))?;
    file.rows(path, |line, r| push(&mut a, line, r))?;
    Ok(a)
}

/// Analyses the trace at `path` against the unit model in file `nominal`.
pub(super) fn analyse_unit(path: &Path, nominal: &Path) -> Result<TraceReport, String> {
    let model = UnitModel::load(nominal)?;
    let a = feed(path, |h| UnitAnalyser::new(h, model), UnitAnalyser::push)?;
    let analysis = a.finish().map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(TraceReport::of_unit(path.display().to_string(), nominal.display().to_string(), analysis))
}

/// Analyses the trace at `path` against `params` (read from the file `scenario`, when
/// given), the live classifier trained on `training`.
pub(super) fn analyse_file(
    path: &Path,
    scenario: Option<&Path>,
    params: crate::model::params::Params,
    training: &[crate::health::classify::dataset::Row],
) -> Result<TraceReport, String> {
    let a = feed(path, |h| TraceAnalyser::new(h, params, training), TraceAnalyser::push)?;
    let analysis = a.finish().map_err(|e| format!("{}: {e}", path.display()))?;
    let nominal = scenario.map(|s| s.display().to_string());
    Ok(TraceReport::of_paper(path.display().to_string(), nominal, analysis))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_the_documented_column_list() {
        assert_eq!(
            header(),
            "time_s,speed_demand_rpm,speed_rpm,speed_meas_rpm,id_a,iq_a,ia_a,ib_a,ic_a,friction_torque_nm,\
             load_torque_nm,position_m,position_demand_m,position_error_mm,end_stop_force_n,vd_v,vq_v,iq_ref_a,torque_nm,motor_viscous_nm,input_power_w,\
             copper_loss_w,mech_power_w,stored_energy_j"
        );
    }
}
