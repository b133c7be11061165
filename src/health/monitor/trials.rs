//! The monitor's trials: healthy units of the realistic dataset for false alarms, and a grid of
//! faults switched in mid-plateau for detection delays. `ema-twin monitor` runs them and
//! docs/health.md reports them.

use crate::health::classify::dataset::{self, Design, Speeds, Subtype};
use crate::health::monitor::detectors::{DETECTORS, Detector, HealthMonitor, MonitorState};
use crate::model::params::Params;
use crate::model::profile::{SpeedProfile, paper_cycle};
use crate::twin::alarms::AlarmFlags;
use crate::twin::faults::{Contact, Fault, FaultKind};
use crate::twin::run::Observer;
use crate::twin::sensors::SensorConfig;
use crate::twin::{Sample, Twin, TwinConfig};
use crate::units::{fraction_to_pct, pct_to_fraction, rad_s_to_rpm};
use rayon::prelude::*;
use serde::Serialize;

/// When the grid's faults are switched in, s: mid-plateau of the paper's cycle.
pub const INJECT_S: f64 = 10.0;

/// What one trial showed.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    /// What was done.
    pub case: String,
    /// Demand speed, rpm.
    pub rpm: f64,
    /// Nominal efficiency, %.
    pub efficiency_pct: f64,
    /// When each detector first rose, s after the fault reached its severity (before it:
    /// negative), in [`Detector::ALL`] order.
    pub first_s: [Option<f64>; DETECTORS],
    /// Detector rises before the fault (false alarms), per detector.
    pub early: [u32; DETECTORS],
    /// Largest |z| of the residual before the fault.
    pub max_z: f64,
    /// Largest |innovation| of the change detector before the fault, in its spreads.
    pub max_innovation: f64,
    /// Largest breakaway ratio judged (a start's over the first start's, load rise taken out);
    /// None with one start.
    pub breakaway_ratio: Option<f64>,
    /// State at the end of the plateau (the verdict before the ramp down) ...
    pub plateau: MonitorState,
    /// ... and at the end of the cycle, after the ramp down showed other speeds.
    pub end: MonitorState,
}

impl Outcome {
    /// The first detection after the fault: the earliest detector, s.
    pub fn delay_s(&self) -> Option<f64> {
        self.first_s.iter().flatten().copied().filter(|&t| t >= 0.0).reduce(f64::min)
    }
}

/// The paper's cycle of `cfg` (lasting `duration_s`, s) run twice back to back, so that a
/// unit starts twice; returns the new duration, s.
pub fn twice(cfg: &mut TwinConfig, duration_s: f64) -> f64 {
    let first = cfg.profile.points().to_vec();
    let end_s = first.last().map_or(0.0, |p| p.0);
    let mut points = first.clone();
    points.extend(first.iter().map(|&(t, w)| (t + duration_s, w)).filter(|&(t, _)| t > end_s));
    cfg.profile = SpeedProfile::new(points).expect("a cycle repeated after its end is a valid profile");
    2.0 * duration_s
}

/// A monitor and what it showed over a trial.
struct Trial {
    m: HealthMonitor,
    /// When the fault is switched in, s.
    fault_s: f64,
    /// The end of the last cycle's plateau, s.
    plateau_end_s: f64,
    first_s: [Option<f64>; DETECTORS],
    early: [u32; DETECTORS],
    was: [bool; DETECTORS],
    plateau: MonitorState,
    max_z: f64,
    max_innovation: f64,
    breakaway_ratio: Option<f64>,
}

impl Observer for Trial {
    #[inline(always)]
    fn observe(&mut self, s: &Sample, _: &AlarmFlags, _: &Twin) {
        self.m.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y, s.current_limited);
        let st = self.m.state();
        for (k, d) in Detector::ALL.iter().enumerate() {
            let up = st.detector(*d);
            if up && !self.was[k] {
                if s.t_s < self.fault_s {
                    self.early[k] += 1;
                } else if self.first_s[k].is_none() {
                    self.first_s[k] = Some(s.t_s - self.fault_s);
                }
            }
            self.was[k] = up;
        }
        if s.t_s < self.fault_s {
            self.max_z = self.max_z.max(st.z.unwrap_or(0.0).abs());
            self.max_innovation = self.max_innovation.max(st.innovation.abs());
        }
        if s.t_s < self.plateau_end_s {
            self.plateau = *st;
        }
        if let Some(r) = st.breakaway_ratio {
            self.breakaway_ratio = Some(self.breakaway_ratio.map_or(r, |b: f64| b.max(r)));
        }
    }
}

/// Runs `cfg` for `duration_s` with a monitor built on `nominal`; detector rises before
/// `fault_s` (s) count as false alarms, times are reported from `fault_s`; the plateau verdict
/// is the last cycle's (`duration_s` holds whole cycles of the paper's).
pub fn run(case: String, cfg: TwinConfig, nominal: &Params, duration_s: f64, fault_s: f64) -> Outcome {
    let rpm = rad_s_to_rpm(cfg.profile.points().iter().map(|p| p.1.abs()).fold(0.0, f64::max)).round();
    let efficiency_pct = fraction_to_pct(nominal.ballscrew.efficiency);
    let ts = cfg.params.drive.sample_time_s();
    let mut twin = Twin::new(cfg);
    let mut t = Trial {
        m: HealthMonitor::new(nominal, ts),
        fault_s,
        plateau_end_s: duration_s - paper_cycle::DURATION_S + paper_cycle::DECEL_START_S,
        first_s: [None; DETECTORS],
        early: [0; DETECTORS],
        was: [false; DETECTORS],
        plateau: MonitorState::default(),
        max_z: 0.0,
        max_innovation: 0.0,
        breakaway_ratio: None,
    };
    crate::twin::run::run(&mut twin, duration_s, None, &mut t);
    Outcome {
        case,
        rpm,
        efficiency_pct,
        first_s: t.first_s,
        early: t.early,
        max_z: t.max_z,
        max_innovation: t.max_innovation,
        breakaway_ratio: t.breakaway_ratio,
        plateau: t.plateau,
        end: *t.m.state(),
    }
}

/// The healthy runs of the realistic dataset (`runs` runs seeded `seed`, envelope speeds):
/// each against its own nominal model, without the unit's friction spread, over two cycles
/// so that the second start calibrates the `breakaway` detector; `progress` is called once per
/// finished run (from any thread).
pub fn healthy(runs: usize, seed: u64, progress: impl Fn() + Sync) -> Vec<Outcome> {
    let conds: Vec<_> =
        dataset::conditions(&Design { runs, seed, speeds: Speeds::Envelope, ..Design::SHIPPED })
            .into_iter()
            .filter(|c| c.subtype == Subtype::Healthy)
            .collect();
    conds
        .par_iter()
        .map(|c| {
            let (mut cfg, nominal, duration, _) = dataset::setup(c);
            let duration = twice(&mut cfg, duration);
            let case = format!("healthy run {} (x{} load)", c.run, c.load_factor);
            let o = run(case, cfg, &nominal, duration, f64::INFINITY);
            progress();
            o
        })
        .collect()
}

/// The Stribeck rise of the grid, switched in at standstill between two cycles: the paper's
/// x1.5 (Figure 14).
pub const STRIBECK_FACTOR: f64 = 1.5;

/// The Coulomb rise of the grid, switched in mid-plateau: Fc x1.5 at both contacts.
pub const COULOMB_FACTOR: f64 = 1.5;

/// A fault case of the grid.
#[derive(Debug, Clone, Copy)]
pub struct Case {
    /// Demand speed, rpm.
    pub rpm: f64,
    /// Nominal efficiency, %.
    pub efficiency_pct: f64,
    /// The fault, switched in at [`INJECT_S`] as a step.
    pub kind: FaultKind,
}

/// The detection grid: jam onsets (severity 0.3 and 1 at each contact), efficiency losses of
/// 10 points, a gust and a Coulomb rise switched in mid-plateau, and a Stribeck rise switched in at standstill
/// before a second cycle, at 250-3000 rpm and 15-80 %.
pub fn grid() -> Vec<Case> {
    let mut v = Vec::new();
    for rpm in [250.0, 500.0, 1500.0, 3000.0] {
        for eff in [15.0, 25.0, 50.0, 80.0] {
            let mut kinds = Vec::new();
            for contact in [Contact::Nut, Contact::Screw, Contact::Both] {
                for severity in [0.3, 1.0] {
                    kinds.push(FaultKind::Jam { contact, severity });
                }
            }
            if eff >= 25.0 {
                kinds.push(FaultKind::EfficiencyDrop { drop: 0.1 });
            }
            kinds.push(FaultKind::LoadFactor { factor: 1.2 });
            kinds.push(FaultKind::Stribeck { factor: STRIBECK_FACTOR });
            kinds.push(FaultKind::Coulomb { factor: COULOMB_FACTOR });
            v.extend(kinds.into_iter().map(|kind| Case { rpm, efficiency_pct: eff, kind }));
        }
    }
    v
}

/// Runs case `c` on the paper's cycle with realistic sensors (seed `seed`), current limit off;
/// a Stribeck rise, which only a start shows, over two cycles with the rise switched in at the
/// end of the first (the second start comes [`paper_cycle::START_S`] later).
pub fn fault(c: &Case, seed: u64) -> Outcome {
    let (mut cfg, mut duration, _) = crate::twin::paper::paper_cycle(c.rpm);
    cfg.params.drive.current_limit_enabled = false;
    cfg.params.ballscrew.efficiency = pct_to_fraction(c.efficiency_pct);
    cfg.sensors = SensorConfig::realistic(cfg.params.drive.sample_time_s());
    cfg.seed = seed;
    let nominal = cfg.params.clone();
    let at_s = if matches!(c.kind, FaultKind::Stribeck { .. }) {
        let first = duration;
        duration = twice(&mut cfg, duration);
        first
    } else {
        INJECT_S
    };
    cfg.faults.push(Fault { kind: c.kind, at_s, ramp_s: 0.0, until_s: None });
    run(describe(&c.kind), cfg, &nominal, duration, at_s)
}

/// A fault in a few words.
pub fn describe(k: &FaultKind) -> String {
    match *k {
        FaultKind::Jam { contact, severity } => format!("jam {contact:?} {severity}").to_lowercase(),
        FaultKind::EfficiencyDrop { drop } => format!("efficiency -{:.0} points", fraction_to_pct(drop)),
        FaultKind::LoadFactor { factor } => format!("gust x{factor}"),
        FaultKind::Stribeck { factor } => format!("stribeck x{factor}"),
        FaultKind::Coulomb { factor } => format!("coulomb x{factor}"),
        FaultKind::ContactAngle { contact, shift_rad } => {
            format!("angle {contact:?} {:+.0} deg", shift_rad.to_degrees()).to_lowercase()
        }
        FaultKind::AxialForce { force_n } => format!("axial force {force_n} N"),
        FaultKind::Seizure => "seizure".to_string(),
    }
}
