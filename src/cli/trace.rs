//! The time-series CSV of `run --csv`: a column per CSV signal of the twin's signal table, in
//! its order and file units.

use super::atomic::{AtomicFile, with_path};
use crate::twin::Sample;
use crate::twin::alarms::AlarmFlags;
use crate::twin::run::Observer;
use crate::twin::signals::{self, TIME, TIME_DECIMALS};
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
    error: Option<std::io::Error>,
}

impl TraceCsv {
    /// Starts a CSV that will become `target`, taking one sample in `every`.
    pub fn create(target: &Path, every: u64) -> Result<Self, std::io::Error> {
        let mut file = AtomicFile::create(target)?;
        writeln!(file, "{}", header()).map_err(|e| with_path(e, target))?;
        Ok(Self { file, every, count: 0, error: None })
    }

    /// Writes `s` if it is the first of its group of `every` samples; the first error is kept
    /// and reported by [`commit`](Self::commit).
    pub fn row(&mut self, s: &Sample) {
        let keep = self.count.is_multiple_of(self.every);
        self.count += 1;
        if !keep || self.error.is_some() {
            return;
        }
        let mut r = write!(self.file, "{:.TIME_DECIMALS$}", s.t_s);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_is_the_documented_column_list() {
        assert_eq!(
            header(),
            "time_s,speed_demand_rpm,speed_rpm,speed_meas_rpm,id_a,iq_a,ia_a,ib_a,ic_a,friction_torque_nm,\
             load_torque_nm,position_m,vd_v,vq_v,iq_ref_a,torque_nm,motor_viscous_nm,input_power_w,\
             copper_loss_w,mech_power_w,stored_energy_j"
        );
    }
}
