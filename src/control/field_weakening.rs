//! Field weakening: above base speed, a negative d-current that keeps the motor's voltage
//! inside the inverter's limit (voltage feedback, the scheme of most servo drives).

use crate::model::params::DriveParams;
use crate::model::pmsm::Pmsm;
use nalgebra::Vector2;

/// Field-weakening loop bandwidth over the current loops' (200 rad/s under the paper drive's
/// 2000): a decade under them, so a voltage excess moves id* no faster than the d loop can
/// follow, and above the paper's speed loop, so the d-current settles before the speed loop
/// notices the lost voltage. A fixed 200 rad/s made a drive with slow current loops step id by
/// tens of amperes per period.
const BANDWIDTH_RATIO: f64 = 0.1;
/// Electrical speed below which the loop's gain stops growing, rad/s.
const MIN_SPEED_RAD_S: f64 = 50.0;

/// The d-current reference and the loop that sets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldWeakening {
    /// Field weakening on (off keeps id* = 0).
    enabled: bool,
    /// Rotational voltage (we |psi|) the loop regulates to, V.
    voltage_v: f64,
    /// Loop bandwidth, rad/s.
    bandwidth_rad_s: f64,
    /// Deepest d-current it asks for, A: the current limit, or the current that cancels the
    /// magnet's flux, whichever is smaller.
    deepest_a: f64,
    /// d-current reference, A (<= 0; the loop's integrator).
    pub id_ref_a: f64,
    /// (0.98 x the set point)^2, V^2: a rotational voltage under its root cannot start the loop.
    quiet_v2: f64,
}

/// Fraction of the set point under which a loop at id* = 0 is known to stay there.
const QUIET_FRACTION: f64 = 0.98;

impl FieldWeakening {
    /// The loop of a drive with parameters `drive` on `motor`.
    pub fn new(drive: &DriveParams, motor: &Pmsm) -> Self {
        let voltage_v = drive.voltage_margin * drive.voltage_limit_v();
        Self {
            enabled: drive.field_weakening,
            voltage_v,
            quiet_v2: (QUIET_FRACTION * voltage_v).powi(2),
            bandwidth_rad_s: BANDWIDTH_RATIO * drive.current_bandwidth_rad_s,
            deepest_a: (motor.flux_wb / motor.ld_h).min(drive.effective_current_limit_a()),
            id_ref_a: 0.0,
        }
    }

    /// One control period of `ts` (s) at measured dq currents `i_dq` (A) and electrical speed
    /// `omega_e` (rad/s): id* integrates the excess of the rotational voltage we |psi| over its
    /// set point. The flux's share of the voltage, psi = (Ld id + psi_m, Lq iq), is regulated
    /// rather than |v|, so the resistive drop and the loops' transients keep the rest of the
    /// limit (motulator's voltage utilisation factor k_u means the same). It equals
    /// |v - Rs i| in steady state, but it is taken from the flux rather than from the command,
    /// because a current loop saturating at standstill (a stall against the limit) would
    /// otherwise read as back-EMF and weaken a motor that is not turning, into a chattering
    /// limit cycle between the current and voltage limits.
    ///
    /// Returns whether the loop is exhausted: it asks for more than its deepest current, so
    /// the voltage limits the motor even though the command stays inside the circle.
    #[inline(always)]
    pub fn update(&mut self, m: &Pmsm, i_dq: &Vector2<f64>, omega_e: f64, ts: f64) -> bool {
        if !self.enabled {
            return false;
        }
        let flux = Vector2::new(m.ld_h * i_dq.x + m.flux_wb, m.lq_h * i_dq.y);
        // Below base speed (nearly every period of most runs) the loop rests at id* = 0 with a
        // positive step that the clamp undoes: known from the squares, with margin for their
        // rounding, without the square root and the division.
        if self.id_ref_a == 0.0 && omega_e * omega_e * flux.norm_squared() < self.quiet_v2 {
            return false;
        }
        let rotational = omega_e.abs() * flux.norm();
        // d|v|/d id is about we Ld at speed: this gain gives the loop its bandwidth.
        let gain = self.bandwidth_rad_s / (omega_e.abs().max(MIN_SPEED_RAD_S) * m.ld_h);
        let id = self.id_ref_a + gain * ts * (self.voltage_v - rotational);
        // Never magnetising, never beyond the deepest current.
        self.id_ref_a = id.clamp(-self.deepest_a, 0.0);
        id < -self.deepest_a
    }
}
