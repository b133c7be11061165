//! PMSM voltage and torque equations in the rotor dq frame (equations 4-8).

use super::params::MotorParams;
use nalgebra::Vector2;

/// The motor's electrical model with its parameters in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pmsm {
    /// Stator resistance, ohm.
    pub rs_ohm: f64,
    /// d-axis inductance, H.
    pub ld_h: f64,
    /// q-axis inductance, H.
    pub lq_h: f64,
    /// Magnet flux linkage, Wb.
    pub flux_wb: f64,
    /// Pole pairs.
    pub pole_pairs: f64,
}

impl Pmsm {
    /// The model of a motor with these parameters.
    pub fn new(p: &MotorParams) -> Self {
        Self {
            rs_ohm: p.resistance_ohm,
            ld_h: p.ld_h,
            lq_h: p.lq_h,
            flux_wb: p.flux_linkage_wb,
            pole_pairs: f64::from(p.pole_pairs),
        }
    }

    /// d/dt of (id, iq) in A/s for dq voltages `v` (V) at electrical speed `omega_e` (rad/s):
    /// equations (4)-(7) solved for the current derivatives.
    #[inline]
    pub fn current_derivative(&self, i: &Vector2<f64>, v: &Vector2<f64>, omega_e: f64) -> Vector2<f64> {
        let lambda_d = self.ld_h * i.x + self.flux_wb;
        let lambda_q = self.lq_h * i.y;
        Vector2::new(
            (v.x - self.rs_ohm * i.x + omega_e * lambda_q) / self.ld_h,
            (v.y - self.rs_ohm * i.y - omega_e * lambda_d) / self.lq_h,
        )
    }

    /// Electromagnetic torque, N m (equation 8 with 3p/4 = 1.5 x pole pairs).
    #[inline]
    pub fn torque_nm(&self, i: &Vector2<f64>) -> f64 {
        1.5 * self.pole_pairs * (self.flux_wb * i.y + (self.ld_h - self.lq_h) * i.x * i.y)
    }

    /// Steady-state dq voltages for currents `i` at electrical speed `omega_e`, V.
    pub fn steady_voltage(&self, i: &Vector2<f64>, omega_e: f64) -> Vector2<f64> {
        Vector2::new(
            self.rs_ohm * i.x - omega_e * self.lq_h * i.y,
            self.rs_ohm * i.y + omega_e * (self.ld_h * i.x + self.flux_wb),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    #[test]
    fn torque_is_kt_times_iq() {
        let p = Params::default().motor;
        let m = Pmsm::new(&p);
        let t = m.torque_nm(&Vector2::new(-3.0, 10.0));
        assert!((t - 16.0).abs() < 1e-4, "{t}");
    }

    #[test]
    fn steady_voltage_zeroes_the_derivative() {
        let m = Pmsm::new(&Params::default().motor);
        let i = Vector2::new(-1.0, 9.6);
        let we = 3000.0 * std::f64::consts::PI / 30.0 * 3.0;
        let v = m.steady_voltage(&i, we);
        assert!(m.current_derivative(&i, &v, we).norm() < 1e-9);
        // Hand check: back-EMF at 3000 rpm is 942.5 rad/s x 0.3556 Wb = 335.1 V.
        assert!((v.y - (1.1 * 9.6 + we * (-7.4e-3 + 0.355556))).abs() < 1e-9);
        assert!((we * 0.355556 - 335.1).abs() < 0.1);
    }
}
