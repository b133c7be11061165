//! Helpers shared by the integration tests.
#![allow(dead_code)]

use ema_twin::analysis::summary::{Summary, run};
use ema_twin::twin::faults::Fault;
use ema_twin::twin::paper::paper_cycle;
use ema_twin::twin::{Sample, Twin, TwinConfig};

/// The paper cycle at `rpm` with `edit` applied to its configuration, run to the end; returns
/// the summary and every sample.
pub fn run_cycle(rpm: f64, faults: Vec<Fault>, edit: impl FnOnce(&mut TwinConfig)) -> (Summary, Vec<Sample>) {
    let (mut cfg, duration, windows) = paper_cycle(rpm);
    cfg.faults = faults;
    edit(&mut cfg);
    let mut twin = Twin::new(cfg);
    let mut samples = Vec::new();
    let s = run(&mut twin, duration, windows, |x| samples.push(*x));
    (s, samples)
}

/// Mean of `f` over the samples with t in [a, b).
pub fn mean(samples: &[Sample], a: f64, b: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    let v: Vec<f64> = samples.iter().filter(|s| s.t_s >= a && s.t_s < b).map(f).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// Max of `f` over the samples with t in [a, b).
pub fn max(samples: &[Sample], a: f64, b: f64, f: impl Fn(&Sample) -> f64) -> f64 {
    samples.iter().filter(|s| s.t_s >= a && s.t_s < b).map(f).fold(f64::NEG_INFINITY, f64::max)
}
