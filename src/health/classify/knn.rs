//! k-nearest-neighbour classification as in the paper (equation 2: Euclidean distance on the
//! raw features), with standardised features for the live classifier and the speed-normalised
//! discriminant of the improved protocol.

use crate::health::classify::discriminant::SpeedDiscriminant;
use crate::health::features::class::HealthClass;
use serde::{Deserialize, Serialize};

/// How a tie in the vote is broken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TieRule {
    /// MATLAB's default ('smallest'): the tied class whose name sorts first
    /// (Degrading < Faulty < Healthy), which is what the paper's Table 13 shows for even k.
    #[default]
    Smallest,
    /// The tied class holding the nearest of the tied neighbours.
    Nearest,
}

/// Class order of the `Smallest` rule: alphabetical, as MATLAB sorts class names.
fn alphabetical_rank(c: HealthClass) -> usize {
    match c {
        HealthClass::Degrading => 0,
        HealthClass::Faulty => 1,
        HealthClass::Healthy => 2,
    }
}

/// How features are mapped before distances are taken; fitted on the training rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum FeatureMap {
    /// Raw features, as the paper's equation 2.
    #[default]
    Raw,
    /// Every feature to zero mean and unit standard deviation over the training set.
    Standardised,
    /// [rpm, currents...] to one standardised score ([`SpeedDiscriminant`]).
    SpeedDiscriminant,
}

/// Mapped features a model can hold per row.
const MAX_MAPPED: usize = 8;

/// A fitted [`FeatureMap`].
#[derive(Debug, Clone)]
enum Mapping {
    /// Per-feature (mean, scale); identity for raw features.
    Affine(Vec<(f64, f64)>),
    /// A discriminant score, then its training (mean, scale).
    Discriminant(SpeedDiscriminant, (f64, f64)),
}

impl Mapping {
    fn fit(rows: &[Vec<f64>], labels: &[HealthClass], map: FeatureMap) -> Self {
        let dim = rows[0].len();
        match map {
            FeatureMap::Raw => Mapping::Affine(vec![(0.0, 1.0); dim]),
            FeatureMap::Standardised => {
                Mapping::Affine((0..dim).map(|j| mean_scale(rows.iter().map(|r| r[j]))).collect())
            }
            FeatureMap::SpeedDiscriminant => match SpeedDiscriminant::fit(rows, labels) {
                Some(d) => {
                    let scores: Vec<f64> = rows.iter().map(|r| d.score(r)).collect();
                    let scale = mean_scale(scores.iter().copied());
                    Mapping::Discriminant(d, scale)
                }
                // Rows the discriminant cannot take (a non-positive entry) keep their
                // standardised features rather than fail the fit.
                None => Mapping::fit(rows, labels, FeatureMap::Standardised),
            },
        }
    }

    fn out_dim(&self) -> usize {
        match self {
            Mapping::Affine(s) => s.len(),
            Mapping::Discriminant(..) => 1,
        }
    }

    /// Maps `q` into `out[..out_dim]`.
    fn apply(&self, q: &[f64], out: &mut [f64; MAX_MAPPED]) {
        match self {
            Mapping::Affine(s) => {
                for ((o, v), (m, sc)) in out.iter_mut().zip(q).zip(s) {
                    *o = (v - m) / sc;
                }
            }
            Mapping::Discriminant(d, (m, sc)) => out[0] = (d.score(q) - m) / sc,
        }
    }
}

/// Mean and standard deviation of `xs` (1 where the deviation is zero).
fn mean_scale(xs: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = xs.clone().count().max(1) as f64;
    let mean = xs.clone().sum::<f64>() / n;
    let var = xs.map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, if var > 0.0 { var.sqrt() } else { 1.0 })
}

/// A prediction with its evidence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Prediction {
    /// Predicted class.
    pub class: HealthClass,
    /// Votes per class, in [`HealthClass::ALL`] order.
    pub votes: [usize; 3],
    /// Distance to the nearest training point, in mapped feature units.
    pub nearest_distance: f64,
}

impl Prediction {
    /// Vote shares per class, 0-1.
    pub fn shares(&self) -> [f64; 3] {
        let n: usize = self.votes.iter().sum();
        self.votes.map(|v| v as f64 / n.max(1) as f64)
    }
}

/// A trained k-NN model.
#[derive(Debug, Clone)]
pub struct Knn {
    /// Features per input row.
    dim: usize,
    /// Training features, row-major, already mapped (`mapping.out_dim()` per row).
    x: Vec<f64>,
    y: Vec<HealthClass>,
    mapping: Mapping,
    k: usize,
    tie: TieRule,
}

impl Knn {
    /// Trains on `rows` (each of length `dim`) and labels, mapping features by `map`.
    pub fn fit(rows: &[Vec<f64>], labels: &[HealthClass], k: usize, tie: TieRule, map: FeatureMap) -> Self {
        assert!(!rows.is_empty() && rows.len() == labels.len() && k >= 1);
        let dim = rows[0].len();
        assert!(dim <= MAX_MAPPED, "at most {MAX_MAPPED} features");
        let mapping = Mapping::fit(rows, labels, map);
        let out = mapping.out_dim();
        let mut buf = [0.0; MAX_MAPPED];
        let mut x = Vec::with_capacity(rows.len() * out);
        for r in rows {
            mapping.apply(r, &mut buf);
            x.extend_from_slice(&buf[..out]);
        }
        Self { dim, x, y: labels.to_vec(), mapping, k, tie }
    }

    /// Neighbourhood size.
    pub fn k(&self) -> usize {
        self.k
    }

    /// Classifies `q` (same features, unscaled).
    pub fn predict(&self, q: &[f64]) -> Prediction {
        self.predict_into(q, &mut Vec::with_capacity(self.y.len()))
    }

    /// Classifies `q` using `scratch` for the distances, so that repeated calls (the live
    /// classifier) allocate nothing once `scratch` has grown to the training-set size.
    pub fn predict_into(&self, q: &[f64], scratch: &mut Vec<(f64, usize)>) -> Prediction {
        assert_eq!(q.len(), self.dim);
        let mut mapped = [0.0; MAX_MAPPED];
        self.mapping.apply(q, &mut mapped);
        let out = self.mapping.out_dim();
        let mapped = &mapped[..out];
        scratch.clear();
        scratch.extend(self.x.chunks_exact(out).enumerate().map(|(i, p)| {
            let d2 = p.iter().zip(mapped).map(|(a, v)| (a - v).powi(2)).sum::<f64>();
            (d2, i)
        }));
        // Equal distances keep training order, so results never depend on the sort.
        let order = |a: &(f64, usize), b: &(f64, usize)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        let k = self.k.min(scratch.len());
        if k < scratch.len() {
            scratch.select_nth_unstable_by(k, order);
        }
        let nearest = &mut scratch[..k];
        nearest.sort_by(order);
        let mut votes = [0usize; 3];
        for &(_, i) in nearest.iter() {
            votes[self.y[i].index()] += 1;
        }
        let top = *votes.iter().max().expect("three classes");
        let tied = |c: &HealthClass| votes[c.index()] == top;
        let class = match self.tie {
            TieRule::Smallest => HealthClass::ALL
                .into_iter()
                .filter(tied)
                .min_by_key(|c| alphabetical_rank(*c))
                .expect("a top class"),
            TieRule::Nearest => {
                nearest.iter().map(|&(_, i)| self.y[i]).find(tied).expect("a top class among neighbours")
            }
        };
        Prediction { class, votes, nearest_distance: nearest[0].0.sqrt() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use HealthClass::*;

    fn model(k: usize, tie: TieRule) -> Knn {
        // Hand-made: three Healthy near (0,0), two Degrading near (10,0), one Faulty at (4,0).
        let rows = vec![
            vec![0.0, 0.0],
            vec![0.0, 1.0],
            vec![1.0, 0.0],
            vec![10.0, 0.0],
            vec![10.0, 1.0],
            vec![4.0, 0.0],
        ];
        Knn::fit(&rows, &[Healthy, Healthy, Healthy, Degrading, Degrading, Faulty], k, tie, FeatureMap::Raw)
    }

    #[test]
    fn one_nn_by_hand() {
        let m = model(1, TieRule::Smallest);
        let p = m.predict(&[3.6, 0.0]);
        assert_eq!(p.class, Faulty);
        assert!((p.nearest_distance - 0.4).abs() < 1e-12);
        assert_eq!(m.predict(&[9.0, 0.5]).class, Degrading);
    }

    #[test]
    fn even_k_ties_follow_the_rule() {
        // Query at (6, 0): nearest Faulty (2), then Degrading (4) -> 1:1 tie at k = 2.
        let q = [6.0, 0.0];
        let smallest = model(2, TieRule::Smallest).predict(&q);
        assert_eq!(smallest.votes, [0, 1, 1]);
        assert_eq!(smallest.class, Degrading, "MATLAB order: Degrading before Faulty");
        assert_eq!(model(2, TieRule::Nearest).predict(&q).class, Faulty);
    }

    #[test]
    fn majority_and_standardisation() {
        // k = 3 at (2, 0): neighbours (1,0) H, (0,0) H, (4,0) F ... H wins 2:1.
        let p = model(3, TieRule::Smallest).predict(&[2.0, 0.0]);
        assert_eq!((p.class, p.votes), (Healthy, [2, 0, 1]));
        assert_eq!(p.shares(), [2.0 / 3.0, 0.0, 1.0 / 3.0]);
        // Standardising makes a feature in large units stop dominating.
        let rows = vec![vec![0.0, 1000.0], vec![1.0, 0.0]];
        let raw = Knn::fit(&rows, &[Healthy, Faulty], 1, TieRule::Smallest, FeatureMap::Raw);
        let std = Knn::fit(&rows, &[Healthy, Faulty], 1, TieRule::Smallest, FeatureMap::Standardised);
        let q = [0.1, 600.0];
        assert_eq!(raw.predict(&q).class, Healthy);
        assert_eq!(std.predict(&q).class, Healthy);
        let q = [0.9, 400.0];
        assert_eq!(raw.predict(&q).class, Faulty);
        assert_eq!(std.predict(&q).class, Faulty);
    }
}
