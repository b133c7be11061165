//! Health: what the drive's measurements say of the actuator, in floors, each importing only
//! the ones before it (`tests/layers.rs` checks it):
//!
//! - [`features`]: the paper's three states, the features of a run and the friction identified
//!   from what the drive measures;
//! - [`classify`]: the Table 3 dataset, k-NN and cross-validation, the forest and discriminant
//!   beside it, the paper's protocol and queries, the ceiling, the live classifier;
//! - [`monitor`]: the model-based monitor (the nominal reference, its fault fit, the
//!   detectors), its verdict fused with the k-NN, the pipeline of both, their report and trials;
//! - [`traces`]: recorded or measured traces read (the stand's columns, its motions) and
//!   analysed against the paper actuator's model;
//! - [`unit`]: a real unit's model fitted to its healthy runs, its monitor, the Cranfield rig's
//!   reader and benchmark;
//! - [`reports`]: the results of `run` and `analyse` as the command line prints and serialises
//!   them.
//!
//! Builds on the twin and on the run analysis of [`crate::analysis`].

pub mod classify;
pub mod features;
pub mod monitor;
pub mod reports;
pub mod traces;
pub mod unit;
