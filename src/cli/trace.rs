//! The time-series CSV of `run --csv`.

use super::atomic::{AtomicFile, with_path};
use crate::twin::Sample;
use std::io::Write;
use std::path::Path;

const RAD_S_TO_RPM: f64 = 30.0 / std::f64::consts::PI;

/// Columns, with units.
pub const HEADER: &str = "time_s,speed_demand_rpm,speed_rpm,speed_meas_rpm,id_a,iq_a,ia_a,ib_a,ic_a,friction_torque_nm,load_torque_nm,position_m,vd_v,vq_v,iq_ref_a,torque_nm,motor_viscous_nm,input_power_w,copper_loss_w,mech_power_w,stored_energy_j";

/// A trace CSV being written.
pub struct TraceCsv {
    file: AtomicFile,
    count: u64,
    error: Option<std::io::Error>,
}

impl TraceCsv {
    /// Starts a CSV that will become `target`.
    pub fn create(target: &Path) -> Result<Self, std::io::Error> {
        let mut file = AtomicFile::create(target)?;
        writeln!(file, "{HEADER}").map_err(|e| with_path(e, target))?;
        Ok(Self { file, count: 0, error: None })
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
            self.file,
            "{:.6},{:.4},{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5},{:.7},{:.4},{:.4},{:.5},{:.5},{:.5},{:.4},{:.4},{:.4},{:.7}",
            s.t_s,
            s.speed_ref_rad_s * RAD_S_TO_RPM,
            s.speed_rad_s * RAD_S_TO_RPM,
            s.speed_meas_rad_s * RAD_S_TO_RPM,
            s.i_dq_meas.x,
            s.i_dq_meas.y,
            abc.x,
            abc.y,
            abc.z,
            s.friction_torque_nm,
            s.load_torque_nm,
            s.position_m,
            s.v_dq.x,
            s.v_dq.y,
            s.iq_ref_a,
            s.torque_nm,
            s.motor_viscous_nm,
            s.input_power_w,
            s.copper_loss_w,
            s.mech_power_w,
            s.stored_energy_j
        );
        if let Err(e) = r {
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
