//! Data of the paper's result figures, reproduced with the twin (the plots are drawn by the
//! command line). Each figure is a set of named (x, y) series.

use super::summary::run;
use crate::twin::faults::{Contact, Fault, FaultKind};
use crate::twin::paper::paper_cycle;
use crate::twin::run::EachSample;
use crate::twin::{Sample, Twin, TwinConfig};
use rayon::prelude::*;

/// One named curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
}

/// A figure's data.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem, e.g. `fig12_iq_three_speeds`.
    pub name: &'static str,
    /// Title.
    pub title: String,
    /// x-axis label with unit.
    pub x_label: &'static str,
    /// y-axis label with unit.
    pub y_label: &'static str,
    /// Curves.
    pub series: Vec<Series>,
    /// Draw points instead of lines.
    pub points_only: bool,
}

/// Demand speeds of the speed sweeps, rpm.
pub const SWEEP_RPM: [f64; 12] =
    [250.0, 500.0, 750.0, 1000.0, 1250.0, 1500.0, 1750.0, 2000.0, 2250.0, 2500.0, 2750.0, 3000.0];

/// Runs `cfg` to `end_s` and keeps every `every`-th sample from `from_s` on.
fn simulate(cfg: TwinConfig, end_s: f64, from_s: f64, every: usize) -> Vec<Sample> {
    let mut twin = Twin::new(cfg);
    let (mut kept, mut seen) = (Vec::new(), 0usize);
    let mut keep = EachSample(|s: &Sample| {
        if s.t_s >= from_s {
            if seen.is_multiple_of(every) {
                kept.push(*s);
            }
            seen += 1;
        }
    });
    crate::twin::run::run(&mut twin, end_s, None, &mut keep);
    kept
}

fn series(name: impl Into<String>, samples: &[Sample], y: impl Fn(&Sample) -> f64) -> Series {
    Series { name: name.into(), points: samples.iter().map(|s| (s.t_s, y(s))).collect() }
}

/// Figure 12: Iq over the cycle at 500, 1500 and 3000 rpm (every 20th control period).
pub fn fig12() -> Figure {
    let series = [500.0, 1500.0, 3000.0]
        .par_iter()
        .map(|&rpm| {
            let (cfg, end, _) = paper_cycle(rpm);
            let s = simulate(cfg, end, 0.0, 20);
            series(format!("{rpm} rpm"), &s, |s| s.i_dq_meas.y)
        })
        .collect();
    Figure {
        name: "fig12_iq_three_speeds",
        title: "Iq over the paper's cycle".into(),
        x_label: "time (s)",
        y_label: "Iq (A)",
        series,
        points_only: false,
    }
}

/// Figure 14: the start-up Iq at 500 rpm with the Stribeck coefficient raised.
pub fn fig14() -> Figure {
    // Above about x1.6 the breakaway needs more than the drive's 28.7 A and the motor stalls.
    let series = [1.0, 1.25, 1.5]
        .par_iter()
        .map(|&k| {
            let (mut cfg, _, _) = paper_cycle(500.0);
            cfg.faults.push(Fault {
                kind: FaultKind::Stribeck { factor: k },
                at_s: 0.0,
                ramp_s: 0.0,
                until_s: None,
            });
            let s = simulate(cfg, 1.3, 0.98, 1);
            series(format!("Stribeck x{k}"), &s, |s| s.i_dq_meas.y)
        })
        .collect();
    Figure {
        name: "fig14_stribeck_spike",
        title: "Start-up Iq at 500 rpm, raised Stribeck coefficient".into(),
        x_label: "time (s)",
        y_label: "Iq (A)",
        series,
        points_only: false,
    }
}

/// Peak steady Iq over the sweep speeds for a configuration edit.
fn sweep(name: &str, edit: impl Fn(&mut TwinConfig) + Sync) -> Series {
    let points = SWEEP_RPM
        .par_iter()
        .map(|&rpm| {
            let (mut cfg, end, windows) = paper_cycle(rpm);
            edit(&mut cfg);
            let mut twin = Twin::new(cfg);
            (rpm, run(&mut twin, end, windows, |_| {}).peak_iq_steady_a)
        })
        .collect();
    Series { name: name.into(), points }
}

/// Figure 15: peak Iq against demand speed, motor alone and motor + ballscrew.
pub fn fig15() -> Figure {
    let motor_only = sweep("motor only", |c| {
        let f = &mut c.params.friction;
        for contact in [&mut f.nut, &mut f.screw] {
            contact.breakaway_n = 0.0;
            contact.stribeck_n = 0.0;
            contact.viscous_n_s_per_m = 0.0;
        }
        c.params.ballscrew.preload_n = 0.0;
    });
    let both = sweep("motor + ballscrew", |_| {});
    Figure {
        name: "fig15_speed_sweep",
        title: "Peak steady Iq against demand speed".into(),
        x_label: "demand speed (rpm)",
        y_label: "peak Iq (A)",
        series: vec![motor_only, both],
        points_only: false,
    }
}

/// Figure 19: peak Iq against demand speed as viscous friction rises.
pub fn fig19() -> Figure {
    let series = [1.0, 1.5, 2.0, 3.0]
        .iter()
        .map(|&k| {
            sweep(&format!("viscous x{k}"), move |c| {
                c.params.friction.nut.viscous_n_s_per_m *= k;
                c.params.friction.screw.viscous_n_s_per_m *= k;
            })
        })
        .collect();
    Figure {
        name: "fig19_viscous_friction",
        title: "Peak steady Iq as viscous friction rises".into(),
        x_label: "demand speed (rpm)",
        y_label: "peak Iq (A)",
        series,
        points_only: false,
    }
}

/// Figure 20: phase currents and Iq around a contact-angle fault seeded at 10 s, 500 rpm.
pub fn fig20() -> Figure {
    let (mut cfg, _, _) = paper_cycle(500.0);
    for (contact, deg) in [(Contact::Nut, -5.0f64), (Contact::Screw, 3.0)] {
        cfg.faults.push(Fault {
            kind: FaultKind::ContactAngle { contact, shift_rad: deg.to_radians() },
            at_s: 10.0,
            ramp_s: 0.0,
            until_s: None,
        });
    }
    let s = simulate(cfg, 10.6, 9.8, 1);
    let series = vec![
        series("ia", &s, |s| s.phase_currents().x),
        series("ib", &s, |s| s.phase_currents().y),
        series("ic", &s, |s| s.phase_currents().z),
        series("iq", &s, |s| s.i_dq_meas.y),
    ];
    Figure {
        name: "fig20_contact_angle_fault",
        title: "Contact-angle fault at 10 s, 500 rpm".into(),
        x_label: "time (s)",
        y_label: "current (A)",
        series,
        points_only: false,
    }
}

/// All line figures (12, 14, 15, 19, 20), in order.
pub fn all() -> Vec<Figure> {
    vec![fig12(), fig14(), fig15(), fig19(), fig20()]
}
