//! Field-oriented control: a speed PI feeding a q-current reference, dq current PIs with
//! decoupling feed-forward, current and voltage limits, anti-windup by conditional integration.

use super::params::DriveParams;
use super::pmsm::Pmsm;
use nalgebra::Vector2;

/// A discrete PI controller (forward-Euler integral), with reference weighting on its
/// proportional path: u = kp (b r - y) + ki ∫(r - y). b = 1 is the classic 1DOF PI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pi {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain, per second.
    pub ki: f64,
    /// Weight b of the reference in the proportional path (dimensionless, 0-1).
    pub b: f64,
    /// Integrator state, in the output's unit.
    pub integral: f64,
}

impl Pi {
    /// A 1DOF PI with gains `kp`, `ki` and an empty integrator.
    pub fn new(kp: f64, ki: f64) -> Self {
        Self { kp, ki, b: 1.0, integral: 0.0 }
    }

    /// The output for error `e` if the integrator advanced by one period `ts`, and that new
    /// integrator value; the caller commits it only when the output is not limited.
    #[inline]
    fn propose(&self, e: f64, ts: f64) -> (f64, f64) {
        let integral = self.integral + self.ki * ts * e;
        (self.kp * e + integral, integral)
    }

    /// [`Pi::propose`] for reference `r` and feedback `y`, with the reference weighted by `b`
    /// in the proportional path only, so the integral still removes every steady error.
    #[inline]
    fn propose_weighted(&self, r: f64, y: f64, ts: f64) -> (f64, f64) {
        let integral = self.integral + self.ki * ts * (r - y);
        (self.kp * (self.b * r - y) + integral, integral)
    }
}

/// What the controller commands for one period.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// dq voltage applied over the period, V.
    pub v_dq: Vector2<f64>,
    /// q-current reference, A.
    pub iq_ref_a: f64,
    /// The speed loop asked for more than the current limit.
    pub current_limited: bool,
    /// The current loops asked for more than the inverter's voltage.
    pub voltage_saturated: bool,
}

/// The cascaded speed and current controller of Figure 5.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foc {
    /// Speed loop: rad/s error -> A.
    pub speed: Pi,
    /// d-current loop: A error -> V.
    pub d: Pi,
    /// q-current loop: A error -> V.
    pub q: Pi,
    motor: Pmsm,
    ts: f64,
    current_limit_a: f64,
    voltage_limit_v: f64,
    /// Field weakening on.
    field_weakening: bool,
    /// Rotational voltage (we |psi|) field weakening regulates to, V.
    fw_voltage_v: f64,
    /// Field-weakening loop bandwidth, rad/s.
    fw_bandwidth_rad_s: f64,
    /// d-current reference, A (<= 0; the field-weakening integrator).
    pub id_ref_a: f64,
}

/// Fraction of the current limit the measured current must reach for the limit to count.
const LIMIT_REACHED: f64 = 0.95;
/// Field-weakening loop bandwidth over the current loops' (200 rad/s under the paper drive's
/// 2000): a decade under them, so a voltage excess moves id* no faster than the d loop can
/// follow, and above the paper's speed loop, so the d-current settles before the speed loop
/// notices the lost voltage. A fixed 200 rad/s made a drive with slow current loops step id by
/// tens of amperes per period.
const FW_BANDWIDTH_RATIO: f64 = 0.1;
/// Electrical speed below which the field-weakening gain stops growing, rad/s.
const FW_MIN_SPEED_RAD_S: f64 = 50.0;

impl Foc {
    /// Tuning rule: current PIs cancel the winding pole (Kp = L wc, Ki = R wc) for a first-order
    /// current loop of bandwidth wc; the speed PI has Kp = J ws / Kt and its zero at
    /// `speed_pi_zero_ratio` x ws, for a speed loop of bandwidth about ws.
    pub fn new(drive: &DriveParams, motor: Pmsm, inertia_kg_m2: f64) -> Self {
        let wc = drive.current_bandwidth_rad_s;
        let ws = drive.speed_bandwidth_rad_s;
        let kt = 1.5 * motor.pole_pairs * motor.flux_wb;
        let kp_w = inertia_kg_m2 * ws / kt;
        let speed =
            Pi { b: drive.speed_reference_weight, ..Pi::new(kp_w, kp_w * ws * drive.speed_pi_zero_ratio) };
        Self {
            speed,
            d: Pi::new(motor.ld_h * wc, motor.rs_ohm * wc),
            q: Pi::new(motor.lq_h * wc, motor.rs_ohm * wc),
            motor,
            ts: drive.sample_time_s(),
            current_limit_a: drive.effective_current_limit_a(),
            voltage_limit_v: drive.voltage_limit_v(),
            field_weakening: drive.field_weakening,
            fw_voltage_v: drive.voltage_margin * drive.voltage_limit_v(),
            fw_bandwidth_rad_s: FW_BANDWIDTH_RATIO * wc,
            id_ref_a: 0.0,
        }
    }

    /// One control period: speed reference and measured speed (mechanical, rad/s), measured dq
    /// currents (A) and electrical speed (rad/s) in, the voltage to apply out.
    ///
    /// id* is 0 below base speed. Above it, field weakening integrates the excess of the
    /// rotational voltage we |psi| (the command less the resistive drop) over
    /// `voltage_margin` x the limit into a negative id* (voltage feedback, the scheme of most
    /// servo drives), and the q-current limit shrinks to what the current circle leaves.
    /// Anti-windup runs through the cascade: the current PIs hold while the voltage saturates,
    /// and so does the speed PI, which would otherwise wind up against a voltage it cannot get.
    #[inline]
    pub fn step(&mut self, speed_ref: f64, speed: f64, i_dq: &Vector2<f64>, omega_e: f64) -> Command {
        let id_ref = self.id_ref_a;
        let lim = (self.current_limit_a * self.current_limit_a - id_ref * id_ref).max(0.0).sqrt();
        let (iq_raw, speed_int) = self.speed.propose_weighted(speed_ref, speed, self.ts);
        let iq_ref = iq_raw.clamp(-lim, lim);
        // The limit is reached when the loop asks for more and the current is there: under a
        // voltage limit the loop may ask for more than the current it can get, which is not
        // the current limit's doing.
        let current_limited = iq_raw.abs() > lim && i_dq.norm() >= LIMIT_REACHED * self.current_limit_a;

        let m = &self.motor;
        let (ed, eq) = (id_ref - i_dq.x, iq_ref - i_dq.y);
        let (ud, d_int) = self.d.propose(ed, self.ts);
        let (uq, q_int) = self.q.propose(eq, self.ts);
        // Decoupling feed-forward of the rotational EMF terms of equations (4)-(5).
        let v = Vector2::new(ud - omega_e * m.lq_h * i_dq.y, uq + omega_e * (m.ld_h * i_dq.x + m.flux_wb));
        let norm = v.norm();
        let voltage_saturated = norm > self.voltage_limit_v;
        let v_dq = if voltage_saturated {
            v * (self.voltage_limit_v / norm)
        } else {
            self.d.integral = d_int;
            self.q.integral = q_int;
            v
        };
        // Conditional integration of the speed PI: hold it while the current limit or the
        // voltage limit is pushing against it.
        let pushing = (iq_raw - iq_ref) * (speed_ref - speed) > 0.0
            || (voltage_saturated && iq_ref * (speed_ref - speed) > 0.0);
        if !pushing {
            self.speed.integral = speed_int;
        }
        if self.field_weakening {
            // The flux's share of the voltage, we |psi|, psi = (Ld id + psi_m, Lq iq): regulating
            // it rather than |v| leaves the resistive drop and the loops' transients the rest of
            // the limit (motulator's voltage utilisation factor k_u means the same). It equals
            // |v - Rs i| in steady state, but it is taken from the flux rather than from the
            // command, because a current loop saturating at standstill (a stall against the
            // limit) would otherwise read as back-EMF and weaken a motor that is not turning,
            // into a chattering limit cycle between the current and voltage limits.
            let flux = Vector2::new(m.ld_h * i_dq.x + m.flux_wb, m.lq_h * i_dq.y);
            let rotational = omega_e.abs() * flux.norm();
            // d|v|/d id is about we Ld at speed: this gain gives the loop its bandwidth.
            let gain = self.fw_bandwidth_rad_s / (omega_e.abs().max(FW_MIN_SPEED_RAD_S) * m.ld_h);
            let id = id_ref + gain * self.ts * (self.fw_voltage_v - rotational);
            // Never magnetising, never beyond the current limit (or the flux it takes to
            // cancel the magnet, past which weakening only costs current).
            let deepest = (m.flux_wb / m.ld_h).min(self.current_limit_a);
            self.id_ref_a = id.clamp(-deepest, 0.0);
        }
        Command { v_dq, iq_ref_a: iq_ref, current_limited, voltage_saturated }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    fn foc() -> Foc {
        let p = Params::default();
        Foc::new(&p.drive, Pmsm::new(&p.motor), 0.0138)
    }

    #[test]
    fn gains_follow_the_tuning_rule() {
        let f = foc();
        assert!((f.q.kp - 7.4e-3 * 2000.0).abs() < 1e-12);
        assert!((f.q.ki - 1.1 * 2000.0).abs() < 1e-9);
        assert!((f.speed.kp - 0.0138 * 100.0 / 1.6).abs() < 1e-5);
        assert!((f.speed.ki - f.speed.kp * 25.0).abs() < 1e-9);
    }

    #[test]
    fn current_limit_clamps_and_holds_the_integrator() {
        let mut f = foc();
        let mut last = 0.0;
        for _ in 0..1000 {
            // The current is at the limit: the limit is reached.
            let c = f.step(1000.0, 0.0, &Vector2::new(0.0, 28.7), 0.0);
            assert!(c.current_limited && (c.iq_ref_a - 28.7).abs() < 1e-12);
            last = f.speed.integral;
        }
        // Asking for more while the current is far below the limit clamps the reference but
        // does not count as the limit reached.
        let c = f.step(1000.0, 0.0, &Vector2::new(0.0, 5.0), 0.0);
        assert!(!c.current_limited && (c.iq_ref_a - 28.7).abs() < 1e-12);
        // Without anti-windup the integral would be ki x 0.1 s x 1000 rad/s = 2156 A.
        assert!(last < 30.0, "integrator wound up to {last}");
    }

    #[test]
    fn voltage_limit_scales_to_the_circle() {
        let mut f = foc();
        let we = 2000.0;
        let c = f.step(400.0, 0.0, &Vector2::new(0.0, 50.0), we);
        assert!(c.voltage_saturated);
        assert!((c.v_dq.norm() - 1100.0 / 3f64.sqrt()).abs() < 1e-9);
        assert_eq!(f.q.integral, 0.0);
    }
}
