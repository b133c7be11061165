//! Elementary functions as the step loop needs them: over the narrow ranges it evaluates them
//! on, without the library's calls, branches for special cases and divisions, and the same on
//! every platform (the library's transcendental functions are not specified to the last bit).

/// Largest |z| that [`cos_sinc_series`] takes: a rotation of 0.25 rad (|omega_e h| <= 0.1 rad
/// per control period in the paper's drive), where the series' first omitted terms are below
/// 1e-19.
pub const SERIES_LIMIT: f64 = 0.0625;

/// sum z^k / (2k)! and sum z^k / (2k + 1)! for |z| <= [`SERIES_LIMIT`]: cos x and sin x / x at
/// z = -x^2, cosh x and sinh x / x at z = x^2. No square root, no division and no branch on the
/// sign of z, where the closed forms need all three.
#[inline(always)]
pub fn cos_sinc_series(z: f64) -> (f64, f64) {
    const C: [f64; 7] =
        [1.0, 1.0 / 2.0, 1.0 / 24.0, 1.0 / 720.0, 1.0 / 40_320.0, 1.0 / 3_628_800.0, 1.0 / 479_001_600.0];
    const S: [f64; 7] = [
        1.0,
        1.0 / 6.0,
        1.0 / 120.0,
        1.0 / 5040.0,
        1.0 / 362_880.0,
        1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
    ];
    let z2 = z * z;
    let z4 = z2 * z2;
    // Up to |z| = 0.01 (a rotation of 0.1 rad: 3000 rpm on the paper's drive) the terms past
    // z^4 are below 3e-17 and are left out.
    let long = z.abs() > 0.01;
    // Estrin's scheme: the powers and the pairs evaluate side by side, not one after another.
    let poly = |k: &[f64; 7]| {
        let short = (k[0] + k[1] * z) + z2 * (k[2] + k[3] * z) + z4 * k[4];
        if long { short + z4 * (k[5] * z + z2 * k[6]) } else { short }
    };
    (poly(&C), poly(&S))
}

/// sin and cos of `x` (rad): by their series when |x| <= 0.25 rad (the rotation of one control
/// period), the library's beyond.
#[inline(always)]
pub fn small_sin_cos(x: f64) -> (f64, f64) {
    let z = -x * x;
    if z < -SERIES_LIMIT {
        return x.sin_cos();
    }
    let (cos, sinc) = cos_sinc_series(z);
    (x * sinc, cos)
}

/// e^-x for 0 <= x <= 700, within an ulp of the library's: e^-x = 2^-(n/8) e^r with n the nearest integer to
/// 8 x / ln 2 and |r| <= ln 2 / 16, 2^-(n/8) from its exponent bits and a table of eighths,
/// e^r by its Taylor series. The Stribeck law's exponential, evaluated at every control period
/// of a slow run.
#[inline(always)]
pub fn exp_neg(x: f64) -> f64 {
    debug_assert!((0.0..=700.0).contains(&x), "exp_neg({x}) is out of its range");
    // Adding 1.5 2^52 rounds to an integer held in the low bits of the mantissa.
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    const EIGHTS_PER_UNIT: f64 = 8.0 * std::f64::consts::LOG2_E;
    // ln 2 / 8 split so that n ln2_hi / 8 is exact for n < 2^21 (fdlibm's ln 2, over 8).
    const LN2_HI_8: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000) / 8.0;
    const LN2_LO_8: f64 = f64::from_bits(0x3dea_39ef_3579_3c76) / 8.0;
    /// 2^(-j/8), j = 0..8, correctly rounded.
    const EIGHTHS: [f64; 8] = [
        1.0,
        0.917_004_043_204_671_2,
        0.840_896_415_253_714_5,
        0.771_105_412_703_970_4,
        std::f64::consts::FRAC_1_SQRT_2,
        0.648_419_777_325_504_8,
        0.594_603_557_501_360_5,
        0.545_253_866_332_628_8,
    ];
    let t = x * EIGHTS_PER_UNIT + SHIFT;
    let n = t.to_bits() as u32;
    let nf = t - SHIFT;
    // r = n ln 2 / 8 - x, so that e^-x = 2^-(n/8) e^r.
    let r = (nf * LN2_HI_8 - x) + nf * LN2_LO_8;
    let (r2, r4) = (r * r, r * r * r * r);
    // e^r - 1 through r^8 / 8!: the first omitted term is below 2e-18 at |r| = ln 2 / 16. The
    // 1 is added last, with the table's factor, so that no small term is rounded against it.
    let p = (r + r2 * (1.0 / 2.0 + r * (1.0 / 6.0)))
        + r4 * ((1.0 / 24.0 + r * (1.0 / 120.0)) + r2 * (1.0 / 720.0 + r * (1.0 / 5040.0)))
        + r4 * r4 * (1.0 / 40_320.0);
    let eighth = EIGHTHS[(n & 7) as usize];
    // n / 8 <= 1010 keeps 2^-(n / 8) normal.
    (eighth + eighth * p) * f64::from_bits(u64::from(1023 - (n >> 3)) << 52)
}

/// The larger of a running maximum `acc` and a new value `x`, as `acc.max(x)` while `acc` is
/// never NaN (a NaN `x` is passed over, as `f64::max` does): one instruction where the
/// library's NaN handling of either side takes seven.
#[inline(always)]
pub fn running_max(acc: f64, x: f64) -> f64 {
    if x > acc { x } else { acc }
}

/// `v` rounded to the nearest integer (ties to even): adding and removing 1.5 2^52 leaves no
/// fraction bits, without the library call `f64::round` is on baseline x86-64.
#[inline(always)]
pub fn round_nearest(v: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    if v.abs() < 2_251_799_813_685_248.0 { (v + SHIFT) - SHIFT } else { v }
}

/// The largest integer <= `v`.
#[inline(always)]
pub fn floor(v: f64) -> f64 {
    let r = round_nearest(v);
    if r > v { r - 1.0 } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_angle_sin_cos_is_the_library_s_to_rounding() {
        for k in -3000..=3000 {
            let x = f64::from(k) * 1e-4;
            let (s, c) = small_sin_cos(x);
            assert!((s - x.sin()).abs() < 3e-16 && (c - x.cos()).abs() < 3e-16, "{x}");
        }
        assert_eq!(small_sin_cos(1.0), 1f64.sin_cos());
    }

    #[test]
    fn the_series_are_the_closed_forms_to_rounding() {
        for k in -1000..=1000 {
            let z = f64::from(k) / 1000.0 * SERIES_LIMIT;
            let (c, s) = cos_sinc_series(z);
            let x = z.abs().sqrt();
            let (closed_c, closed_s) = match z {
                0.0 => (1.0, 1.0),
                z if z < 0.0 => (x.cos(), x.sin() / x),
                _ => (x.cosh(), x.sinh() / x),
            };
            // Within 5 ulp of 1: the closed forms' own rounding (sinh x / x, a quotient of two
            // rounded values) is most of it; a wrong coefficient would be off by 1e-10 or more.
            assert!((c - closed_c).abs() < 1.2e-15 && (s - closed_s).abs() < 1.2e-15, "{z}: {c} {s}");
        }
    }

    #[test]
    fn exp_neg_is_the_library_s_within_one_ulp() {
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).abs();
        let mut worst = 0;
        for k in 0..=700_000 {
            let x = f64::from(k) * 1e-3 + 1e-7 * f64::from(k % 7);
            let (fast, library) = (exp_neg(x), (-x).exp());
            worst = worst.max(ulps(fast, library));
            assert!(ulps(fast, library) <= 1, "{x}: {fast:e} against {library:e}");
        }
        // Exact where the reduction is: e^0 and e^-(k ln 2) up to rounding of ln 2.
        assert_eq!(exp_neg(0.0), 1.0);
        assert!(worst >= 1, "the comparison compared nothing");
    }

    #[test]
    fn a_running_maximum_is_the_library_s_and_passes_over_nan() {
        let mut acc = f64::NEG_INFINITY;
        let mut library = f64::NEG_INFINITY;
        for k in 0..1000 {
            let x = if k % 17 == 0 { f64::NAN } else { (f64::from(k) * 0.37).sin() * f64::from(k) };
            (acc, library) = (running_max(acc, x), library.max(x));
            assert_eq!(acc.to_bits(), library.to_bits(), "{k}");
        }
        assert!(acc > 900.0);
    }

    #[test]
    fn fast_rounding_matches_the_library() {
        for k in -5000..5000 {
            let v = f64::from(k) * 0.173 + 0.5 * f64::from(k % 3);
            assert_eq!(floor(v), v.floor(), "{v}");
            assert_eq!(round_nearest(v), v.round_ties_even(), "{v}");
        }
        assert_eq!(floor(-0.5), -1.0);
        assert_eq!(floor(1e17 + 2.0), 1e17 + 2.0);
    }
}
