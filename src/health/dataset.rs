//! The health-state dataset of the paper's Table 3: many simulated actuators in known states on
//! the paper's cycle, one row of conditions and measured features per run.
//!
//! Composition (docs/dataset.md): a balanced design of cells (class x demand speed x load)
//! dealt to the runs in a seeded random order, so that a run's index says nothing about its
//! class. Within a cell the conditions are drawn from Table 3's ranges by a ChaCha8 stream of
//! the run's own (seed, stream = run index), together with the unit's own friction
//! coefficients (each within +-[`Design::unit_spread`] of nominal, [`UNIT_SPREAD`] by default)
//! and its sensor-noise seed; any row can be regenerated alone and the dataset does not depend
//! on the number of threads.

use super::class::HealthClass;
use super::features::{FeatureExtractor, Features};
use super::identify::{NotIdentified, reference_viscous_nm_s_per_rad};
use crate::analysis::alarms::AlarmMonitor;
use crate::analysis::reproduce::paper_cycle;
use crate::analysis::summary::Windows;
use crate::model::mechanics::total_inertia_kg_m2;
use crate::model::params::Params;
use crate::twin::Twin;
use crate::twin::TwinConfig;
use crate::twin::faults::{Contact, Fault, FaultKind};
use crate::twin::sensors::SensorConfig;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardUniform};
use rayon::prelude::*;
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
pub struct Condition {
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

/// One dataset row: the condition and the features of its run (flat, for CSV). Every column
/// name carries its unit; a feature that was not identified is empty, with the reason beside.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Run index (regenerates the row; carries no information about the class).
    pub run: usize,
    /// True health state.
    pub class: HealthClass,
    /// How it was drawn.
    pub subtype: Subtype,
    /// Demand speed, rpm.
    pub demand_rpm: f64,
    /// Ball-nut contact angle, deg.
    pub bn_deg: f64,
    /// Ball-screw contact angle, deg.
    pub bs_deg: f64,
    /// Mechanical efficiency, %.
    pub efficiency_pct: f64,
    /// Load factor (1.2 with the external load), dimensionless.
    pub load_factor: f64,
    /// Jammed contact(s).
    pub jam_site: JamSite,
    /// Jam severity, 0-1.
    pub jam_severity: f64,
    /// Unit friction: multiplier on the ball-nut viscous coefficient.
    pub unit_viscous_nut_factor: f64,
    /// Unit friction: multiplier on the ball-screw viscous coefficient.
    pub unit_viscous_screw_factor: f64,
    /// Unit friction: multiplier on the ball-nut breakaway force.
    pub unit_breakaway_nut_factor: f64,
    /// Unit friction: multiplier on the ball-screw breakaway force.
    pub unit_breakaway_screw_factor: f64,
    /// Unit friction: multiplier on the pre-load drag.
    pub unit_preload_factor: f64,
    /// Unit friction: multiplier on the Stribeck velocities.
    pub unit_stribeck_speed_factor: f64,
    /// How the run was measured.
    pub measurement: Measurement,
    /// The paper's feature: largest 20 ms mean of measured Iq in the steady window, A.
    pub peak_iq_steady_a: Option<f64>,
    /// Largest 1 ms mean of measured Iq in the start-up window, A.
    pub peak_iq_start_a: Option<f64>,
    /// Identified Coulomb level at the motor, N m.
    pub coulomb_nm: Option<f64>,
    /// Identified viscous coefficient at the motor, N m s/rad.
    pub viscous_nm_s_per_rad: Option<f64>,
    /// Identified Stribeck excess at the motor, N m.
    pub stribeck_nm: Option<f64>,
    /// Stribeck speed of the best fit, rad/s.
    pub stribeck_speed_rad_s: Option<f64>,
    /// Standard error of the Coulomb level, N m.
    pub coulomb_se_nm: Option<f64>,
    /// Standard error of the viscous coefficient, N m s/rad.
    pub viscous_se_nm_s_per_rad: Option<f64>,
    /// Share of the Coulomb level in the friction at the fastest speed, 0-1.
    pub coulomb_fraction: Option<f64>,
    /// Why the friction was not identified (empty if it was).
    pub friction_reason: Option<String>,
    /// Efficiency implied by the identified viscous friction (eta / load factor), %.
    pub efficiency_est_pct: Option<f64>,
    /// Its standard error, %.
    pub efficiency_est_se_pct: Option<f64>,
    /// Why the efficiency was not identified (empty if it was).
    pub efficiency_reason: Option<String>,
    /// Kinds of alarm the drive raised during the run.
    pub alarm_count: usize,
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
pub fn conditions(design: &Design) -> Vec<Condition> {
    cell_order(design.runs, design.seed)
        .into_iter()
        .enumerate()
        .map(|(i, cell)| condition_of(i, cell, design))
        .collect()
}

/// The condition of run `i` of the shipped design with `runs` runs seeded with `seed`.
pub fn condition(i: usize, runs: usize, seed: u64) -> Condition {
    let design = Design { runs, seed, ..Design::SHIPPED };
    condition_of(i, cell_order(runs, seed)[i], &design)
}

/// Run `i` placed in design cell `cell`: class = cell mod 3, speed = (cell div 3) mod 3,
/// load = (cell div 9) mod 2; r = cell div 18 picks the subtype: a third of the Degrading
/// runs are angle offsets at 70-80 % (r mod 3 = 0; the paper "also tested" them beside its
/// main degraded state, 35-65 %), half the Faulty runs are jam onsets (r odd).
fn condition_of(i: usize, cell: usize, design: &Design) -> Condition {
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
    Condition {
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

/// A condition set up on the paper's cycle (current limit off, as the paper's drive): the
/// twin's configuration with the unit's friction, the nominal parameters the drive believes
/// (the condition without the unit's spread), the run length (s) and feature windows.
pub fn setup(c: &Condition) -> (TwinConfig, Params, f64, Windows) {
    let (mut cfg, duration, windows) = paper_cycle(c.rpm);
    let p = &mut cfg.params;
    p.drive.current_limit_enabled = false;
    p.ballscrew.contact_angle_nut_rad = c.bn_deg.to_radians();
    p.ballscrew.contact_angle_screw_rad = c.bs_deg.to_radians();
    p.ballscrew.efficiency = c.efficiency_pct / 100.0;
    p.ballscrew.load_factor = c.load_factor;
    let nominal = p.clone();
    let u = &c.unit;
    p.ballscrew.preload_n *= u.preload;
    for (f, viscous, breakaway) in [
        (&mut p.friction.nut, u.viscous_nut, u.breakaway_nut),
        (&mut p.friction.screw, u.viscous_screw, u.breakaway_screw),
    ] {
        f.viscous_n_s_per_m *= viscous;
        f.breakaway_n *= breakaway;
        f.stribeck_n *= breakaway;
        f.stribeck_velocity_m_s *= u.stribeck_speed;
    }
    let contact = match c.jam {
        JamSite::None => None,
        JamSite::Nut => Some(Contact::Nut),
        JamSite::Screw => Some(Contact::Screw),
        JamSite::Both => Some(Contact::Both),
    };
    if let Some(contact) = contact {
        cfg.faults.push(Fault {
            kind: FaultKind::Jam { contact, severity: c.jam_severity },
            at_s: 0.0,
            ramp_s: 0.0,
            until_s: None,
        });
    }
    let ts = cfg.params.drive.sample_time_s();
    cfg.sensors = match c.measurement {
        Measurement::Realistic => SensorConfig::realistic(ts),
        Measurement::Ideal => SensorConfig::IDEAL,
    };
    cfg.seed = c.noise_seed;
    (cfg, nominal, duration, windows)
}

/// Simulates one condition on the paper's cycle (see [`setup`]) and extracts its features
/// from the drive's measurements.
pub fn simulate(c: &Condition) -> Row {
    let (cfg, _, duration, windows) = setup(c);
    let p = &cfg.params;
    let ts = p.drive.sample_time_s();
    // The drive knows its motor: the nominal torque constant and inertia, not the unit's friction.
    let kt = p.motor.torque_constant_nm_per_a();
    let inertia = total_inertia_kg_m2(&p.motor, &p.ballscrew);
    let mut twin = Twin::new(cfg);
    let mut alarms = AlarmMonitor::new(ts);
    let mut raised = [false; crate::analysis::alarms::ALARMS];
    let mut features = FeatureExtractor::new(windows, ts, kt, inertia);
    // Nothing after the steady window enters a feature: the ramp down is not simulated.
    let end_s = windows.steady_s.1.min(duration);
    let steps = (end_s / ts).round() as u64 + 1;
    for _ in 0..steps {
        let s = twin.step();
        for (r, up) in raised.iter_mut().zip(alarms.push(&s)) {
            *r |= up;
        }
        features.push(s.t_s, s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y);
    }
    let alarm_count = raised.iter().filter(|&&r| r).count();
    row_from(c, &features.finish(), alarm_count, reference_viscous_nm_s_per_rad())
}

fn row_from(c: &Condition, f: &Features, alarm_count: usize, reference: f64) -> Row {
    let id = f.identification(reference);
    let friction = id.friction.as_ref();
    let code = |r: Option<NotIdentified>| r.map(|e| e.code().to_string());
    Row {
        run: c.run,
        class: c.class,
        subtype: c.subtype,
        demand_rpm: c.rpm,
        bn_deg: c.bn_deg,
        bs_deg: c.bs_deg,
        efficiency_pct: c.efficiency_pct,
        load_factor: c.load_factor,
        jam_site: c.jam,
        jam_severity: c.jam_severity,
        unit_viscous_nut_factor: c.unit.viscous_nut,
        unit_viscous_screw_factor: c.unit.viscous_screw,
        unit_breakaway_nut_factor: c.unit.breakaway_nut,
        unit_breakaway_screw_factor: c.unit.breakaway_screw,
        unit_preload_factor: c.unit.preload,
        unit_stribeck_speed_factor: c.unit.stribeck_speed,
        measurement: c.measurement,
        peak_iq_steady_a: f.peak_iq_steady_a,
        peak_iq_start_a: f.peak_iq_start_a,
        coulomb_nm: friction.map(|e| e.coulomb_nm),
        viscous_nm_s_per_rad: friction.map(|e| e.viscous_nm_s_per_rad),
        stribeck_nm: friction.map(|e| e.stribeck_nm),
        stribeck_speed_rad_s: friction.map(|e| e.stribeck_speed_rad_s),
        coulomb_se_nm: friction.map(|e| e.coulomb_se_nm),
        viscous_se_nm_s_per_rad: friction.map(|e| e.viscous_se_nm_s_per_rad),
        coulomb_fraction: id.coulomb_fraction,
        friction_reason: code(id.friction_reason),
        efficiency_est_pct: id.efficiency_est_pct,
        efficiency_est_se_pct: id.efficiency_est_se_pct,
        efficiency_reason: code(id.efficiency_reason),
        alarm_count,
    }
}

impl Row {
    /// The condition the row was simulated under.
    pub fn condition(&self) -> Condition {
        Condition {
            run: self.run,
            class: self.class,
            subtype: self.subtype,
            rpm: self.demand_rpm,
            bn_deg: self.bn_deg,
            bs_deg: self.bs_deg,
            efficiency_pct: self.efficiency_pct,
            load_factor: self.load_factor,
            jam: self.jam_site,
            jam_severity: self.jam_severity,
            unit: UnitFriction {
                viscous_nut: self.unit_viscous_nut_factor,
                viscous_screw: self.unit_viscous_screw_factor,
                breakaway_nut: self.unit_breakaway_nut_factor,
                breakaway_screw: self.unit_breakaway_screw_factor,
                preload: self.unit_preload_factor,
                stribeck_speed: self.unit_stribeck_speed_factor,
            },
            measurement: self.measurement,
            noise_seed: 0,
        }
    }
}

/// Generates the rows of `design` in parallel on the current rayon pool; `progress` is called
/// once per finished run (from any thread). Row order is run order.
pub fn generate(design: &Design, progress: impl Fn() + Sync) -> Vec<Row> {
    conditions(design)
        .into_par_iter()
        .map(|c| {
            let row = simulate(&c);
            progress();
            row
        })
        .collect()
}

/// Writes rows as CSV with a header.
pub fn write_csv<W: std::io::Write>(rows: &[Row], out: W) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(out);
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}

/// Reads rows written by [`write_csv`].
pub fn read_csv<R: std::io::Read>(input: R) -> Result<Vec<Row>, String> {
    let mut reader = csv::Reader::from_reader(input);
    let header = reader.headers().map_err(|e| e.to_string())?.clone();
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| e.to_string())?;
        // Rows are 1-based after the header line, as an editor shows them.
        let line = record.position().map_or(i as u64 + 2, |p| p.line());
        // A NaN or infinite feature would poison every distance and loop the plots' bounds.
        for (cell, name) in record.iter().zip(header.iter()) {
            if let Ok(v) = cell.trim().parse::<f64>()
                && !v.is_finite()
            {
                return Err(format!("line {line}, column {name}: {cell} is not a finite number"));
            }
        }
        rows.push(record.deserialize(Some(&header)).map_err(|e| format!("line {line}: {e}"))?);
    }
    Ok(rows)
}

/// The shipped default dataset (667 runs, seed 2018, realistic measurement), compiled in.
pub const DEFAULT_DATASET_CSV: &str = include_str!("../../assets/dataset.csv");

/// The shipped default dataset.
pub fn default_dataset() -> Vec<Row> {
    read_csv(DEFAULT_DATASET_CSV.as_bytes()).expect("assets/dataset.csv is valid")
}

/// Runs in the shipped envelope set.
pub const ENVELOPE_RUNS: usize = 1200;

/// The shipped envelope training set (1200 runs over 250-3000 rpm, seed 2018), compiled in.
pub const ENVELOPE_DATASET_CSV: &str = include_str!("../../assets/envelope.csv");

/// The shipped envelope training set of the live classifier.
pub fn envelope_dataset() -> Vec<Row> {
    read_csv(ENVELOPE_DATASET_CSV.as_bytes()).expect("assets/envelope.csv is valid")
}
