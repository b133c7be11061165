//! Friction identification from motor current and speed: the drive's own signals, nothing else.
//!
//! While the shaft turns, Kt Iq - J dw/dt = T(|w|) sign(w), with J the known inertia and dw/dt
//! the measured speed's slope over a short baseline (a difference over `BASELINE` samples, which
//! divides speed noise by the baseline instead of by one sample time). T is fitted by linear least squares as
//! T(w) = a + b w + s exp(-w / w_s): a the Coulomb level, b the viscous coefficient and s the
//! Stribeck excess at the motor, for each of a few Stribeck speeds w_s, keeping the best fit.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// Candidate Stribeck speeds at the motor, rad/s.
const STRIBECK_SPEEDS_RAD_S: [f64; 6] = [2.0, 3.0, 4.0, 5.0, 6.5, 8.0];
/// Samples below this speed are left out (friction direction undefined), rad/s.
const MIN_SPEED_RAD_S: f64 = 0.5;
/// Samples spanned by the speed difference that estimates the acceleration.
const BASELINE: usize = 20;

/// Identified friction at the motor shaft with standard errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct FrictionEstimate {
    /// Coulomb level a, N m.
    pub coulomb_nm: f64,
    /// Viscous coefficient b, N m s/rad.
    pub viscous_nm_s_per_rad: f64,
    /// Stribeck excess s over the Coulomb level at standstill, N m.
    pub stribeck_nm: f64,
    /// Stribeck speed w_s of the best fit, rad/s.
    pub stribeck_speed_rad_s: f64,
    /// Standard error of a, N m.
    pub coulomb_se_nm: f64,
    /// Standard error of b, N m s/rad.
    pub viscous_se_nm_s_per_rad: f64,
    /// Standard error of s, N m.
    pub stribeck_se_nm: f64,
    /// Residual rms, N m.
    pub residual_rms_nm: f64,
    /// Samples used.
    pub samples: u64,
}

impl FrictionEstimate {
    /// Friction torque the estimate predicts at |speed| `w` (rad/s), N m.
    pub fn torque_nm(&self, w: f64) -> f64 {
        self.coulomb_nm
            + self.viscous_nm_s_per_rad * w
            + self.stribeck_nm * (-w / self.stribeck_speed_rad_s).exp()
    }
}

/// Viscous friction at the motor of the nominal healthy screw (angles 39/39 deg) at 100 %
/// efficiency and no load factor, N m s/rad: the yardstick of the efficiency estimate.
pub fn reference_viscous_nm_s_per_rad() -> f64 {
    use crate::model::ballscrew::{Ballscrew, Condition};
    let p = crate::model::params::Params::default();
    let c = Condition {
        contact_angle_nut_rad: 39f64.to_radians(),
        contact_angle_screw_rad: 39f64.to_radians(),
        efficiency: 1.0,
        load_factor: 1.0,
        ..Condition::from_params(&p.ballscrew)
    };
    Ballscrew::new(&p.ballscrew, &p.friction, &c).motor_friction_law().viscous_nm_s_per_rad
}

impl FrictionEstimate {
    /// Mechanical efficiency implied by the viscous coefficient against the nominal screw's,
    /// with its standard error, both fractions. A load factor is indistinguishable from an
    /// efficiency loss here: this estimates eta / load factor.
    pub fn efficiency(&self, reference_viscous: f64) -> (f64, f64) {
        let eta = reference_viscous / self.viscous_nm_s_per_rad;
        (eta, eta * self.viscous_se_nm_s_per_rad / self.viscous_nm_s_per_rad.abs())
    }

    /// Stribeck excess over viscous coefficient, rad/s: a friction signature that efficiency
    /// and load factor divide out of, leaving the contacts' geometry.
    pub fn signature_rad_s(&self) -> f64 {
        self.stribeck_nm / self.viscous_nm_s_per_rad
    }
}

/// Least-squares accumulator: allocation-free, one update per sample.
#[derive(Debug, Clone)]
pub struct FrictionIdentifier {
    kt: f64,
    inertia: f64,
    ts: f64,
    /// Ring of the last BASELINE + 1 (speed, Iq) samples, so the torque balance is taken at the
    /// middle of the difference.
    ring: [(f64, f64); BASELINE + 1],
    filled: usize,
    head: usize,
    xtx: [Matrix3<f64>; 6],
    xty: [Vector3<f64>; 6],
    yty: f64,
    n: u64,
}

impl FrictionIdentifier {
    /// An identifier for a drive with torque constant `kt` (N m/A), inertia `inertia` (kg m^2)
    /// and sample time `ts` (s).
    pub fn new(kt: f64, inertia: f64, ts: f64) -> Self {
        Self {
            kt,
            inertia,
            ts,
            ring: [(0.0, 0.0); BASELINE + 1],
            filled: 0,
            head: 0,
            xtx: [Matrix3::zeros(); 6],
            xty: [Vector3::zeros(); 6],
            yty: 0.0,
            n: 0,
        }
    }

    /// Takes one sample: measured speed (rad/s) and measured Iq (A).
    #[inline]
    pub fn push(&mut self, speed: f64, iq: f64) {
        let n = BASELINE + 1;
        self.ring[self.head] = (speed, iq);
        self.head = (self.head + 1) % n;
        if self.filled < n {
            self.filled += 1;
            return;
        }
        // head now points at the oldest sample; the middle one is BASELINE / 2 after it.
        let oldest = self.ring[self.head].0;
        let newest = speed;
        let (w_mid, iq_mid) = self.ring[(self.head + BASELINE / 2) % n];
        let accel = (newest - oldest) / (BASELINE as f64 * self.ts);
        let w = w_mid.abs();
        if w < MIN_SPEED_RAD_S {
            return;
        }
        let y = (self.kt * iq_mid - self.inertia * accel) * w_mid.signum();
        for (k, ws) in STRIBECK_SPEEDS_RAD_S.iter().enumerate() {
            let x = Vector3::new(1.0, w, (-w / ws).exp());
            self.xtx[k] += x * x.transpose();
            self.xty[k] += x * y;
        }
        self.yty += y * y;
        self.n += 1;
    }

    /// The best fit so far, if the data determine one (enough samples over a range of speeds).
    pub fn estimate(&self) -> Option<FrictionEstimate> {
        if self.n < 10 {
            return None;
        }
        let mut best: Option<FrictionEstimate> = None;
        for (k, &ws) in STRIBECK_SPEEDS_RAD_S.iter().enumerate() {
            let Some(inv) = self.xtx[k].try_inverse() else {
                continue;
            };
            let beta = inv * self.xty[k];
            let rss = (self.yty - 2.0 * beta.dot(&self.xty[k]) + (beta.transpose() * self.xtx[k] * beta)[0])
                .max(0.0);
            let dof = (self.n as f64 - 3.0).max(1.0);
            let sigma2 = rss / dof;
            let se = |i: usize| (sigma2 * inv[(i, i)]).max(0.0).sqrt();
            let e = FrictionEstimate {
                coulomb_nm: beta[0],
                viscous_nm_s_per_rad: beta[1],
                stribeck_nm: beta[2],
                stribeck_speed_rad_s: ws,
                coulomb_se_nm: se(0),
                viscous_se_nm_s_per_rad: se(1),
                stribeck_se_nm: se(2),
                residual_rms_nm: (rss / self.n as f64).sqrt(),
                samples: self.n,
            };
            if e.residual_rms_nm.is_finite() && best.is_none_or(|b| e.residual_rms_nm < b.residual_rms_nm) {
                best = Some(e);
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_synthetic_law_exactly() {
        let (kt, j, ts) = (1.6, 0.01, 1e-3);
        let truth = |w: f64| 0.3 + 0.02 * w + 2.0 * (-w / 5.0).exp();
        let mut id = FrictionIdentifier::new(kt, j, ts);
        // A ramp at 100 rad/s^2 to 200 rad/s, then a hold.
        for k in 0..5000 {
            let w_ref = (f64::from(k) * ts * 100.0).min(200.0);
            let accel = if w_ref < 200.0 { 100.0 } else { 0.0 };
            let iq = (truth(w_ref) + j * accel) / kt;
            id.push(w_ref, iq);
        }
        let e = id.estimate().unwrap();
        assert_eq!(e.stribeck_speed_rad_s, 5.0);
        assert!((e.coulomb_nm - 0.3).abs() < 1e-3, "{e:?}");
        assert!((e.viscous_nm_s_per_rad - 0.02).abs() < 1e-5);
        assert!((e.stribeck_nm - 2.0).abs() < 1e-2);
    }
}
