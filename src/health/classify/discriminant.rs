//! The improved protocol's feature map: currents normalised for speed, then projected on the
//! one direction that best separates Healthy from Faulty.
//!
//! Why: a unit's current measures its efficiency (divided by any load factor) about as
//! 1 / eta at every speed (the slope of ln Iq on ln eta is -0.96 to -1.12 at 500, 1500 and
//! 3000 rpm on the shipped dataset), but its level grows with speed. Standardised raw currents
//! leave k-NN to find neighbours at the same speed only, a third of the training rows each.
//! Taking each current's logarithm relative to a smooth curve of ln rpm (fitted to every
//! training row, whatever its class) puts all speeds on one scale of efficiency, so every
//! neighbour counts. The steady and start-up peaks then read the efficiency through different
//! frictions (viscous and breakaway) whose unit spreads are independent; Fisher's discriminant
//! weighs the two readings by their pooled within-class scatter, which is what averaging two
//! noisy measurements of one quantity should do. Fitted on training rows alone, so that
//! cross-validation holds it out with everything else.

use crate::health::features::class::HealthClass;
use nalgebra::{DMatrix, DVector};

/// Highest power of ln rpm in the speed curve: a quadratic through the paper's three speeds
/// is their mean exactly; on continuous speeds it stays smooth.
const MAX_DEGREE: usize = 2;
/// Ridge added to the within-class scatter, relative to its mean diagonal, so that two
/// collinear readings still give a direction.
const RIDGE: f64 = 1e-9;

/// A fitted map from [demand rpm, current 1 A, current 2 A, ...] to one score.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedDiscriminant {
    /// Centre and scale of ln rpm (conditions the polynomial).
    u_centre: f64,
    u_scale: f64,
    /// Per current: polynomial coefficients of ln(current) in the scaled ln rpm, lowest first.
    curves: Vec<Vec<f64>>,
    /// Weight of each current's log residual in the score.
    weights: Vec<f64>,
}

impl SpeedDiscriminant {
    /// Fits on `rows` ([rpm, currents...], every value positive and finite) and their labels.
    /// `None` if there are no rows, a row has fewer than two entries or a non-positive value.
    pub fn fit(rows: &[Vec<f64>], labels: &[HealthClass]) -> Option<Self> {
        let dim = rows.first()?.len();
        if dim < 2 || rows.len() != labels.len() || rows.iter().any(|r| r.len() != dim || !positive(r)) {
            return None;
        }
        let u: Vec<f64> = rows.iter().map(|r| r[0].ln()).collect();
        let n = u.len() as f64;
        let u_centre = u.iter().sum::<f64>() / n;
        let sd = (u.iter().map(|v| (v - u_centre).powi(2)).sum::<f64>() / n).sqrt();
        let u_scale = if sd > 0.0 { sd } else { 1.0 };
        let scaled: Vec<f64> = u.iter().map(|v| (v - u_centre) / u_scale).collect();
        let degree = distinct_count(&scaled).saturating_sub(1).min(MAX_DEGREE);
        let basis = DMatrix::from_fn(rows.len(), degree + 1, |i, d| scaled[i].powi(d as i32));
        let curves: Vec<Vec<f64>> = (1..dim)
            .map(|j| {
                let y = DVector::from_iterator(rows.len(), rows.iter().map(|r| r[j].ln()));
                least_squares(&basis, &y)
            })
            .collect::<Option<_>>()?;
        let mut map = Self { u_centre, u_scale, curves, weights: vec![1.0; dim - 1] };
        let residuals: Vec<Vec<f64>> = rows.iter().map(|r| map.residuals(r).collect()).collect();
        map.weights = fisher_direction(&residuals, labels).unwrap_or_else(|| vec![1.0; dim - 1]);
        Some(map)
    }

    /// Entries a row must have: the speed and the currents.
    pub fn dim(&self) -> usize {
        self.curves.len() + 1
    }

    /// The score of a row: larger is further towards Faulty. NaN for a non-positive entry.
    pub fn score(&self, row: &[f64]) -> f64 {
        if !positive(row) {
            return f64::NAN;
        }
        // Without a vector of residuals: cross-validation scores every row of every fold.
        self.residuals(row).zip(&self.weights).map(|(r, w)| r * w).sum()
    }

    /// Each current's natural log relative to its speed curve.
    fn residuals<'a>(&'a self, row: &'a [f64]) -> impl Iterator<Item = f64> + 'a {
        let s = (row[0].ln() - self.u_centre) / self.u_scale;
        self.curves
            .iter()
            .zip(&row[1..])
            .map(move |(c, v)| v.ln() - c.iter().rev().fold(0.0, |acc, a| acc * s + a))
    }
}

fn positive(row: &[f64]) -> bool {
    row.iter().all(|v| v.is_finite() && *v > 0.0)
}

fn distinct_count(xs: &[f64]) -> usize {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup();
    v.len()
}

fn least_squares(a: &DMatrix<f64>, y: &DVector<f64>) -> Option<Vec<f64>> {
    let at = a.transpose();
    let coef = (&at * a).cholesky()?.solve(&(&at * y));
    coef.iter().all(|c| c.is_finite()).then(|| coef.iter().copied().collect())
}

/// Fisher's direction from the mildest to the severest class present, against the pooled
/// within-class scatter; `None` with fewer than two classes.
fn fisher_direction(x: &[Vec<f64>], labels: &[HealthClass]) -> Option<Vec<f64>> {
    let m = x.first()?.len();
    let mean_of = |c: HealthClass| {
        let members: Vec<&Vec<f64>> =
            x.iter().zip(labels).filter(|(_, l)| **l == c).map(|(v, _)| v).collect();
        (!members.is_empty()).then(|| {
            DVector::from_fn(m, |j, _| members.iter().map(|v| v[j]).sum::<f64>() / members.len() as f64)
        })
    };
    let means: Vec<(HealthClass, DVector<f64>)> =
        HealthClass::ALL.into_iter().filter_map(|c| mean_of(c).map(|mu| (c, mu))).collect();
    if means.len() < 2 {
        return None;
    }
    let mut scatter = DMatrix::zeros(m, m);
    for (v, l) in x.iter().zip(labels) {
        let mu = &means.iter().find(|(c, _)| c == l).expect("every label has a mean").1;
        let d = DVector::from_column_slice(v) - mu;
        scatter += &d * d.transpose();
    }
    let ridge = RIDGE * scatter.trace().max(f64::MIN_POSITIVE) / m as f64;
    scatter += DMatrix::identity(m, m) * ridge;
    let gap = &means[means.len() - 1].1 - &means[0].1;
    let w = scatter.cholesky()?.solve(&gap);
    w.iter().all(|v| v.is_finite()).then(|| w.iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use HealthClass::*;

    #[test]
    fn the_speed_curve_takes_out_the_speed_and_the_weights_favour_the_quieter_reading() {
        // Current = g(rpm) / eta, read twice: with a +-2 % and a +-30 % error, independent of
        // each other, of the class and of the speed (72 rows balance every combination).
        // Healthy eta 0.8, Faulty eta 0.3.
        let g = |rpm: f64| 0.01 * rpm.powf(0.7);
        let mut rows = Vec::new();
        let mut labels = Vec::new();
        for (i, rpm) in [500.0f64, 1500.0, 3000.0].into_iter().cycle().take(72).enumerate() {
            let (eta, class) = if i % 2 == 0 { (0.8, Healthy) } else { (0.3, Faulty) };
            let quiet = if (i / 4) % 2 == 0 { 1.02 } else { 1.0 / 1.02 };
            let loud = if (i / 2) % 2 == 0 { 1.3 } else { 1.0 / 1.3 };
            rows.push(vec![rpm, g(rpm) / eta * quiet, 2.0 * g(rpm) / eta * loud]);
            labels.push(class);
        }
        let map = SpeedDiscriminant::fit(&rows, &labels).unwrap();
        assert_eq!(map.dim(), 3);
        // Fisher weighs each reading by the inverse of its scatter: (ln 1.02 / ln 1.3)^2.
        let ratio = map.weights[1] / map.weights[0];
        let expected = (1.02f64.ln() / 1.3f64.ln()).powi(2);
        assert!(map.weights[0] > 0.0 && (ratio - expected).abs() < 0.01 * expected, "{:?}", map.weights);
        // Same efficiency, any speed: the same score. Lower efficiency: higher by the weights
        // times ln(0.8 / 0.3).
        let at = |rpm: f64, eta: f64| map.score(&[rpm, g(rpm) / eta, 2.0 * g(rpm) / eta]);
        assert!((at(500.0, 0.8) - at(3000.0, 0.8)).abs() < 1e-9 * map.weights[0]);
        let rise = (map.weights[0] + map.weights[1]) * (0.8f64 / 0.3).ln();
        assert!((at(1500.0, 0.3) - at(1500.0, 0.8) - rise).abs() < 1e-9 * rise);
        assert!(map.score(&[1500.0, 0.0, 1.0]).is_nan());
    }

    #[test]
    fn degenerate_inputs_give_none_or_a_usable_map() {
        assert_eq!(SpeedDiscriminant::fit(&[], &[]), None);
        assert_eq!(SpeedDiscriminant::fit(&[vec![500.0]], &[Healthy]), None);
        assert_eq!(SpeedDiscriminant::fit(&[vec![500.0, -1.0]], &[Healthy]), None);
        // One speed, one class: a constant curve and equal weights.
        let one = SpeedDiscriminant::fit(&[vec![500.0, 2.0], vec![500.0, 3.0]], &[Healthy, Healthy]).unwrap();
        assert!(one.score(&[500.0, 3.0]) > one.score(&[500.0, 2.0]));
    }
}
