//! A dataset's rows: each run's condition and measured features, flat for CSV, and the shipped
//! datasets.

use super::design::{JamSite, Measurement, RunCondition, Subtype, UnitFriction};
use crate::health::features::class::HealthClass;
use serde::{Deserialize, Serialize};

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

impl Row {
    /// The condition the row was simulated under.
    pub fn condition(&self) -> RunCondition {
        RunCondition {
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

/// Writes rows as CSV with a header.
pub fn write_csv<W: std::io::Write>(rows: &[Row], out: W) -> Result<(), csv::Error> {
    let mut w = csv::Writer::from_writer(out);
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}

/// Largest magnitude a dataset value may have: far beyond any speed (rpm), current (A) or
/// friction of the design, far below what would swamp a distance.
const MAX_VALUE: f64 = 1e9;

/// Reads rows written by [`write_csv`].
pub fn read_csv<R: std::io::Read>(input: R) -> Result<Vec<Row>, String> {
    let mut reader = csv::Reader::from_reader(input);
    let header = reader.headers().map_err(|e| e.to_string())?.clone();
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| e.to_string())?;
        // Rows are 1-based after the header line, as an editor shows them.
        let line = record.position().map_or(i as u64 + 2, |p| p.line());
        // A NaN or infinite feature would poison every distance and loop the plots' bounds; a
        // finite one beyond any actuator's (1e308 A) would swamp every other feature unseen.
        for (cell, name) in record.iter().zip(header.iter()) {
            match cell.trim().parse::<f64>() {
                Ok(v) if !v.is_finite() => {
                    return Err(format!("line {line}, column {name}: {cell} is not a finite number"));
                }
                Ok(v) if v.abs() > MAX_VALUE => {
                    return Err(format!(
                        "line {line}, column {name}: {v:e} is beyond +-{MAX_VALUE:e}, where no value of an actuator's run lies"
                    ));
                }
                _ => {}
            }
        }
        rows.push(record.deserialize(Some(&header)).map_err(|e| format!("line {line}: {e}"))?);
    }
    Ok(rows)
}

/// The shipped default dataset (667 runs, seed 2018, realistic measurement), compiled in.
pub const DEFAULT_DATASET_CSV: &str = include_str!("../../../../assets/dataset.csv");

/// The shipped default dataset.
pub fn default_dataset() -> Vec<Row> {
    read_csv(DEFAULT_DATASET_CSV.as_bytes()).expect("assets/dataset.csv is valid")
}

/// Runs in the shipped envelope set.
pub const ENVELOPE_RUNS: usize = 1200;

/// The shipped envelope training set (1200 runs over 250-3000 rpm, seed 2018), compiled in.
pub const ENVELOPE_DATASET_CSV: &str = include_str!("../../../../assets/envelope.csv");

/// The shipped envelope training set of the live classifier.
pub fn envelope_dataset() -> Vec<Row> {
    read_csv(ENVELOPE_DATASET_CSV.as_bytes()).expect("assets/envelope.csv is valid")
}
