//! Model parameters in SI units, read from TOML where angles are in degrees and efficiency in
//! percent; defaults come from `assets/default_params.toml` (the paper's Tables 1-2 plus this
//! project's friction calibration).

use serde::{Deserialize, Deserializer};

/// The default parameter file, compiled in so that the binary needs no files at run time.
pub const DEFAULT_PARAMS_TOML: &str = include_str!("../../assets/default_params.toml");

/// Every parameter of the model.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// PMSM (Table 1).
    pub motor: MotorParams,
    /// Inverter and FOC cascade.
    pub drive: DriveParams,
    /// Screw geometry, load and operating condition (Table 2).
    pub ballscrew: BallscrewParams,
    /// Stribeck friction at the two contacts.
    pub friction: FrictionParams,
}

impl Default for Params {
    fn default() -> Self {
        // The asset is compiled in and covered by a unit test, so a failure here is a build bug.
        toml::from_str(DEFAULT_PARAMS_TOML).expect("assets/default_params.toml is valid")
    }
}

impl Params {
    /// The defaults with `overrides` (a partial `[params]` table) merged over them, key by key.
    pub fn with_overrides(overrides: &toml::Table) -> Result<Self, toml::de::Error> {
        let mut merged: toml::Table =
            toml::from_str(DEFAULT_PARAMS_TOML).expect("assets/default_params.toml is valid");
        merge_tables(&mut merged, overrides);
        merged.try_into()
    }
}

/// Deep-merges `over` into `base`: tables merge recursively, any other value replaces.
pub fn merge_tables(base: &mut toml::Table, over: &toml::Table) {
    for (key, value) in over {
        match (base.get_mut(key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            _ => {
                base.insert(key.clone(), value.clone());
            }
        }
    }
}

/// Permanent-magnet synchronous motor.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    /// Stator phase resistance Rs, ohm.
    pub resistance_ohm: f64,
    /// d-axis inductance Ld, H.
    #[serde(rename = "inductance_d_h")]
    pub ld_h: f64,
    /// q-axis inductance Lq, H.
    #[serde(rename = "inductance_q_h")]
    pub lq_h: f64,
    /// Pole pairs (Table 1's p = 6 poles is 3 pole pairs).
    pub pole_pairs: u32,
    /// Permanent-magnet flux linkage lambda_af, Wb (amplitude-invariant frame).
    pub flux_linkage_wb: f64,
    /// Rotor inertia Jm, kg m^2.
    pub inertia_kg_m2: f64,
    /// Motor viscous friction B, N m s/rad.
    pub viscous_nm_s_per_rad: f64,
}

impl MotorParams {
    /// Torque constant Kt = 1.5 p lambda_af, N m/A (equation 8 with Ld = Lq).
    pub fn torque_constant_nm_per_a(&self) -> f64 {
        1.5 * f64::from(self.pole_pairs) * self.flux_linkage_wb
    }
}

/// Inverter, sampling and controller tuning.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveParams {
    /// Control loop rate, Hz.
    pub sample_rate_hz: f64,
    /// Plant integration steps per control period.
    pub substeps: u32,
    /// DC-link voltage, V; the phase-voltage limit is Vdc / sqrt(3).
    pub dc_link_v: f64,
    /// Peak current limit on |i_dq|, A.
    pub current_limit_a: f64,
    /// Whether the current limit is applied (the paper's drive had none).
    pub current_limit_enabled: bool,
    /// Current-loop bandwidth, rad/s.
    pub current_bandwidth_rad_s: f64,
    /// Speed-loop bandwidth, rad/s.
    pub speed_bandwidth_rad_s: f64,
    /// Speed PI zero as a fraction of the speed bandwidth (dimensionless).
    pub speed_pi_zero_ratio: f64,
    /// Weight of the speed reference in the speed PI's proportional path (dimensionless,
    /// 0-1): 1 is the classic 1DOF PI, 0.5 motulator's 2DOF default.
    pub speed_reference_weight: f64,
    /// One control period of computation delay: the voltage computed from the samples at
    /// t_k is applied over the next period (angle-compensated, as real drives do).
    pub computation_delay: bool,
    /// Field weakening: a negative d-current that keeps the voltage inside the inverter's
    /// limit above base speed (voltage feedback); off keeps id* = 0.
    pub field_weakening: bool,
    /// Fraction of the voltage limit the rotational voltage we |psi| may use under field
    /// weakening, dimensionless (motulator's k_u); the rest is left to the resistive drop.
    pub voltage_margin: f64,
}

impl DriveParams {
    /// Control period, s.
    pub fn sample_time_s(&self) -> f64 {
        1.0 / self.sample_rate_hz
    }
    /// Largest phase-voltage amplitude the inverter can make (linear SVPWM), V.
    pub fn voltage_limit_v(&self) -> f64 {
        self.dc_link_v / 3f64.sqrt()
    }
    /// The current limit in force, A (infinite when switched off).
    pub fn effective_current_limit_a(&self) -> f64 {
        if self.current_limit_enabled { self.current_limit_a } else { f64::INFINITY }
    }
}

/// Ballscrew geometry, load and operating condition.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallscrewParams {
    /// Lead L, m per revolution.
    pub lead_m: f64,
    /// Screw length l, m.
    pub length_m: f64,
    /// Screw (pitch) diameter Ds, m.
    pub screw_diameter_m: f64,
    /// Ball diameter D, m.
    pub ball_diameter_m: f64,
    /// Lead angle beta, rad.
    #[serde(rename = "lead_angle_deg", deserialize_with = "deg")]
    pub lead_angle_rad: f64,
    /// Screw material density rho, kg/m^3.
    pub density_kg_m3: f64,
    /// Pre-load friction coefficient mu (equation 16), dimensionless.
    pub preload_friction_coefficient: f64,
    /// Pre-load force F_pf, N.
    pub preload_n: f64,
    /// Translating load mass m, kg.
    pub load_mass_kg: f64,
    /// Ball-nut contact angle alpha_n, rad.
    #[serde(rename = "contact_angle_nut_deg", deserialize_with = "deg")]
    pub contact_angle_nut_rad: f64,
    /// Ball-screw contact angle alpha_s, rad.
    #[serde(rename = "contact_angle_screw_deg", deserialize_with = "deg")]
    pub contact_angle_screw_rad: f64,
    /// Mechanical system efficiency eta, fraction (0-1].
    #[serde(rename = "efficiency_pct", deserialize_with = "pct")]
    pub efficiency: f64,
    /// Constant external axial force on the nut, N (positive opposes extension).
    pub external_force_n: f64,
    /// Load factor on the whole reflected load (the paper's gust x1.2), dimensionless.
    pub load_factor: f64,
    /// Nut position at t = 0, m from the retracted end of the stroke (0 to `length_m`).
    pub initial_position_m: f64,
    /// Hard stops at both ends of the stroke (0 and `length_m`): stiff, damped, with an alarm.
    /// Off by default: the paper's speed cycles travel metres on a 0.3 m screw.
    pub end_stops: bool,
}

/// Friction at both ball contacts.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionParams {
    /// Motor speed below which the friction direction is blended smoothly, rad/s.
    pub regularisation_speed_rad_s: f64,
    /// What happens at rest: a smooth sign only (the calibration's default), or a stick band
    /// that holds the screw still under any torque below breakaway.
    pub standstill: Standstill,
    /// Ball-nut contact.
    pub nut: ContactFriction,
    /// Ball-screw contact.
    pub screw: ContactFriction,
}

/// How friction behaves at standstill.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Standstill {
    /// Direction blended through zero speed: never sticks, creeps at a few mrad/s under a
    /// torque below breakaway (what the paper's tables were calibrated with).
    Smooth,
    /// Karnopp stick band: at rest, inside the regularisation band or crossing zero, the screw
    /// holds while the torque that would move it is below breakaway; above it, it slides with
    /// the friction's full value outside the band (so a sliding screw re-sticks, never creeps).
    Stick,
}

/// Stribeck friction law (equation 1) of one contact and its contact-angle sensitivity.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactFriction {
    /// Fc: friction at zero sliding speed (breakaway), N.
    pub breakaway_n: f64,
    /// Fs: fall from breakaway to the Coulomb level, N.
    pub stribeck_n: f64,
    /// Fv: viscous coefficient, N s/m.
    pub viscous_n_s_per_m: f64,
    /// v0: sliding speed scale of the Stribeck fall, m/s.
    pub stribeck_velocity_m_s: f64,
    /// Contact angle of least friction, rad.
    #[serde(rename = "design_angle_deg", deserialize_with = "deg")]
    pub design_angle_rad: f64,
    /// Relative friction rise per radian away from the design angle, 1/rad.
    #[serde(rename = "conformity_per_deg", deserialize_with = "per_deg")]
    pub conformity_per_rad: f64,
}

fn deg<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    f64::deserialize(d).map(f64::to_radians)
}

fn per_deg<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    f64::deserialize(d).map(|x| x.to_degrees())
}

fn pct<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    f64::deserialize(d).map(crate::units::pct_to_fraction)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_parse_and_match_the_paper() {
        let p = Params::default();
        assert_eq!(p.motor.pole_pairs, 3);
        assert!((p.motor.torque_constant_nm_per_a() - 1.6).abs() < 1e-5);
        assert!((p.ballscrew.contact_angle_nut_rad - 40f64.to_radians()).abs() < 1e-12);
        assert!((p.ballscrew.efficiency - 0.8).abs() < 1e-12);
        assert!((p.friction.nut.conformity_per_rad - 0.0234 * 180.0 / std::f64::consts::PI).abs() < 1e-9);
    }

    #[test]
    fn partial_tables_keep_defaults() {
        let over: toml::Table =
            toml::from_str("[ballscrew]\nefficiency_pct = 35\n[friction.nut]\nbreakaway_n = 1.0\n").unwrap();
        let p = Params::with_overrides(&over).unwrap();
        let d = Params::default();
        assert!((p.ballscrew.efficiency - 0.35).abs() < 1e-12);
        assert_eq!(p.friction.nut.breakaway_n, 1.0);
        assert_eq!(p.friction.nut.viscous_n_s_per_m, d.friction.nut.viscous_n_s_per_m);
        assert_eq!(p.motor, d.motor);
    }
}
