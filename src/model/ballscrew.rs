//! Ballscrew kinematics (equations 17-25) and the load torque it reflects to the motor
//! (equation 16 with the contact friction added to the end load).

use super::friction::{Stribeck, saturating_sign, smooth_sign};
use super::params::{BallscrewParams, ContactFriction, FrictionParams, Standstill};
use std::f64::consts::PI;

/// The operating condition of the screw: everything a fault can change, in SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    /// Ball-nut contact angle, rad.
    pub contact_angle_nut_rad: f64,
    /// Ball-screw contact angle, rad.
    pub contact_angle_screw_rad: f64,
    /// Mechanical efficiency, fraction.
    pub efficiency: f64,
    /// Ball-nut jam severity: 0 free, 1 stuck (friction at its breakaway value).
    pub jam_nut: f64,
    /// Ball-screw jam severity: 0 free, 1 stuck (friction at its breakaway value).
    pub jam_screw: f64,
    /// Load factor on the whole reflected load, dimensionless.
    pub load_factor: f64,
    /// External axial force on the nut, N (positive opposes positive motor speed).
    pub external_force_n: f64,
    /// Multiplier on both contacts' Stribeck fall Fs, dimensionless.
    pub stribeck_factor: f64,
    /// Multiplier on both contacts' Coulomb coefficient Fc (friction at zero speed),
    /// dimensionless.
    pub coulomb_factor: f64,
    /// Seizure: 0 free, 1 locked (a friction of [`SEIZED_TORQUE_NM`] at the motor).
    pub seized: f64,
}

/// A locked screw as the motor sees it, N m: a friction torque 43 times the paper motor's
/// 46 N m at its 28.7 A limit, and over what the largest load the scenarios allow back-drives
/// at the motor (1 MN through L / 2 pi at full efficiency: 796 N m). Friction and not a stiff
/// damper, so that the rotor stops over milliseconds (3000 rpm in 2.2 ms at the paper's
/// inertia: 22 control periods) and every column accounts for the kinetic energy it takes:
/// a damper stopped it within one step, at an instantaneous torque of mega-newton-metres no
/// sampled column can integrate. Taken with the friction's direction factor, which makes it
/// a steep damper within the regularisation band (the drive's 46 N m turns it at about
/// 1 mrad/s on the smooth law; the stick model holds it still).
pub const SEIZED_TORQUE_NM: f64 = 2000.0;

impl Condition {
    /// The condition the parameters describe, with no fault applied.
    pub fn from_params(p: &BallscrewParams) -> Self {
        Self {
            contact_angle_nut_rad: p.contact_angle_nut_rad,
            contact_angle_screw_rad: p.contact_angle_screw_rad,
            efficiency: p.efficiency,
            jam_nut: 0.0,
            jam_screw: 0.0,
            load_factor: p.load_factor,
            external_force_n: p.external_force_n,
            stribeck_factor: 1.0,
            coulomb_factor: 1.0,
            seized: 0.0,
        }
    }

    /// Keeps every field physical after faults were summed onto it.
    pub fn clamped(mut self) -> Self {
        self.efficiency = self.efficiency.clamp(0.01, 1.0);
        self.jam_nut = self.jam_nut.clamp(0.0, 1.0);
        self.jam_screw = self.jam_screw.clamp(0.0, 1.0);
        self.load_factor = self.load_factor.max(0.0);
        self.stribeck_factor = self.stribeck_factor.max(0.0);
        self.coulomb_factor = self.coulomb_factor.max(0.0);
        self.seized = self.seized.clamp(0.0, 1.0);
        let lim = 89f64.to_radians();
        self.contact_angle_nut_rad = self.contact_angle_nut_rad.clamp(1f64.to_radians(), lim);
        self.contact_angle_screw_rad = self.contact_angle_screw_rad.clamp(1f64.to_radians(), lim);
        self
    }
}

/// Ball angular velocity per unit screw speed, omega_b / omega_m (equations 21 and 23, with
/// the ball-centre diameter d_s taken as the screw diameter D_s).
pub fn ball_speed_ratio(p: &BallscrewParams, contact_angle_rad: f64) -> f64 {
    let ds = p.screw_diameter_m;
    (ds - p.ball_diameter_m * contact_angle_rad.sin()) * p.lead_angle_rad.cos() / ds
}

/// Relative angular velocities (omega_BN, omega_BS) in rad/s at screw speed `omega_m`:
/// equation (25) with the nut angle and (24) with the screw angle.
pub fn relative_angular_velocities(p: &BallscrewParams, c: &Condition, omega_m: f64) -> (f64, f64) {
    let an = c.contact_angle_nut_rad;
    let as_ = c.contact_angle_screw_rad;
    let w_bn = -ball_speed_ratio(p, an) * omega_m * an.cos();
    let w_bs = (omega_m - ball_speed_ratio(p, as_) * omega_m) * as_.cos();
    (w_bn, w_bs)
}

/// Wei and Lin's ratio omega_BS / omega_BN (equation 19); documented, not used by the model.
pub fn wei_lin_ratio(p: &BallscrewParams, c: &Condition) -> f64 {
    let (an, as_) = (c.contact_angle_nut_rad, c.contact_angle_screw_rad);
    let delta = p.ball_diameter_m / p.screw_diameter_m;
    let tb = p.lead_angle_rad.tan();
    (1.0 + delta * an.cos()) * (as_.cos() + tb * as_.sin())
        / ((1.0 - delta * as_.cos()) * (an.cos() + tb * an.sin()))
}

/// Sliding speeds per unit motor speed (m/s per rad/s) at the nut and the screw contacts:
/// equations (18) and (17) solved for the linear speeds, with the nut contact on the diameter
/// d_n = D_s + D and the screw contact on D_s - D.
pub fn sliding_speed_per_motor_speed(p: &BallscrewParams, c: &Condition) -> (f64, f64) {
    let (w_bn, w_bs) = relative_angular_velocities(p, c, 1.0);
    let r_nut = 0.5 * (p.screw_diameter_m + p.ball_diameter_m);
    let r_screw = 0.5 * (p.screw_diameter_m - p.ball_diameter_m);
    (w_bn.abs() * r_nut, w_bs.abs() * r_screw)
}

/// Friction multiplier of a contact running at `angle_rad`: 1 + kappa |alpha - alpha_design|.
pub fn conformity_factor(f: &ContactFriction, angle_rad: f64) -> f64 {
    1.0 + f.conformity_per_rad * (angle_rad - f.design_angle_rad).abs()
}

/// One contact, reduced to what the step loop needs.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ContactLoad {
    law: Stribeck,
    /// Sliding speed per unit motor speed, m/s per rad/s.
    speed_per_omega: f64,
    /// Conformity factor, dimensionless.
    gain: f64,
    /// Jam severity, 0-1.
    jam: f64,
}

impl ContactLoad {
    /// Force magnitude (N) and its slope in motor speed (N s/rad). A jam drives the contact's
    /// relative velocity towards zero, where the Stribeck law gives its breakaway value: the
    /// force moves from its sliding value F towards Fc, F + s (Fc - F), and never below F.
    #[inline(always)]
    fn force_and_slope(&self, omega_abs: f64) -> (f64, f64) {
        let (f, s) = self.law.force_and_slope(self.speed_per_omega * omega_abs);
        let lift = self.law.breakaway_n() - f;
        // A free contact (nearly every run) lifts by nothing: skipped.
        let (f, s) =
            if self.jam != 0.0 && lift > 0.0 { (f + self.jam * lift, (1.0 - self.jam) * s) } else { (f, s) };
        (self.gain * f, self.gain * s * self.speed_per_omega)
    }
}

/// Friction at the motor shaft as a function of motor speed (see [`Ballscrew::motor_friction_law`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorFrictionLaw {
    /// Coulomb level, N m.
    pub coulomb_nm: f64,
    /// Viscous coefficient, N m s/rad.
    pub viscous_nm_s_per_rad: f64,
    /// Stribeck excess at standstill, N m.
    pub stribeck_nm: f64,
    /// Stribeck speed, rad/s.
    pub stribeck_speed_rad_s: f64,
}

/// Torques the ballscrew loads the motor with, N m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoadTorque {
    /// Friction (contacts and pre-load) reflected to the motor, N m; same sign as the speed.
    pub friction_nm: f64,
    /// External axial force reflected to the motor, N m.
    pub external_nm: f64,
    /// d(friction + external)/d omega, N m s/rad, for the linearly implicit step: the external
    /// force's share is its blend from 1/eta to eta through standstill, steep at low efficiency.
    pub slope_nm_s_per_rad: f64,
}

/// The ballscrew as the motor sees it under one operating condition; rebuilt when a fault
/// changes the condition, so the step loop only evaluates two Stribeck laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ballscrew {
    nut: ContactLoad,
    screw: ContactLoad,
    /// Pre-load drag mu F_pf, N.
    preload_drag_n: f64,
    /// Lead over 2 pi, m/rad.
    lead_per_rad: f64,
    efficiency: f64,
    load_factor: f64,
    external_force_n: f64,
    /// Contact forces to motor torque, load factor x lead / eta, m/rad.
    reflect_m_per_rad: f64,
    /// The external force's torque at the motor blended through standstill, T_mean + T_span x
    /// dir, N m: T (1/eta + eta) / 2 and |T| (1/eta - eta) / 2 for the torque T = load factor
    /// x F x lead without the screw's efficiency.
    external_mean_nm: f64,
    external_span_nm: f64,
    regularisation_rad_s: f64,
    /// The direction factor saturates at the regularisation speed (the stick model) instead of
    /// approaching 1 smoothly.
    saturating: bool,
    /// A seizure's friction at the motor, N m.
    lock_nm: f64,
    /// Nut position at zero screw angle, m.
    initial_position_m: f64,
    /// The stroke's ends when end stops are fitted, m.
    stops_m: Option<(f64, f64)>,
}

/// End-stop stiffness, N/m: a steel stop that the paper motor's largest thrust (about 46 kN at
/// 28.7 A) compresses by about 46 um.
pub const END_STOP_STIFFNESS_N_PER_M: f64 = 1e9;
/// End-stop damping once the nut is [`END_STOP_DAMPING_DEPTH_M`] into a stop, N s/m: critical
/// there for the paper's motor inertia seen at the nut (J / (L / 2 pi)^2 = 21.8 t), so a hit
/// does not bounce.
pub const END_STOP_DAMPING_N_S_PER_M: f64 = 9.3e6;
/// Depth at which the stop's damping reaches [`END_STOP_DAMPING_N_S_PER_M`], m: the paper
/// motor's largest thrust on the stop's stiffness. The damping grows in proportion to the
/// depth (Hunt and Crossley's contact), so the force starts from zero at contact: a damping
/// of fixed size would put C v (1.2 MN at 1500 rpm) on the nut the instant it touched, a step
/// no sampled column can integrate, and would pull the nut back as it left the stop.
pub const END_STOP_DAMPING_DEPTH_M: f64 = 46e-6;

/// What the end stops do to the motor at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EndStopLoad {
    /// How far the nut is pressed into a stop, m (positive past the far end, negative past the
    /// near end, 0 off the stops).
    pub penetration_m: f64,
    /// Stiffness the stop puts on the motor angle, N m/rad (0 off the stops).
    pub stiffness_nm_per_rad: f64,
    /// Damping the stop puts on the motor speed, N m s/rad (0 off the stops, growing with the
    /// depth).
    pub damping_nm_s_per_rad: f64,
}

impl EndStopLoad {
    /// Force the stop puts on the nut at speed `omega_m` (rad/s) on a screw of `lead_per_rad`
    /// (m/rad), N (positive opposes positive speed).
    #[inline]
    pub fn force_n(&self, omega_m: f64, lead_per_rad: f64) -> f64 {
        self.torque_nm(omega_m, lead_per_rad) / lead_per_rad
    }

    /// Torque the stop puts on the motor at speed `omega_m` (rad/s) on a screw of `lead_per_rad`
    /// (m/rad), N m: K x + C v at the nut, reflected (positive opposes positive speed).
    #[inline]
    pub fn torque_nm(&self, omega_m: f64, lead_per_rad: f64) -> f64 {
        self.stiffness_nm_per_rad * self.penetration_m / lead_per_rad + self.damping_nm_s_per_rad * omega_m
    }
}

impl Ballscrew {
    /// The screw described by `p` and `f` in condition `c`.
    pub fn new(p: &BallscrewParams, f: &FrictionParams, c: &Condition) -> Self {
        let (k_nut, k_screw) = sliding_speed_per_motor_speed(p, c);
        let lead_per_rad = p.lead_m / (2.0 * PI);
        let external_nm = c.load_factor * c.external_force_n * lead_per_rad;
        Self {
            nut: ContactLoad {
                law: Stribeck::new(&f.nut, c.stribeck_factor, c.coulomb_factor),
                speed_per_omega: k_nut,
                gain: conformity_factor(&f.nut, c.contact_angle_nut_rad),
                jam: c.jam_nut,
            },
            screw: ContactLoad {
                law: Stribeck::new(&f.screw, c.stribeck_factor, c.coulomb_factor),
                speed_per_omega: k_screw,
                gain: conformity_factor(&f.screw, c.contact_angle_screw_rad),
                jam: c.jam_screw,
            },
            preload_drag_n: p.preload_friction_coefficient * p.preload_n,
            lead_per_rad,
            efficiency: c.efficiency,
            load_factor: c.load_factor,
            external_force_n: c.external_force_n,
            reflect_m_per_rad: c.load_factor * lead_per_rad / c.efficiency,
            external_mean_nm: external_nm * 0.5 * (1.0 / c.efficiency + c.efficiency),
            external_span_nm: external_nm.abs() * 0.5 * (1.0 / c.efficiency - c.efficiency),
            regularisation_rad_s: f.regularisation_speed_rad_s,
            saturating: f.standstill == Standstill::Stick,
            lock_nm: c.seized * SEIZED_TORQUE_NM,
            initial_position_m: p.initial_position_m,
            stops_m: p.end_stops.then_some((0.0, p.length_m)),
        }
    }

    /// Speed under which the friction direction is blended, rad/s: under the stick model, the
    /// band in which a screw below breakaway is held.
    pub fn regularisation_rad_s(&self) -> f64 {
        self.regularisation_rad_s
    }

    /// Lead over 2 pi: nut travel per motor radian, m/rad.
    pub fn lead_per_rad(&self) -> f64 {
        self.lead_per_rad
    }

    /// The end stops' hold on the nut at screw angle `theta_m_rad` (rad); None without stops
    /// or off them. The stop force is K x + C v on the nut, L / 2 pi times that at the motor (a
    /// stop carries the nut directly, with no screw efficiency in between).
    #[inline]
    pub fn end_stop(&self, theta_m_rad: f64) -> Option<EndStopLoad> {
        let (lo, hi) = self.stops_m?;
        let x = self.position_m(theta_m_rad);
        let penetration_m = if x > hi {
            x - hi
        } else if x < lo {
            x - lo
        } else {
            return None;
        };
        let l2 = self.lead_per_rad * self.lead_per_rad;
        let depth = penetration_m.abs() / END_STOP_DAMPING_DEPTH_M;
        Some(EndStopLoad {
            penetration_m,
            stiffness_nm_per_rad: END_STOP_STIFFNESS_N_PER_M * l2,
            damping_nm_s_per_rad: END_STOP_DAMPING_N_S_PER_M * l2 * depth,
        })
    }

    /// The torque it takes to start the screw from rest, N m at the motor: the friction's
    /// limit at zero speed (every contact at its breakaway force, and a seizure's lock).
    pub fn breakaway_nm(&self) -> f64 {
        self.reflect_m_per_rad * self.end_friction_n(0.0) + self.lock_nm
    }

    /// Nut position after a screw rotation of `theta_m_rad` from the start, m.
    pub fn position_m(&self, theta_m_rad: f64) -> f64 {
        self.initial_position_m + self.lead_per_rad * theta_m_rad
    }

    /// Friction force magnitude summed over the contacts and pre-load at motor speed
    /// `omega_m` (rad/s), N, before the load factor and reflection.
    pub fn end_friction_n(&self, omega_m: f64) -> f64 {
        let w = omega_m.abs();
        self.preload_drag_n + self.nut.force_and_slope(w).0 + self.screw.force_and_slope(w).0
    }

    /// The friction this screw puts on the motor shaft written as one law in motor speed,
    /// T(w) = coulomb + viscous w + stribeck exp(-w / w_s) (N m, N m s/rad, N m, rad/s), for
    /// free contacts; w_s is the contacts' mean Stribeck speed (the calibrated ones are equal).
    /// This is what friction identification from motor current estimates.
    pub fn motor_friction_law(&self) -> MotorFrictionLaw {
        let reflect = self.reflect_m_per_rad;
        let c = |x: &ContactLoad| x.gain * (x.law.breakaway_n() - x.law.stribeck_n());
        let v = |x: &ContactLoad| x.gain * x.law.viscous_n_s_per_m() * x.speed_per_omega;
        let s = |x: &ContactLoad| x.gain * x.law.stribeck_n();
        let ws = |x: &ContactLoad| x.law.stribeck_velocity_m_s() / x.speed_per_omega;
        MotorFrictionLaw {
            coulomb_nm: reflect * (self.preload_drag_n + c(&self.nut) + c(&self.screw)),
            viscous_nm_s_per_rad: reflect * (v(&self.nut) + v(&self.screw)),
            stribeck_nm: reflect * (s(&self.nut) + s(&self.screw)),
            stribeck_speed_rad_s: 0.5 * (ws(&self.nut) + ws(&self.screw)),
        }
    }

    /// The external force's torque at the motor counted against a screw at rest that the drive
    /// pushes with `drive_nm` (N m): anywhere between its reflection were the screw moving
    /// backwards (through eta when the force back-drives it, 1/eta when driven against) and
    /// forwards, so the value nearest the drive's torque. What is left of the drive's torque is
    /// what friction must hold: the screw holds while that is within its breakaway torque.
    pub fn external_at_rest_nm(&self, drive_nm: f64) -> f64 {
        let t = self.load_factor * self.external_force_n * self.lead_per_rad;
        let (against, aided) = (t / self.efficiency, t * self.efficiency);
        // Resisting forward motion is always the larger, signed: (t/eta, t eta) for t >= 0.
        let (forward, backward) = if t >= 0.0 { (against, aided) } else { (aided, against) };
        drive_nm.clamp(backward, forward)
    }

    /// Load torques at motor speed `omega_m`, rad/s.
    #[inline(always)]
    pub fn torque(&self, omega_m: f64) -> LoadTorque {
        let w = omega_m.abs();
        let (f_nut, s_nut) = self.nut.force_and_slope(w);
        let (f_screw, s_screw) = self.screw.force_and_slope(w);
        let reflect = self.reflect_m_per_rad;
        let (dir, ddir) = if self.saturating {
            saturating_sign(omega_m, self.regularisation_rad_s)
        } else {
            smooth_sign(omega_m, self.regularisation_rad_s)
        };
        let magnitude = reflect * (self.preload_drag_n + f_nut + f_screw) + self.lock_nm;
        let friction_nm = dir * magnitude;
        // d/dw (dir * m(|w|)) = ddir * m + |dir| * m'(|w|); the Stribeck fall makes m' negative.
        let slope = ddir * magnitude + dir.abs() * reflect * (s_nut + s_screw);
        // An external force is reflected through 1/eta when the motor drives against it and
        // through eta when it back-drives the motor; blended smoothly through standstill with
        // the friction's direction factor.
        LoadTorque {
            friction_nm,
            external_nm: self.external_mean_nm + self.external_span_nm * dir,
            slope_nm_s_per_rad: slope + self.external_span_nm * ddir,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    fn setup() -> (Params, Condition) {
        let p = Params::default();
        let c = Condition::from_params(&p.ballscrew);
        (p, c)
    }

    #[test]
    fn kinematics_by_hand_at_40_degrees() {
        let (p, c) = setup();
        // omega_b/omega_m = (16 - 3.15 sin 40) cos 7 / 16 = 0.86687
        let r = ball_speed_ratio(&p.ballscrew, c.contact_angle_nut_rad);
        let hand = (16.0 - 3.15 * 40f64.to_radians().sin()) * 7f64.to_radians().cos() / 16.0;
        assert!((r - hand).abs() < 1e-12 && (r - 0.86687).abs() < 1e-4);
        let (bn, bs) = relative_angular_velocities(&p.ballscrew, &c, 100.0);
        assert!((bn + 100.0 * hand * 40f64.to_radians().cos()).abs() < 1e-9);
        assert!((bs - 100.0 * (1.0 - hand) * 40f64.to_radians().cos()).abs() < 1e-9);
        // The nut contact slides much faster than the screw contact.
        let (kn, ks) = sliding_speed_per_motor_speed(&p.ballscrew, &c);
        assert!(kn > 5.0 * ks && ks > 0.0);
        // Equation 19 disagrees with (24)/(25): it is not used (docs/model.md).
        assert!((wei_lin_ratio(&p.ballscrew, &c) - (bs / bn).abs()).abs() > 0.5);
    }

    #[test]
    fn friction_opposes_motion_and_vanishes_at_standstill() {
        let (p, c) = setup();
        let b = Ballscrew::new(&p.ballscrew, &p.friction, &c);
        let zero = b.torque(0.0);
        assert_eq!(zero.friction_nm, 0.0);
        assert!(zero.slope_nm_s_per_rad.is_finite() && zero.slope_nm_s_per_rad > 0.0);
        for k in 1..2000 {
            let w = f64::from(k) * 0.2;
            let pos = b.torque(w).friction_nm;
            let neg = b.torque(-w).friction_nm;
            assert!(pos > 0.0 && pos.is_finite(), "w={w}");
            assert!((pos + neg).abs() < 1e-9 * pos, "odd in speed at w={w}");
        }
    }

    #[test]
    fn the_slope_is_the_derivative_of_friction_and_external_torque() {
        // With a 20 kN force on the nut at 20 % efficiency, through the blend around standstill
        // (where the force's reflection swings from 1/eta to eta) and beyond it, by central
        // differences.
        let (p, mut c) = setup();
        c.external_force_n = -2e4;
        c.efficiency = 0.2;
        let b = Ballscrew::new(&p.ballscrew, &p.friction, &c);
        let total = |w: f64| {
            let t = b.torque(w);
            t.friction_nm + t.external_nm
        };
        for w in [-3.0, -0.04, -0.01, 0.0, 0.003, 0.02, 0.05, 0.5, 40.0] {
            let d = 1e-6;
            let numeric = (total(w + d) - total(w - d)) / (2.0 * d);
            let slope = b.torque(w).slope_nm_s_per_rad;
            assert!(
                (slope - numeric).abs() < 1e-4 * numeric.abs().max(1.0),
                "w={w}: {slope} against {numeric}"
            );
        }
    }

    #[test]
    fn breakaway_spike_then_viscous_rise() {
        let (p, c) = setup();
        let b = Ballscrew::new(&p.ballscrew, &p.friction, &c);
        // Just above the regularisation band friction is near breakaway, far above the level at
        // 30 rad/s where the Stribeck fall is complete, and it then rises with speed.
        let low = b.torque(0.5).friction_nm;
        let mid = b.torque(30.0).friction_nm;
        let high = b.torque(300.0).friction_nm;
        assert!(low > 3.0 * mid, "{low} {mid}");
        assert!(high > 5.0 * mid);
        let raised = Ballscrew::new(&p.ballscrew, &p.friction, &Condition { stribeck_factor: 2.0, ..c });
        assert!(raised.torque(0.5).friction_nm > 1.5 * low);
        assert!((raised.torque(300.0).friction_nm - high).abs() < 1e-6 * high);
    }

    #[test]
    fn efficiency_and_load_factor_scale_the_reflected_torque() {
        let (p, c) = setup();
        let t80 = Ballscrew::new(&p.ballscrew, &p.friction, &c).torque(100.0).friction_nm;
        let t40 = Ballscrew::new(&p.ballscrew, &p.friction, &Condition { efficiency: 0.4, ..c });
        assert!((t40.torque(100.0).friction_nm / t80 - 2.0).abs() < 1e-12);
        let g = Ballscrew::new(&p.ballscrew, &p.friction, &Condition { load_factor: 1.2, ..c });
        assert!((g.torque(100.0).friction_nm / t80 - 1.2).abs() < 1e-12);
    }

    #[test]
    fn external_force_through_efficiency_both_ways() {
        let (p, c) = setup();
        let b = Ballscrew::new(&p.ballscrew, &p.friction, &Condition { external_force_n: 1000.0, ..c });
        let lead = 5e-3 / (2.0 * PI);
        assert!((b.torque(50.0).external_nm - 1000.0 * lead / 0.8).abs() < 1e-5);
        assert!((b.torque(-50.0).external_nm - 1000.0 * lead * 0.8).abs() < 1e-5);
    }

    #[test]
    fn jam_raises_friction_monotonically_with_severity() {
        let (p, c) = setup();
        for w in [5.0, 50.0, 314.0] {
            let mut last = 0.0;
            for k in 0..=10 {
                let s = f64::from(k) / 10.0;
                let b =
                    Ballscrew::new(&p.ballscrew, &p.friction, &Condition { jam_nut: s, jam_screw: s, ..c });
                let t = b.torque(w).friction_nm;
                assert!(t >= last, "severity {s} at {w} rad/s: {t} < {last}");
                last = t;
            }
        }
    }

    #[test]
    fn full_jam_holds_the_contact_at_breakaway() {
        let (p, c) = setup();
        let j = Ballscrew::new(&p.ballscrew, &p.friction, &Condition { jam_screw: 1.0, ..c });
        let g = conformity_factor(&p.friction.screw, c.contact_angle_screw_rad);
        let free = Ballscrew::new(&p.ballscrew, &p.friction, &c);
        // At 300 rad/s the jammed screw contact contributes its breakaway force times g.
        let (_, ks) = sliding_speed_per_motor_speed(&p.ballscrew, &c);
        let screw_free = g * Stribeck::new(&p.friction.screw, 1.0, 1.0).force_and_slope(ks * 300.0).0;
        let diff = j.end_friction_n(300.0) - free.end_friction_n(300.0);
        assert!((diff - (g * p.friction.screw.breakaway_n - screw_free)).abs() < 1e-6);
    }

    #[test]
    fn motor_friction_law_matches_the_torque_away_from_standstill() {
        let (p, c) = setup();
        let b = Ballscrew::new(&p.ballscrew, &p.friction, &c);
        let law = b.motor_friction_law();
        for w in [2.0, 10.0, 100.0, 300.0] {
            let t = law.coulomb_nm
                + law.viscous_nm_s_per_rad * w
                + law.stribeck_nm * (-w / law.stribeck_speed_rad_s).exp();
            let exact = b.torque(w).friction_nm;
            // The two contacts' Stribeck speeds differ by under 2 %, so the single-exponential law is close.
            assert!((t - exact).abs() < 0.01 * exact, "w={w}: {t} vs {exact}");
        }
    }
}
