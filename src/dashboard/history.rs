//! Fixed-size scrolling histories of the signals the dashboard plots, sampled in simulated time
//! so that the plots look the same at any speed multiplier.

use crate::twin::Sample;
use std::collections::VecDeque;

/// Trend signals are kept at this period, s ...
pub const TREND_PERIOD_S: f64 = 0.01;
/// ... over this many points (6 s).
pub const TREND_POINTS: usize = 600;
/// Phase currents are kept every this many control periods ...
pub const WAVE_EVERY: u64 = 2;
/// ... over this many points (0.1 s at 10 kHz).
pub const WAVE_POINTS: usize = 500;

/// A bounded queue that drops its oldest value.
#[derive(Debug, Clone)]
pub struct Ring<T> {
    buf: VecDeque<T>,
    cap: usize,
}

impl<T: Copy> Ring<T> {
    /// An empty ring holding at most `cap` values.
    pub fn new(cap: usize) -> Self {
        Self { buf: VecDeque::with_capacity(cap), cap }
    }
    /// Appends, dropping the oldest value when full.
    pub fn push(&mut self, v: T) {
        if self.buf.len() == self.cap {
            self.buf.pop_front();
        }
        self.buf.push_back(v);
    }
    /// Values, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &T> {
        self.buf.iter()
    }
    /// Number of values.
    pub fn len(&self) -> usize {
        self.buf.len()
    }
    /// Whether it is empty.
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }
    /// The newest value.
    pub fn last(&self) -> Option<&T> {
        self.buf.back()
    }
    /// Empties it.
    pub fn clear(&mut self) {
        self.buf.clear();
    }
}

/// One trend point: (sim time s, value).
pub type Point = (f64, f64);

/// All plotted histories.
#[derive(Debug, Clone)]
pub struct History {
    /// Iq, A.
    pub iq: Ring<Point>,
    /// Id, A.
    pub id: Ring<Point>,
    /// Speed demand, rpm.
    pub speed_ref: Ring<Point>,
    /// Speed, rpm.
    pub speed: Ring<Point>,
    /// Friction torque at the motor, N m.
    pub friction: Ring<Point>,
    /// External-load torque at the motor, N m.
    pub load: Ring<Point>,
    /// Nut position, mm.
    pub position: Ring<Point>,
    /// Phase currents (t, ia, ib, ic), A.
    pub phases: Ring<(f64, f64, f64, f64)>,
    next_trend_s: f64,
    wave_count: u64,
}

impl Default for History {
    fn default() -> Self {
        Self {
            iq: Ring::new(TREND_POINTS),
            id: Ring::new(TREND_POINTS),
            speed_ref: Ring::new(TREND_POINTS),
            speed: Ring::new(TREND_POINTS),
            friction: Ring::new(TREND_POINTS),
            load: Ring::new(TREND_POINTS),
            position: Ring::new(TREND_POINTS),
            phases: Ring::new(WAVE_POINTS),
            next_trend_s: f64::NEG_INFINITY,
            wave_count: 0,
        }
    }
}

impl History {
    /// Records `s`, taken at display time `t_s` (s, cycles added up), where it is due.
    #[inline]
    pub fn record(&mut self, t_s: f64, s: &Sample, position_offset_m: f64) {
        if t_s >= self.next_trend_s {
            self.next_trend_s = t_s + TREND_PERIOD_S;
            let rpm = 30.0 / std::f64::consts::PI;
            self.iq.push((t_s, s.i_dq_meas.y));
            self.id.push((t_s, s.i_dq_meas.x));
            self.speed_ref.push((t_s, s.speed_ref_rad_s * rpm));
            self.speed.push((t_s, s.speed_rad_s * rpm));
            self.friction.push((t_s, s.friction_torque_nm));
            self.load.push((t_s, s.load_torque_nm));
            self.position.push((t_s, (s.position_m + position_offset_m) * 1e3));
        }
        self.wave_count += 1;
        if self.wave_count.is_multiple_of(WAVE_EVERY) {
            let abc = s.phase_currents();
            self.phases.push((t_s, abc.x, abc.y, abc.z));
        }
    }
}
