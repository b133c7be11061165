//! Fixed-size scrolling histories of the signals the dashboard plots, sampled in simulated time
//! so that the plots look the same at any speed multiplier.

use crate::health::monitor::verdict::ClassSet;
use crate::twin::Sample;
use crate::twin::signals::{FRICTION, ID, IQ, IQ_REF, LOAD, POSITION, SPEED, SPEED_DEMAND, Signal};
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

/// One trend point: (sim time s, value in the signal's file units).
pub type Point = (f64, f64);

/// The signals the trends keep, in the order of [`History::trends`] and of snapshots.
pub const TRENDS: [&Signal; 8] = [IQ, IQ_REF, ID, SPEED_DEMAND, SPEED, FRICTION, LOAD, POSITION];

/// All plotted histories.
#[derive(Debug, Clone)]
pub struct History {
    /// Iq, A.
    pub iq: Ring<Point>,
    /// Its demand iq*, A.
    pub iq_ref: Ring<Point>,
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
    /// Nut position over the session, m (the travel of earlier cycles added).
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
            iq_ref: Ring::new(TREND_POINTS),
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
    /// The trends of [`TRENDS`], in its order.
    pub fn trends(&self) -> [&Ring<Point>; TRENDS.len()] {
        [
            &self.iq,
            &self.iq_ref,
            &self.id,
            &self.speed_ref,
            &self.speed,
            &self.friction,
            &self.load,
            &self.position,
        ]
    }

    fn trends_mut(&mut self) -> [&mut Ring<Point>; TRENDS.len()] {
        let Self { iq, iq_ref, id, speed_ref, speed, friction, load, position, .. } = self;
        [iq, iq_ref, id, speed_ref, speed, friction, load, position]
    }

    /// Records `s`, taken at display time `t_s` (s, cycles added up), where it is due; the nut's
    /// travel in earlier cycles, `position_offset_m` (m), is added to its position.
    #[inline]
    pub fn record(&mut self, t_s: f64, s: &Sample, position_offset_m: f64) {
        if t_s >= self.next_trend_s {
            self.next_trend_s = t_s + TREND_PERIOD_S;
            let session = Sample { position_m: s.position_m + position_offset_m, ..*s };
            for (signal, ring) in TRENDS.iter().zip(self.trends_mut()) {
                ring.push((t_s, signal.file_value(&session)));
            }
        }
        self.wave_count += 1;
        if self.wave_count.is_multiple_of(WAVE_EVERY) {
            let abc = s.phase_currents();
            self.phases.push((t_s, abc.x, abc.y, abc.z));
        }
    }
}

/// The verdict over the whole session, in at most [`SESSION_BUCKETS`] buckets whose length
/// doubles whenever they fill (pairs merged): bounded memory however long the session. A
/// bucket keeps its severest verdict *as it was*: a class set that could not be told apart
/// stays a set, so that an honest ambiguity is never stored as a fault.
#[derive(Debug, Clone)]
pub struct SessionTrend {
    buckets: Vec<ClassSet>,
    /// Severest verdict of the bucket being filled, and the entries in it.
    open: (ClassSet, usize),
    /// Entries per bucket.
    per_bucket: usize,
}

/// Buckets of the session trend.
pub const SESSION_BUCKETS: usize = 64;

/// The severer of two verdicts: the worse worst class first; at the same worst class, a single
/// class outranks a set (Faulty alone outranks "Degrading or Faulty"). Not judged ranks last.
pub fn severer(a: ClassSet, b: ClassSet) -> ClassSet {
    let key = |s: ClassSet| (s.worst(), s.single().is_some());
    if key(b) > key(a) { b } else { a }
}

impl Default for SessionTrend {
    fn default() -> Self {
        Self { buckets: Vec::with_capacity(SESSION_BUCKETS), open: (ClassSet::default(), 0), per_bucket: 1 }
    }
}

impl SessionTrend {
    /// Adds one entry (an empty set: not judged).
    pub fn push(&mut self, c: ClassSet) {
        self.open = (severer(self.open.0, c), self.open.1 + 1);
        if self.open.1 < self.per_bucket {
            return;
        }
        self.buckets.push(self.open.0);
        self.open = (ClassSet::default(), 0);
        if self.buckets.len() == SESSION_BUCKETS {
            let merged: Vec<_> = self.buckets.chunks(2).map(|p| severer(p[0], p[1])).collect();
            self.buckets = merged;
            self.per_bucket *= 2;
        }
    }

    /// Entries each bucket covers.
    pub fn per_bucket(&self) -> usize {
        self.per_bucket
    }

    /// The trend in at most `width` cells, oldest first: each the severest of the buckets it
    /// covers, the bucket being filled included.
    pub fn cells(&self, width: usize) -> Vec<ClassSet> {
        let mut all = self.buckets.clone();
        if self.open.1 > 0 {
            all.push(self.open.0);
        }
        if all.len() <= width || width == 0 {
            return if width == 0 { Vec::new() } else { all };
        }
        (0..width)
            .map(|i| {
                let (a, b) =
                    (i * all.len() / width, ((i + 1) * all.len() / width).max(i * all.len() / width + 1));
                all[a..b].iter().copied().fold(ClassSet::default(), severer)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::health::features::class::HealthClass::{Degrading, Faulty, Healthy};

    #[test]
    fn the_session_trend_keeps_the_worst_class_in_bounded_buckets() {
        let (h, d, f) = (ClassSet::of(Healthy), ClassSet::of(Degrading), ClassSet::of(Faulty));
        let mut t = SessionTrend::default();
        for _ in 0..1000 {
            t.push(h);
        }
        t.push(f);
        for _ in 0..1000 {
            t.push(d);
        }
        let cells = t.cells(1000);
        assert!(cells.len() <= SESSION_BUCKETS + 1, "{}", cells.len());
        assert!(t.per_bucket() >= 2001 / SESSION_BUCKETS);
        // The single Faulty entry survives every merge, in order between the two halves.
        let at = cells.iter().position(|c| *c == f).expect("the Faulty entry is kept");
        assert!(cells[..at].iter().all(|c| *c == h));
        assert!(cells[at + 1..].iter().all(|c| *c == d));
        // Squeezed into 4 cells: still there.
        assert!(t.cells(4).contains(&f));
        assert_eq!(t.cells(0), Vec::new());
    }

    #[test]
    fn an_ambiguity_is_kept_as_one_and_never_becomes_a_fault() {
        let h = ClassSet::of(Healthy);
        let all = h.with(Degrading).with(Faulty);
        let mut t = SessionTrend::default();
        for i in 0..3000 {
            t.push(if (1000..1010).contains(&i) { all } else { h });
        }
        let cells = t.cells(8);
        assert!(cells.contains(&all) && !cells.contains(&ClassSet::of(Faulty)), "{cells:?}");
        // Faulty alone outranks the ambiguity that names it; the ambiguity outranks Degrading.
        assert_eq!(severer(all, ClassSet::of(Faulty)), ClassSet::of(Faulty));
        assert_eq!(severer(ClassSet::of(Degrading), all), all);
        assert_eq!(severer(ClassSet::default(), h), h);
    }
}
