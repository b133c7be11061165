//! ema-twin: a digital twin of an aircraft electromechanical actuator (PMSM under field-oriented
//! control driving a ballscrew with Stribeck friction), after Hussain et al., IJPHM 9 (2018).
//!
//! Layers, inside out; each imports only the ones before it:
//! [`units`] -> [`model`] (the plant) -> [`control`] (the drive's loops) -> [`twin`]
//! (composition, faults, sensors, signals, alarms and the run loop) -> [`analysis`] (run
//! summaries, the paper's tables and figures) -> [`health`] (features, identification, dataset,
//! classifiers, the monitor) -> [`session`] (the run loop with the health pipeline and its
//! outputs) -> [`scenario`] (files and expectations) -> [`recording`], [`dashboard`] and
//! [`cli`] (front ends). The dashboard and Rerun recording are cargo features (`dashboard`,
//! `recording`), on by default; without them the library and the headless commands build alone.

pub mod analysis;
pub mod atomic;
pub mod cli;
pub mod control;
#[cfg(feature = "dashboard")]
pub mod dashboard;
pub mod health;
pub mod model;
pub mod recording;
pub mod scenario;
pub mod session;
pub mod twin;
pub mod units;
