//! Live features and health class from samples as the twin produces them: the dashboard calls
//! [`LiveClassifier::push`] every sample and reads [`LiveClassifier::state`] every frame.
//!
//! Features follow the paper, from what the drive measures: the demand speed of the current
//! plateau and the peak Iq over the last second of it (the largest 20 ms mean, as in the
//! dataset), once the demand has been constant for the settling time. Off a plateau
//! (standstill, ramps) no class is given. Allocation-free per sample.
//!
//! Unlike the paper's protocol the features are the logarithms of speed and current,
//! standardised: on a training set whose speeds cover the envelope continuously, raw [rpm, A]
//! distances are all rpm (the nearest neighbours of a jammed actuator would be healthy ones a
//! few rpm away), and on a linear current scale the 2 A of a 500 rpm plateau would be resolved
//! ten times more coarsely, relative to its size, than the 20 A of a fault. Friction grows
//! about in proportion to speed and efficiency divides it, so equal steps in log current are
//! equal steps in efficiency at any speed.

use crate::analysis::peak::STEADY_BLOCK_S;
use crate::health::classify::dataset::Row;
use crate::health::classify::knn::{FeatureMap, Knn, Prediction, TieRule};
use crate::health::features::class::HealthClass;
use crate::health::features::extractor::Identification;
use crate::health::features::identify::{FrictionIdentifier, reference_viscous_nm_s_per_rad};
use serde::Serialize;

/// The demand must hold this long before features count as steady, s (the paper's 1 s).
const SETTLE_S: f64 = 1.0;
/// The peak is taken over this many 20 ms means: the last second.
const BLOCKS: usize = 50;
/// Demand changes smaller than this (rad/s) do not end a plateau.
const PLATEAU_TOL_RAD_S: f64 = 1e-6;
/// Plateaus slower than this (rad/s) are treated as standstill.
const MIN_SPEED_RAD_S: f64 = 10.0;
/// The class is refreshed this often, s.
const UPDATE_S: f64 = 0.1;
/// A query this far (in training standard deviations) from every training point is flagged.
pub const OUTSIDE_DISTANCE: f64 = 0.3;

/// Smallest current the logarithm is taken of, A: a plateau drawing less is at the noise floor.
const MIN_IQ_A: f64 = 0.01;

/// The classifier's features: ln(rpm) and ln(peak Iq in A).
fn log_features(rpm: f64, peak_iq_a: f64) -> [f64; 2] {
    [rpm.max(1.0).ln(), peak_iq_a.max(MIN_IQ_A).ln()]
}

/// What the live classifier knows now.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct LiveState {
    /// Demand speed of the current plateau, rpm (0 off a plateau).
    pub rpm: f64,
    /// Peak Iq over the last second of the plateau (largest 20 ms mean), A.
    pub peak_iq_a: f64,
    /// The demand has been steady for the settling time.
    pub steady: bool,
    /// Class and votes, when steady.
    pub prediction: Option<Prediction>,
    /// Distance to the nearest training point in training standard deviations.
    pub nearest_std: f64,
    /// The operating point is far from every training point: the class is not to be trusted.
    pub outside_training: bool,
    /// Friction and the efficiency it implies, identified since the motor last started.
    pub identification: Identification,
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
    reference_viscous: f64,
    ts: f64,
    demand: f64,
    plateau_s: f64,
    /// Means of the last [`BLOCKS`] 20 ms blocks (NEG_INFINITY: none yet), a ring.
    blocks: [f64; BLOCKS],
    block: usize,
    block_len: u32,
    in_block: u32,
    block_sum: f64,
    every: u32,
    since_update: u32,
    state: LiveState,
}

impl LiveClassifier {
    /// A classifier trained on `rows` (standardised [rpm, peak steady Iq], `k` neighbours) for
    /// samples `ts` (s) apart of a drive with torque constant `kt` (N m/A) and inertia
    /// `inertia` (kg m^2), the last two for the friction identification. Rows without a
    /// steady-state peak are left out; `rows` must hold at least one with it.
    pub fn new(rows: &[Row], k: usize, tie: TieRule, ts: f64, kt: f64, inertia: f64) -> Self {
        let (x, y): (Vec<Vec<f64>>, Vec<HealthClass>) = rows
            .iter()
            .filter_map(|r| r.peak_iq_steady_a.map(|iq| (log_features(r.demand_rpm, iq).to_vec(), r.class)))
            .unzip();
        Self {
            model: Knn::fit(&x, &y, k, tie, FeatureMap::Standardised),
            scratch: Vec::with_capacity(x.len()),
            identifier: FrictionIdentifier::new(kt, inertia, ts),
            reference_viscous: reference_viscous_nm_s_per_rad(),
            ts,
            demand: 0.0,
            plateau_s: 0.0,
            blocks: [f64::NEG_INFINITY; BLOCKS],
            block: 0,
            block_len: ((STEADY_BLOCK_S / ts).round() as u32).max(1),
            in_block: 0,
            block_sum: 0.0,
            every: ((UPDATE_S / ts).round() as u32).max(1),
            since_update: 0,
            state: LiveState::default(),
        }
    }

    /// A classifier for a drive with parameters `p` sampled `ts` s apart (its torque constant
    /// and inertia), trained on `rows` with the dashboard's settings (5 neighbours, MATLAB's
    /// tie rule).
    pub fn for_drive(rows: &[Row], p: &crate::model::params::Params, ts: f64) -> Self {
        let inertia = crate::model::mechanics::total_inertia_kg_m2(&p.motor, &p.ballscrew);
        Self::new(rows, 5, TieRule::Smallest, ts, p.motor.torque_constant_nm_per_a(), inertia)
    }

    /// The latest state.
    pub fn state(&self) -> &LiveState {
        &self.state
    }

    /// Takes one sample: speed demand (rad/s), measured speed (rad/s) and measured Iq (A).
    #[inline]
    pub fn push(&mut self, speed_ref: f64, speed: f64, iq: f64) {
        // A start from standstill begins a new identification.
        if self.demand == 0.0 && speed_ref != 0.0 {
            self.identifier.reset();
        }
        self.identifier.push(speed, iq);
        if (speed_ref - self.demand).abs() > PLATEAU_TOL_RAD_S {
            self.demand = speed_ref;
            self.plateau_s = 0.0;
            self.blocks = [f64::NEG_INFINITY; BLOCKS];
            (self.in_block, self.block_sum) = (0, 0.0);
        }
        self.plateau_s += self.ts;
        // Only samples after the settling time count towards the steady peak; retracting, the
        // drive pushes the other way, so the feature is the current against motion.
        if self.plateau_s >= SETTLE_S {
            self.block_sum += iq * self.demand.signum();
            self.in_block += 1;
            if self.in_block == self.block_len {
                self.block = (self.block + 1) % BLOCKS;
                self.blocks[self.block] = self.block_sum / f64::from(self.block_len);
                (self.in_block, self.block_sum) = (0, 0.0);
            }
        }
        self.since_update += 1;
        if self.since_update >= self.every {
            self.since_update = 0;
            self.update();
        }
    }

    fn update(&mut self) {
        let identification = Identification::of(self.identifier.estimate(), self.reference_viscous);
        let base = LiveState { identification, ..LiveState::default() };
        let steady = self.plateau_s >= SETTLE_S + self.ts && self.demand.abs() >= MIN_SPEED_RAD_S;
        let rpm = crate::units::rad_s_to_rpm(self.demand.abs());
        let peak = self.blocks.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if !steady || !peak.is_finite() {
            self.state = LiveState { rpm: if steady { rpm } else { 0.0 }, ..base };
            return;
        }
        let prediction = self.model.predict_into(&log_features(rpm, peak), &mut self.scratch);
        self.state = LiveState {
            rpm,
            peak_iq_a: peak,
            steady: true,
            prediction: Some(prediction),
            nearest_std: prediction.nearest_distance,
            outside_training: prediction.nearest_distance > OUTSIDE_DISTANCE,
            ..base
        };
    }
}
