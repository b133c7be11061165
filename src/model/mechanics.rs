//! Inertia seen by the motor (equations 13-15).

use super::params::{BallscrewParams, MotorParams};
use std::f64::consts::PI;

/// Screw inertia as a solid cylinder, pi l rho Ds^4 / 32 (equation 14), kg m^2.
pub fn screw_inertia_kg_m2(b: &BallscrewParams) -> f64 {
    PI * b.length_m * b.density_kg_m3 * b.screw_diameter_m.powi(4) / 32.0
}

/// Load mass reflected through the lead: m (L / 2 pi)^2, kg m^2. Equation (15) as printed is
/// not an inertia dimensionally; this is the kinetic-energy equivalent it stands for.
pub fn load_inertia_kg_m2(b: &BallscrewParams) -> f64 {
    b.load_mass_kg * (b.lead_m / (2.0 * PI)).powi(2)
}

/// Total inertia J = Jm + J_BS + J_l (equation 13), kg m^2.
pub fn total_inertia_kg_m2(m: &MotorParams, b: &BallscrewParams) -> f64 {
    m.inertia_kg_m2 + screw_inertia_kg_m2(b) + load_inertia_kg_m2(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;

    #[test]
    fn inertias_by_hand() {
        let p = Params::default();
        // pi x 0.3 x 7750 x 0.016^4 / 32 = 1.4963e-5 kg m^2
        assert!((screw_inertia_kg_m2(&p.ballscrew) - 1.4963e-5).abs() < 1e-8);
        let mut b = p.ballscrew.clone();
        b.load_mass_kg = 1000.0;
        assert!((load_inertia_kg_m2(&b) - 1000.0 * (0.005 / (2.0 * PI)).powi(2)).abs() < 1e-15);
        assert!((total_inertia_kg_m2(&p.motor, &p.ballscrew) - 0.0138149).abs() < 1e-6);
    }
}
