//! The Stribeck friction law (equation 1) and the smooth friction direction used at standstill.

use super::elementary::exp_neg;
use super::params::ContactFriction;

/// Beyond this many Stribeck velocities the exponential is below 1e-13 (of a Stribeck fall of
/// newtons to kilonewtons: nanonewtons) and is skipped.
const STRIBECK_CUTOFF: f64 = 30.0;

/// Stribeck law of one contact with the Stribeck fault already applied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stribeck {
    /// Friction at zero sliding speed (breakaway), N.
    breakaway_n: f64,
    /// Fall from breakaway to the Coulomb level, N.
    stribeck_n: f64,
    /// Viscous coefficient, N s/m.
    viscous_n_s_per_m: f64,
    /// Stribeck velocity v0, m/s.
    stribeck_velocity_m_s: f64,
    /// 1 / v0, s/m, and the fall's slope at zero speed Fs / v0, N s/m: the step loop multiplies
    /// where it would divide.
    inv_velocity: f64,
    fall_slope: f64,
}

impl Stribeck {
    /// The law of contact `c` with its Stribeck fall Fs scaled by `stribeck` and its Coulomb
    /// coefficient Fc (equation 1's friction at zero speed) by `coulomb`. A raised Stribeck
    /// coefficient keeps the Coulomb level Fc - Fs, so it raises the breakaway spike alone; a
    /// raised Coulomb coefficient keeps Fs, so it raises the friction at every speed.
    pub fn new(c: &ContactFriction, stribeck: f64, coulomb: f64) -> Self {
        let stribeck_n = stribeck * c.stribeck_n;
        Self {
            breakaway_n: coulomb * c.breakaway_n + (stribeck - 1.0) * c.stribeck_n,
            stribeck_n,
            viscous_n_s_per_m: c.viscous_n_s_per_m,
            stribeck_velocity_m_s: c.stribeck_velocity_m_s,
            inv_velocity: 1.0 / c.stribeck_velocity_m_s,
            fall_slope: stribeck_n / c.stribeck_velocity_m_s,
        }
    }

    /// Friction at zero sliding speed (breakaway), N.
    pub fn breakaway_n(&self) -> f64 {
        self.breakaway_n
    }

    /// Fall from breakaway to the Coulomb level, N.
    pub fn stribeck_n(&self) -> f64 {
        self.stribeck_n
    }

    /// Viscous coefficient, N s/m.
    pub fn viscous_n_s_per_m(&self) -> f64 {
        self.viscous_n_s_per_m
    }

    /// Stribeck velocity v0, m/s.
    pub fn stribeck_velocity_m_s(&self) -> f64 {
        self.stribeck_velocity_m_s
    }

    /// Friction force magnitude at sliding speed `speed_m_s` >= 0, N, and its slope dF/dv, N s/m.
    #[inline(always)]
    pub fn force_and_slope(&self, speed_m_s: f64) -> (f64, f64) {
        let x = speed_m_s * self.inv_velocity;
        let e = if x < STRIBECK_CUTOFF { exp_neg(x) } else { 0.0 };
        let force = self.breakaway_n + self.stribeck_n * (e - 1.0) + self.viscous_n_s_per_m * speed_m_s;
        let slope = self.viscous_n_s_per_m - self.fall_slope * e;
        (force, slope)
    }
}

/// Smooth sign of `omega`: omega / sqrt(omega^2 + w^2) with `w` the regularisation speed, and its
/// derivative. Friction is multiplied by it so that it vanishes smoothly at standstill instead of
/// switching sign (no chattering, no division by zero).
#[inline]
pub fn smooth_sign(omega: f64, w: f64) -> (f64, f64) {
    let r2 = omega * omega + w * w;
    let r = r2.sqrt();
    (omega / r, w * w / (r2 * r))
}

/// Saturating sign of `omega`: omega / w inside the band |omega| < `w`, exactly +-1 outside it,
/// and its derivative. The stick model's direction factor: outside its hold band friction has
/// its full value, so a screw moving slower than the Stribeck speed under a torque below
/// breakaway slows into the band (where the stick model holds it) instead of settling into
/// the smooth sign's creep, where friction is short of its law by the factor
/// omega / sqrt(omega^2 + w^2).
#[inline]
pub fn saturating_sign(omega: f64, w: f64) -> (f64, f64) {
    if omega.abs() < w { (omega / w, 1.0 / w) } else { (omega.signum(), 0.0) }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn law() -> Stribeck {
        let c = ContactFriction {
            breakaway_n: 100.0,
            stribeck_n: 60.0,
            viscous_n_s_per_m: 10.0,
            stribeck_velocity_m_s: 0.01,
            design_angle_rad: 0.6,
            conformity_per_rad: 0.0,
        };
        Stribeck::new(&c, 1.0, 1.0)
    }

    #[test]
    fn equation_one_by_hand() {
        let f = law();
        assert_eq!(f.force_and_slope(0.0).0, 100.0);
        // v = v0: 100 + 60 (e^-1 - 1) + 10 x 0.01 = 62.1733
        assert!((f.force_and_slope(0.01).0 - (100.0 + 60.0 * ((-1f64).exp() - 1.0) + 0.1)).abs() < 1e-12);
        // Far above v0 only Coulomb + viscous remain: 40 + 10 v.
        assert!((f.force_and_slope(2.0).0 - 60.0).abs() < 1e-12);
        // Slope by finite difference.
        let (a, s) = f.force_and_slope(0.013);
        let b = f.force_and_slope(0.013 + 1e-7).0;
        assert!(((b - a) / 1e-7 - s).abs() < 1e-3 * s.abs().max(1.0));
    }

    #[test]
    fn stribeck_factor_raises_breakaway_not_coulomb() {
        let c = ContactFriction {
            breakaway_n: 100.0,
            stribeck_n: 60.0,
            viscous_n_s_per_m: 10.0,
            stribeck_velocity_m_s: 0.01,
            design_angle_rad: 0.6,
            conformity_per_rad: 0.0,
        };
        let base = Stribeck::new(&c, 1.0, 1.0);
        let raised = Stribeck::new(&c, 2.0, 1.0);
        assert_eq!(raised.force_and_slope(0.0).0, 160.0);
        assert!((raised.force_and_slope(1.0).0 - base.force_and_slope(1.0).0).abs() < 1e-9);
    }

    #[test]
    fn coulomb_factor_raises_friction_at_every_speed() {
        // Fc = Fs = 100 N (the calibration's kind: no Coulomb level of its own): Fc x1.5 with
        // Fs kept gives a breakaway of 150 N and a Coulomb level of 50 N, so the friction is
        // 50 N higher at any speed, by hand.
        let c = ContactFriction {
            breakaway_n: 100.0,
            stribeck_n: 100.0,
            viscous_n_s_per_m: 10.0,
            stribeck_velocity_m_s: 0.01,
            design_angle_rad: 0.6,
            conformity_per_rad: 0.0,
        };
        let base = Stribeck::new(&c, 1.0, 1.0);
        let raised = Stribeck::new(&c, 1.0, 1.5);
        for v in [0.0, 0.005, 0.01, 0.1, 2.0] {
            let (a, sa) = base.force_and_slope(v);
            let (b, sb) = raised.force_and_slope(v);
            assert!((b - a - 50.0).abs() < 1e-9 && sa == sb, "v={v}: {a} -> {b}");
        }
        assert!((raised.force_and_slope(2.0).0 - (50.0 + 10.0 * 2.0)).abs() < 1e-9);
    }

    #[test]
    fn smooth_sign_is_odd_bounded_and_finite_at_zero() {
        let w = 0.05;
        assert_eq!(smooth_sign(0.0, w).0, 0.0);
        assert!(smooth_sign(0.0, w).1.is_finite());
        for k in 1..1000 {
            let om = f64::from(k) * 0.01;
            let (p, _) = smooth_sign(om, w);
            let (n, _) = smooth_sign(-om, w);
            assert!(p > 0.0 && p < 1.0 && (p + n).abs() < 1e-15);
        }
        assert!(smooth_sign(10.0, w).0 > 0.9999);
    }
}
