//! Demand profiles: piecewise linear in time, the paper's trapezoid among them, and the windows
//! of a cycle in which its features are taken.

use serde::Serialize;

/// The paper's cycle: the motor starts at 1 s; this project's ramp rate and the start of the
/// ramp down (the paper gives neither) keep the steady window 2-19 s clear of both ramps.
pub mod paper_cycle {
    /// Motor starts turning, s.
    pub const START_S: f64 = 1.0;
    /// Ramp rate, rpm/s (3000 rpm in 0.5 s).
    pub const ACCEL_RPM_PER_S: f64 = 6000.0;
    /// Ramp down starts, s.
    pub const DECEL_START_S: f64 = 19.0;
    /// Cycle length, s (a landing-gear extension).
    pub const DURATION_S: f64 = 20.0;
    /// The steady-state window starts this long after the motor starts, s (the paper: 2 s).
    pub const SETTLE_S: f64 = 1.0;
}

/// Time windows the features of a cycle are taken over, s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Windows {
    /// Start-up window (peak starting current), s.
    pub start_s: (f64, f64),
    /// Steady-state window (the paper's peak Iq feature), s.
    pub steady_s: (f64, f64),
}

impl Windows {
    /// The windows of a trapezoid starting at `start_s` with a ramp of `ramp_s` and its ramp
    /// down at `decel_start_s` (s): start-up until the motor has settled, steady until the ramp
    /// down.
    pub fn for_trapezoid(start_s: f64, ramp_s: f64, decel_start_s: f64) -> Self {
        let settle = (start_s + paper_cycle::SETTLE_S).max(start_s + ramp_s).min(decel_start_s);
        Self { start_s: (start_s, settle), steady_s: (settle, decel_start_s) }
    }
}

/// Piecewise-linear speed demand; holds the first value before its first point and the last
/// value after its last.
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedProfile {
    /// (time s, mechanical speed rad/s), strictly increasing in time.
    points: Vec<(f64, f64)>,
    /// Segment the last look-up fell in: runs advance monotonically, so most look-ups only
    /// test that they are still inside it.
    segment: Segment,
}

/// One piece of a profile: the speed w0 + slope (t - t0) for times in [from, to).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Segment {
    /// Where it holds, s (infinite before the first point and after the last).
    from_s: f64,
    to_s: f64,
    /// Its line: time s, speed rad/s there, and slope rad/s^2 (0 where the profile holds).
    t0_s: f64,
    w0_rad_s: f64,
    slope: f64,
}

impl Segment {
    /// The piece of the profile through `points` that holds at `t_s` (s).
    fn of(points: &[(f64, f64)], t_s: f64) -> Self {
        let held =
            |from_s, to_s, (t0_s, w0_rad_s): (f64, f64)| Self { from_s, to_s, t0_s, w0_rad_s, slope: 0.0 };
        // Points at or before the time.
        let k = points.partition_point(|p| p.0 <= t_s);
        match k {
            0 => held(f64::NEG_INFINITY, points[0].0, points[0]),
            k if k == points.len() => held(points[k - 1].0, f64::INFINITY, points[k - 1]),
            k => {
                let ((t0, w0), (t1, w1)) = (points[k - 1], points[k]);
                Self { from_s: t0, to_s: t1, t0_s: t0, w0_rad_s: w0, slope: (w1 - w0) / (t1 - t0) }
            }
        }
    }
}

/// Why a list of points is not a profile.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// Fewer than two points.
    #[error("a profile needs at least two points")]
    TooFewPoints,
    /// Times not strictly increasing.
    #[error("point {index}: time {time_s} s is not after the previous point's")]
    NotIncreasing {
        /// Index of the offending point.
        index: usize,
        /// Its time, s.
        time_s: f64,
    },
}

impl SpeedProfile {
    /// A profile through `points` (time s, speed rad/s).
    pub fn new(points: Vec<(f64, f64)>) -> Result<Self, ProfileError> {
        if points.len() < 2 {
            return Err(ProfileError::TooFewPoints);
        }
        for (index, w) in points.windows(2).enumerate() {
            // NaN times fail too.
            if w[1].0.partial_cmp(&w[0].0) != Some(std::cmp::Ordering::Greater) {
                return Err(ProfileError::NotIncreasing { index: index + 1, time_s: w[1].0 });
            }
        }
        let segment = Segment::of(&points, points[0].0);
        Ok(Self { points, segment })
    }

    /// The paper's cycle: standstill until `start_s`, ramp at `accel_rad_s2` to `speed_rad_s`,
    /// hold, ramp down from `decel_start_s`, standstill to `duration_s`.
    pub fn trapezoid(
        speed_rad_s: f64,
        start_s: f64,
        accel_rad_s2: f64,
        decel_start_s: f64,
        duration_s: f64,
    ) -> Result<Self, ProfileError> {
        let ramp = speed_rad_s.abs() / accel_rad_s2;
        let mut pts =
            vec![(0.0, 0.0), (start_s, 0.0), (start_s + ramp, speed_rad_s), (decel_start_s, speed_rad_s)];
        pts.push((decel_start_s + ramp, 0.0));
        if duration_s > decel_start_s + ramp {
            pts.push((duration_s, 0.0));
        }
        pts.dedup_by(|b, a| a.0 == b.0 && a.1 == b.1);
        Self::new(pts)
    }

    /// The paper's cycle at `speed_rad_s` (rad/s, below 108 000 rpm): the trapezoid of
    /// [`paper_cycle`].
    pub fn paper_cycle(speed_rad_s: f64) -> Self {
        use paper_cycle::*;
        let accel = crate::units::rpm_to_rad_s(ACCEL_RPM_PER_S);
        // Valid below 108 000 rpm, where the 6000 rpm/s ramp still ends before the ramp down.
        Self::trapezoid(speed_rad_s, START_S, accel, DECEL_START_S, DURATION_S)
            .expect("the paper's cycle is a valid profile")
    }

    /// The points, (time s, speed rad/s).
    pub fn points(&self) -> &[(f64, f64)] {
        &self.points
    }

    /// Time of the last point, s.
    pub fn end_s(&self) -> f64 {
        self.points[self.points.len() - 1].0
    }

    /// Slope of the segment at time `t_s` (per second; 0 before the first and after the
    /// last point): the demand's own rate, for feed-forward. Call after [`SpeedProfile::at`]
    /// for the same time, which finds the segment.
    #[inline]
    pub fn slope_at(&self, t_s: f64) -> f64 {
        debug_assert!(!(t_s < self.segment.from_s || t_s >= self.segment.to_s), "slope_at before at");
        self.segment.slope
    }

    /// Demand at time `t_s`, rad/s.
    #[inline]
    pub fn at(&mut self, t_s: f64) -> f64 {
        let s = &self.segment;
        if !(t_s >= s.from_s && t_s < s.to_s) {
            self.segment = Segment::of(&self.points, t_s);
        }
        let s = &self.segment;
        s.w0_rad_s + s.slope * (t_s - s.t0_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trapezoid_shape() {
        let w = 314.159;
        let mut p = SpeedProfile::trapezoid(w, 1.0, 628.318, 19.0, 20.0).unwrap();
        assert_eq!(p.at(0.5), 0.0);
        assert!((p.at(1.25) - w / 2.0).abs() < 1e-3);
        assert_eq!(p.at(10.0), w);
        assert!((p.at(19.25) - w / 2.0).abs() < 1e-3);
        assert_eq!(p.at(19.9), 0.0);
        assert_eq!(p.at(25.0), 0.0);
        // Going back in time works too.
        assert!((p.at(1.25) - w / 2.0).abs() < 1e-3);
        assert_eq!(p.end_s(), 20.0);
    }

    #[test]
    fn reversal_and_errors() {
        let mut p = SpeedProfile::new(vec![(0.0, 0.0), (1.0, 100.0), (2.0, -100.0)]).unwrap();
        assert!((p.at(1.5)).abs() < 1e-12);
        assert_eq!(p.at(2.0), -100.0);
        assert_eq!(SpeedProfile::new(vec![(0.0, 1.0)]), Err(ProfileError::TooFewPoints));
        assert!(matches!(
            SpeedProfile::new(vec![(0.0, 1.0), (0.0, 2.0)]),
            Err(ProfileError::NotIncreasing { index: 1, .. })
        ));
    }
}
