//! What a run amounts to: the paper's features (peak steady-state and starting Iq), the peak
//! phase current, the final speed, and the alarms raised.

use super::peak::{BlockPeak, START_BLOCK_S, STEADY_BLOCK_S};
use crate::model::elementary::running_max;
use crate::model::profile::Windows;
use crate::twin::Sample;
use crate::twin::alarms::{ALARMS, AlarmFlags, AlarmKind};
use crate::twin::run::{EachSample, Observer};
use crate::units::{m_to_mm, rad_s_to_rpm};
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
    /// Largest |position demand - position| over the run, mm, when a position loop ran (None
    /// for a speed profile).
    pub max_position_error_mm: Option<f64>,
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
    /// Largest |i_dq|^2 so far, A^2.
    peak_phase_sq: f64,
    max_track: f64,
    /// Largest |position demand - position|, m: 0 exactly under a speed profile, whose demand
    /// is its position.
    max_position_error: f64,
    /// Speed at the last sample, rad/s.
    last_speed_rad_s: f64,
    steps: u64,
    /// (first time, steps up) per alarm kind, in [`AlarmKind::ALL`] order.
    alarms: [(f64, u64); ALARMS],
}

impl SummaryBuilder {
    /// A builder for a run with control period `ts` (s) and feature windows `windows`.
    pub fn new(windows: Windows, ts: f64) -> Self {
        Self {
            windows,
            ts,
            peak_steady: BlockPeak::new(windows.steady_s.0, windows.steady_s.1, STEADY_BLOCK_S, ts),
            peak_start: BlockPeak::new(windows.start_s.0, windows.start_s.1, START_BLOCK_S, ts),
            peak_phase_sq: 0.0,
            max_track: 0.0,
            max_position_error: 0.0,
            last_speed_rad_s: 0.0,
            steps: 0,
            alarms: [(f64::NAN, 0); ALARMS],
        }
    }

    fn raise(&mut self, kind: usize, t: f64) {
        let a = &mut self.alarms[kind];
        if a.1 == 0 {
            a.0 = t;
        }
        a.1 += 1;
    }

    /// Takes in one sample with the alarms up at it.
    #[inline(always)]
    pub fn push(&mut self, s: &Sample, alarms: &AlarmFlags) {
        let t = s.t_s;
        let iq = s.i_dq_meas.y;
        let (a, b) = self.windows.steady_s;
        if t >= a && t <= b {
            self.max_track = running_max(self.max_track, (s.speed_ref_rad_s - s.speed_rad_s).abs());
        }
        self.peak_steady.push(t, iq);
        self.peak_start.push(t, iq);
        // Squared: the square root of the largest is the largest root, taken once at the end.
        self.peak_phase_sq = running_max(self.peak_phase_sq, s.i_dq.norm_squared());
        self.max_position_error =
            running_max(self.max_position_error, (s.position_demand_m - s.position_m).abs());
        // Nearly every sample has no alarm up: one test for all of them.
        if alarms.iter().fold(false, |any, &up| any | up) {
            for (kind, &up) in alarms.iter().enumerate() {
                if up {
                    self.raise(kind, t);
                }
            }
        }
        self.last_speed_rad_s = s.speed_rad_s;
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
            peak_phase_current_a: self.peak_phase_sq.sqrt(),
            final_speed_rpm: rad_s_to_rpm(self.last_speed_rad_s),
            max_tracking_error_rpm: rad_s_to_rpm(self.max_track),
            // A speed profile reports its position as its own demand.
            max_position_error_mm: (self.max_position_error > 0.0).then(|| m_to_mm(self.max_position_error)),
            duration_s: self.steps as f64 * self.ts,
            steps: self.steps,
            alarms,
            windows: self.windows,
        }
    }
}

impl<C: ?Sized> Observer<C> for SummaryBuilder {
    #[inline(always)]
    fn observe(&mut self, s: &Sample, alarms: &AlarmFlags, _: &C) {
        self.push(s, alarms);
    }
}

/// Runs `twin` from its start to `end_s` (s), feeding every sample to `observe`, and
/// summarises it.
pub fn run(
    twin: &mut crate::twin::Twin,
    end_s: f64,
    windows: Windows,
    observe: impl FnMut(&Sample),
) -> Summary {
    let mut b = SummaryBuilder::new(windows, twin.sample_time_s());
    crate::twin::run::run(twin, end_s, None, &mut (&mut b, EachSample(observe)));
    b.finish()
}
