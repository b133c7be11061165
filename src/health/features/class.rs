//! The three health states of the paper's Table 3.

use serde::{Deserialize, Serialize};
use std::fmt;

/// Health state of an actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum HealthClass {
    /// Contact angles 38-40 deg, efficiency 70-80 %.
    Healthy,
    /// Contact angles 35-43 deg at 70-80 %, or efficiency 35-65 %.
    Degrading,
    /// Efficiency 15-35 % with the contact sliding speeds driven towards zero (jam onset).
    Faulty,
}

impl HealthClass {
    /// All classes, in the order of confusion-matrix rows.
    pub const ALL: [HealthClass; 3] = [HealthClass::Healthy, HealthClass::Degrading, HealthClass::Faulty];

    /// Row index in [`ALL`](Self::ALL).
    pub fn index(self) -> usize {
        self as usize
    }

    /// One-letter code (H, D, F) as in the paper's query tables.
    pub fn letter(self) -> char {
        match self {
            HealthClass::Healthy => 'H',
            HealthClass::Degrading => 'D',
            HealthClass::Faulty => 'F',
        }
    }

    /// The class for a one-letter code.
    pub fn from_letter(c: char) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.letter() == c)
    }
}

impl fmt::Display for HealthClass {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            HealthClass::Healthy => "Healthy",
            HealthClass::Degrading => "Degrading",
            HealthClass::Faulty => "Faulty",
        })
    }
}
