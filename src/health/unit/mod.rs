//! A real unit judged against itself: its nominal model fitted to its healthy runs, that
//! model's monitor, and the Cranfield linear-actuator rig's reader and benchmark.

pub mod cranfield;
pub mod fit;
pub mod model;
pub mod monitor;
pub mod rig_benchmark;
