//! The operator's fault keys as actions: how big one press of each is.

use crate::twin::actions::Action;
use crate::twin::faults::{Contact, FaultKind};

/// Contact-angle step, deg.
pub const ANGLE_STEP_DEG: f64 = 1.0;
/// Efficiency step, percentage points.
pub const EFFICIENCY_STEP_PCT: f64 = 5.0;
/// Jam severity step: the first press is already a Faulty onset (0.3 or more), the third a
/// full jam, the fourth a seizure.
pub const JAM_STEP: f64 = 1.0 / 3.0;
/// The paper's gust load factor.
pub const GUST_FACTOR: f64 = 1.2;
/// Axial-force gust: force (N), ramp (s), length (s).
pub const AXIAL_GUST: (f64, f64, f64) = (3000.0, 0.2, 2.0);
/// Raised Stribeck friction factor.
pub const STRIBECK_FACTOR: f64 = 1.5;
/// Raised Coulomb friction factor.
pub const COULOMB_FACTOR: f64 = 1.5;

/// Contact-angle shift of `sign` x one step at `contact`.
pub fn angle(contact: Contact, sign: f64) -> Action {
    Action::step(FaultKind::ContactAngle { contact, shift_rad: (sign * ANGLE_STEP_DEG).to_radians() })
}
/// One efficiency step down.
pub fn efficiency() -> Action {
    Action::step(FaultKind::EfficiencyDrop { drop: EFFICIENCY_STEP_PCT / 100.0 })
}
/// One jam-severity step at `contact`.
pub fn jam(contact: Contact) -> Action {
    Action::step(FaultKind::Jam { contact, severity: JAM_STEP })
}
/// The paper's x1.2 gust.
pub fn gust() -> Action {
    Action::step(FaultKind::LoadFactor { factor: GUST_FACTOR })
}
/// A physical gust: axial force ramped in and out.
pub fn axial_gust() -> Action {
    let (force_n, ramp_s, d) = AXIAL_GUST;
    Action::Inject { kind: FaultKind::AxialForce { force_n }, ramp_s, duration_s: Some(d) }
}
/// Raised Stribeck friction.
pub fn stribeck() -> Action {
    Action::step(FaultKind::Stribeck { factor: STRIBECK_FACTOR })
}
/// Raised Coulomb friction (equation 1's Fc, at every speed).
pub fn coulomb() -> Action {
    Action::step(FaultKind::Coulomb { factor: COULOMB_FACTOR })
}
