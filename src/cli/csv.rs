//! Time-series CSV written to a temporary file beside the target and renamed into place on
//! success, so an interrupted or failed run never leaves a half-written file.

use crate::twin::Sample;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use tempfile::NamedTempFile;

const RAD_S_TO_RPM: f64 = 30.0 / std::f64::consts::PI;

/// Columns, with units.
pub const HEADER: &str = "time_s,speed_demand_rpm,speed_rpm,id_a,iq_a,ia_a,ib_a,ic_a,friction_torque_nm,load_torque_nm,position_m";

/// A CSV being written.
pub struct AtomicCsv {
    target: PathBuf,
    out: BufWriter<NamedTempFile>,
    count: u64,
    error: Option<std::io::Error>,
}

impl AtomicCsv {
    /// Starts a CSV that will become `target`.
    pub fn create(target: &Path) -> Result<Self, std::io::Error> {
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let tmp = NamedTempFile::new_in(dir).map_err(|e| with_path(e, target))?;
        let mut out = BufWriter::new(tmp);
        writeln!(out, "{HEADER}").map_err(|e| with_path(e, target))?;
        Ok(Self {
            target: target.to_path_buf(),
            out,
            count: 0,
            error: None,
        })
    }

    /// Writes `s` if it is the first of its group of `every` samples; the first error is kept
    /// and reported by [`commit`](Self::commit).
    pub fn row(&mut self, s: &Sample, every: u64) {
        let keep = self.count.is_multiple_of(every);
        self.count += 1;
        if !keep || self.error.is_some() {
            return;
        }
        let abc = s.phase_currents();
        let r = writeln!(
            self.out,
            "{:.6},{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.7}",
            s.t_s,
            s.speed_ref_rad_s * RAD_S_TO_RPM,
            s.speed_rad_s * RAD_S_TO_RPM,
            s.i_dq_meas.x,
            s.i_dq_meas.y,
            abc.x,
            abc.y,
            abc.z,
            s.friction_torque_nm,
            s.load_torque_nm,
            s.position_m
        );
        if let Err(e) = r {
            self.error = Some(e);
        }
    }

    /// Flushes and renames the file into place; on error the temporary file is removed.
    pub fn commit(self) -> Result<(), std::io::Error> {
        let target = self.target;
        if let Some(e) = self.error {
            return Err(with_path(e, &target));
        }
        let tmp = self
            .out
            .into_inner()
            .map_err(|e| with_path(e.into_error(), &target))?;
        tmp.as_file()
            .sync_all()
            .map_err(|e| with_path(e, &target))?;
        tmp.persist(&target)
            .map_err(|e| with_path(e.error, &target))?;
        Ok(())
    }
}

fn with_path(e: std::io::Error, p: &Path) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("cannot write {}: {e}", p.display()))
}
