//! The model-based monitor: the nominal model's reference current, the fit of an excess load as
//! an efficiency loss or a jam, the detectors, the verdict fused with the k-NN, the pipeline
//! that runs both on every sample, the report of a run, and the trials over a grid of faults.

pub mod detectors;
mod fault_fit;
pub mod pipeline;
pub mod reference;
pub mod report;
pub mod trials;
pub mod verdict;
