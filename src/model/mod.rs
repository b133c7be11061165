//! The pure physical model: no I/O, no terminal, no global state.

pub mod ballscrew;
pub mod controller;
pub mod friction;
pub mod mechanics;
pub mod params;
pub mod park;
pub mod pmsm;
pub mod position;
pub mod profile;
