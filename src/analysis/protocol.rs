//! The two classification protocols compared on the same dataset and folds: the paper's
//! (features [demand rpm, peak steady Iq], raw Euclidean) and the improved one (standardised
//! current and identified-friction features).

use super::crossval::{Evaluation, cross_validate};
use super::dataset::Row;
use super::health::HealthClass;
use super::knn::{Knn, TieRule};
use serde::{Deserialize, Serialize};

/// A feature set with its scaling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// [demand rpm, peak steady Iq A], raw Euclidean distance (the paper's equation 2).
    Paper,
    /// Standardised [demand rpm, peak steady Iq, identified friction signature (Stribeck excess
    /// over viscous coefficient), identified Coulomb friction].
    Improved,
}

impl Protocol {
    /// Names of the features, in order.
    pub fn feature_names(self) -> &'static [&'static str] {
        match self {
            Protocol::Paper => &["rpm", "peak_iq_steady_a"],
            Protocol::Improved => &["rpm", "peak_iq_steady_a", "signature_rad_s", "coulomb_nm"],
        }
    }

    /// The feature vector of a row.
    pub fn features(self, r: &Row) -> Vec<f64> {
        match self {
            Protocol::Paper => vec![r.rpm, r.peak_iq_steady_a],
            Protocol::Improved => vec![r.rpm, r.peak_iq_steady_a, r.signature_rad_s, r.coulomb_nm],
        }
    }

    fn standardise(self) -> bool {
        self == Protocol::Improved
    }

    /// Trains a model on all `rows`.
    pub fn fit(self, rows: &[Row], k: usize, tie: TieRule) -> Knn {
        let (x, y) = self.matrix(rows);
        Knn::fit(&x, &y, k, tie, self.standardise())
    }

    /// Cross-validates on `rows`.
    pub fn evaluate(self, rows: &[Row], k: usize, tie: TieRule, folds: usize, seed: u64) -> Evaluation {
        let (x, y) = self.matrix(rows);
        cross_validate(&x, &y, k, tie, self.standardise(), folds, seed)
    }

    fn matrix(self, rows: &[Row]) -> (Vec<Vec<f64>>, Vec<HealthClass>) {
        rows.iter().map(|r| (self.features(r), r.class)).unzip()
    }
}
