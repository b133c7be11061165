//! Field-oriented control: a speed PI feeding a q-current reference, dq current PIs with
//! decoupling feed-forward, current and voltage limits, anti-windup by conditional integration,
//! and field weakening above base speed.

use super::field_weakening::FieldWeakening;
use super::pi::Pi;
use crate::model::params::DriveParams;
use crate::model::pmsm::Pmsm;
use nalgebra::Vector2;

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
    /// The d-current reference's loop.
    pub field_weakening: FieldWeakening,
}

/// Fraction of the current limit the measured current must reach for the limit to count.
const LIMIT_REACHED: f64 = 0.95;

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
            field_weakening: FieldWeakening::new(drive, &motor),
            motor,
            ts: drive.sample_time_s(),
            current_limit_a: drive.effective_current_limit_a(),
            voltage_limit_v: drive.voltage_limit_v(),
        }
    }

    /// One control period: speed reference and measured speed (mechanical, rad/s), measured dq
    /// currents (A) and electrical speed (rad/s) in, the voltage to apply out.
    ///
    /// id* is 0 below base speed; above it, field weakening ([`FieldWeakening`]) makes it
    /// negative, and the q-current limit shrinks to what the current circle leaves.
    /// Anti-windup runs through the cascade: the current PIs hold while the voltage saturates,
    /// and so does the speed PI, which would otherwise wind up against a voltage it cannot get.
    #[inline]
    pub fn step(&mut self, speed_ref: f64, speed: f64, i_dq: &Vector2<f64>, omega_e: f64) -> Command {
        let id_ref = self.field_weakening.id_ref_a;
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
        self.field_weakening.update(m, i_dq, omega_e, self.ts);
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
