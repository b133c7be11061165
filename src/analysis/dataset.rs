//! The health-state dataset of the paper's Table 3: many simulated actuators in known states on
//! the paper's cycle, one row of conditions and features per run.
//!
//! Composition (docs/dataset.md): run i has demand speed [500, 1500, 3000][i mod 3], the x1.2
//! external load when (i div 3) is odd, and class [Healthy, Degrading, Faulty][(i div 6) mod 3];
//! Degrading runs alternate (by (i div 18) mod 2) between contact-angle offsets at 70-80 % and
//! low efficiency 35-65 %. The remaining conditions are drawn uniformly from Table 3's ranges by
//! a ChaCha8 stream of its own per run (seed, stream i), so any run can be regenerated alone and
//! the dataset does not depend on the number of threads.

use super::health::HealthClass;
use super::identify::{FrictionEstimate, FrictionIdentifier, reference_viscous_nm_s_per_rad};
use super::reproduce::paper_cycle;
use super::summary::SummaryBuilder;
use crate::model::mechanics::total_inertia_kg_m2;
use crate::twin::Twin;
use crate::twin::faults::{Contact, Fault, FaultKind};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardUniform};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The paper's dataset size.
pub const DEFAULT_RUNS: usize = 667;
/// Seed of the shipped dataset.
pub const DEFAULT_SEED: u64 = 2018;
/// The paper's demand speeds, rpm.
pub const PAPER_SPEEDS_RPM: [f64; 3] = [500.0, 1500.0, 3000.0];
/// Length of the start-up window searched for the Stribeck spike, s.
pub const SPIKE_WINDOW_S: f64 = 0.02;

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
    /// Faulty: efficiency 15-35 %, a contact jammed (severity 0.8-1.0), angles 35-43 deg.
    JamOnset,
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

/// The condition of one run, in file units (rpm, degrees, percent).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
}

/// One dataset row: the condition and the features of its run (flat, for CSV).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Row {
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
    /// The paper's feature: maximum Iq over the steady-state window, A.
    pub peak_iq_steady_a: f64,
    /// Maximum Iq over the start-up window, A.
    pub peak_iq_start_a: f64,
    /// Maximum Iq in the first 20 ms of motion (the Stribeck spike), A.
    pub stribeck_spike_a: f64,
    /// Identified Coulomb friction at the motor, N m.
    pub coulomb_nm: f64,
    /// Identified viscous coefficient at the motor, N m s/rad.
    pub viscous_nm_s_per_rad: f64,
    /// Identified Stribeck excess at the motor, N m.
    pub stribeck_nm: f64,
    /// Standard error of the viscous coefficient, N m s/rad.
    pub viscous_se_nm_s_per_rad: f64,
    /// Identified Stribeck excess over viscous coefficient, rad/s (independent of efficiency
    /// and load factor).
    pub signature_rad_s: f64,
    /// Efficiency implied by the identified viscous friction (eta / load factor), %.
    pub efficiency_est_pct: f64,
    /// Its standard error, %.
    pub efficiency_est_se_pct: f64,
    /// Alarms raised (count of kinds).
    pub alarms: usize,
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    let u: f64 = StandardUniform.sample(rng);
    lo + (hi - lo) * u
}

/// Rounds to 0.01 so that conditions print exactly.
fn r2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// Which demand speeds a dataset covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Speeds {
    /// The paper's 500, 1500 and 3000 rpm, in turn.
    Paper,
    /// Drawn uniformly over the operating envelope, 250-3000 rpm (the live classifier's
    /// training set).
    Envelope,
}

/// Lowest and highest demand speed of the envelope set, rpm.
pub const ENVELOPE_RPM: (f64, f64) = (250.0, 3000.0);

/// The condition of run `i` of the paper's dataset seeded with `seed`.
pub fn condition(i: usize, seed: u64) -> Condition {
    condition_in(i, seed, Speeds::Paper)
}

/// The condition of run `i` of a dataset over `speeds` seeded with `seed`.
pub fn condition_in(i: usize, seed: u64, speeds: Speeds) -> Condition {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(i as u64);
    let rpm = match speeds {
        Speeds::Paper => PAPER_SPEEDS_RPM[i % 3],
        Speeds::Envelope => uniform(&mut rng, ENVELOPE_RPM.0, ENVELOPE_RPM.1).round(),
    };
    let load_factor = if (i / 3) % 2 == 1 { 1.2 } else { 1.0 };
    let class = HealthClass::ALL[(i / 6) % 3];
    let subtype = match class {
        HealthClass::Healthy => Subtype::Healthy,
        HealthClass::Degrading if (i / 18).is_multiple_of(2) => Subtype::AngleOffset,
        HealthClass::Degrading => Subtype::LowEfficiency,
        HealthClass::Faulty => Subtype::JamOnset,
    };
    let (mut bn, mut bs, eff) = match subtype {
        Subtype::Healthy => {
            (uniform(&mut rng, 38.0, 40.0), uniform(&mut rng, 38.0, 40.0), uniform(&mut rng, 70.0, 80.0))
        }
        Subtype::AngleOffset => {
            (uniform(&mut rng, 35.0, 43.0), uniform(&mut rng, 35.0, 43.0), uniform(&mut rng, 70.0, 80.0))
        }
        Subtype::LowEfficiency => {
            (uniform(&mut rng, 35.0, 43.0), uniform(&mut rng, 35.0, 43.0), uniform(&mut rng, 35.0, 65.0))
        }
        Subtype::JamOnset => {
            (uniform(&mut rng, 35.0, 43.0), uniform(&mut rng, 35.0, 43.0), uniform(&mut rng, 15.0, 35.0))
        }
    };
    // An angle-offset actuator has at least one angle outside the healthy band.
    let healthy_band = |a: f64| (38.0..=40.0).contains(&a);
    while subtype == Subtype::AngleOffset && healthy_band(bn) && healthy_band(bs) {
        bn = uniform(&mut rng, 35.0, 43.0);
        bs = uniform(&mut rng, 35.0, 43.0);
    }
    let (jam, jam_severity) = if subtype == Subtype::JamOnset {
        let site =
            [JamSite::Nut, JamSite::Screw, JamSite::Both][(uniform(&mut rng, 0.0, 3.0) as usize).min(2)];
        (site, r2(uniform(&mut rng, 0.8, 1.0)))
    } else {
        (JamSite::None, 0.0)
    };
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
    }
}

/// Simulates one condition on the paper's cycle (current limit off, as the paper's drive) and
/// extracts its features.
pub fn simulate(c: &Condition) -> Row {
    let (mut cfg, duration, windows) = paper_cycle(c.rpm);
    let p = &mut cfg.params;
    p.drive.current_limit_enabled = false;
    p.ballscrew.contact_angle_nut_rad = c.bn_deg.to_radians();
    p.ballscrew.contact_angle_screw_rad = c.bs_deg.to_radians();
    p.ballscrew.efficiency = c.efficiency_pct / 100.0;
    p.ballscrew.load_factor = c.load_factor;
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
    let kt = p.motor.torque_constant_nm_per_a();
    let inertia = total_inertia_kg_m2(&p.motor, &p.ballscrew);
    let mut twin = Twin::new(cfg);
    let ts = twin.sample_time_s();
    let mut summary = SummaryBuilder::new(windows, ts);
    let mut ident = FrictionIdentifier::new(kt, inertia, ts);
    let spike_start = windows.start_s.0;
    let mut spike = f64::NEG_INFINITY;
    let steps = (duration / ts).round() as u64;
    for _ in 0..steps {
        let s = twin.step();
        summary.push(&s);
        ident.push(s.speed_rad_s, s.i_dq_meas.y);
        if s.t_s >= spike_start && s.t_s < spike_start + SPIKE_WINDOW_S {
            spike = spike.max(s.i_dq_meas.y);
        }
    }
    let sum = summary.finish();
    let f = ident.estimate().unwrap_or_default();
    row_from(c, &sum, spike, &f, reference_viscous_nm_s_per_rad())
}

fn row_from(
    c: &Condition,
    s: &super::summary::Summary,
    spike: f64,
    f: &FrictionEstimate,
    reference: f64,
) -> Row {
    let (eta, eta_se) = f.efficiency(reference);
    Row {
        run: c.run,
        class: c.class,
        subtype: c.subtype,
        rpm: c.rpm,
        bn_deg: c.bn_deg,
        bs_deg: c.bs_deg,
        efficiency_pct: c.efficiency_pct,
        load_factor: c.load_factor,
        jam: c.jam,
        jam_severity: c.jam_severity,
        peak_iq_steady_a: s.peak_iq_steady_a,
        peak_iq_start_a: s.peak_iq_start_a,
        stribeck_spike_a: spike,
        coulomb_nm: f.coulomb_nm,
        viscous_nm_s_per_rad: f.viscous_nm_s_per_rad,
        stribeck_nm: f.stribeck_nm,
        viscous_se_nm_s_per_rad: f.viscous_se_nm_s_per_rad,
        signature_rad_s: f.signature_rad_s(),
        efficiency_est_pct: 100.0 * eta,
        efficiency_est_se_pct: 100.0 * eta_se,
        alarms: s.alarms.len(),
    }
}

impl Row {
    /// The condition the row was simulated under.
    pub fn condition(&self) -> Condition {
        Condition {
            run: self.run,
            class: self.class,
            subtype: self.subtype,
            rpm: self.rpm,
            bn_deg: self.bn_deg,
            bs_deg: self.bs_deg,
            efficiency_pct: self.efficiency_pct,
            load_factor: self.load_factor,
            jam: self.jam,
            jam_severity: self.jam_severity,
        }
    }
}

/// Generates `runs` rows over `speeds` seeded with `seed` in parallel on the current rayon
/// pool; `progress` is called once per finished run (from any thread). Row order is run order.
pub fn generate(runs: usize, seed: u64, speeds: Speeds, progress: impl Fn() + Sync) -> Vec<Row> {
    (0..runs)
        .into_par_iter()
        .map(|i| {
            let row = simulate(&condition_in(i, seed, speeds));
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
pub fn read_csv<R: std::io::Read>(input: R) -> Result<Vec<Row>, csv::Error> {
    csv::Reader::from_reader(input).deserialize().collect()
}

/// The shipped default dataset (667 runs, seed 2018), compiled in.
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
