//! Stratified k-fold cross-validation with a seeded shuffle, confusion matrix and per-class
//! precision and recall.

use crate::health::classify::knn::{FeatureMap, Knn, TieRule};
use crate::health::features::class::HealthClass;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardUniform};
use serde::Serialize;

/// Cross-validated performance of one protocol.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// Fraction of held-out rows classified correctly, 0-1.
    pub accuracy: f64,
    /// Counts; rows = true class, columns = predicted (Healthy, Degrading, Faulty).
    pub confusion: [[usize; 3]; 3],
    /// Per-class precision (of predictions of that class, the share right), 0-1.
    pub precision: [f64; 3],
    /// Per-class recall (of rows of that class, the share found), 0-1.
    pub recall: [f64; 3],
    /// Neighbourhood size.
    pub k: usize,
    /// Folds.
    pub folds: usize,
    /// Shuffle seed.
    pub seed: u64,
}

impl Evaluation {
    /// Confusion in percent of each true class's rows.
    pub fn confusion_pct(&self) -> [[f64; 3]; 3] {
        percent_of_rows(&self.confusion)
    }

    /// Healthy rows called Faulty plus Faulty rows called Healthy.
    pub fn healthy_faulty_confusions(&self) -> usize {
        self.confusion[0][2] + self.confusion[2][0]
    }
}

/// Fold of every row: within each class, rows are shuffled (seeded) and dealt round-robin.
pub fn stratified_folds(labels: &[HealthClass], folds: usize, seed: u64) -> Vec<usize> {
    let mut fold = vec![0; labels.len()];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for class in HealthClass::ALL {
        let mut idx: Vec<usize> = (0..labels.len()).filter(|&i| labels[i] == class).collect();
        // Fisher-Yates with the seeded stream.
        for i in (1..idx.len()).rev() {
            let u: f64 = StandardUniform.sample(&mut rng);
            let j = ((u * (i + 1) as f64) as usize).min(i);
            idx.swap(i, j);
        }
        for (n, &i) in idx.iter().enumerate() {
            fold[i] = n % folds;
        }
    }
    fold
}

/// How a k-NN model is built: neighbourhood size, tie rule, feature scaling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KnnSpec {
    /// Neighbourhood size.
    pub k: usize,
    /// How a tied vote is broken.
    pub tie: TieRule,
    /// How features are mapped, fitted on each training set.
    pub map: FeatureMap,
}

impl KnnSpec {
    fn fit(&self, x: &[Vec<f64>], y: &[HealthClass]) -> Knn {
        Knn::fit(x, y, self.k, self.tie, self.map)
    }
}

/// Accuracy over many fold seeds plus leave-one-out: the figures a protocol is reported by.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assessment {
    /// Mean accuracy of stratified k-fold cross-validation over the fold seeds, 0-1.
    pub accuracy: f64,
    /// Its standard deviation over the seeds (population), 0-1.
    pub accuracy_sd: f64,
    /// Lowest and highest accuracy over the seeds, 0-1.
    pub accuracy_range: (f64, f64),
    /// Fold seeds (1, 2, ... `seeds`).
    pub seeds: usize,
    /// Folds per seed.
    pub folds: usize,
    /// Leave-one-out accuracy, 0-1.
    pub loo_accuracy: f64,
    /// Leave-one-out confusion counts; rows = true class, columns = predicted (Healthy,
    /// Degrading, Faulty).
    pub confusion: [[usize; 3]; 3],
    /// Leave-one-out precision per class, 0-1.
    pub precision: [f64; 3],
    /// Leave-one-out recall per class, 0-1.
    pub recall: [f64; 3],
    /// Neighbourhood size.
    pub k: usize,
}

impl Assessment {
    /// Healthy rows called Faulty plus Faulty rows called Healthy (leave-one-out).
    pub fn healthy_faulty_confusions(&self) -> usize {
        self.confusion[0][2] + self.confusion[2][0]
    }

    /// Degrading rows called Faulty plus Faulty rows called Degrading (leave-one-out).
    pub fn degrading_faulty_confusions(&self) -> usize {
        self.confusion[1][2] + self.confusion[2][1]
    }

    /// Leave-one-out confusion in percent of each true class's rows.
    pub fn confusion_pct(&self) -> [[f64; 3]; 3] {
        percent_of_rows(&self.confusion)
    }
}

/// Mean, population standard deviation, minimum and maximum.
pub fn mean_sd(xs: &[f64]) -> (f64, f64, f64, f64) {
    let n = xs.len().max(1) as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, sd, lo, hi)
}

/// Assesses k-NN on `x` and `y`: stratified `folds`-fold cross-validation for fold seeds
/// 1..=`seeds` (in parallel), and leave-one-out.
pub fn assess(x: &[Vec<f64>], y: &[HealthClass], spec: KnnSpec, folds: usize, seeds: usize) -> Assessment {
    use rayon::prelude::*;
    let accs: Vec<f64> = (1..=seeds as u64)
        .into_par_iter()
        .map(|seed| cross_validate(x, y, spec, folds, seed).accuracy)
        .collect();
    let (accuracy, accuracy_sd, lo, hi) = mean_sd(&accs);
    let loo = leave_one_out(x, y, spec);
    Assessment {
        accuracy,
        accuracy_sd,
        accuracy_range: (lo, hi),
        seeds,
        folds,
        loo_accuracy: loo.accuracy,
        confusion: loo.confusion,
        precision: loo.precision,
        recall: loo.recall,
        k: spec.k,
    }
}

fn percent_of_rows(confusion: &[[usize; 3]; 3]) -> [[f64; 3]; 3] {
    confusion.map(|row| {
        let n: usize = row.iter().sum();
        row.map(|c| 100.0 * c as f64 / n.max(1) as f64)
    })
}

/// Accuracy, precision and recall of a confusion matrix.
pub fn scores(confusion: &[[usize; 3]; 3]) -> (f64, [f64; 3], [f64; 3]) {
    let total: usize = confusion.iter().flatten().sum();
    let correct: usize = (0..3).map(|i| confusion[i][i]).sum();
    let col = |j: usize| (0..3).map(|i| confusion[i][j]).sum::<usize>();
    let row = |i: usize| confusion[i].iter().sum::<usize>();
    let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    (
        ratio(correct, total),
        [0, 1, 2].map(|j| ratio(confusion[j][j], col(j))),
        [0, 1, 2].map(|i| ratio(confusion[i][i], row(i))),
    )
}

/// Cross-validates k-NN on `x` (features per row) and labels `y`.
pub fn cross_validate(
    x: &[Vec<f64>],
    y: &[HealthClass],
    spec: KnnSpec,
    folds: usize,
    seed: u64,
) -> Evaluation {
    let fold = stratified_folds(y, folds, seed);
    let confusion = confusion_over_folds(x, y, spec, &fold, folds);
    let (accuracy, precision, recall) = scores(&confusion);
    Evaluation { accuracy, confusion, precision, recall, k: spec.k, folds, seed }
}

/// Neighbourhood sizes nested cross-validation chooses among.
pub const NESTED_K: [usize; 12] = [1, 3, 5, 7, 9, 11, 15, 21, 31, 41, 51, 71];
/// Inner folds of nested cross-validation.
const INNER_FOLDS: usize = 5;

/// Stratified `folds`-fold cross-validation with fold seed `seed` in which each outer fold's
/// k is chosen from [`NESTED_K`] by an inner 5-fold cross-validation on that fold's training
/// rows alone (the smallest k among the best), so that no held-out row helps choose it.
/// Returns the evaluation (its `k` the most often chosen) and the k chosen per outer fold.
pub fn nested_cross_validate(
    x: &[Vec<f64>],
    y: &[HealthClass],
    spec: KnnSpec,
    folds: usize,
    seed: u64,
) -> (Evaluation, Vec<usize>) {
    let fold = stratified_folds(y, folds, seed);
    let mut confusion = [[0usize; 3]; 3];
    let mut chosen = Vec::with_capacity(folds);
    for f in 0..folds {
        let (train_x, train_y): (Vec<Vec<f64>>, Vec<HealthClass>) =
            (0..x.len()).filter(|&i| fold[i] != f).map(|i| (x[i].clone(), y[i])).unzip();
        if train_x.is_empty() {
            continue;
        }
        let inner =
            |k: usize| cross_validate(&train_x, &train_y, KnnSpec { k, ..spec }, INNER_FOLDS, seed).accuracy;
        let scored: Vec<(usize, f64)> = NESTED_K.iter().map(|&k| (k, inner(k))).collect();
        let best = scored.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
        let k = scored.iter().find(|s| s.1 == best).map_or(spec.k, |s| s.0);
        chosen.push(k);
        let model = KnnSpec { k, ..spec }.fit(&train_x, &train_y);
        for i in (0..x.len()).filter(|&i| fold[i] == f) {
            confusion[y[i].index()][model.predict(&x[i]).class.index()] += 1;
        }
    }
    let (accuracy, precision, recall) = scores(&confusion);
    let mode =
        NESTED_K.iter().copied().max_by_key(|k| chosen.iter().filter(|c| *c == k).count()).unwrap_or(spec.k);
    (Evaluation { accuracy, confusion, precision, recall, k: mode, folds, seed }, chosen)
}

/// Nested cross-validation over fold seeds: the accuracy with k chosen inside every fold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NestedAssessment {
    /// Mean accuracy over the fold seeds, 0-1.
    pub accuracy: f64,
    /// Its standard deviation over the seeds (population), 0-1.
    pub accuracy_sd: f64,
    /// Lowest and highest accuracy over the seeds, 0-1.
    pub accuracy_range: (f64, f64),
    /// Healthy rows called Faulty plus Faulty rows called Healthy, summed over the seeds.
    pub healthy_faulty: usize,
    /// The k each outer fold chose, seed after seed.
    pub k_chosen: Vec<usize>,
}

/// [`nested_cross_validate`] for fold seeds 1..=`seeds` (in parallel).
pub fn assess_nested(
    x: &[Vec<f64>],
    y: &[HealthClass],
    spec: KnnSpec,
    folds: usize,
    seeds: usize,
) -> NestedAssessment {
    use rayon::prelude::*;
    let runs: Vec<_> = (1..=seeds as u64)
        .into_par_iter()
        .map(|seed| nested_cross_validate(x, y, spec, folds, seed))
        .collect();
    let accs: Vec<f64> = runs.iter().map(|r| r.0.accuracy).collect();
    let (accuracy, accuracy_sd, lo, hi) = mean_sd(&accs);
    NestedAssessment {
        accuracy,
        accuracy_sd,
        accuracy_range: (lo, hi),
        healthy_faulty: runs.iter().map(|r| r.0.healthy_faulty_confusions()).sum(),
        k_chosen: runs.into_iter().flat_map(|r| r.1).collect(),
    }
}

/// Leave-one-out: every row classified by a model trained on all the others.
pub fn leave_one_out(x: &[Vec<f64>], y: &[HealthClass], spec: KnnSpec) -> Evaluation {
    let fold: Vec<usize> = (0..x.len()).collect();
    let confusion = confusion_over_folds(x, y, spec, &fold, x.len());
    let (accuracy, precision, recall) = scores(&confusion);
    Evaluation { accuracy, confusion, precision, recall, k: spec.k, folds: x.len(), seed: 0 }
}

/// Held-out predictions of rows in fold 0..`folds` (`fold[i]` is row i's), counted by
/// (true, predicted) class.
fn confusion_over_folds(
    x: &[Vec<f64>],
    y: &[HealthClass],
    spec: KnnSpec,
    fold: &[usize],
    folds: usize,
) -> [[usize; 3]; 3] {
    let mut confusion = [[0usize; 3]; 3];
    for f in 0..folds {
        let (train_x, train_y): (Vec<Vec<f64>>, Vec<HealthClass>) =
            (0..x.len()).filter(|&i| fold[i] != f).map(|i| (x[i].clone(), y[i])).unzip();
        if train_x.is_empty() {
            continue;
        }
        let model = spec.fit(&train_x, &train_y);
        for i in (0..x.len()).filter(|&i| fold[i] == f) {
            confusion[y[i].index()][model.predict(&x[i]).class.index()] += 1;
        }
    }
    confusion
}

#[cfg(test)]
mod tests {
    use super::*;
    use HealthClass::*;

    const ONE_NN: KnnSpec = KnnSpec { k: 1, tie: TieRule::Smallest, map: FeatureMap::Raw };

    #[test]
    fn folds_are_stratified_and_seeded() {
        let y: Vec<HealthClass> = (0..90).map(|i| HealthClass::ALL[i % 3]).collect();
        let f = stratified_folds(&y, 5, 7);
        for fold in 0..5 {
            for c in HealthClass::ALL {
                assert_eq!((0..90).filter(|&i| f[i] == fold && y[i] == c).count(), 6);
            }
        }
        assert_eq!(f, stratified_folds(&y, 5, 7));
        assert_ne!(f, stratified_folds(&y, 5, 8));
    }

    #[test]
    fn separable_classes_score_perfectly_and_metrics_add_up() {
        let x: Vec<Vec<f64>> = (0..60).map(|i| vec![(i % 3) as f64 * 10.0 + (i as f64) * 0.01]).collect();
        let y: Vec<HealthClass> = (0..60).map(|i| HealthClass::ALL[i % 3]).collect();
        let e = cross_validate(&x, &y, ONE_NN, 5, 1);
        assert_eq!(e.accuracy, 1.0);
        assert_eq!(e.confusion, [[20, 0, 0], [0, 20, 0], [0, 0, 20]]);
        // Identical features in two classes: 1-NN cannot do better than chance between them.
        let x2: Vec<Vec<f64>> = (0..60).map(|i| vec![if i % 3 == 2 { 10.0 } else { 0.0 }]).collect();
        let e2 = cross_validate(&x2, &y, ONE_NN, 5, 1);
        assert_eq!(e2.confusion[2], [0, 0, 20]);
        assert_eq!(e2.confusion[0][0] + e2.confusion[0][1], 20);
        assert!(e2.accuracy < 0.9);
        assert_eq!(e2.healthy_faulty_confusions(), 0);
        let _ = (Healthy, Degrading, Faulty);
    }

    #[test]
    fn nested_cross_validation_chooses_k_on_the_training_rows() {
        // Separable classes: every k scores 1 inside, so the smallest is chosen in every fold.
        let x: Vec<Vec<f64>> = (0..60).map(|i| vec![(i % 3) as f64 * 10.0 + (i as f64) * 0.01]).collect();
        let y: Vec<HealthClass> = (0..60).map(|i| HealthClass::ALL[i % 3]).collect();
        let (e, ks) = nested_cross_validate(&x, &y, ONE_NN, 5, 1);
        assert_eq!((e.accuracy, ks), (1.0, vec![1; 5]));
        // Two classes, each a tight pair of clusters, plus one stray of the other class inside
        // each cluster: a single neighbour follows the strays, a wider vote ignores them, and
        // the inner folds see it.
        let mut x = Vec::new();
        let mut y = Vec::new();
        for c in 0..2usize {
            for i in 0..40 {
                x.push(vec![c as f64 * 100.0 + (i % 20) as f64 * 0.1]);
                y.push(HealthClass::ALL[c]);
            }
            for i in 0..4 {
                x.push(vec![c as f64 * 100.0 + i as f64 * 0.5 + 0.05]);
                y.push(HealthClass::ALL[1 - c]);
            }
        }
        let (_, ks) = nested_cross_validate(&x, &y, ONE_NN, 4, 1);
        assert!(ks.iter().all(|&k| k > 1), "{ks:?}");
    }
}
