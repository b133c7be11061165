//! Friction identification from motor current and speed: the drive's own measurements,
//! nothing else.
//!
//! Samples are averaged over 1 ms blocks (what a drive's monitor logs, and it divides the
//! sensor noise by the block length). While the shaft turns,
//! Kt Iq - J dw/dt = T(|w|) sign(w), with J the known inertia and dw/dt the central difference
//! of the neighbouring blocks' speeds. T is fitted as T(w) = a + b w + s exp(-w / w_s): a the
//! Coulomb level, b the viscous coefficient and s the Stribeck excess at the motor, for each of a
//! few Stribeck speeds w_s, keeping the best fit. The fit is constrained to a, b, s >= 0 (a
//! friction law cannot push the shaft along), solved exactly by trying every set of free
//! coefficients on the accumulated normal equations. What the data cannot determine is reported
//! as [`NotIdentified`] with its reason, never as a number.

use crate::model::elementary::exp_neg;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use std::fmt;

/// Candidate Stribeck speeds at the motor, rad/s.
const STRIBECK_SPEEDS_RAD_S: [f64; 6] = [2.0, 3.0, 4.0, 5.0, 6.5, 8.0];
/// Blocks slower than this are left out (friction direction undefined), rad/s.
const MIN_SPEED_RAD_S: f64 = 0.5;
/// Length of the averaging block, s.
pub const BLOCK_S: f64 = 1e-3;
/// Blocks needed for a fit.
const MIN_BLOCKS: u64 = 50;
/// The used blocks' speeds must span this much for viscous and Coulomb friction to separate,
/// rad/s (about 100 rpm).
const MIN_SPAN_RAD_S: f64 = 10.0;

/// Why a quantity was not identified.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum NotIdentified {
    /// Too few blocks with the shaft turning (standstill, a stall, or too early).
    TooFewSamples {
        /// Blocks with the shaft turning.
        blocks: u64,
    },
    /// The shaft turned at too narrow a range of speeds to tell Coulomb from viscous friction.
    NarrowSpeedRange {
        /// Span of the turning blocks' speeds, rad/s.
        span_rad_s: f64,
    },
    /// The normal equations are singular or the fit is not finite.
    Degenerate,
    /// No viscous friction was seen, so no efficiency follows from it.
    NoViscousFriction,
    /// The efficiency implied by the viscous friction lies outside 0-100 %.
    EfficiencyOutOfRange {
        /// The implied value, %.
        implied_pct: f64,
    },
    /// The drive gives no torque current, so Kt I is no torque and no friction law follows.
    NoTorqueCurrent,
    /// The trace is judged against a fitted unit model, which is in current, not in friction
    /// terms.
    UnitModel,
}

impl fmt::Display for NotIdentified {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Self::TooFewSamples { blocks } => {
                write!(f, "shaft turning in only {blocks} ms (standstill or stall); {MIN_BLOCKS} ms needed")
            }
            Self::NarrowSpeedRange { span_rad_s } => write!(
                f,
                "speeds span only {span_rad_s:.1} rad/s; {MIN_SPAN_RAD_S} rad/s needed to tell Coulomb from viscous friction"
            ),
            Self::Degenerate => f.write_str("the data do not determine the friction law"),
            Self::NoViscousFriction => f.write_str("no viscous friction seen (a seized or jammed contact?)"),
            Self::EfficiencyOutOfRange { implied_pct } => {
                write!(f, "implied efficiency {implied_pct:.0} % is outside 0-100 %")
            }
            Self::NoTorqueCurrent => f.write_str("the drive gives no torque current"),
            Self::UnitModel => f.write_str("a fitted unit model is in current, not in friction terms"),
        }
    }
}

impl NotIdentified {
    /// A few words for narrow displays.
    pub fn short(&self) -> &'static str {
        match self {
            Self::TooFewSamples { .. } => "not turning",
            Self::NarrowSpeedRange { .. } => "one speed only",
            Self::Degenerate => "undetermined",
            Self::NoViscousFriction => "no viscous part",
            Self::EfficiencyOutOfRange { .. } => "out of 0-100 %",
            Self::NoTorqueCurrent => "no torque current",
            Self::UnitModel => "unit model",
        }
    }

    /// A short machine-readable name of the reason (CSV cells, JSON).
    pub fn code(&self) -> &'static str {
        match self {
            Self::TooFewSamples { .. } => "too_few_samples",
            Self::NarrowSpeedRange { .. } => "narrow_speed_range",
            Self::Degenerate => "degenerate",
            Self::NoViscousFriction => "no_viscous_friction",
            Self::EfficiencyOutOfRange { .. } => "efficiency_out_of_range",
            Self::NoTorqueCurrent => "no_torque_current",
            Self::UnitModel => "unit_model",
        }
    }
}

/// Identified friction at the motor shaft with standard errors; every field finite and every
/// coefficient and standard error non-negative.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct FrictionEstimate {
    /// Coulomb level a, N m.
    pub coulomb_nm: f64,
    /// Viscous coefficient b, N m s/rad.
    pub viscous_nm_s_per_rad: f64,
    /// Stribeck excess s over the Coulomb level at standstill, N m.
    pub stribeck_nm: f64,
    /// Stribeck speed w_s of the best fit, rad/s.
    pub stribeck_speed_rad_s: f64,
    /// Standard error of a, N m.
    pub coulomb_se_nm: f64,
    /// Standard error of b, N m s/rad.
    pub viscous_se_nm_s_per_rad: f64,
    /// Standard error of s, N m.
    pub stribeck_se_nm: f64,
    /// Residual rms, N m.
    pub residual_rms_nm: f64,
    /// Blocks used.
    pub blocks: u64,
    /// Fastest block used, rad/s.
    pub max_speed_rad_s: f64,
}

/// An efficiency estimate with its standard error, fractions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EfficiencyEstimate {
    /// eta / load factor, 0-1.
    pub efficiency: f64,
    /// Its standard error, >= 0.
    pub se: f64,
}

/// One coefficient of an identified friction law with its standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// What it is, as reports name it.
    pub name: &'static str,
    /// Its value, in `unit`.
    pub value: f64,
    /// Its standard error, in `unit`.
    pub se: f64,
    /// The unit of both.
    pub unit: &'static str,
    /// Decimals that show its resolution in reports.
    pub decimals: usize,
}

impl Term {
    /// Whether the data determine it: a standard error larger than the value itself says the
    /// term could as well be zero.
    pub fn identified(&self) -> bool {
        self.se <= self.value.abs()
    }
}

impl FrictionEstimate {
    /// The law's three coefficients, Coulomb, viscous and Stribeck, each with the rule that
    /// says whether it is identified.
    pub fn terms(&self) -> [Term; 3] {
        [
            Term {
                name: "Coulomb",
                value: self.coulomb_nm,
                se: self.coulomb_se_nm,
                unit: "N m",
                decimals: 3,
            },
            Term {
                name: "viscous",
                value: self.viscous_nm_s_per_rad,
                se: self.viscous_se_nm_s_per_rad,
                unit: "N m s/rad",
                decimals: 5,
            },
            Term {
                name: "Stribeck",
                value: self.stribeck_nm,
                se: self.stribeck_se_nm,
                unit: "N m",
                decimals: 3,
            },
        ]
    }

    /// Friction torque the estimate predicts at |speed| `w` (rad/s), N m.
    pub fn torque_nm(&self, w: f64) -> f64 {
        self.coulomb_nm
            + self.viscous_nm_s_per_rad * w
            + self.stribeck_nm * (-w / self.stribeck_speed_rad_s).exp()
    }

    /// Share of the Coulomb level in the friction at the fastest speed seen, 0-1: small for a
    /// free screw (its friction is viscous), large once a contact sticks near breakaway (jam
    /// onset). Efficiency and load factor scale both parts alike and divide out.
    pub fn coulomb_fraction(&self) -> f64 {
        let total = self.torque_nm(self.max_speed_rad_s);
        if total > 0.0 { (self.coulomb_nm / total).clamp(0.0, 1.0) } else { 0.0 }
    }

    /// Mechanical efficiency implied by the viscous coefficient against the nominal screw's
    /// (`reference_viscous`, N m s/rad at 100 %). A load factor is indistinguishable from an
    /// efficiency loss here: this estimates eta / load factor.
    pub fn efficiency(&self, reference_viscous: f64) -> Result<EfficiencyEstimate, NotIdentified> {
        if self.viscous_nm_s_per_rad <= 0.0 {
            return Err(NotIdentified::NoViscousFriction);
        }
        let eta = reference_viscous / self.viscous_nm_s_per_rad;
        if !eta.is_finite() || eta <= 0.0 || eta > 1.0 {
            return Err(NotIdentified::EfficiencyOutOfRange { implied_pct: 100.0 * eta });
        }
        Ok(EfficiencyEstimate {
            efficiency: eta,
            se: eta * self.viscous_se_nm_s_per_rad / self.viscous_nm_s_per_rad,
        })
    }
}

/// Viscous friction at the motor of the nominal healthy screw (angles 39/39 deg) at 100 %
/// efficiency and no load factor, N m s/rad: the yardstick of the efficiency estimate.
pub fn reference_viscous_nm_s_per_rad() -> f64 {
    use crate::model::ballscrew::{Ballscrew, Condition};
    let p = crate::model::params::Params::default();
    let c = Condition {
        contact_angle_nut_rad: 39f64.to_radians(),
        contact_angle_screw_rad: 39f64.to_radians(),
        efficiency: 1.0,
        load_factor: 1.0,
        ..Condition::from_params(&p.ballscrew)
    };
    Ballscrew::new(&p.ballscrew, &p.friction, &c).motor_friction_law().viscous_nm_s_per_rad
}

/// Least-squares accumulator: allocation-free, one update per block.
#[derive(Debug, Clone)]
pub struct FrictionIdentifier {
    kt: f64,
    inertia: f64,
    ts: f64,
    /// Samples per block.
    per_block: u32,
    block_s: f64,
    in_block: u32,
    sum_speed: f64,
    sum_iq: f64,
    /// The last three blocks' (mean speed, mean Iq), oldest first.
    blocks: [(f64, f64); 3],
    filled: usize,
    /// The normal equations' sums over the blocks, for the regressors x = (1, w, e_k) with
    /// e_k = exp(-w / w_k) and the target y: those without e_k, shared by every candidate
    /// Stribeck speed w_k, as (sum w, sum w^2, sum y, sum w y) ...
    common: [f64; 4],
    /// ... and per candidate (sum e, sum w e, sum e^2, sum e y).
    per_speed: [[f64; 4]; 6],
    yty: f64,
    n: u64,
    min_w: f64,
    max_w: f64,
}

impl FrictionIdentifier {
    /// An identifier for a drive with torque constant `kt` (N m/A) and inertia `inertia`
    /// (kg m^2), fed every `ts` (s).
    pub fn new(kt: f64, inertia: f64, ts: f64) -> Self {
        let per_block = ((BLOCK_S / ts).round() as u32).max(1);
        Self {
            kt,
            inertia,
            ts,
            per_block,
            block_s: f64::from(per_block) * ts,
            in_block: 0,
            sum_speed: 0.0,
            sum_iq: 0.0,
            blocks: [(0.0, 0.0); 3],
            filled: 0,
            common: [0.0; 4],
            per_speed: [[0.0; 4]; 6],
            yty: 0.0,
            n: 0,
            min_w: f64::INFINITY,
            max_w: 0.0,
        }
    }

    /// Forgets every sample (a new start).
    pub fn reset(&mut self) {
        *self = Self::new(self.kt, self.inertia, self.ts);
    }

    /// Takes one sample: measured speed (rad/s) and measured Iq (A).
    #[inline(always)]
    pub fn push(&mut self, speed: f64, iq: f64) {
        self.sum_speed += speed;
        self.sum_iq += iq;
        self.in_block += 1;
        if self.in_block >= self.per_block {
            self.end_block();
        }
    }

    /// Closes the block the last sample completed: once every `per_block` samples, so out of
    /// the loop that sums them.
    #[inline(never)]
    fn end_block(&mut self) {
        let k = f64::from(self.per_block);
        let block = (self.sum_speed / k, self.sum_iq / k);
        (self.in_block, self.sum_speed, self.sum_iq) = (0, 0.0, 0.0);
        self.blocks = [self.blocks[1], self.blocks[2], block];
        self.filled = (self.filled + 1).min(3);
        if self.filled == 3 {
            self.fit_block();
        }
    }

    /// Adds the middle of the last three blocks to the normal equations.
    #[inline]
    fn fit_block(&mut self) {
        let [(w0, _), (w_mid, iq_mid), (w2, _)] = self.blocks;
        let w = w_mid.abs();
        // A reversal inside the window has no single friction direction.
        if w < MIN_SPEED_RAD_S || w0 * w2 <= 0.0 {
            return;
        }
        let accel = (w2 - w0) / (2.0 * self.block_s);
        let y = (self.kt * iq_mid - self.inertia * accel) * w_mid.signum();
        if !y.is_finite() {
            return;
        }
        for (sums, x) in self.common.iter_mut().zip([w, w * w, y, w * y]) {
            *sums += x;
        }
        for (sums, ws) in self.per_speed.iter_mut().zip(STRIBECK_SPEEDS_RAD_S) {
            // Far above the Stribeck speed the term is below 1e-13: zero, without the call.
            let r = w / ws;
            let e = if r < 30.0 { exp_neg(r) } else { 0.0 };
            for (sum, x) in sums.iter_mut().zip([e, w * e, e * e, e * y]) {
                *sum += x;
            }
        }
        self.yty += y * y;
        self.n += 1;
        self.min_w = self.min_w.min(w);
        self.max_w = self.max_w.max(w);
    }

    /// Blocks used so far.
    pub fn blocks(&self) -> u64 {
        self.n
    }

    /// The best constrained fit so far, or why there is none.
    pub fn estimate(&self) -> Result<FrictionEstimate, NotIdentified> {
        if self.n < MIN_BLOCKS {
            return Err(NotIdentified::TooFewSamples { blocks: self.n });
        }
        let span = self.max_w - self.min_w;
        if span < MIN_SPAN_RAD_S {
            return Err(NotIdentified::NarrowSpeedRange { span_rad_s: span });
        }
        let mut best: Option<FrictionEstimate> = None;
        let [s_w, s_ww, s_y, s_wy] = self.common;
        let n = self.n as f64;
        for (&[s_e, s_we, s_ee, s_ey], &ws) in self.per_speed.iter().zip(STRIBECK_SPEEDS_RAD_S.iter()) {
            let xtx = Matrix3::new(n, s_w, s_e, s_w, s_ww, s_we, s_e, s_we, s_ee);
            let xty = Vector3::new(s_y, s_wy, s_ey);
            let (beta, rss) = nonnegative_fit(&xtx, &xty, self.yty);
            let Some(inv) = xtx.try_inverse() else {
                continue;
            };
            let dof = (self.n as f64 - 3.0).max(1.0);
            let sigma2 = rss / dof;
            let se = |i: usize| (sigma2 * inv[(i, i)]).max(0.0).sqrt();
            let e = FrictionEstimate {
                coulomb_nm: beta[0],
                viscous_nm_s_per_rad: beta[1],
                stribeck_nm: beta[2],
                stribeck_speed_rad_s: ws,
                coulomb_se_nm: se(0),
                viscous_se_nm_s_per_rad: se(1),
                stribeck_se_nm: se(2),
                residual_rms_nm: (rss / self.n as f64).sqrt(),
                blocks: self.n,
                max_speed_rad_s: self.max_w,
            };
            let finite = [e.coulomb_se_nm, e.viscous_se_nm_s_per_rad, e.stribeck_se_nm, e.residual_rms_nm]
                .iter()
                .chain(beta.iter())
                .all(|v| v.is_finite());
            if finite && best.is_none_or(|b| e.residual_rms_nm < b.residual_rms_nm) {
                best = Some(e);
            }
        }
        best.ok_or(NotIdentified::Degenerate)
    }
}

/// Least squares with every coefficient >= 0 from the normal equations: the unconstrained fit
/// on each subset of free coefficients (the rest held at 0), keeping the feasible one of least
/// residual, which is the constrained optimum. Returns the coefficients and the residual sum
/// of squares.
fn nonnegative_fit(xtx: &Matrix3<f64>, xty: &Vector3<f64>, yty: f64) -> (Vector3<f64>, f64) {
    let mut best: Option<(Vector3<f64>, f64)> = None;
    for mask in 1u8..8 {
        let Some(beta) = solve_subset(xtx, xty, mask) else {
            continue;
        };
        if beta.iter().any(|&b| b < 0.0) {
            continue;
        }
        let rss = (yty - 2.0 * beta.dot(xty) + (beta.transpose() * xtx * beta)[0]).max(0.0);
        if best.is_none_or(|(_, r)| rss < r) {
            best = Some((beta, rss));
        }
    }
    // All coefficients at zero is always feasible.
    best.unwrap_or((Vector3::zeros(), yty.max(0.0)))
}

/// The unconstrained fit on the coefficients whose bits are set in `mask`, the others at 0,
/// or `None` if singular.
fn solve_subset(xtx: &Matrix3<f64>, xty: &Vector3<f64>, mask: u8) -> Option<Vector3<f64>> {
    let mut beta = Vector3::zeros();
    let mut idx = [0usize; 3];
    let mut len = 0;
    for i in 0..3 {
        if mask & (1 << i) != 0 {
            idx[len] = i;
            len += 1;
        }
    }
    match idx[..len] {
        [i] => {
            let d = xtx[(i, i)];
            if d <= 0.0 {
                return None;
            }
            beta[i] = xty[i] / d;
        }
        [i, j] => {
            let m = nalgebra::Matrix2::new(xtx[(i, i)], xtx[(i, j)], xtx[(j, i)], xtx[(j, j)]);
            let b = m.try_inverse()? * nalgebra::Vector2::new(xty[i], xty[j]);
            (beta[i], beta[j]) = (b.x, b.y);
        }
        _ => beta = xtx.try_inverse()? * xty,
    }
    Some(beta)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds a ramp at 100 rad/s^2 to `top` rad/s then a hold, `ts` apart, with `truth` the
    /// friction law.
    fn feed(truth: impl Fn(f64) -> f64, top: f64, secs: f64) -> FrictionIdentifier {
        let (kt, j, ts) = (1.6, 0.01, 1e-4);
        let mut id = FrictionIdentifier::new(kt, j, ts);
        for k in 0..(secs / ts) as u32 {
            let t = f64::from(k) * ts;
            let w = (t * 100.0).min(top);
            let accel = if w < top { 100.0 } else { 0.0 };
            id.push(w, (truth(w) + j * accel) / kt);
        }
        id
    }

    #[test]
    fn recovers_a_synthetic_law() {
        let id = feed(|w| 0.3 + 0.02 * w + 2.0 * (-w / 5.0).exp(), 200.0, 5.0);
        let e = id.estimate().unwrap();
        assert_eq!(e.stribeck_speed_rad_s, 5.0);
        assert!((e.coulomb_nm - 0.3).abs() < 1e-2, "{e:?}");
        assert!((e.viscous_nm_s_per_rad - 0.02).abs() < 1e-4);
        assert!((e.stribeck_nm - 2.0).abs() < 0.1);
        // Coulomb share at 200 rad/s: 0.3 / (0.3 + 4) by hand.
        assert!((e.coulomb_fraction() - 0.3 / 4.3).abs() < 0.01);
    }

    #[test]
    fn a_law_without_coulomb_level_is_fitted_at_the_bound_not_below_it() {
        // A purely viscous law slightly perturbed downwards at low speed would pull an
        // unconstrained Coulomb level negative; the constrained fit holds it at zero.
        let id = feed(|w| 0.02 * w - 0.05 * (-w / 3.0).exp(), 200.0, 5.0);
        let e = id.estimate().unwrap();
        assert!(e.coulomb_nm >= 0.0 && e.stribeck_nm >= 0.0 && e.viscous_nm_s_per_rad > 0.0, "{e:?}");
        assert!(e.coulomb_se_nm >= 0.0 && e.viscous_se_nm_s_per_rad >= 0.0 && e.stribeck_se_nm >= 0.0);
    }

    #[test]
    fn standstill_and_constant_speed_are_not_identified() {
        let still = feed(|_| 0.0, 0.0, 2.0);
        assert!(matches!(still.estimate(), Err(NotIdentified::TooFewSamples { blocks: 0 })));
        // Only a steady speed (no ramp seen): Coulomb and viscous cannot be told apart.
        let (kt, ts) = (1.6, 1e-4);
        let mut id = FrictionIdentifier::new(kt, 0.01, ts);
        for _ in 0..20_000 {
            id.push(150.0, 3.0 / kt);
        }
        assert!(matches!(id.estimate(), Err(NotIdentified::NarrowSpeedRange { .. })), "{:?}", id.estimate());
    }

    #[test]
    fn efficiency_is_valid_or_not_identified() {
        let e = FrictionEstimate {
            viscous_nm_s_per_rad: 0.05,
            viscous_se_nm_s_per_rad: 0.001,
            ..Default::default()
        };
        let ok = e.efficiency(0.04).unwrap();
        assert!((ok.efficiency - 0.8).abs() < 1e-12 && (ok.se - 0.016).abs() < 1e-12);
        assert_eq!(e.efficiency(0.06), Err(NotIdentified::EfficiencyOutOfRange { implied_pct: 120.0 }));
        let zero = FrictionEstimate::default();
        assert_eq!(zero.efficiency(0.04), Err(NotIdentified::NoViscousFriction));
    }
}
