//! ema-twin: a digital twin of an aircraft electromechanical actuator (PMSM under field-oriented
//! control driving a ballscrew with Stribeck friction), after Hussain et al., IJPHM 9 (2018).
//!
//! Layers, inside out: [`model`] (physics) -> [`twin`] (composition, faults, sensors) ->
//! [`analysis`] (run summaries, alarms, expectations, paper reproduction) and [`health`]
//! (features, identification, dataset, classifiers) -> [`scenario`], [`cli`], [`dashboard`]
//! and [`recording`] (front ends). The dashboard and Rerun recording are cargo features
//! (`dashboard`, `recording`), on by default; without them the library and the headless
//! commands build alone.

pub mod analysis;
pub mod cli;
#[cfg(feature = "dashboard")]
pub mod dashboard;
pub mod health;
pub mod model;
pub mod recording;
pub mod scenario;
pub mod twin;
