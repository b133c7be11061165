//! ema-twin: a digital twin of an aircraft electromechanical actuator (PMSM under field-oriented
//! control driving a ballscrew with Stribeck friction), after Hussain et al., IJPHM 9 (2018).
//!
//! Layers, inside out: [`model`] (physics) -> [`twin`] (composition, faults, sensors) ->
//! [`analysis`] (summaries, paper reproduction) -> [`scenario`] and [`cli`] (front ends).

pub mod analysis;
pub mod cli;
pub mod dashboard;
pub mod model;
pub mod recording;
pub mod scenario;
pub mod twin;
