//! What one run's measurements give: the paper's health classes, the peak features and the
//! friction law identified from measured Iq and speed.

pub mod class;
pub mod extractor;
pub mod identify;
