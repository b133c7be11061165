//! Position control of the nut: the outer loop that turns a position demand into the speed
//! loop's demand, as an aircraft EMA is flown (the paper's cycles are speed demands instead).

use crate::model::profile::SpeedProfile;

/// Share of the acceleration limit the braking curve plans with.
const BRAKE_SHARE: f64 = 0.5;

/// A nut position demand: what the loop follows, with its own rate for feed-forward.
#[derive(Debug, Clone, PartialEq)]
pub enum PositionDemand {
    /// Piecewise linear through (time s, position m) points.
    Points(SpeedProfile),
    /// A sine, drawn from its formula (no chords, so its rate has no steps).
    Sine(Sine),
}

/// offset + amplitude sin(w (t - start)) from `start_s` to `end_s`, held before and after.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine {
    /// Centre, m.
    pub offset_m: f64,
    /// Amplitude, m.
    pub amplitude_m: f64,
    /// Angular frequency, rad/s.
    pub angular_rad_s: f64,
    /// Start of the sine, s.
    pub start_s: f64,
    /// End of the sine, s.
    pub end_s: f64,
}

impl Sine {
    /// Phase at `t_s` (rad), clamped to the sine's span.
    #[inline]
    fn phase(&self, t_s: f64) -> f64 {
        self.angular_rad_s * (t_s.clamp(self.start_s, self.end_s) - self.start_s)
    }
}

impl PositionDemand {
    /// Demanded position at `t_s`, m.
    #[inline]
    pub fn at(&mut self, t_s: f64) -> f64 {
        match self {
            Self::Points(p) => p.at(t_s),
            Self::Sine(s) => s.offset_m + s.amplitude_m * s.phase(t_s).sin(),
        }
    }

    /// Demanded position (m) and its rate (m/s) at `t_s`; the rate is 0 outside the demand's
    /// moving span.
    #[inline]
    pub fn at_with_rate(&mut self, t_s: f64) -> (f64, f64) {
        match self {
            Self::Points(p) => (p.at(t_s), p.slope_at(t_s)),
            Self::Sine(s) => {
                let (sin, cos) = s.phase(t_s).sin_cos();
                let moving = t_s >= s.start_s && t_s < s.end_s;
                let rate = if moving { s.amplitude_m * s.angular_rad_s * cos } else { 0.0 };
                (s.offset_m + s.amplitude_m * sin, rate)
            }
        }
    }
}

/// A position loop with speed feed-forward around the drive's speed loop: proportional near
/// the target, the braking curve sqrt(2 a |e|) far from it, so that a step is a trapezoid in
/// speed within the acceleration limit and stops on the target.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionLoop {
    /// The nut position demand.
    pub demand: PositionDemand,
    /// Position-loop bandwidth (its proportional gain), rad/s.
    pub bandwidth_rad_s: f64,
    /// Largest motor speed the loop asks for, rad/s.
    pub max_speed_rad_s: f64,
    /// Largest rate of change of the speed it asks for, motor rad/s^2.
    pub max_accel_rad_s2: f64,
    /// The speed demand it gave last, rad/s.
    last_rad_s: f64,
}

impl PositionLoop {
    /// The loop following `demand` (time s, nut position m) at `bandwidth_rad_s`, never asking
    /// for more than `max_speed_rad_s` or changing its demand faster than `max_accel_rad_s2`
    /// (motor, rad/s and rad/s^2).
    pub fn new(
        demand: PositionDemand,
        bandwidth_rad_s: f64,
        max_speed_rad_s: f64,
        max_accel_rad_s2: f64,
    ) -> Self {
        Self { demand, bandwidth_rad_s, max_speed_rad_s, max_accel_rad_s2, last_rad_s: 0.0 }
    }

    /// Demanded position at `t_s`, m.
    #[inline]
    pub fn position_m(&mut self, t_s: f64) -> f64 {
        self.demand.at(t_s)
    }

    /// Motor speed demand (rad/s) at `t_s` for a nut measured at `position_m`, on a screw of
    /// `lead_per_rad` (m of travel per motor radian), `dt_s` after the last call: the demand's
    /// own speed fed forward plus the correction for the position error, within the speed and
    /// acceleration limits.
    #[inline]
    pub fn speed_demand(&mut self, t_s: f64, position_m: f64, lead_per_rad: f64, dt_s: f64) -> f64 {
        let (x, v) = self.demand.at_with_rate(t_s);
        let e = x - position_m;
        // Proportional near the target; far from it, the speed from which half the
        // acceleration limit stops the nut on the target (the other half is the speed loop's
        // margin to follow the braking demand without overshoot).
        let brake = (2.0 * BRAKE_SHARE * self.max_accel_rad_s2 * lead_per_rad * e.abs()).sqrt();
        let correction = e.signum() * (self.bandwidth_rad_s * e.abs()).min(brake);
        let w = ((v + correction) / lead_per_rad).clamp(-self.max_speed_rad_s, self.max_speed_rad_s);
        let dw = self.max_accel_rad_s2 * dt_s;
        self.last_rad_s = w.clamp(self.last_rad_s - dw, self.last_rad_s + dw);
        self.last_rad_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feed_forward_plus_proportional_correction() {
        let lead = 0.005 / std::f64::consts::TAU;
        // 0 to 100 mm over 1 s: 0.1 m/s, 125.7 rad/s at the motor.
        let d = PositionDemand::Points(SpeedProfile::new(vec![(0.0, 0.0), (1.0, 0.1), (2.0, 0.1)]).unwrap());
        // No acceleration limit to speak of: the loop's own law.
        let mut l = PositionLoop::new(d, 20.0, 1000.0, 1e12);
        assert!((l.speed_demand(0.5, 0.05, lead, 1e-4) - 0.1 / lead).abs() < 1e-9);
        // 1 mm behind: 20 /s x 1 mm = 20 mm/s more.
        assert!((l.speed_demand(0.5, 0.049, lead, 1e-4) - 0.12 / lead).abs() < 1e-9);
        // Holding after the ramp: only the correction.
        assert!((l.speed_demand(1.5, 0.101, lead, 1e-4) + 0.02 / lead).abs() < 1e-9);
        // Far off: the speed limit.
        assert_eq!(l.speed_demand(1.5, 0.0, lead, 1e-4), 1000.0);
        // With an acceleration limit of 600 rad/s^2 the demand changes by 0.06 rad/s per 100 us,
        // and far from the target it follows the braking curve at half that: 20 mm off it is
        // sqrt(2 x 300 x 20 mm / lead) = 434 rad/s, under the 20 /s x 20 mm = 503 rad/s of the
        // proportional law; 0.2 mm off the proportional law's 5.0 rad/s is the smaller.
        let d = PositionDemand::Points(SpeedProfile::new(vec![(0.0, 0.1), (2.0, 0.1)]).unwrap());
        let mut l = PositionLoop::new(d, 20.0, 1000.0, 600.0);
        assert!((l.speed_demand(0.0, 0.0, lead, 1e-4) - 0.06).abs() < 1e-9);
        let settle = |l: &mut PositionLoop, x: f64| {
            (0..20_000).map(|_| l.speed_demand(1.0, x, lead, 1e-4)).last().unwrap()
        };
        let brake = (2.0 * 300.0 * 0.02 / lead).sqrt();
        assert!((settle(&mut l, 0.08) - brake).abs() < 1e-6, "{brake}");
        assert!((settle(&mut l, 0.0998) - 20.0 * 0.0002 / lead).abs() < 1e-6);
    }

    #[test]
    fn a_sine_demand_and_its_rate_come_from_the_formula() {
        // 150 +- 20 mm at 1 Hz from 1 s to 3 s.
        let w = std::f64::consts::TAU;
        let mut d = PositionDemand::Sine(Sine {
            offset_m: 0.15,
            amplitude_m: 0.02,
            angular_rad_s: w,
            start_s: 1.0,
            end_s: 3.0,
        });
        assert_eq!(d.at_with_rate(0.5), (0.15, 0.0));
        // A quarter period in: at the crest, not moving; at the start: 0.02 x 2 pi m/s.
        let (x, v) = d.at_with_rate(1.25);
        assert!((x - 0.17).abs() < 1e-15 && v.abs() < 1e-15);
        let (x, v) = d.at_with_rate(1.0);
        assert!((x - 0.15).abs() < 1e-15 && (v - 0.02 * w).abs() < 1e-15);
        let t = 1.3;
        let (x, v) = d.at_with_rate(t);
        assert!((x - (0.15 + 0.02 * (w * 0.3).sin())).abs() < 1e-15);
        assert!((v - 0.02 * w * (w * 0.3).cos()).abs() < 1e-15);
        // Held after the end.
        let (x, v) = d.at_with_rate(4.0);
        assert!((x - 0.15).abs() < 1e-12 && v == 0.0);
    }
}
