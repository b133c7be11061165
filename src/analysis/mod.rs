//! Run analysis: what a run amounts to (its summary and the paper's peak features), and the
//! reproduction of the paper's Tables 4-10 and figures.

pub mod figures;
pub mod peak;
pub mod reproduce;
pub mod summary;
