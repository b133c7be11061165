//! Live features and health class from samples as the twin produces them: the dashboard calls
//! [`LiveClassifier::push`] every sample and reads [`LiveClassifier::state`] every frame.
//!
//! Features follow the paper: the demand speed of the current plateau and the peak Iq over the
//! last second of it, once the demand has been constant for the settling time. Off a plateau
//! (standstill, ramps) no class is given. Allocation-free per sample.
//!
//! Unlike the paper's protocol the two features are standardised: on a training set whose
//! speeds cover the envelope continuously, raw [rpm, A] distances are all rpm, and the nearest
//! neighbours of a jammed actuator would be healthy ones a few rpm away.

use super::dataset::Row;
use super::health::HealthClass;
use super::identify::{FrictionEstimate, FrictionIdentifier, reference_viscous_nm_s_per_rad};
use super::knn::{Knn, Prediction, TieRule};
use serde::Serialize;

/// The demand must hold this long before features count as steady, s (the paper's 1 s).
const SETTLE_S: f64 = 1.0;
/// Peak Iq is taken over this many blocks ...
const BLOCKS: usize = 10;
/// ... of this length each, s: a sliding maximum over the last second.
const BLOCK_S: f64 = 0.1;
/// Demand changes smaller than this (rad/s) do not end a plateau.
const PLATEAU_TOL_RAD_S: f64 = 1e-6;
/// Plateaus slower than this (rad/s) are treated as standstill.
const MIN_SPEED_RAD_S: f64 = 10.0;
/// A query this far (in training standard deviations) from every training point is flagged.
pub const OUTSIDE_DISTANCE: f64 = 0.3;

/// What the live classifier knows now.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct LiveState {
    /// Demand speed of the current plateau, rpm (0 off a plateau).
    pub rpm: f64,
    /// Peak Iq over the last second of the plateau, A.
    pub peak_iq_a: f64,
    /// The demand has been steady for the settling time.
    pub steady: bool,
    /// Class and votes, when steady.
    pub prediction: Option<Prediction>,
    /// Distance to the nearest training point in training standard deviations.
    pub nearest_std: f64,
    /// The operating point is far from every training point: the class is not to be trusted.
    pub outside_training: bool,
    /// Friction identified since the motor last started, when the data determine it.
    pub friction: Option<FrictionEstimate>,
    /// Efficiency implied by the identified viscous friction (eta / load factor), %.
    pub efficiency_est_pct: Option<f64>,
}

impl LiveState {
    /// The live class, if any.
    pub fn class(&self) -> Option<HealthClass> {
        self.prediction.map(|p| p.class)
    }
}

/// Streaming feature extractor and k-NN classifier.
#[derive(Debug, Clone)]
pub struct LiveClassifier {
    model: Knn,
    /// Distance buffer of the k-NN search, reused so that classifying allocates nothing.
    scratch: Vec<(f64, usize)>,
    identifier: FrictionIdentifier,
    fresh_identifier: FrictionIdentifier,
    reference_viscous: f64,
    ts: f64,
    demand: f64,
    plateau_s: f64,
    blocks: [f64; BLOCKS],
    block: usize,
    in_block_s: f64,
    every: u32,
    since_update: u32,
    state: LiveState,
}

impl LiveClassifier {
    /// A classifier trained on `rows` (standardised [rpm, peak steady Iq], `k` neighbours) for
    /// samples `ts` (s) apart of a drive with torque constant `kt` (N m/A) and inertia
    /// `inertia` (kg m^2), the last two for the friction identification.
    pub fn new(rows: &[Row], k: usize, tie: TieRule, ts: f64, kt: f64, inertia: f64) -> Self {
        let x: Vec<Vec<f64>> = rows.iter().map(|r| vec![r.rpm, r.peak_iq_steady_a]).collect();
        let y: Vec<HealthClass> = rows.iter().map(|r| r.class).collect();
        let identifier = FrictionIdentifier::new(kt, inertia, ts);
        Self {
            model: Knn::fit(&x, &y, k, tie, true),
            scratch: Vec::with_capacity(rows.len()),
            fresh_identifier: identifier.clone(),
            identifier,
            reference_viscous: reference_viscous_nm_s_per_rad(),
            ts,
            demand: 0.0,
            plateau_s: 0.0,
            blocks: [f64::NEG_INFINITY; BLOCKS],
            block: 0,
            in_block_s: 0.0,
            // Classify ten times a second: plenty for a display, cheap for the loop.
            every: ((BLOCK_S / ts).round() as u32).max(1),
            since_update: 0,
            state: LiveState::default(),
        }
    }

    /// A classifier for `twin`'s drive (its sample time, torque constant and inertia), trained
    /// on `rows` with the dashboard's settings (5 neighbours, MATLAB's tie rule).
    pub fn for_twin(rows: &[Row], twin: &crate::twin::Twin) -> Self {
        let p = twin.params();
        let inertia = crate::model::mechanics::total_inertia_kg_m2(&p.motor, &p.ballscrew);
        Self::new(
            rows,
            5,
            TieRule::Smallest,
            twin.sample_time_s(),
            p.motor.torque_constant_nm_per_a(),
            inertia,
        )
    }

    /// The latest state.
    pub fn state(&self) -> &LiveState {
        &self.state
    }

    /// Takes one sample: demand and measured speed (rad/s) and measured Iq (A).
    #[inline]
    pub fn push(&mut self, speed_ref: f64, speed: f64, iq: f64) {
        // A start from standstill begins a new identification.
        if self.demand == 0.0 && speed_ref != 0.0 {
            self.identifier.clone_from(&self.fresh_identifier);
        }
        self.identifier.push(speed, iq);
        if (speed_ref - self.demand).abs() > PLATEAU_TOL_RAD_S {
            self.demand = speed_ref;
            self.plateau_s = 0.0;
            self.blocks = [f64::NEG_INFINITY; BLOCKS];
            self.in_block_s = 0.0;
        }
        // Retracting, the drive pushes the other way: the feature is the current against motion.
        let iq = iq * self.demand.signum();
        self.plateau_s += self.ts;
        self.in_block_s += self.ts;
        if self.in_block_s >= BLOCK_S {
            self.in_block_s = 0.0;
            self.block = (self.block + 1) % BLOCKS;
            self.blocks[self.block] = f64::NEG_INFINITY;
        }
        // Only samples after the settling time count towards the steady peak.
        if self.plateau_s >= SETTLE_S {
            self.blocks[self.block] = self.blocks[self.block].max(iq);
        }
        self.since_update += 1;
        if self.since_update >= self.every {
            self.since_update = 0;
            self.update();
        }
    }

    fn update(&mut self) {
        let friction = self.identifier.estimate();
        let efficiency_est_pct = friction.map(|f| 100.0 * f.efficiency(self.reference_viscous).0);
        let steady = self.plateau_s >= SETTLE_S + self.ts && self.demand.abs() >= MIN_SPEED_RAD_S;
        let rpm = self.demand.abs() * 30.0 / std::f64::consts::PI;
        let peak = self.blocks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !steady || !peak.is_finite() {
            let rpm = if steady { rpm } else { 0.0 };
            self.state = LiveState { rpm, friction, efficiency_est_pct, ..LiveState::default() };
            return;
        }
        let prediction = self.model.predict_into(&[rpm, peak], &mut self.scratch);
        self.state = LiveState {
            rpm,
            peak_iq_a: peak,
            steady: true,
            prediction: Some(prediction),
            nearest_std: prediction.nearest_distance,
            outside_training: prediction.nearest_distance > OUTSIDE_DISTANCE,
            friction,
            efficiency_est_pct,
        };
    }
}
