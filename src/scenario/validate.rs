//! Physical ranges of every parameter, checked in file units (rpm, degrees, percent).

use crate::model::params::Params;
use crate::model::profile::Windows;

type R = Result<(), (String, String)>;

/// Checks lo <= v <= hi (NaN fails); the error names the range and its unit.
pub fn range(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> R {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        let (lo, hi) = short_range(lo, hi);
        Err((field.to_string(), format!("{} is outside the allowed range {lo} to {hi} {unit}", shown(v))))
    }
}

/// `v` as a message shows it: [`tidy`], and in exponent form when it is huge or tiny (1e308, not
/// 309 digits).
pub fn shown(v: f64) -> String {
    let t = tidy(v);
    if t == 0.0 || !t.is_finite() || (1e-6..1e9).contains(&t.abs()) {
        return format!("{t}");
    }
    // Ten significant digits, trailing zeros of the mantissa dropped.
    let e = format!("{v:.9e}");
    let (mantissa, exp) = e.split_once('e').unwrap_or((&e, "0"));
    let mantissa =
        if mantissa.contains('.') { mantissa.trim_end_matches('0').trim_end_matches('.') } else { mantissa };
    format!("{mantissa}e{exp}")
}

/// `v` rounded to 10 significant digits, so that a bound computed from other fields (5 x 1e-6)
/// prints as 0.000005, not 0.0000049999999999999996.
fn tidy(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(9 - v.abs().log10().floor() as i32);
    let r = (v * scale).round() / scale;
    if r.is_finite() { r } else { v }
}

/// `lo..=hi` in as few significant digits (4, 6 or 10) as keep it inside the true range: the
/// lower bound rounded up, the upper one down, so that a value chosen from the message is
/// accepted (0.2833333333 shows as 0.2834).
fn short_range(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = (tidy(lo), tidy(hi));
    for digits in [4, 6] {
        let (a, b) = (round_sig(lo, digits, f64::ceil), round_sig(hi, digits, f64::floor));
        if a <= b {
            return (a, b);
        }
    }
    (lo, hi)
}

/// `v` to `digits` significant digits with `rounding` (ceil or floor); a value already that
/// short stays as it is.
fn round_sig(v: f64, digits: i32, rounding: fn(f64) -> f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let scale = 10f64.powi(digits - 1 - v.abs().log10().floor() as i32);
    let x = v * scale;
    let r = if (x - x.round()).abs() < 1e-6 { x.round() } else { rounding(x) };
    let out = r / scale;
    if out.is_finite() { tidy(out) } else { v }
}

/// `v` to 3 significant digits for a message, in plain notation between 0.001 and 1e6.
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    if (1e-3..1e6).contains(&v.abs()) {
        let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{v:.2e}")
    }
}

/// Checks that `v` is a whole number within lo..=hi.
pub fn integer(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> R {
    range(field, v, lo, hi, unit)?;
    if v.fract() == 0.0 {
        Ok(())
    } else {
        Err((field.to_string(), format!("{v} is not a whole number ({lo} to {hi} {unit})")))
    }
}

/// The allowed range of one model parameter, in file units, given the other parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamRange {
    /// Dotted path in a scenario file (`params.ballscrew.efficiency_pct`).
    pub field: String,
    /// Its present value, file units.
    pub value: f64,
    /// Smallest allowed value, file units.
    pub lo: f64,
    /// Largest allowed value, file units.
    pub hi: f64,
    /// Unit and any dependence on other fields, as error messages give it.
    pub unit: &'static str,
    /// Whether the file holds an integer.
    pub integer: bool,
}

/// Every ranged model parameter of `p` with its allowed range, in the order they are checked;
/// a range that depends on other fields (the Stribeck fall on breakaway, the loop bandwidths on
/// the sample rate) comes after them.
pub fn param_ranges(p: &Params) -> Vec<ParamRange> {
    let mut out = Vec::with_capacity(48);
    let mut add = |field: &str, value: f64, lo: f64, hi: f64, unit: &'static str| {
        out.push(ParamRange {
            field: format!("params.{field}"),
            value,
            lo: tidy(lo),
            hi: tidy(hi),
            unit,
            integer: false,
        });
    };
    let m = &p.motor;
    add("motor.resistance_ohm", m.resistance_ohm, 1e-4, 100.0, "ohm");
    add("motor.inductance_d_h", m.ld_h, 1e-6, 1.0, "H");
    // Saliency within what machines have (an interior-magnet motor reaches Lq/Ld of 3 to 4):
    // far outside it the d and q loops, tuned alike, no longer converge with the step.
    add(
        "motor.inductance_q_h",
        m.lq_h,
        (0.2 * m.ld_h).max(1e-6),
        (5.0 * m.ld_h).min(1.0),
        "H (0.2 to 5 x inductance_d_h)",
    );
    add("motor.pole_pairs", f64::from(m.pole_pairs), 1.0, 50.0, "pole pairs");
    add("motor.flux_linkage_wb", m.flux_linkage_wb, 1e-4, 10.0, "Wb");
    add("motor.inertia_kg_m2", m.inertia_kg_m2, 1e-7, 100.0, "kg m^2");
    add("motor.viscous_nm_s_per_rad", m.viscous_nm_s_per_rad, 0.0, 10.0, "N m s/rad");
    let d = &p.drive;
    add("drive.sample_rate_hz", d.sample_rate_hz, 1000.0, 1e6, "Hz");
    add("drive.substeps", f64::from(d.substeps), 1.0, 100.0, "steps per period");
    add("drive.dc_link_v", d.dc_link_v, 10.0, 10_000.0, "V");
    add("drive.current_limit_a", d.current_limit_a, 0.1, 1000.0, "A");
    // The current loop must stay well inside the sampling rate to be stable when discretised.
    let wc_max = 0.5 * d.sample_rate_hz;
    add(
        "drive.current_bandwidth_rad_s",
        d.current_bandwidth_rad_s,
        10.0,
        wc_max,
        "rad/s (up to 0.5 x sample rate)",
    );
    let ws_max = d.current_bandwidth_rad_s / 4.0;
    add(
        "drive.speed_bandwidth_rad_s",
        d.speed_bandwidth_rad_s,
        0.1,
        ws_max,
        "rad/s (up to current bandwidth / 4)",
    );
    add("drive.speed_pi_zero_ratio", d.speed_pi_zero_ratio, 0.01, 1.0, "(fraction of the speed bandwidth)");
    add("drive.speed_reference_weight", d.speed_reference_weight, 0.0, 1.0, "(weight of the reference)");
    add("drive.voltage_margin", d.voltage_margin, 0.5, 1.0, "(fraction of the voltage limit)");
    let b = &p.ballscrew;
    add("ballscrew.lead_m", b.lead_m, 1e-4, 0.1, "m");
    add("ballscrew.length_m", b.length_m, 0.01, 10.0, "m");
    add("ballscrew.screw_diameter_m", b.screw_diameter_m, 1e-3, 0.5, "m");
    let ball_max = b.screw_diameter_m / 2.0;
    add("ballscrew.ball_diameter_m", b.ball_diameter_m, 1e-4, ball_max, "m (up to half the screw diameter)");
    add("ballscrew.lead_angle_deg", b.lead_angle_rad.to_degrees(), 0.5, 45.0, "deg");
    add("ballscrew.density_kg_m3", b.density_kg_m3, 100.0, 30_000.0, "kg/m^3");
    add("ballscrew.preload_friction_coefficient", b.preload_friction_coefficient, 0.0, 1.0, "");
    add("ballscrew.preload_n", b.preload_n, 0.0, 1e6, "N");
    add("ballscrew.load_mass_kg", b.load_mass_kg, 0.0, 1e6, "kg");
    add("ballscrew.contact_angle_nut_deg", b.contact_angle_nut_rad.to_degrees(), 20.0, 60.0, "deg");
    add("ballscrew.contact_angle_screw_deg", b.contact_angle_screw_rad.to_degrees(), 20.0, 60.0, "deg");
    add("ballscrew.efficiency_pct", crate::units::fraction_to_pct(b.efficiency), 1.0, 100.0, "%");
    add("ballscrew.external_force_n", b.external_force_n, -1e6, 1e6, "N");
    add("ballscrew.load_factor", b.load_factor, 0.0, 10.0, "");
    add("ballscrew.initial_position_m", b.initial_position_m, 0.0, b.length_m, "m (0 to length_m)");
    add("friction.regularisation_speed_rad_s", p.friction.regularisation_speed_rad_s, 1e-4, 10.0, "rad/s");
    for (name, c) in [("nut", &p.friction.nut), ("screw", &p.friction.screw)] {
        let f = |n: &str| format!("friction.{name}.{n}");
        add(&f("breakaway_n"), c.breakaway_n, 0.0, 1e6, "N");
        add(&f("stribeck_n"), c.stribeck_n, 0.0, c.breakaway_n, "N (0 to breakaway_n)");
        add(&f("viscous_n_s_per_m"), c.viscous_n_s_per_m, 0.0, 1e7, "N s/m");
        add(&f("stribeck_velocity_m_s"), c.stribeck_velocity_m_s, 1e-6, 10.0, "m/s");
        add(&f("design_angle_deg"), c.design_angle_rad.to_degrees(), 20.0, 60.0, "deg");
        add(&f("conformity_per_deg"), c.conformity_per_rad.to_radians(), 0.0, 1.0, "per deg");
    }
    for r in &mut out {
        r.integer = r.field.ends_with("pole_pairs") || r.field.ends_with("substeps");
    }
    out
}

/// Integration steps the electromechanical time constant must span for the peak current to
/// converge (halving the step moves it by under 0.1 %; `tests/robustness.rs`).
pub const STEPS_PER_ELECTROMECHANICAL_TIME: f64 = 50.0;
/// Electrical angle the rotor may turn in one control period at the profile's top speed, rad:
/// 10 periods per electrical revolution, the least a sampled current loop follows.
pub const MAX_ELECTRICAL_ANGLE_PER_PERIOD_RAD: f64 = std::f64::consts::TAU / 10.0;

/// Checks every model parameter, then the combinations the integration cannot follow.
pub fn params(p: &Params) -> R {
    for r in param_ranges(p) {
        range(&r.field, r.value, r.lo, r.hi, r.unit)?;
    }
    step_fits_the_motor(p)
}

/// The electromechanical time constant J R / (1.5 (p psi)^2), s: how fast the back-EMF
/// couples speed and current. The plant takes the speed as frozen over a step, so the step must
/// be a small fraction of it.
pub fn electromechanical_time_s(p: &Params) -> f64 {
    let m = &p.motor;
    let j = crate::model::mechanics::total_inertia_kg_m2(m, &p.ballscrew);
    let k = f64::from(m.pole_pairs) * m.flux_linkage_wb;
    j * m.resistance_ohm / (1.5 * k * k)
}

fn step_fits_the_motor(p: &Params) -> R {
    let d = &p.drive;
    let tem = electromechanical_time_s(p);
    let h = 1.0 / (d.sample_rate_hz * f64::from(d.substeps));
    if h * STEPS_PER_ELECTROMECHANICAL_TIME <= tem {
        return Ok(());
    }
    let need = (STEPS_PER_ELECTROMECHANICAL_TIME / (tem * d.sample_rate_hz)).ceil();
    let rate = STEPS_PER_ELECTROMECHANICAL_TIME / (tem * 100.0);
    let fix = if need <= 100.0 {
        format!("set drive.substeps to {need} or more")
    } else if rate <= 1e6 {
        format!(
            "even 100 substeps are too few: raise drive.sample_rate_hz to {} Hz or more, with 100 substeps",
            sig(rate)
        )
    } else {
        "no step the drive allows (1 MHz x 100 substeps) is that short: more inertia or resistance, or less pole_pairs x flux_linkage_wb, make a motor that can be simulated".to_string()
    };
    Err((
        "drive.substeps".into(),
        format!(
            "the integration step 1 / (sample_rate_hz x substeps) = {} s is too long for this motor: its electromechanical time constant J R / (1.5 (pole_pairs x flux_linkage_wb)^2) = {} s needs {STEPS_PER_ELECTROMECHANICAL_TIME} steps; {fix}",
            sig(h),
            sig(tem)
        ),
    ))
}

/// The drive samples fast enough for the electrical frequency at `top_speed_rad_s` (the
/// profile's largest speed, mechanical rad/s).
pub fn sampling_fits_the_speed(p: &Params, top_speed_rad_s: f64) -> R {
    let d = &p.drive;
    let per_period = f64::from(p.motor.pole_pairs) * top_speed_rad_s / d.sample_rate_hz;
    if per_period <= MAX_ELECTRICAL_ANGLE_PER_PERIOD_RAD {
        return Ok(());
    }
    let rate = f64::from(p.motor.pole_pairs) * top_speed_rad_s / MAX_ELECTRICAL_ANGLE_PER_PERIOD_RAD;
    let fix = if rate <= 1e6 {
        format!("use {} Hz or more", sig(rate.ceil()))
    } else {
        "even 1 MHz is too slow: fewer pole pairs or a slower profile".to_string()
    };
    Err((
        "drive.sample_rate_hz".into(),
        format!(
            "{} Hz is too slow for the profile's top speed of {} rpm: the electrical angle would turn {} rad per control period, more than the {} rad (10 periods per electrical revolution) a sampled current loop can follow; {fix}",
            d.sample_rate_hz,
            sig(crate::units::rad_s_to_rpm(top_speed_rad_s)),
            sig(per_period),
            sig(MAX_ELECTRICAL_ANGLE_PER_PERIOD_RAD)
        ),
    ))
}

/// Checks the feature windows against the run's length.
pub fn windows(w: &Windows, duration_s: f64) -> R {
    for (name, (a, b)) in [("windows.start_s", w.start_s), ("windows.steady_s", w.steady_s)] {
        range(name, a, 0.0, duration_s, "s (window start, within the run)")?;
        range(name, b, a, duration_s, "s (window end, after its start, within the run)")?;
    }
    Ok(())
}

/// Checks sensor-noise levels.
pub fn noise(current_a: &f64, speed_rpm: &f64) -> R {
    range("noise.current_a", *current_a, 0.0, 10.0, "A rms")?;
    range("noise.speed_rpm", *speed_rpm, 0.0, 1000.0, "rpm rms")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn huge_and_tiny_values_print_in_exponent_form() {
        assert_eq!(shown(1e308), "1e308");
        assert_eq!(shown(-1.0000000000000006e308), "-1e308");
        assert_eq!(shown(1.5e-9), "1.5e-9");
        assert_eq!(shown(1500.0), "1500");
        assert_eq!(shown(0.000005), "0.000005");
    }

    #[test]
    fn ranges_print_short_and_inside_the_true_range() {
        assert_eq!(short_range(0.2 + 1.0 / 12.0, 0.6144), (0.2834, 0.6144));
        assert_eq!(short_range(5.0 * 1e-6, 20.0), (0.000005, 20.0));
        assert_eq!(short_range(0.2, 1.0 / 3.0), (0.2, 0.3333));
        // A narrow range keeps the digits it needs.
        assert_eq!(short_range(1.00001, 1.00002), (1.00001, 1.00002));
    }
}
