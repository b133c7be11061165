//! A trace's motions, as a fitted unit model sees them: each stretch of one direction of the
//! demand, from the demand leaving standstill, with the part fast enough to be judged (see
//! docs/real-data.md). Allocation-free per sample.

use crate::health::traces::derive::StandSample;
use serde::Serialize;

/// A direction of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Positive speed.
    Extend,
    /// Negative speed.
    Retract,
}

impl Direction {
    /// Both, in index order.
    pub const ALL: [Direction; 2] = [Direction::Extend, Direction::Retract];

    /// The direction of a speed (None at zero).
    pub fn of(speed: f64) -> Option<Self> {
        if speed > 0.0 {
            Some(Direction::Extend)
        } else if speed < 0.0 {
            Some(Direction::Retract)
        } else {
            None
        }
    }

    /// +1 or -1.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Extend => 1.0,
            Direction::Retract => -1.0,
        }
    }

    /// 0 or 1.
    pub fn index(self) -> usize {
        self as usize
    }

    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Extend => "extend",
            Direction::Retract => "retract",
        }
    }
}

/// Demand speeds below this fraction of the judged floor count as standstill: a start is
/// timed from there.
const STILL_FRACTION: f64 = 0.1;

/// Where a sample lies in the trace's motions.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Phase {
    /// The direction, when the sample is judged (fast enough, one direction since the start).
    pub judged: Option<Direction>,
    /// Time since the demand left standstill, s.
    pub since_start_s: f64,
    /// A judged stretch ended just before this sample, in this direction.
    pub ended: Option<Direction>,
}

/// Follows the demand through starts and stretches of motion.
#[derive(Debug, Clone)]
pub struct Motions {
    /// Judged from this demand speed, per direction (speed unit of the trace).
    floor: [f64; 2],
    since_start_s: f64,
    moving: Option<Direction>,
    in_stretch: Option<Direction>,
    last_t: Option<f64>,
}

impl Motions {
    /// Judges demands of at least `floor[direction]` (the trace's speed unit); a direction
    /// whose floor is infinite is never judged.
    pub fn new(floor: [f64; 2]) -> Self {
        Self { floor, since_start_s: 0.0, moving: None, in_stretch: None, last_t: None }
    }

    /// Takes the next sample.
    #[inline]
    pub fn push(&mut self, s: &StandSample) -> Phase {
        let dt = self.last_t.map_or(0.0, |t| s.t_s - t);
        self.last_t = Some(s.t_s);
        let dir = Direction::of(s.demand);
        let still = match dir {
            Some(d) => s.demand.abs() < STILL_FRACTION * self.floor[d.index()].min(f64::MAX),
            None => true,
        };
        if still || dir != self.moving {
            // A start: from standstill, or a reversal without one.
            self.since_start_s = 0.0;
            self.moving = if still { None } else { dir };
        } else {
            self.since_start_s += dt;
        }
        let judged = dir.filter(|d| !still && s.demand.abs() >= self.floor[d.index()]);
        let ended = if judged != self.in_stretch { self.in_stretch } else { None };
        self.in_stretch = judged;
        Phase { judged, since_start_s: self.since_start_s, ended }
    }

    /// The stretch still open at the end of the trace.
    pub fn open(&self) -> Option<Direction> {
        self.in_stretch
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stretches_start_and_end_with_the_demand() {
        let mut m = Motions::new([1.0, 1.0]);
        let demands = [0.0, 2.0, 2.0, 0.5, 0.0, -2.0, -2.0, 2.0];
        let phases: Vec<Phase> = demands
            .iter()
            .enumerate()
            .map(|(k, &d)| m.push(&StandSample { t_s: k as f64, demand: d, ..Default::default() }))
            .collect();
        let judged: Vec<_> = phases.iter().map(|p| p.judged).collect();
        use Direction::*;
        assert_eq!(
            judged,
            [None, Some(Extend), Some(Extend), None, None, Some(Retract), Some(Retract), Some(Extend)]
        );
        assert_eq!(phases[3].ended, Some(Extend));
        assert_eq!(phases[7].ended, Some(Retract));
        // 0.5 is above standstill (0.1): the start is timed from sample 1.
        assert_eq!(phases[3].since_start_s, 2.0);
        assert_eq!(phases[6].since_start_s, 1.0);
        assert_eq!(phases[7].since_start_s, 0.0);
    }
}
