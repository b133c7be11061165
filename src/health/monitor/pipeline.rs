//! The health pipeline every front end runs: the paper's k-NN with its features and friction
//! identification, and the model-based monitor, fed the same measured samples and fused into
//! one verdict. The dashboard, `run`, `check` and `analyse` all hold one of these, so a
//! verdict means the same wherever it is shown.

use crate::health::classify::dataset::Row;
use crate::health::classify::stream::{LiveClassifier, LiveState};
use crate::health::monitor::detectors::{HealthMonitor, MonitorState};
use crate::health::monitor::verdict::{Verdict, fuse};
use crate::model::params::Params;
use crate::twin::Sample;

/// k-NN and monitor side by side.
#[derive(Debug, Clone)]
pub struct HealthPipeline {
    live: LiveClassifier,
    monitor: HealthMonitor,
    /// The fused verdict after the last sample.
    verdict: Verdict,
}

impl HealthPipeline {
    /// A pipeline for an actuator with nominal parameters `nominal`, sampled `ts` s apart, its
    /// k-NN trained on `training` with the dashboard's settings (5 neighbours, MATLAB's ties).
    pub fn new(nominal: &Params, ts: f64, training: &[Row]) -> Self {
        Self {
            live: LiveClassifier::for_drive(training, nominal, ts),
            monitor: HealthMonitor::new(nominal, ts),
            verdict: Verdict::default(),
        }
    }

    /// Takes one sample: speed demand and measured speed (rad/s), measured Iq (A), and whether
    /// the drive held its current limit.
    #[inline]
    pub fn push(&mut self, speed_ref: f64, speed: f64, iq: f64, current_limited: bool) {
        self.live.push(speed_ref, speed, iq);
        self.monitor.push(speed_ref, speed, iq, current_limited);
        self.verdict = fuse(self.monitor.state().verdict, self.live.state().prediction);
    }

    /// Takes what the drive measured at sample `s`.
    #[inline]
    pub fn push_sample(&mut self, s: &Sample) {
        self.push(s.speed_ref_rad_s, s.speed_meas_rad_s, s.i_dq_meas.y, s.current_limited);
    }

    /// The k-NN's state: features, class, identified friction.
    pub fn live(&self) -> &LiveState {
        self.live.state()
    }

    /// The monitor's state.
    pub fn monitor(&self) -> &MonitorState {
        self.monitor.state()
    }

    /// The fused verdict.
    pub fn verdict(&self) -> Verdict {
        self.verdict
    }
}
