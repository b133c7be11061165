//! Park transform (equation 3) and its inverse (equation 12), amplitude-invariant.

use nalgebra::{Matrix3, Vector2, Vector3};
use std::f64::consts::FRAC_PI_3;

const TWO_THIRDS_PI: f64 = 2.0 * FRAC_PI_3;

/// abc -> dq0 at electrical angle `theta_e_rad` (equation 3, with its 2/3 factor).
pub fn park(abc: &Vector3<f64>, theta_e_rad: f64) -> Vector3<f64> {
    let (sa, ca) = theta_e_rad.sin_cos();
    let (sb, cb) = (theta_e_rad - TWO_THIRDS_PI).sin_cos();
    let (sc, cc) = (theta_e_rad + TWO_THIRDS_PI).sin_cos();
    let m = Matrix3::new(ca, cb, cc, -sa, -sb, -sc, 0.5, 0.5, 0.5);
    m * abc * (2.0 / 3.0)
}

/// sin and cos of theta -+ 120 deg from those of theta (angle sums: no further trigonometry).
#[inline]
fn shifted(s: f64, c: f64) -> ((f64, f64), (f64, f64)) {
    const S120: f64 = 0.866_025_403_784_438_6;
    let (sb, cb) = (s * -0.5 - c * S120, c * -0.5 + s * S120);
    let (sc, cc) = (s * -0.5 + c * S120, c * -0.5 - s * S120);
    ((sb, cb), (sc, cc))
}

/// [`park`]'s dq of a balanced set known by its phases a and b (c = -a - b), given sin and
/// cos of the electrical angle: the Clarke transform of two phases, alpha = a and beta =
/// (a + 2b) / sqrt 3, then the rotation. The sensors' hot path.
#[inline]
pub fn park_ab_sc(a: f64, b: f64, s: f64, c: f64) -> Vector2<f64> {
    const INV_SQRT3: f64 = 0.577_350_269_189_625_8;
    let beta = (a + 2.0 * b) * INV_SQRT3;
    Vector2::new(c * a + s * beta, c * beta - s * a)
}

/// Phases a and b of [`phase_currents_sc`]: what a drive measuring two phases reads.
#[inline]
pub fn phases_ab_sc(i_dq: &Vector2<f64>, s: f64, c: f64) -> (f64, f64) {
    let ((sb, cb), _) = shifted(s, c);
    (c * i_dq.x - s * i_dq.y, cb * i_dq.x - sb * i_dq.y)
}

/// [`phase_currents`] given sin and cos of the electrical angle.
#[inline]
pub fn phase_currents_sc(i_dq: &Vector2<f64>, s: f64, c: f64) -> Vector3<f64> {
    let ((sb, cb), (sc, cc)) = shifted(s, c);
    Vector3::new(c * i_dq.x - s * i_dq.y, cb * i_dq.x - sb * i_dq.y, cc * i_dq.x - sc * i_dq.y)
}

/// dq0 -> abc at electrical angle `theta_e_rad` (equation 12).
pub fn inverse_park(dq0: &Vector3<f64>, theta_e_rad: f64) -> Vector3<f64> {
    let (sa, ca) = theta_e_rad.sin_cos();
    let (sb, cb) = (theta_e_rad - TWO_THIRDS_PI).sin_cos();
    let (sc, cc) = (theta_e_rad + TWO_THIRDS_PI).sin_cos();
    let m = Matrix3::new(ca, -sa, 1.0, cb, -sb, 1.0, cc, -sc, 1.0);
    m * dq0
}

/// Phase currents of a balanced machine (zero-sequence 0) from its dq currents, A.
pub fn phase_currents(i_dq: &Vector2<f64>, theta_e_rad: f64) -> Vector3<f64> {
    inverse_park(&Vector3::new(i_dq.x, i_dq.y, 0.0), theta_e_rad)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_identity() {
        for k in 0..100 {
            let theta = -7.0 + 0.37 * f64::from(k);
            let dq0 = Vector3::new(1.5 - 0.1 * f64::from(k), 3.0, 0.25);
            let back = park(&inverse_park(&dq0, theta), theta);
            assert!((back - dq0).norm() < 1e-12, "theta {theta}: {back:?} vs {dq0:?}");
            let abc = Vector3::new(2.0, -0.5, 0.7 + 0.01 * f64::from(k));
            assert!((inverse_park(&park(&abc, theta), theta) - abc).norm() < 1e-12);
        }
    }

    #[test]
    fn precomputed_angle_forms_match() {
        for k in 0..100 {
            let theta = -4.0 + 0.29 * f64::from(k);
            let (s, c) = theta.sin_cos();
            let abc = Vector3::new(2.0, -0.5, 0.7 - 0.02 * f64::from(k));
            // Balanced: the third phase minus the sum of the first two.
            let abc = Vector3::new(abc.x, abc.y, -abc.x - abc.y);
            let full = park(&abc, theta);
            assert!((park_ab_sc(abc.x, abc.y, s, c) - Vector2::new(full.x, full.y)).norm() < 1e-12);
            let dq = Vector2::new(1.0 - 0.03 * f64::from(k), 4.0);
            let phases = phase_currents(&dq, theta);
            assert!((phase_currents_sc(&dq, s, c) - phases).norm() < 1e-12);
            let (a, b) = phases_ab_sc(&dq, s, c);
            assert!((a - phases.x).abs() < 1e-12 && (b - phases.y).abs() < 1e-12);
        }
    }

    #[test]
    fn amplitude_invariant() {
        // A pure q current of 10 A makes phase currents of 10 A peak, phase a lagging -sin.
        let i = Vector2::new(0.0, 10.0);
        let mut peak: f64 = 0.0;
        for k in 0..3600 {
            let theta = f64::from(k).to_radians() / 10.0;
            let abc = phase_currents(&i, theta);
            assert!((abc.x - (-10.0 * theta.sin())).abs() < 1e-12);
            assert!(abc.sum().abs() < 1e-12);
            peak = peak.max(abc.x.abs());
        }
        assert!((peak - 10.0).abs() < 1e-3);
    }
}
