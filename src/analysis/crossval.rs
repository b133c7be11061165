//! Stratified k-fold cross-validation with a seeded shuffle, confusion matrix and per-class
//! precision and recall.

use super::health::HealthClass;
use super::knn::{Knn, TieRule};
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
        self.confusion.map(|row| {
            let n: usize = row.iter().sum();
            row.map(|c| 100.0 * c as f64 / n.max(1) as f64)
        })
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

/// Cross-validates k-NN on `x` (features per row) and labels `y`.
pub fn cross_validate(
    x: &[Vec<f64>],
    y: &[HealthClass],
    k: usize,
    tie: TieRule,
    standardise: bool,
    folds: usize,
    seed: u64,
) -> Evaluation {
    let fold = stratified_folds(y, folds, seed);
    let mut confusion = [[0usize; 3]; 3];
    for f in 0..folds {
        let (train_x, train_y): (Vec<Vec<f64>>, Vec<HealthClass>) =
            (0..x.len()).filter(|&i| fold[i] != f).map(|i| (x[i].clone(), y[i])).unzip();
        if train_x.is_empty() {
            continue;
        }
        let model = Knn::fit(&train_x, &train_y, k, tie, standardise);
        for i in (0..x.len()).filter(|&i| fold[i] == f) {
            confusion[y[i].index()][model.predict(&x[i]).class.index()] += 1;
        }
    }
    let total: usize = confusion.iter().flatten().sum();
    let correct: usize = (0..3).map(|i| confusion[i][i]).sum();
    let col = |j: usize| (0..3).map(|i| confusion[i][j]).sum::<usize>();
    let row = |i: usize| confusion[i].iter().sum::<usize>();
    let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
    Evaluation {
        accuracy: ratio(correct, total),
        confusion,
        precision: [0, 1, 2].map(|j| ratio(confusion[j][j], col(j))),
        recall: [0, 1, 2].map(|i| ratio(confusion[i][i], row(i))),
        k,
        folds,
        seed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use HealthClass::*;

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
        let e = cross_validate(&x, &y, 1, TieRule::Smallest, false, 5, 1);
        assert_eq!(e.accuracy, 1.0);
        assert_eq!(e.confusion, [[20, 0, 0], [0, 20, 0], [0, 0, 20]]);
        // Identical features in two classes: 1-NN cannot do better than chance between them.
        let x2: Vec<Vec<f64>> = (0..60).map(|i| vec![if i % 3 == 2 { 10.0 } else { 0.0 }]).collect();
        let e2 = cross_validate(&x2, &y, 1, TieRule::Smallest, false, 5, 1);
        assert_eq!(e2.confusion[2], [0, 0, 20]);
        assert_eq!(e2.confusion[0][0] + e2.confusion[0][1], 20);
        assert!(e2.accuracy < 0.9);
        assert_eq!(e2.healthy_faulty_confusions(), 0);
        let _ = (Healthy, Degrading, Faulty);
    }
}
