//! Classifying health states from features: the Table 3 dataset, k-NN with its
//! cross-validation, a random forest and a discriminant score beside it, the paper's protocol
//! and an improved one, the paper's Table 11 queries, the ceiling any classifier of motor
//! current meets, and the live classifier that streams samples.

pub mod ceiling;
pub mod crossval;
pub mod dataset;
pub mod discriminant;
pub mod forest;
pub mod knn;
pub mod protocol;
pub mod queries;
pub mod stream;
