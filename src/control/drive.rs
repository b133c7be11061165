//! The drive as one controller: the speed demand (a profile, or the position loop around the
//! nut), the field-oriented speed and current loops, and the one-period computation delay
//! between what the loops compute and the voltage the inverter applies.

use super::foc::{Command, Foc};
use super::position::PositionLoop;
use crate::model::params::DriveParams;
use crate::model::pmsm::Pmsm;
use crate::model::profile::SpeedProfile;
use nalgebra::Vector2;

/// The drive's controllers and their state.
#[derive(Debug, Clone)]
pub struct Drive {
    foc: Foc,
    profile: SpeedProfile,
    position: Option<PositionLoop>,
    /// The drive's one-period computation delay is on.
    delay: bool,
    /// The voltage computed last period, waiting to go out (with the delay on), V.
    v_pending: Vector2<f64>,
}

impl Drive {
    /// The drive of `drive` for `motor` on a load of inertia `inertia_kg_m2`, following
    /// `profile`, or the position loop `position` when it is set.
    pub fn new(
        drive: &DriveParams,
        motor: Pmsm,
        inertia_kg_m2: f64,
        profile: SpeedProfile,
        position: Option<PositionLoop>,
    ) -> Self {
        Self {
            foc: Foc::new(drive, motor, inertia_kg_m2),
            profile,
            position,
            delay: drive.computation_delay,
            v_pending: Vector2::zeros(),
        }
    }

    /// The speed profile.
    pub fn profile(&self) -> &SpeedProfile {
        &self.profile
    }

    /// The speed demand at time `t_s` (s), rad/s, and the nut's position demand, m (the
    /// position `position_m` itself without a position loop); the loop runs on a screw of
    /// `lead_per_rad` (m/rad) every `dt_s` (s).
    #[inline(always)]
    pub fn demand(&mut self, t_s: f64, position_m: f64, lead_per_rad: f64, dt_s: f64) -> (f64, f64) {
        match &mut self.position {
            Some(l) => (l.speed_demand(t_s, position_m, lead_per_rad, dt_s), l.position_m(t_s)),
            None => (self.profile.at(t_s), position_m),
        }
    }

    /// One period of the loops from the measured speed (rad/s), dq currents (A) and electrical
    /// speed (rad/s): what they command, and the voltage applied this period, V (last
    /// period's command with the delay on).
    #[inline(always)]
    pub fn control(
        &mut self,
        speed_ref: f64,
        speed: f64,
        i_dq: &Vector2<f64>,
        omega_e: f64,
    ) -> (Command, Vector2<f64>) {
        let cmd = self.foc.step(speed_ref, speed, i_dq, omega_e);
        let v = if self.delay { std::mem::replace(&mut self.v_pending, cmd.v_dq) } else { cmd.v_dq };
        (cmd, v)
    }
}
