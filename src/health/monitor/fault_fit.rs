//! The monitor's fault fit: the excess load of the blocks since the last change, fitted as a
//! proportional rise of the nominal load plus jam-shaped lifts at either contact, and an
//! inertia off its nominal value (what the ramps can say about it).

use nalgebra::{Matrix4, RowVector4, Vector4};

/// The fit separates proportional from jam-shaped excess only over speeds this far apart.
const SEPARABLE_RATIO: f64 = 2.0;
/// Weighted squared error (in squared measurement spreads) a jam term must remove to enter
/// the fault fit.
const MODEL_PENALTY: f64 = 25.0;
/// Prior precision of the inertia term (its coefficient is the inertia's relative error):
/// 1 / 0.5^2, an inertia known to about half. Negligible beside a ramp's data (a block of a
/// 6000 rpm/s ramp weighs some 1e5 to 1e6 in the same units); it keeps the term at zero when
/// no block accelerates.
const INERTIA_PRIOR: f64 = 4.0;

/// The normal matrix before any block: the inertia term's prior alone.
#[rustfmt::skip]
const PRIOR: Matrix4<f64> = Matrix4::new(
    0.0, 0.0, 0.0, 0.0,
    0.0, 0.0, 0.0, 0.0,
    0.0, 0.0, 0.0, 0.0,
    0.0, 0.0, 0.0, INERTIA_PRIOR,
);

/// Weighted least-squares sums of the fault fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Fit {
    xtx: Matrix4<f64>,
    xty: Vector4<f64>,
    pub(super) n: u32,
    w_min: f64,
    w_max: f64,
    /// (a, b_nut, b_screw, c): proportional rise, jam lifts, relative inertia error.
    pub(super) theta: Vector4<f64>,
    /// Jam severity (largest contact) of the models that explain the data, 0 when none needs one.
    pub(super) jam: f64,
}

impl Fit {
    pub(super) const EMPTY: Fit = Fit {
        xtx: PRIOR,
        xty: Vector4::new(0.0, 0.0, 0.0, 0.0),
        n: 0,
        w_min: f64::INFINITY,
        w_max: 0.0,
        theta: Vector4::new(0.0, 0.0, 0.0, 0.0),
        jam: 0.0,
    };

    /// Adds a block with regressors `x` (N m: the nominal load, the two jam lifts, the
    /// acceleration torque), excess `y` (N m), `weight` (1 / spread^2) at `speed` (rad/s).
    pub(super) fn add(&mut self, x: &Vector4<f64>, y: f64, weight: f64, speed: f64) {
        self.xtx += weight * x * x.transpose();
        self.xty += weight * y * x;
        self.n += 1;
        self.w_min = self.w_min.min(speed);
        self.w_max = self.w_max.max(speed);
    }

    /// Whether `speed` (rad/s) lies within the speeds fitted so far, give or take 2 %.
    pub(super) fn covers(&self, speed: f64) -> bool {
        speed >= self.w_min / 1.02 && speed <= self.w_max * 1.02
    }

    pub(super) fn separable(&self) -> bool {
        self.n > 0 && self.w_max >= SEPARABLE_RATIO * self.w_min
    }

    /// Solves for (a, b_nut, b_screw, c) with a and c free and b >= 0, only a and c when not
    /// separable. The simplest model that explains the data is kept: a jam term, and then the
    /// second one, only when it lowers the weighted squared error by [`MODEL_PENALTY`]
    /// (overlapping windows are correlated, so a plain F-test would take noise for a jam).
    pub(super) fn solve(&mut self) {
        let plain = [true, false, false, true];
        let mut best = self.solve_subset(plain).unwrap_or_else(Vector4::zeros);
        self.jam = 0.0;
        if !self.separable() {
            self.theta = best;
            return;
        }
        let none = self.cost(&best);
        let mut best_cost = none;
        let mut candidates = [(f64::INFINITY, 0.0); 3];
        for (k, (terms, set)) in [
            (1.0, [true, true, false, true]),
            (1.0, [true, false, true, true]),
            (2.0, [true, true, true, true]),
        ]
        .into_iter()
        .enumerate()
        {
            let Some(t) = self.solve_subset(set) else { continue };
            let c = self.cost(&t) + MODEL_PENALTY * terms;
            candidates[k] = (c, t[1].max(t[2]));
            if c < best_cost {
                (best, best_cost) = (t, c);
            }
        }
        self.theta = best;
        if best_cost < none {
            // Over the speeds of one cycle the two contacts' jam shapes are close, so the
            // contact is uncertain but the lifted torque is not: the severity reported is the
            // largest of the models that explain the data about as well as the best.
            self.jam = candidates
                .iter()
                .filter(|(c, _)| *c <= best_cost + MODEL_PENALTY)
                .map(|&(_, j)| j)
                .fold(0.0, f64::max);
        }
    }

    /// The least-squares solution with the coefficients outside `set` pinned to zero, when it
    /// is feasible (jam terms >= 0).
    fn solve_subset(&self, set: [bool; 4]) -> Option<Vector4<f64>> {
        let mut m = self.xtx;
        let mut v = self.xty;
        for (i, on) in set.iter().enumerate() {
            if !on {
                // Pin the coefficient to zero: an identity row and column.
                m.set_row(i, &RowVector4::zeros());
                m.set_column(i, &Vector4::zeros());
                m[(i, i)] = 1.0;
                v[i] = 0.0;
            }
        }
        let t = m.try_inverse()? * v;
        (t[1] >= 0.0 && t[2] >= 0.0 && t.iter().all(|x| x.is_finite())).then_some(t)
    }

    /// Weighted squared error, up to the constant y'y.
    fn cost(&self, t: &Vector4<f64>) -> f64 {
        (t.transpose() * self.xtx * t)[0] - 2.0 * t.dot(&self.xty)
    }
}
