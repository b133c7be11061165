//! A random forest (smartcore's) cross-validated on exactly the folds k-NN is, as the standard
//! classifier the k-NN protocols are compared with.

use crate::health::classify::crossval::{mean_sd, scores, stratified_folds};
use crate::health::features::class::HealthClass;
use serde::Serialize;
use smartcore::ensemble::random_forest_classifier::{
    RandomForestClassifier, RandomForestClassifierParameters,
};
use smartcore::linalg::basic::matrix::DenseMatrix;

/// Trees per forest.
pub const TREES: u16 = 100;

/// Cross-validated accuracy of the forest over fold seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ForestAssessment {
    /// Mean accuracy over the fold seeds, 0-1.
    pub accuracy: f64,
    /// Its standard deviation over the seeds, 0-1.
    pub accuracy_sd: f64,
    /// Fold seeds (1 to `seeds`).
    pub seeds: usize,
    /// Folds per seed.
    pub folds: usize,
    /// Trees per forest.
    pub trees: u16,
    /// Confusion counts summed over the seeds' held-out predictions; rows true class.
    pub confusion: [[usize; 3]; 3],
}

/// Stratified `folds`-fold cross-validation of a random forest on `x`, `y` for fold seeds
/// 1..=`seeds` (the folds [`crate::health::classify::crossval::cross_validate`] uses), in parallel over seeds.
/// Each forest is seeded by its fold seed and fold, so the result is reproducible. `None` if
/// a fold cannot be trained (fewer rows than folds).
pub fn assess_forest(
    x: &[Vec<f64>],
    y: &[HealthClass],
    folds: usize,
    seeds: usize,
) -> Option<ForestAssessment> {
    use rayon::prelude::*;
    let per_seed: Vec<[[usize; 3]; 3]> = (1..=seeds as u64)
        .into_par_iter()
        .map(|seed| {
            let fold = stratified_folds(y, folds, seed);
            let mut confusion = [[0usize; 3]; 3];
            for f in 0..folds {
                let train: Vec<usize> = (0..x.len()).filter(|&i| fold[i] != f).collect();
                let test: Vec<usize> = (0..x.len()).filter(|&i| fold[i] == f).collect();
                if train.is_empty() || test.is_empty() {
                    return None;
                }
                let tx: Vec<Vec<f64>> = train.iter().map(|&i| x[i].clone()).collect();
                let ty: Vec<u32> = train.iter().map(|&i| y[i].index() as u32).collect();
                // Every split may use every feature: with two to four features, drawing one at
                // random (the usual square root) leaves splits blind to speed, whose value
                // decides what a current means.
                let mut params = RandomForestClassifierParameters::default()
                    .with_n_trees(TREES)
                    .with_seed(seed * 1000 + f as u64);
                params.m = Some(x[0].len());
                let model =
                    RandomForestClassifier::fit(&DenseMatrix::from_2d_vec(&tx).ok()?, &ty, params).ok()?;
                let qx: Vec<Vec<f64>> = test.iter().map(|&i| x[i].clone()).collect();
                let pred: Vec<u32> = model.predict(&DenseMatrix::from_2d_vec(&qx).ok()?).ok()?;
                for (&i, &p) in test.iter().zip(&pred) {
                    confusion[y[i].index()][(p as usize).min(2)] += 1;
                }
            }
            Some(confusion)
        })
        .collect::<Option<Vec<_>>>()?;
    let accs: Vec<f64> = per_seed.iter().map(|c| scores(c).0).collect();
    let (accuracy, accuracy_sd, _, _) = mean_sd(&accs);
    let mut confusion = [[0usize; 3]; 3];
    for c in &per_seed {
        for (row, add) in confusion.iter_mut().zip(c) {
            for (a, b) in row.iter_mut().zip(add) {
                *a += b;
            }
        }
    }
    Some(ForestAssessment { accuracy, accuracy_sd, seeds, folds, trees: TREES, confusion })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separates_separable_classes_and_is_reproducible() {
        let x: Vec<Vec<f64>> =
            (0..90).map(|i| vec![(i % 3) as f64 * 10.0 + (i as f64) * 0.01, 1.0]).collect();
        let y: Vec<HealthClass> = (0..90).map(|i| HealthClass::ALL[i % 3]).collect();
        let a = assess_forest(&x, &y, 5, 2).unwrap();
        assert_eq!(a.accuracy, 1.0);
        assert_eq!(a.confusion.iter().flatten().sum::<usize>(), 180);
        assert_eq!(a, assess_forest(&x, &y, 5, 2).unwrap());
    }
}
