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

/// A viewer that stops reading: `accept` takes connections and holds them unread (a stalled
/// viewer, or `kill -STOP` after the handshake); otherwise it never accepts at all (a suspended
/// viewer, whose kernel still completes the handshake). Returns its address.
pub fn silent_viewer(accept: bool) -> String {
    let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        let mut held = Vec::new();
        if accept {
            for conn in listener.incoming() {
                held.push(conn);
            }
        } else {
            std::thread::sleep(std::time::Duration::from_secs(3600));
            drop(listener);
        }
    });
    format!("rerun+http://127.0.0.1:{port}/proxy")
}
