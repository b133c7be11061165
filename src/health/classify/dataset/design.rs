//! What a dataset is drawn from, and the condition of each of its runs: a balanced design of
//! cells dealt to the runs in a seeded order, each run's condition drawn from its own stream.

use crate::health::features::class::HealthClass;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardUniform};
use serde::{Deserialize, Serialize};

/// The paper's dataset size.
pub const DEFAULT_RUNS: usize = 667;
/// Seed of the shipped dataset.
pub const DEFAULT_SEED: u64 = 2018;
/// The paper's demand speeds, rpm.
pub const PAPER_SPEEDS_RPM: [f64; 3] = [500.0, 1500.0, 3000.0];
/// Unit-to-unit spread of every friction coefficient in the shipped dataset, +- fraction of
/// nominal.
pub const UNIT_SPREAD: f64 = 0.15;
/// The largest unit-to-unit spread a design accepts, +- fraction of nominal: a unit with half
/// or one and a half times the nominal friction is already far outside any catalogue tolerance.
pub const MAX_UNIT_SPREAD: f64 = 0.5;
/// Jam severity of a jam-onset run, drawn uniformly in this range.
pub const JAM_SEVERITY: (f64, f64) = (0.3, 1.0);
/// Lowest and highest demand speed of the envelope set, rpm.
pub const ENVELOPE_RPM: (f64, f64) = (250.0, 3000.0);

/// How a run's condition was drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Subtype {
    /// Healthy: angles 38-40 deg, efficiency 70-80 %.
    Healthy,
    /// Degrading: angles 35-43 deg (at least one outside 38-40), efficiency 70-80 %.
    AngleOffset,
    /// Degrading: angles 35-43 deg, efficiency 35-65 %.
    LowEfficiency,
    /// Faulty, the first sign of jamming: efficiency 15-35 %, contacts still sliding (the
    /// paper's Table 8).
    EfficiencyLoss,
    /// Faulty, jamming under way: efficiency 15-35 % and the relative velocity at one or both
    /// contacts driven towards zero, severity 0.3-1 (the paper's Table 9).
    JamOnset,
}

impl Subtype {
    /// The efficiency range of the subtype, %.
    pub fn efficiency_range_pct(self) -> (f64, f64) {
        match self {
            Subtype::Healthy | Subtype::AngleOffset => (70.0, 80.0),
            Subtype::LowEfficiency => (35.0, 65.0),
            Subtype::EfficiencyLoss | Subtype::JamOnset => (15.0, 35.0),
        }
    }

    /// The contact-angle range of the subtype, deg.
    pub fn angle_range_deg(self) -> (f64, f64) {
        if self == Subtype::Healthy { (38.0, 40.0) } else { (35.0, 43.0) }
    }

    /// The class the subtype belongs to.
    pub fn class(self) -> HealthClass {
        match self {
            Subtype::Healthy => HealthClass::Healthy,
            Subtype::AngleOffset | Subtype::LowEfficiency => HealthClass::Degrading,
            Subtype::EfficiencyLoss | Subtype::JamOnset => HealthClass::Faulty,
        }
    }
}

/// Jammed contact(s) of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JamSite {
    /// No jam.
    None,
    /// Ball-nut contact.
    Nut,
    /// Ball-screw contact.
    Screw,
    /// Both.
    Both,
}

/// How the runs are measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Measurement {
    /// A servo drive's sensors: [`SensorConfig::realistic`].
    #[default]
    Realistic,
    /// Exact currents and speed, as in the paper's simulation.
    Ideal,
}

/// Which demand speeds a dataset covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Speeds {
    /// The paper's 500, 1500 and 3000 rpm.
    Paper,
    /// Drawn uniformly over the operating envelope, 250-3000 rpm (the live classifier's
    /// training set).
    Envelope,
}

/// What a dataset is drawn from: its size, seed, speeds, measurement and unit spread.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// Number of runs.
    pub runs: usize,
    /// Seed of the condition draws.
    pub seed: u64,
    /// Which demand speeds it covers.
    pub speeds: Speeds,
    /// How the runs are measured.
    pub measurement: Measurement,
    /// Unit-to-unit spread of every friction coefficient, +- fraction of nominal (0 to
    /// [`MAX_UNIT_SPREAD`]).
    pub unit_spread: f64,
}

impl Design {
    /// The shipped dataset's design: 667 runs, seed 2018, the paper's speeds, realistic
    /// measurement, +-15 % units.
    pub const SHIPPED: Self = Self {
        runs: DEFAULT_RUNS,
        seed: DEFAULT_SEED,
        speeds: Speeds::Paper,
        measurement: Measurement::Realistic,
        unit_spread: UNIT_SPREAD,
    };
}

/// A unit's own friction: multipliers on the nominal coefficients, each within
/// 1 +- [`Design::unit_spread`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct UnitFriction {
    /// On the ball-nut viscous coefficient.
    pub viscous_nut: f64,
    /// On the ball-screw viscous coefficient.
    pub viscous_screw: f64,
    /// On the ball-nut breakaway force (and its Stribeck fall).
    pub breakaway_nut: f64,
    /// On the ball-screw breakaway force (and its Stribeck fall).
    pub breakaway_screw: f64,
    /// On the pre-load drag.
    pub preload: f64,
    /// On both contacts' Stribeck velocities.
    pub stribeck_speed: f64,
}

impl UnitFriction {
    /// The nominal unit.
    pub const NOMINAL: Self = Self {
        viscous_nut: 1.0,
        viscous_screw: 1.0,
        breakaway_nut: 1.0,
        breakaway_screw: 1.0,
        preload: 1.0,
        stribeck_speed: 1.0,
    };
}

/// The condition of one run, in file units (rpm, degrees, percent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunCondition {
    /// Run index.
    pub run: usize,
    /// True health state.
    pub class: HealthClass,
    /// How it was drawn.
    pub subtype: Subtype,
    /// Demand speed, rpm.
    pub rpm: f64,
    /// Ball-nut contact angle, deg.
    pub bn_deg: f64,
    /// Ball-screw contact angle, deg.
    pub bs_deg: f64,
    /// Mechanical efficiency, %.
    pub efficiency_pct: f64,
    /// Load factor (1.2 with the external load).
    pub load_factor: f64,
    /// Jammed contact(s).
    pub jam: JamSite,
    /// Jam severity, 0-1.
    pub jam_severity: f64,
    /// The unit's friction coefficients.
    pub unit: UnitFriction,
    /// How it is measured.
    pub measurement: Measurement,
    /// Seed of its sensor noise.
    pub noise_seed: u64,
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    let u: f64 = StandardUniform.sample(rng);
    lo + (hi - lo) * u
}

/// Rounds to 0.01 so that conditions print exactly.
fn r2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// Rounds a unit factor to 0.001.
fn r3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// The order in which the balanced design's cells are dealt to the runs: a seeded shuffle, so
/// that the run index is independent of the class.
fn cell_order(runs: usize, seed: u64) -> Vec<usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // Stream u64::MAX is no run's: the runs use streams 0, 1, 2, ...
    rng.set_stream(u64::MAX);
    let mut order: Vec<usize> = (0..runs).collect();
    for i in (1..runs).rev() {
        let u: f64 = StandardUniform.sample(&mut rng);
        order.swap(i, ((u * (i + 1) as f64) as usize).min(i));
    }
    order
}

/// The conditions of a dataset drawn from `design`.
pub fn conditions(design: &Design) -> Vec<RunCondition> {
    conditions_of_runs(design, 0..design.runs)
}

/// The conditions of runs `runs` of a dataset drawn from `design`: each as in the whole
/// dataset (the cells are dealt over all its runs).
pub fn conditions_of_runs(design: &Design, runs: std::ops::Range<usize>) -> Vec<RunCondition> {
    let order = cell_order(design.runs, design.seed);
    runs.map(|i| condition_of(i, order[i], design)).collect()
}

/// The condition of run `i` of the shipped design with `runs` runs seeded with `seed`.
pub fn condition(i: usize, runs: usize, seed: u64) -> RunCondition {
    let design = Design { runs, seed, ..Design::SHIPPED };
    condition_of(i, cell_order(runs, seed)[i], &design)
}

/// Run `i` placed in design cell `cell`: class = cell mod 3, speed = (cell div 3) mod 3,
/// load = (cell div 9) mod 2; r = cell div 18 picks the subtype: a third of the Degrading
/// runs are angle offsets at 70-80 % (r mod 3 = 0; the paper "also tested" them beside its
/// main degraded state, 35-65 %), half the Faulty runs are jam onsets (r odd).
fn condition_of(i: usize, cell: usize, design: &Design) -> RunCondition {
    let Design { seed, speeds, measurement, unit_spread, .. } = *design;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(i as u64);
    let class = HealthClass::ALL[cell % 3];
    let rpm = match speeds {
        Speeds::Paper => PAPER_SPEEDS_RPM[(cell / 3) % 3],
        Speeds::Envelope => uniform(&mut rng, ENVELOPE_RPM.0, ENVELOPE_RPM.1).round(),
    };
    let load_factor = if (cell / 9) % 2 == 1 { 1.2 } else { 1.0 };
    let r = cell / 18;
    let subtype = match class {
        HealthClass::Healthy => Subtype::Healthy,
        HealthClass::Degrading if r.is_multiple_of(3) => Subtype::AngleOffset,
        HealthClass::Degrading => Subtype::LowEfficiency,
        HealthClass::Faulty if r % 2 == 1 => Subtype::JamOnset,
        HealthClass::Faulty => Subtype::EfficiencyLoss,
    };
    let (a0, a1) = subtype.angle_range_deg();
    let (e0, e1) = subtype.efficiency_range_pct();
    let (mut bn, mut bs) = (uniform(&mut rng, a0, a1), uniform(&mut rng, a0, a1));
    let eff = uniform(&mut rng, e0, e1);
    // An angle-offset actuator has at least one angle outside the healthy band.
    let healthy_band = |a: f64| (38.0..=40.0).contains(&r2(a));
    while subtype == Subtype::AngleOffset && healthy_band(bn) && healthy_band(bs) {
        bn = uniform(&mut rng, a0, a1);
        bs = uniform(&mut rng, a0, a1);
    }
    let (jam, jam_severity) = if subtype == Subtype::JamOnset {
        let site =
            [JamSite::Nut, JamSite::Screw, JamSite::Both][(uniform(&mut rng, 0.0, 3.0) as usize).min(2)];
        (site, r2(uniform(&mut rng, JAM_SEVERITY.0, JAM_SEVERITY.1)))
    } else {
        (JamSite::None, 0.0)
    };
    let mut factor = || r3(uniform(&mut rng, 1.0 - unit_spread, 1.0 + unit_spread));
    let unit = UnitFriction {
        viscous_nut: factor(),
        viscous_screw: factor(),
        breakaway_nut: factor(),
        breakaway_screw: factor(),
        preload: factor(),
        stribeck_speed: factor(),
    };
    let noise_seed = rng.next_u64();
    RunCondition {
        run: i,
        class,
        subtype,
        rpm,
        bn_deg: r2(bn),
        bs_deg: r2(bs),
        efficiency_pct: r2(eff),
        load_factor,
        jam,
        jam_severity,
        unit,
        measurement,
        noise_seed,
    }
}
