//! The two classification protocols compared on the same dataset and folds: the paper's
//! (features [demand rpm, peak steady Iq], raw Euclidean) and the improved one (the steady and
//! the start-up peak, as the paper's conclusion suggests, normalised for speed and weighed into
//! one score by [`crate::health::classify::discriminant::SpeedDiscriminant`]).
//!
//! Why it helps: normalised for speed, every training row is a neighbour whatever its speed,
//! not only the third run at the query's; and the steady peak measures efficiency through the
//! viscous friction, the start-up peak through the breakaway friction, whose unit spreads are
//! independent (docs/dataset.md), so two readings of the same efficiency average part of that
//! scatter out.

use crate::health::classify::crossval::{
    Assessment, Evaluation, KnnSpec, NestedAssessment, assess, assess_nested, cross_validate,
};
use crate::health::classify::dataset::Row;
use crate::health::classify::forest::{ForestAssessment, assess_forest};
use crate::health::classify::knn::{FeatureMap, Knn, TieRule};
use crate::health::features::class::HealthClass;
use serde::{Deserialize, Serialize};

/// A feature set with its scaling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Protocol {
    /// [demand rpm, peak steady Iq A], raw Euclidean distance (the paper's equation 2).
    Paper,
    /// [demand rpm, peak steady Iq A, peak start-up Iq A] mapped to one speed-normalised
    /// discriminant score.
    Improved,
}

/// A protocol's design matrix: the rows that have every feature, and how many did not.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Features per usable row.
    pub x: Vec<Vec<f64>>,
    /// Their classes.
    pub y: Vec<HealthClass>,
    /// Rows left out because a feature was not identified (or, for the improved protocol, a current
    /// was not positive).
    pub left_out: usize,
}

/// One protocol assessed on a dataset, as `classify` reports and plots it.
#[derive(Debug, Clone)]
pub struct ProtocolReport {
    /// Which protocol.
    pub protocol: Protocol,
    /// Its assessment.
    pub assessment: Assessment,
    /// Rows without every feature, left out.
    pub left_out: usize,
    /// A random forest on the same features and folds, when asked for.
    pub forest: Option<ForestAssessment>,
}

impl Protocol {
    /// Names of the features, in order (dataset column names, with their units).
    pub fn feature_names(self) -> &'static [&'static str] {
        match self {
            Protocol::Paper => &["demand_rpm", "peak_iq_steady_a"],
            Protocol::Improved => &["demand_rpm", "peak_iq_steady_a", "peak_iq_start_a"],
        }
    }

    /// The feature vector of a row, if every feature is there.
    pub fn features(self, r: &Row) -> Option<Vec<f64>> {
        let iq = r.peak_iq_steady_a?;
        match self {
            Protocol::Paper => Some(vec![r.demand_rpm, iq]),
            Protocol::Improved => Some(vec![r.demand_rpm, iq, r.peak_iq_start_a?]),
        }
    }

    /// How the features are mapped before distances are taken.
    pub fn feature_map(self) -> FeatureMap {
        match self {
            Protocol::Paper => FeatureMap::Raw,
            Protocol::Improved => FeatureMap::SpeedDiscriminant,
        }
    }

    /// The k-NN model this protocol builds with `k` neighbours and tie rule `tie`.
    pub fn spec(self, k: usize, tie: TieRule) -> KnnSpec {
        KnnSpec { k, tie, map: self.feature_map() }
    }

    /// The design matrix of `rows`.
    pub fn design(self, rows: &[Row]) -> Design {
        let mut d =
            Design { x: Vec::with_capacity(rows.len()), y: Vec::with_capacity(rows.len()), left_out: 0 };
        for r in rows {
            match self.features(r) {
                Some(f)
                    if f.iter().all(|v| v.is_finite())
                        && (self == Protocol::Paper || f.iter().all(|v| *v > 0.0)) =>
                {
                    d.x.push(f);
                    d.y.push(r.class);
                }
                _ => d.left_out += 1,
            }
        }
        d
    }

    /// Trains a model on all usable `rows`, or `None` if there are none.
    pub fn fit(self, rows: &[Row], k: usize, tie: TieRule) -> Option<Knn> {
        let d = self.design(rows);
        (!d.x.is_empty()).then(|| Knn::fit(&d.x, &d.y, k, tie, self.feature_map()))
    }

    /// Cross-validates on `rows` with one fold seed.
    pub fn evaluate(self, rows: &[Row], k: usize, tie: TieRule, folds: usize, seed: u64) -> Evaluation {
        let d = self.design(rows);
        cross_validate(&d.x, &d.y, self.spec(k, tie), folds, seed)
    }

    /// Mean and spread over fold seeds 1..=`seeds`, and leave-one-out.
    pub fn assess(self, rows: &[Row], k: usize, tie: TieRule, folds: usize, seeds: usize) -> Assessment {
        let d = self.design(rows);
        assess(&d.x, &d.y, self.spec(k, tie), folds, seeds)
    }

    /// Mean and spread over fold seeds 1..=`seeds` with k chosen by nested cross-validation
    /// in every outer fold ([`crate::health::classify::crossval::nested_cross_validate`]).
    pub fn assess_nested(self, rows: &[Row], tie: TieRule, folds: usize, seeds: usize) -> NestedAssessment {
        let d = self.design(rows);
        assess_nested(&d.x, &d.y, self.spec(1, tie), folds, seeds)
    }

    /// The protocol assessed on `rows` with `k` neighbours and tie rule `tie` over `folds`
    /// folds and fold seeds 1..=`seeds`; with `forest`, a random forest on the same folds too.
    pub fn report(
        self,
        rows: &[Row],
        k: usize,
        tie: TieRule,
        folds: usize,
        seeds: usize,
        forest: bool,
    ) -> ProtocolReport {
        let design = self.design(rows);
        let assessment = assess(&design.x, &design.y, self.spec(k, tie), folds, seeds);
        let forest = if forest { assess_forest(&design.x, &design.y, folds, seeds) } else { None };
        ProtocolReport { protocol: self, assessment, left_out: design.left_out, forest }
    }
}
