//! Health: the paper's three states, features and friction identified from what the drive
//! measures, the Table 3 dataset, k-NN and cross-validation, the paper's queries, the live
//! classifier, and the model-based monitor with its verdict. Builds on the twin and on the run
//! analysis of [`crate::analysis`].

pub mod ceiling;
pub mod class;
pub mod cranfield;
pub mod crossval;
pub mod dataset;
pub mod discriminant;
pub mod features;
mod fit;
pub mod forest;
pub mod identify;
pub mod knn;
pub mod monitor;
pub mod motion;
pub mod pipeline;
pub mod protocol;
pub mod queries;
pub mod reference;
pub mod report;
pub mod rig_benchmark;
pub mod stand;
pub mod stream;
pub mod trace;
pub mod trials;
pub mod unit_fit;
pub mod unit_model;
pub mod unit_monitor;
pub mod verdict;
