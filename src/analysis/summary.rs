//! What a run amounts to: the paper's features (peak steady-state and starting Iq), the peak
//! phase current, the final speed, and the alarms raised.

pub use super::alarms::AlarmKind;
use super::alarms::AlarmMonitor;
use super::peak::{BlockPeak, START_BLOCK_S, STEADY_BLOCK_S};
use crate::twin::Sample;
use serde::Serialize;

/// An alarm with when it first rose and how long it was up in all, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Alarm {
    /// Which alarm.
    pub kind: AlarmKind,
    /// First time it was raised, s.
    pub first_s: f64,
    /// Total time it was up, s.
    pub duration_s: f64,
}

/// Time windows the features are taken over, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Windows {
    /// Start-up window (peak starting current), s.
    pub start_s: (f64, f64),
    /// Steady-state window (the paper's peak Iq feature), s.
    pub steady_s: (f64, f64),
}

impl Windows {
    /// The windows of a trapezoid starting at `start_s` with a ramp of `ramp_s` and its ramp
    /// down at `decel_start_s`: start-up until the motor has settled, steady until the ramp down.
    pub fn for_trapezoid(start_s: f64, ramp_s: f64, decel_start_s: f64) -> Self {
        let settle =
            (start_s + crate::model::profile::paper_cycle::SETTLE_S).max(start_s + ramp_s).min(decel_start_s);
        Self { start_s: (start_s, settle), steady_s: (settle, decel_start_s) }
    }
}

/// The summary of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Largest 20 ms mean of measured Iq in the steady-state window, A ([`super::peak`]).
    pub peak_iq_steady_a: f64,
    /// Largest 1 ms mean of measured Iq in the start-up window, A.
    pub peak_iq_start_a: f64,
    /// Maximum phase-current amplitude over the run, A.
    pub peak_phase_current_a: f64,
    /// Speed at the end of the run, rpm.
    pub final_speed_rpm: f64,
    /// Largest |speed demand - speed| in the steady window, rpm.
    pub max_tracking_error_rpm: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Control periods simulated.
    pub steps: u64,
    /// Alarms raised, in order of first appearance.
    pub alarms: Vec<Alarm>,
    /// The windows used.
    pub windows: Windows,
}

/// Builds a [`Summary`] sample by sample, allocation-free.
#[derive(Debug, Clone)]
pub struct SummaryBuilder {
    windows: Windows,
    ts: f64,
    peak_steady: BlockPeak,
    peak_start: BlockPeak,
    peak_phase: f64,
    max_track: f64,
    last: Sample,
    steps: u64,
    monitor: AlarmMonitor,
    /// (first time, steps up) per alarm kind, in [`AlarmKind::ALL`] order.
    alarms: [(f64, u64); crate::analysis::alarms::ALARMS],
}

impl SummaryBuilder {
    /// A builder for a run with control period `ts` (s) and feature windows `windows`.
    pub fn new(windows: Windows, ts: f64) -> Self {
        Self {
            windows,
            ts,
            peak_steady: BlockPeak::new(windows.steady_s.0, windows.steady_s.1, STEADY_BLOCK_S, ts),
            peak_start: BlockPeak::new(windows.start_s.0, windows.start_s.1, START_BLOCK_S, ts),
            peak_phase: 0.0,
            max_track: 0.0,
            last: Sample::default(),
            steps: 0,
            monitor: AlarmMonitor::new(ts),
            alarms: [(f64::NAN, 0); crate::analysis::alarms::ALARMS],
        }
    }

    fn raise(&mut self, kind: usize, t: f64) {
        let a = &mut self.alarms[kind];
        if a.1 == 0 {
            a.0 = t;
        }
        a.1 += 1;
    }

    /// Takes in one sample.
    #[inline]
    pub fn push(&mut self, s: &Sample) {
        let t = s.t_s;
        let iq = s.i_dq_meas.y;
        let (a, b) = self.windows.steady_s;
        if t >= a && t <= b {
            self.max_track = self.max_track.max((s.speed_ref_rad_s - s.speed_rad_s).abs());
        }
        self.peak_steady.push(t, iq);
        self.peak_start.push(t, iq);
        self.peak_phase = self.peak_phase.max(s.i_dq.norm());
        for (kind, up) in self.monitor.push(s).into_iter().enumerate() {
            if up {
                self.raise(kind, t);
            }
        }
        self.last = *s;
        self.steps += 1;
    }

    /// The summary of everything pushed.
    pub fn finish(&self) -> Summary {
        let mut alarms: Vec<Alarm> = AlarmKind::ALL
            .iter()
            .zip(self.alarms.iter())
            .filter(|(_, a)| a.1 > 0)
            .map(|(&kind, a)| Alarm { kind, first_s: a.0, duration_s: a.1 as f64 * self.ts })
            .collect();
        alarms.sort_by(|x, y| x.first_s.total_cmp(&y.first_s));
        Summary {
            peak_iq_steady_a: self.peak_steady.peak().unwrap_or(0.0),
            peak_iq_start_a: self.peak_start.peak().unwrap_or(0.0),
            peak_phase_current_a: self.peak_phase,
            final_speed_rpm: self.last.speed_rad_s * 30.0 / std::f64::consts::PI,
            max_tracking_error_rpm: self.max_track * 30.0 / std::f64::consts::PI,
            duration_s: self.steps as f64 * self.ts,
            steps: self.steps,
            alarms,
            windows: self.windows,
        }
    }
}

/// Runs `twin` to `end_s`, feeding every sample to `observe`, and summarises it.
pub fn run(
    twin: &mut crate::twin::Twin,
    end_s: f64,
    windows: Windows,
    observe: impl FnMut(&Sample),
) -> Summary {
    run_until(twin, end_s, windows, &std::sync::atomic::AtomicBool::new(false), observe)
}

/// [`run`], ending early (at a control period's end) once `stop` is set, e.g. by a signal.
pub fn run_until(
    twin: &mut crate::twin::Twin,
    end_s: f64,
    windows: Windows,
    stop: &std::sync::atomic::AtomicBool,
    mut observe: impl FnMut(&Sample),
) -> Summary {
    let ts = twin.sample_time_s();
    let steps = (end_s / ts).round() as u64;
    let mut b = SummaryBuilder::new(windows, ts);
    for k in 0..steps {
        // One relaxed load every 1024 periods keeps the check off the hot path.
        if k % 1024 == 0 && stop.load(std::sync::atomic::Ordering::Relaxed) {
            break;
        }
        let s = twin.step();
        b.push(&s);
        observe(&s);
    }
    b.finish()
}
