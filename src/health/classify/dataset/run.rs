//! Running a dataset: each condition set up on the paper's cycle and simulated, its features
//! taken from what the drive measures, in parallel and in run order.

use super::design::{Design, JamSite, Measurement, RunCondition, conditions_of_runs};
use super::rows::Row;
use crate::health::features::extractor::{FeatureExtractor, Features};
use crate::health::features::identify::{NotIdentified, reference_viscous_nm_s_per_rad};
use crate::model::mechanics::total_inertia_kg_m2;
use crate::model::params::Params;
use crate::model::profile::Windows;
use crate::twin::alarms::{ALARMS, AlarmFlags};
use crate::twin::faults::{Contact, Fault, FaultKind};
use crate::twin::paper::paper_cycle;
use crate::twin::run::{Observer, Runner, periods};
use crate::twin::sensors::SensorConfig;
use crate::twin::{Sample, Twin, TwinConfig};
use crate::units::pct_to_fraction;
use rayon::prelude::*;

/// A condition set up on the paper's cycle (current limit off, as the paper's drive): the
/// twin's configuration with the unit's friction, the nominal parameters the drive believes
/// (the condition without the unit's spread), the run length (s) and feature windows.
pub fn setup(c: &RunCondition) -> (TwinConfig, Params, f64, Windows) {
    let (mut cfg, duration, windows) = paper_cycle(c.rpm);
    let p = &mut cfg.params;
    p.drive.current_limit_enabled = false;
    p.ballscrew.contact_angle_nut_rad = c.bn_deg.to_radians();
    p.ballscrew.contact_angle_screw_rad = c.bs_deg.to_radians();
    p.ballscrew.efficiency = pct_to_fraction(c.efficiency_pct);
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

/// The kinds of alarm a run raised.
#[derive(Default)]
struct Raised([bool; ALARMS]);

impl Observer for Raised {
    #[inline(always)]
    fn observe(&mut self, _: &Sample, alarms: &AlarmFlags, _: &Twin) {
        for (r, up) in self.0.iter_mut().zip(alarms) {
            *r |= up;
        }
    }
}

/// Simulates one condition on the paper's cycle (see [`setup`]) and extracts its features
/// from the drive's measurements.
pub fn simulate(c: &RunCondition) -> Row {
    let (cfg, _, duration, windows) = setup(c);
    let p = &cfg.params;
    let ts = p.drive.sample_time_s();
    // The drive knows its motor: the nominal torque constant and inertia, not the unit's friction.
    let kt = p.motor.torque_constant_nm_per_a();
    let inertia = total_inertia_kg_m2(&p.motor, &p.ballscrew);
    let mut runner = Runner::new(&cfg.params.drive);
    let mut twin = Twin::new(cfg);
    let mut raised = Raised::default();
    let mut features = FeatureExtractor::new(windows, ts, kt, inertia);
    // Nothing after the steady window enters a feature: the ramp down is not simulated.
    let end_s = windows.steady_s.1.min(duration);
    runner.run(&mut twin, periods(end_s, ts) + 1, None, &mut (&mut raised, &mut features));
    let alarm_count = raised.0.iter().filter(|&&r| r).count();
    row_from(c, &features.finish(), alarm_count, reference_viscous_nm_s_per_rad())
}

fn row_from(c: &RunCondition, f: &Features, alarm_count: usize, reference: f64) -> Row {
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

/// Generates the rows of `design` in parallel on the current rayon pool; `progress` is called
/// once per finished run (from any thread). Row order is run order.
pub fn generate(design: &Design, progress: impl Fn() + Sync) -> Vec<Row> {
    generate_runs(design, 0..design.runs, progress)
}

/// Generates the rows of runs `runs` of `design` (a shard of it), as [`generate`] does: the
/// same rows as those runs of the whole dataset.
pub fn generate_runs(design: &Design, runs: std::ops::Range<usize>, progress: impl Fn() + Sync) -> Vec<Row> {
    conditions_of_runs(design, runs)
        .into_par_iter()
        .map(|c| {
            let row = simulate(&c);
            progress();
            row
        })
        .collect()
}
