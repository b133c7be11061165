//! Features of runs and the reproduction of the paper's tables.

pub mod reproduce;
pub mod summary;
