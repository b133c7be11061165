//! Units at the edges. Files, the command line and displays use rpm, degrees, percent and
//! millimetres; everything inside is SI. Each conversion is written here once, so that a value
//! converted in two places is converted the same way, to the last bit.

use std::f64::consts::PI;

/// rad/s per rpm.
pub const RAD_S_PER_RPM: f64 = PI / 30.0;
/// rpm per rad/s.
pub const RPM_PER_RAD_S: f64 = 30.0 / PI;
/// Millimetres per metre.
pub const MM_PER_M: f64 = 1e3;
/// Percent per unit fraction.
pub const PCT_PER_UNIT: f64 = 100.0;

/// A speed in rpm as rad/s.
#[inline]
pub const fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * RAD_S_PER_RPM
}

/// A speed in rad/s as rpm.
#[inline]
pub const fn rad_s_to_rpm(rad_s: f64) -> f64 {
    rad_s * RPM_PER_RAD_S
}

/// A length in millimetres as metres.
#[inline]
pub const fn mm_to_m(mm: f64) -> f64 {
    mm * 1e-3
}

/// A length in metres as millimetres.
#[inline]
pub const fn m_to_mm(m: f64) -> f64 {
    m * MM_PER_M
}

/// A percentage as a fraction (70 % -> 0.7).
#[inline]
pub const fn pct_to_fraction(pct: f64) -> f64 {
    pct / PCT_PER_UNIT
}

/// A fraction as a percentage (0.7 -> 70 %).
#[inline]
pub const fn fraction_to_pct(fraction: f64) -> f64 {
    fraction * PCT_PER_UNIT
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_by_hand() {
        // 3000 rpm is 100 pi rad/s.
        assert!((rpm_to_rad_s(3000.0) - 100.0 * PI).abs() < 1e-12);
        assert!((rad_s_to_rpm(100.0 * PI) - 3000.0).abs() < 1e-9);
        assert_eq!(RAD_S_PER_RPM * RPM_PER_RAD_S, 1.0);
        assert_eq!(pct_to_fraction(35.0), 0.35);
        assert_eq!(fraction_to_pct(0.5), 50.0);
        assert_eq!(mm_to_m(300.0), 0.3);
        assert_eq!(m_to_mm(0.3), 300.0);
    }
}
