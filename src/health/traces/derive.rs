//! Samples of a trace in SI units, and the two slope stages that complete them: speeds derived
//! from positions where the trace logs no speed, and accelerations, each a least-squares slope
//! over [`SLOPE_HALF_S`] either side. Rows go in as read; samples come out up to twice that many
//! samples late, so memory stays constant over any length.

use super::layout::SLOPE_HALF_S;
use std::collections::VecDeque;

/// One sample of a trace, SI.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StandSample {
    /// CSV line of the row.
    pub line: u64,
    /// Time, s.
    pub t_s: f64,
    /// Measured speed: rad/s of the motor, or m/s of the nut (see [`SpeedFrom`]).
    pub speed: f64,
    /// Demanded speed, same unit (the measured one where the trace has no demand).
    pub demand: f64,
    /// Acceleration of the measured speed, speed unit per s.
    pub accel: f64,
    /// Nut position, m, when logged.
    pub position_m: Option<f64>,
    /// Nut position demand, m, when logged.
    pub position_demand_m: Option<f64>,
    /// Axial load, N (0 when not logged).
    pub load_n: f64,
    /// The current: Iq for a field-oriented drive, else the drive current, A.
    pub current_a: f64,
    /// Whether the drive held its current limit (from the flag column; else false, and the
    /// reader's user infers it).
    pub limited: Option<bool>,
}

#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Raw {
    pub(super) sample: StandSample,
    /// Measured motion: speed, or position to be differentiated.
    pub(super) motion: f64,
    /// Demanded motion, same kind.
    pub(super) demand: Option<f64>,
}

/// The two slope stages: speeds (from positions, when derived) and accelerations, each over
/// [`SLOPE_HALF_S`] either side. Rows go in as read; samples come out complete, in order.
#[derive(Debug, Clone)]
pub struct Deriver {
    dt: f64,
    half: usize,
    derived: bool,
    /// Whether accelerations are wanted (the paper actuator's monitor takes its own).
    accel: bool,
    /// Rows waiting for their speed slope, with the history it needs.
    raw: VecDeque<Raw>,
    /// Index in `raw` of the next row to complete.
    next_raw: usize,
    /// Samples with speeds, waiting for their acceleration slope.
    mid: VecDeque<StandSample>,
    /// Index in `mid` of the next sample to complete.
    next_mid: usize,
}

/// Least-squares slope of `values` at equally spaced times `dt` apart.
fn slope(values: impl Iterator<Item = f64> + Clone, dt: f64) -> f64 {
    let n = values.clone().count();
    if n < 2 {
        return 0.0;
    }
    let k_mean = (n as f64 - 1.0) / 2.0;
    let v_mean = values.clone().sum::<f64>() / n as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for (k, v) in values.enumerate() {
        let dk = k as f64 - k_mean;
        num += dk * (v - v_mean);
        den += dk * dk;
    }
    num / (den * dt)
}

impl Deriver {
    /// Stages for samples `dt` s apart; `derived`: the motion is a position, whose slope is the
    /// speed (else it is the speed itself).
    pub fn new(dt: f64, derived: bool) -> Self {
        let half = ((SLOPE_HALF_S / dt).round() as usize).max(1);
        Self {
            dt,
            half,
            derived,
            accel: true,
            raw: VecDeque::with_capacity(2 * half + 2),
            next_raw: 0,
            mid: VecDeque::with_capacity(2 * half + 2),
            next_mid: 0,
        }
    }

    /// Takes the next sample (its speeds and acceleration to be filled in) with its measured
    /// motion (position, m, or speed) and demand of the same kind; completed samples go to
    /// `out`.
    #[inline]
    pub fn push(
        &mut self,
        sample: StandSample,
        motion: f64,
        demand: Option<f64>,
        out: &mut impl FnMut(StandSample),
    ) {
        self.push_raw(Raw { sample, motion, demand }, out);
    }

    pub(super) fn push_raw(&mut self, raw: Raw, out: &mut impl FnMut(StandSample)) {
        self.raw.push_back(raw);
        self.drain(false, out);
    }

    /// Leaves accelerations at 0, for a reader that does not use them.
    pub fn without_acceleration(mut self) -> Self {
        self.accel = false;
        self
    }

    /// Emits every sample still waiting (their windows cut off at the end).
    pub fn finish(&mut self, out: &mut impl FnMut(StandSample)) {
        self.drain(true, out);
    }

    /// Moves rows whose slope windows are complete (all of them at the end) on.
    fn drain(&mut self, end: bool, out: &mut impl FnMut(StandSample)) {
        let (dt, h, derived) = (self.dt, self.half, self.derived);
        // Rows before `next_raw` are the history the next row's slope needs.
        while self.next_raw < self.raw.len() && (end || self.raw.len() > self.next_raw + h) {
            let idx = self.next_raw;
            let (lo, hi) = (idx.saturating_sub(h), (idx + h).min(self.raw.len() - 1));
            let r = self.raw[idx];
            let mut s = r.sample;
            if derived {
                s.speed = slope(self.raw.range(lo..=hi).map(|x| x.motion), dt);
                s.demand = match r.demand {
                    Some(_) => slope(self.raw.range(lo..=hi).map(|x| x.demand.unwrap_or(x.motion)), dt),
                    None => s.speed,
                };
            } else {
                s.speed = r.motion;
                s.demand = r.demand.unwrap_or(r.motion);
            }
            self.mid.push_back(s);
            self.next_raw += 1;
            if self.next_raw > h {
                self.raw.pop_front();
                self.next_raw -= 1;
            }
            self.drain_mid(dt, false, out);
        }
        if end {
            self.drain_mid(dt, true, out);
        }
    }

    /// The acceleration stage: the slope of the measured speed over the same half-width.
    fn drain_mid(&mut self, dt: f64, end: bool, out: &mut impl FnMut(StandSample)) {
        let h = self.half;
        while self.next_mid < self.mid.len() && (end || self.mid.len() > self.next_mid + h) {
            let idx = self.next_mid;
            let (lo, hi) = (idx.saturating_sub(h), (idx + h).min(self.mid.len() - 1));
            let mut s = self.mid[idx];
            if self.accel {
                s.accel = slope(self.mid.range(lo..=hi).map(|x| x.speed), dt);
            }
            out(s);
            self.next_mid += 1;
            if self.next_mid > h {
                self.mid.pop_front();
                self.next_mid -= 1;
            }
        }
    }
}
