//! The plant: motor, transforms, ballscrew, friction, inertia, parameters and the demand
//! profiles it is driven through. Pure: no I/O, no terminal, no global state. The drive's
//! control is [`crate::control`].

pub mod ballscrew;
pub mod elementary;
pub mod friction;
pub mod mechanics;
pub mod params;
pub mod park;
pub mod plant;
pub mod pmsm;
pub mod profile;
