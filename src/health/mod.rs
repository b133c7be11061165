//! Health: the paper's three states, features and friction identified from what the drive
//! measures, the Table 3 dataset, k-NN and cross-validation, the paper's queries and the live
//! classifier. Builds on the twin and on the run summaries of [`crate::analysis`].

pub mod ceiling;
pub mod class;
pub mod crossval;
pub mod dataset;
pub mod features;
pub mod forest;
pub mod identify;
pub mod knn;
pub mod monitor;
pub mod pipeline;
pub mod protocol;
pub mod queries;
pub mod reference;
pub mod stream;
pub mod trace;
pub mod trials;
