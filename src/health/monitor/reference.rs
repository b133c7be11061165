//! The nominal reference: what a healthy actuator with the scenario's nominal parameters
//! needs in torque at a measured speed and acceleration, and how much each contact's full
//! jam would add to it. The monitor compares the measured Iq with it.
//!
//! It is the twin's own load model (the same [`Ballscrew`] law) inverted: the motor torque a
//! healthy screw needs is J dw/dt + B w + T_screw(w), so the reference needs no controller
//! model and follows ramps, overshoots and recoveries exactly as the actuator ran them.

use crate::model::ballscrew::{Ballscrew, Condition};
use crate::model::mechanics::total_inertia_kg_m2;
use crate::model::params::Params;

/// Torques the nominal model expects at one speed, N m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Expected {
    /// Screw load at the motor (friction and nominal external force through the efficiency),
    /// signed like the speed, N m: what an efficiency loss or a gust scales.
    pub screw_nm: f64,
    /// The motor's own viscous torque, N m.
    pub motor_nm: f64,
    /// What a full jam of the ball-nut contact would add, signed like the speed, N m.
    pub jam_nut_nm: f64,
    /// What a full jam of the ball-screw contact would add, signed like the speed, N m.
    pub jam_screw_nm: f64,
}

/// The healthy model of one actuator.
#[derive(Debug, Clone)]
pub struct Reference {
    nominal: Ballscrew,
    jam_nut: Ballscrew,
    jam_screw: Ballscrew,
    /// Torque constant, N m/A.
    pub kt_nm_per_a: f64,
    /// Total inertia at the motor, kg m^2.
    pub inertia_kg_m2: f64,
    motor_viscous: f64,
    /// Nominal efficiency, fraction.
    pub efficiency: f64,
}

impl Reference {
    /// The reference of an actuator with parameters `p`, in the condition they describe.
    pub fn new(p: &Params) -> Self {
        let c = Condition::from_params(&p.ballscrew);
        let screw = |c: &Condition| Ballscrew::new(&p.ballscrew, &p.friction, c);
        Self {
            nominal: screw(&c),
            jam_nut: screw(&Condition { jam_nut: 1.0, ..c }),
            jam_screw: screw(&Condition { jam_screw: 1.0, ..c }),
            kt_nm_per_a: p.motor.torque_constant_nm_per_a(),
            inertia_kg_m2: total_inertia_kg_m2(&p.motor, &p.ballscrew),
            motor_viscous: p.motor.viscous_nm_s_per_rad,
            efficiency: c.efficiency,
        }
    }

    /// The nominal external axial force's torque at the motor at speed `omega` (rad/s), N m:
    /// through 1 / efficiency when the motor drives against it, efficiency when it aids.
    pub fn external_nm(&self, omega: f64) -> f64 {
        self.nominal.torque(omega).external_nm
    }

    /// The torques expected at motor speed `omega` (rad/s).
    #[inline]
    pub fn at(&self, omega: f64) -> Expected {
        let n = self.nominal.torque(omega);
        let screw = n.friction_nm + n.external_nm;
        Expected {
            screw_nm: screw,
            motor_nm: self.motor_viscous * omega,
            jam_nut_nm: self.jam_nut.torque(omega).friction_nm - n.friction_nm,
            jam_screw_nm: self.jam_screw.torque(omega).friction_nm - n.friction_nm,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expected_torque_is_the_twins_steady_current() {
        // At a steady 3000 rpm the paper's healthy actuator draws 9.58 A (Table 5: 9.61 A);
        // the reference must account for it with no acceleration term.
        let r = Reference::new(&Params::default());
        let w = crate::units::rpm_to_rad_s(3000.0);
        let e = r.at(w);
        let iq = (e.screw_nm + e.motor_nm) / r.kt_nm_per_a;
        assert!((iq - 9.58).abs() < 0.02, "{iq}");
        // A jam only adds friction, at both contacts, and more at low speed relative to the
        // load, which is what tells it from an efficiency loss.
        assert!(e.jam_nut_nm > 0.0 && e.jam_screw_nm > 0.0);
        let slow = r.at(crate::units::rpm_to_rad_s(250.0));
        assert!(slow.jam_nut_nm / slow.screw_nm > 5.0 * e.jam_nut_nm / e.screw_nm);
        // Odd in speed.
        let back = r.at(-w);
        assert!((back.screw_nm + e.screw_nm).abs() < 1e-9 && (back.jam_nut_nm + e.jam_nut_nm).abs() < 1e-9);
    }
}
