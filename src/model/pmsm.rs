//! PMSM voltage and torque equations in the rotor dq frame (equations 4-8).

use super::elementary::{SERIES_LIMIT, cos_sinc_series};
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
    /// 1 / Ld and 1 / Lq, 1/H: the step divides by them every period.
    inv_l: (f64, f64),
    /// The speed-free parts of the step's matrix A: its diagonal (-R/Ld, -R/Lq) in 1/s, and
    /// the ratios Lq/Ld, Ld/Lq of its off-diagonal terms (dimensionless).
    diagonal: (f64, f64),
    ratios: (f64, f64),
    /// Equation 8's coefficients: 1.5 p psi (N m/A) and 1.5 p (Ld - Lq) (N m/A^2).
    torque_coefficients: (f64, f64),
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
            inv_l: (1.0 / p.ld_h, 1.0 / p.lq_h),
            diagonal: (-p.resistance_ohm / p.ld_h, -p.resistance_ohm / p.lq_h),
            ratios: (p.lq_h / p.ld_h, p.ld_h / p.lq_h),
            torque_coefficients: (
                1.5 * f64::from(p.pole_pairs) * p.flux_linkage_wb,
                1.5 * f64::from(p.pole_pairs) * (p.ld_h - p.lq_h),
            ),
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

    /// The currents `h` (s) after `i` (A) with dq voltages `v` (V) held and the electrical
    /// speed `omega_e` (rad/s) frozen: the exact solution of the linear equations (4)-(7),
    /// i(h) = i* + exp(A h) (i - i*). Unlike an explicit Runge-Kutta step it stays stable for
    /// any step, however small the electrical time constant L/R or large omega_e h.
    #[inline]
    pub fn step_currents(&self, i: &Vector2<f64>, v: &Vector2<f64>, omega_e: f64, h: f64) -> Vector2<f64> {
        self.step_currents_with(i, v, omega_e, h, self.decay(h))
    }

    /// e^(s h) with s = -(R/Ld + R/Lq) / 2: the part of [`Pmsm::step_currents`] that does not
    /// depend on speed, so a fixed-step loop computes it once.
    pub fn decay(&self, h: f64) -> f64 {
        (-0.5 * (self.rs_ohm / self.ld_h + self.rs_ohm / self.lq_h) * h).exp()
    }

    /// [`Pmsm::step_currents`] given its [`Pmsm::decay`] for `h`.
    #[inline(always)]
    pub fn step_currents_with(
        &self,
        i: &Vector2<f64>,
        v: &Vector2<f64>,
        omega_e: f64,
        h: f64,
        decay: f64,
    ) -> Vector2<f64> {
        let (inv_ld, inv_lq) = self.inv_l;
        let (a11, a22) = self.diagonal;
        let (a12, a21) = (omega_e * self.ratios.0, -omega_e * self.ratios.1);
        let c = Vector2::new(v.x * inv_ld, (v.y - omega_e * self.flux_wb) * inv_lq);
        // Steady state i* = -A^-1 c; det A = R^2 / (Ld Lq) + omega_e^2 > 0 since R > 0.
        let inv_det = 1.0 / (a11 * a22 - a12 * a21);
        let star = Vector2::new(-(a22 * c.x - a12 * c.y) * inv_det, -(-a21 * c.x + a11 * c.y) * inv_det);
        // exp(A h) = e^(s h) (C I + S N) with s = tr A / 2, N = A - s I, N^2 = delta I: C and S
        // are cos(q h) and sin(q h) / q for delta = -q^2 < 0 (the rotating motor), cosh and
        // sinh / q for delta = q^2 > 0, both power series in z = delta h^2.
        let half_diff = 0.5 * (a11 - a22);
        let delta = half_diff * half_diff + a12 * a21;
        let z = delta * h * h;
        let (ec, es) = if z.abs() <= SERIES_LIMIT {
            let (cz, sz) = cos_sinc_series(z);
            (decay * cz, decay * h * sz)
        } else if delta < 0.0 {
            let q = (-delta).sqrt();
            let (sin, cos) = (q * h).sin_cos();
            (decay * cos, decay * sin / q)
        } else {
            // Real eigenvalues s +- q, both negative: combine exponentials so that neither
            // e^(s h) underflows nor cosh(q h) overflows on its own.
            let s = 0.5 * (a11 + a22);
            let q = delta.sqrt();
            let (ep, em) = (((s + q) * h).exp(), ((s - q) * h).exp());
            (0.5 * (ep + em), 0.5 * (ep - em) / q)
        };
        let d = i - star;
        let n_d = Vector2::new(half_diff * d.x + a12 * d.y, a21 * d.x - half_diff * d.y);
        star + d * ec + n_d * es
    }

    /// Electromagnetic torque, N m (equation 8 with 3p/4 = 1.5 x pole pairs).
    #[inline]
    pub fn torque_nm(&self, i: &Vector2<f64>) -> f64 {
        let (magnet, reluctance) = self.torque_coefficients;
        (magnet + reluctance * i.x) * i.y
    }

    /// Electrical power into the windings at voltage `v` and currents `i`, W: 1.5 (vd id + vq iq)
    /// in the amplitude-invariant frame.
    #[inline]
    pub fn input_power_w(&self, v: &Vector2<f64>, i: &Vector2<f64>) -> f64 {
        1.5 * v.dot(i)
    }

    /// Copper loss at currents `i`, W: 1.5 Rs |i|^2.
    #[inline]
    pub fn copper_loss_w(&self, i: &Vector2<f64>) -> f64 {
        1.5 * self.rs_ohm * i.norm_squared()
    }

    /// Magnetic energy stored in the winding inductances at currents `i`, J: 0.75 (Ld id^2 +
    /// Lq iq^2), so that input power = copper loss + Te wm + its rate of change.
    #[inline]
    pub fn stored_energy_j(&self, i: &Vector2<f64>) -> f64 {
        0.75 * (self.ld_h * i.x * i.x + self.lq_h * i.y * i.y)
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

    /// Against the classical RK4 step it replaces, where RK4 is accurate (1 us steps), for a
    /// salient motor (Ld != Lq: real eigenvalues at standstill, complex at speed) and a round one.
    #[test]
    fn exact_current_step_matches_rk4_where_rk4_is_accurate() {
        let rk4 = |m: &Pmsm, i: Vector2<f64>, v: &Vector2<f64>, we: f64, h: f64, n: usize| {
            let mut i = i;
            let h = h / n as f64;
            for _ in 0..n {
                let k1 = m.current_derivative(&i, v, we);
                let k2 = m.current_derivative(&(i + k1 * (0.5 * h)), v, we);
                let k3 = m.current_derivative(&(i + k2 * (0.5 * h)), v, we);
                let k4 = m.current_derivative(&(i + k3 * h), v, we);
                i += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            }
            i
        };
        let mut p = Params::default().motor;
        for lq in [p.lq_h, 3.0 * p.ld_h] {
            p.lq_h = lq;
            let m = Pmsm::new(&p);
            // At the drive's 0.1 ms step the series serve up to 2500 rad/s; at 1 ms, to 250.
            for (h, we) in [1e-3, 1e-4].into_iter().flat_map(|h| {
                [0.0, 1e-9, 5.0, 942.0, 2499.0, 2501.0, -3000.0].into_iter().map(move |we| (h, we))
            }) {
                let (i0, v) = (Vector2::new(-2.0, 7.0), Vector2::new(40.0, -250.0));
                let exact = m.step_currents(&i0, &v, we, h);
                let reference = rk4(&m, i0, &v, we, h, 1000);
                assert!(
                    (exact - reference).norm() < 1e-9 * reference.norm().max(1.0),
                    "{h} s, {we} rad/s: {exact} {reference}"
                );
            }
        }
    }

    /// Where RK4 at the control period diverges (L/R far below the step, fast rotation), the
    /// exact step decays onto the steady state.
    #[test]
    fn exact_current_step_is_stable_for_stiff_and_fast_motors() {
        let mut p = Params::default().motor;
        p.ld_h = 1e-6;
        p.lq_h = 2e-6;
        p.resistance_ohm = 3.0;
        let m = Pmsm::new(&p);
        let v = Vector2::new(1.0, 2.0);
        for we in [0.0, 50_000.0] {
            let mut i = Vector2::new(100.0, -100.0);
            for _ in 0..10 {
                i = m.step_currents(&i, &v, we, 1e-3);
            }
            // Settled: the voltage held is the steady-state voltage of the currents reached.
            assert!((m.steady_voltage(&i, we) - v).norm() < 1e-9, "{we}: {i}");
            let settled = m.step_currents(&i, &v, we, 1e-3);
            assert!((settled - i).norm() < 1e-12 * i.norm().max(1.0), "{we}: {i} {settled}");
        }
    }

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
        let we = crate::units::rpm_to_rad_s(3000.0) * 3.0;
        let v = m.steady_voltage(&i, we);
        assert!(m.current_derivative(&i, &v, we).norm() < 1e-9);
        // Hand check: back-EMF at 3000 rpm is 942.5 rad/s x 0.3556 Wb = 335.1 V.
        assert!((v.y - (1.1 * 9.6 + we * (-7.4e-3 + 0.355556))).abs() < 1e-9);
        assert!((we * 0.355556 - 335.1).abs() < 0.1);
    }
}
