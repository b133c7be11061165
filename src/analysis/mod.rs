//! Features of runs and the reproduction of the paper's tables.

pub mod alarms;
pub mod crossval;
pub mod dataset;
pub mod expect;
pub mod figures;
pub mod health;
pub mod identify;
pub mod knn;
pub mod protocol;
pub mod queries;
pub mod reproduce;
pub mod stream;
pub mod summary;
