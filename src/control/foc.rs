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
    /// The current loops asked for more than the inverter's voltage, or field weakening is at
    /// its deepest and still short of it.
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
    /// The q-current limit the current circle leaves, A, and the d-current reference (A) it
    /// was taken at: a square root only when field weakening moves.
    q_limit: (f64, f64),
    /// That limit is under [`FIELD_WEAKENING_BINDS`] of the current limit.
    q_limit_narrowed: bool,
}

/// Fraction of the current limit the measured current must reach for the limit to count.
const LIMIT_REACHED: f64 = 0.95;
/// Field weakening counts as the limit once the q current's room under the current limit is
/// below this fraction of it (its d current over 31 % of the limit) and the speed loop wants
/// more than that room.
const FIELD_WEAKENING_BINDS: f64 = 0.95;
/// Under the voltage limit, how far the speed loop's output may run ahead of the q current
/// the voltage gives, as a fraction of the current limit (1.4 A on the paper drive).
const VOLTAGE_MARGIN_A: f64 = 0.05;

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
            q_limit: (q_room(drive.effective_current_limit_a(), 0.0), 0.0),
            q_limit_narrowed: false,
        }
    }

    /// One control period: speed reference and measured speed (mechanical, rad/s), measured dq
    /// currents (A) and electrical speed (rad/s) in, the voltage to apply out.
    ///
    /// id* is 0 below base speed; above it, field weakening ([`FieldWeakening`]) makes it
    /// negative, and the q-current limit shrinks to what the current circle leaves.
    /// Anti-windup runs through the cascade: the current PIs hold while the voltage saturates,
    /// and so does the speed PI, which would otherwise wind up against a voltage it cannot get.
    #[inline(always)]
    pub fn step(&mut self, speed_ref: f64, speed: f64, i_dq: &Vector2<f64>, omega_e: f64) -> Command {
        let id_ref = self.field_weakening.id_ref_a;
        if id_ref != self.q_limit.1 {
            self.q_limit = (q_room(self.current_limit_a, id_ref), id_ref);
            self.q_limit_narrowed = self.q_limit.0 < FIELD_WEAKENING_BINDS * self.current_limit_a;
        }
        let lim = self.q_limit.0;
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
        // The voltage limit with the d axis first: the d loop keeps the voltage it needs (id
        // stays on its reference, the field is neither strengthened nor weakened by the
        // limit), q gets what the circle leaves. Scaling both onto the circle instead left vd
        // short of its decoupling term, and id drifted to +3 A at 600 V and 3000 rpm with
        // field weakening off, strengthening the field against the voltage it lacked.
        let vmax = self.voltage_limit_v;
        let voltage_saturated = v.norm_squared() > vmax * vmax;
        // Inside the circle (nearly every period) nothing is limited: no square root.
        let v_dq = if voltage_saturated {
            let vd = v.x.clamp(-vmax, vmax);
            let q_room = (vmax * vmax - vd * vd).max(0.0).sqrt();
            Vector2::new(vd, v.y.clamp(-q_room, q_room))
        } else {
            v
        };
        if v_dq.x == v.x {
            self.d.integral = d_int;
        }
        if v_dq.y == v.y {
            self.q.integral = q_int;
        }
        // Conditional integration of the speed PI: hold it while the current limit or the
        // voltage limit is pushing against it.
        let pushing = (iq_raw - iq_ref) * (speed_ref - speed) > 0.0
            || (voltage_saturated && iq_ref * (speed_ref - speed) > 0.0);
        if !pushing {
            self.speed.integral = speed_int;
        }
        if voltage_saturated {
            // Under the voltage limit the integrator is kept within a margin of the current
            // the voltage gives, so that the demand coming back within reach meets the
            // current there: held at its ramp-up value, it put a 13 A burst into the motor and
            // an overshoot of 44 rpm where a 3000 rpm demand began to fall at 600 V.
            let e_p = self.speed.b * speed_ref - speed;
            let reach = VOLTAGE_MARGIN_A * self.current_limit_a;
            let (lo, hi) = (i_dq.y - reach, i_dq.y + reach);
            let i = self.speed.integral + self.speed.kp * e_p;
            self.speed.integral = i.clamp(lo.min(hi), hi.max(lo)) - self.speed.kp * e_p;
        }
        // Field weakening that has taken the q current's room is the voltage limit too: the
        // command fits the circle only because the q current has given way to the d current.
        // So is a loop at its deepest current. (At 600 V a 6000 rpm demand stops the paper's
        // motor at 4761 rpm with id -24.3 A and iq 15.2 A on the current circle: a speed limit
        // of the supply, not a jam.)
        let exhausted = self.field_weakening.update(m, i_dq, omega_e, self.ts);
        let weakened_out = self.q_limit_narrowed && iq_raw.abs() > lim;
        let voltage_saturated = voltage_saturated || exhausted || weakened_out;
        Command { v_dq, iq_ref_a: iq_ref, current_limited, voltage_saturated }
    }
}

/// The q current the circle of radius `limit_a` (A) leaves beside a d current `id_a` (A), A.
fn q_room(limit_a: f64, id_a: f64) -> f64 {
    (limit_a * limit_a - id_a * id_a).max(0.0).sqrt()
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
    fn the_voltage_limit_serves_the_d_axis_first() {
        let mut f = foc();
        let we = 2000.0;
        // At 2000 rad/s electrical with 5 A of q current and 1 A of d current off its 0 A
        // reference, the q axis wants far more than the 635 V circle.
        let i = Vector2::new(1.0, 5.0);
        let c = f.step(400.0, 0.0, &i, we);
        assert!(c.voltage_saturated);
        let vmax = 1100.0 / 3f64.sqrt();
        assert!((c.v_dq.norm() - vmax).abs() < 1e-9);
        // d keeps all it asked for: its PI on the -1 A error plus the decoupling -we Lq iq.
        let m = Pmsm::new(&Params::default().motor);
        let vd = -f.d.kp + f.d.integral - we * m.lq_h * i.y;
        assert!((c.v_dq.x - vd).abs() < 1e-9, "{} V against {vd} V", c.v_dq.x);
        // The d integrator advanced (its loop is not limited), the q one held.
        assert!((f.d.integral + f.d.ki * f.ts).abs() < 1e-12);
        assert_eq!(f.q.integral, 0.0);
        // The speed integrator stays within 5 % of the current limit of the q current there.
        assert!((f.speed.integral + f.speed.kp * 400.0 - 5.0).abs() <= 0.05 * 28.7 + 1e-9);
    }
}
