//! Alarms the drive raises from its own signals, sample by sample: current at the limit,
//! voltage saturation, speed tracking lost (beyond the speed loop's designed lag), and a jam
//! (held back from the demand at the current limit, or a stall at the limit for [`STALL_S`]: a
//! seizure is reported within 100 ms). The run loop
//! ([`super::run`]) evaluates them once per control period for every consumer.

use super::Sample;
use crate::model::elementary::running_max;
use crate::model::params::DriveParams;
use crate::units::rpm_to_rad_s;
use serde::Serialize;

/// Speed error that counts as a tracking alarm: this fraction of the demand ...
const TRACKING_FRACTION: f64 = 0.05;
/// ... plus this band, rad/s (50 rpm: the paper drive's lag behind its 3000 rpm/s ramps is
/// 46 rpm, which is not a fault).
const TRACKING_FLOOR_RAD_S: f64 = rpm_to_rad_s(50.0);
/// How long the error must last before the alarm rises, s.
const TRACKING_DELAY_S: f64 = 0.15;
/// Over-speed: the speed beyond this multiple of the largest demand so far ...
const OVERSPEED_FACTOR: f64 = 1.2;
/// ... plus this band, rad/s (100 rpm), raises the alarm at once.
const OVERSPEED_FLOOR_RAD_S: f64 = rpm_to_rad_s(100.0);
/// Stall: the speed below this fraction of a demand of at least [`STALL_MIN_DEMAND_RAD_S`] ...
const STALL_ALARM_FRACTION: f64 = 0.05;
/// ... for this long, s, whatever the current.
const STALL_ALARM_S: f64 = 0.2;
/// A stall at the current limit this long raises the jam alarm, s.
pub const STALL_S: f64 = 0.03;
/// Below this fraction of the demand the motor counts as stalled ...
pub const STALL_FRACTION: f64 = 0.5;
/// ... for demands of at least this much, rad/s.
pub const STALL_MIN_DEMAND_RAD_S: f64 = 5.0;

/// Whether a drive at the current limit with demand `speed_ref` and speed `speed` (rad/s) is
/// stalled.
#[inline]
pub fn stalled(current_limited: bool, speed_ref: f64, speed: f64) -> bool {
    current_limited
        && speed_ref.abs() >= STALL_MIN_DEMAND_RAD_S
        && speed.abs() < STALL_FRACTION * speed_ref.abs()
}

/// Alarm kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AlarmKind {
    /// The speed loop asked for more than the drive's current limit.
    CurrentLimit,
    /// The current loops asked for more than the DC link can give.
    VoltageSaturation,
    /// Speed far from its demand for longer than the tracking delay.
    SpeedTracking,
    /// Tracking lost while at the current limit short of the demand (not voltage-limited), or
    /// stalled there: the motor cannot overcome its load.
    Jam,
    /// Faster than the demand allows: a runaway.
    OverSpeed,
    /// Not turning although asked to, at any current.
    Stall,
    /// The nut is pressed into an end stop of the stroke.
    EndStop,
}

/// Number of alarm kinds.
pub const ALARMS: usize = 7;

impl AlarmKind {
    /// All kinds, in index order.
    pub const ALL: [AlarmKind; ALARMS] = [
        AlarmKind::CurrentLimit,
        AlarmKind::VoltageSaturation,
        AlarmKind::SpeedTracking,
        AlarmKind::Jam,
        AlarmKind::OverSpeed,
        AlarmKind::Stall,
        AlarmKind::EndStop,
    ];

    /// Position in [`AlarmKind::ALL`] and in [`AlarmFlags`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Its name in scenario files and JSON.
    pub fn name(self) -> &'static str {
        match self {
            AlarmKind::CurrentLimit => "current_limit",
            AlarmKind::VoltageSaturation => "voltage_saturation",
            AlarmKind::SpeedTracking => "speed_tracking",
            AlarmKind::Jam => "jam",
            AlarmKind::OverSpeed => "over_speed",
            AlarmKind::Stall => "stall",
            AlarmKind::EndStop => "end_stop",
        }
    }

    /// At most 13 characters, for narrow displays.
    pub fn short_label(self) -> &'static str {
        match self {
            AlarmKind::VoltageSaturation => "voltage sat.",
            AlarmKind::SpeedTracking => "tracking",
            AlarmKind::Jam => "jam",
            other => other.label(),
        }
    }

    /// Short label for displays.
    pub fn label(self) -> &'static str {
        match self {
            AlarmKind::CurrentLimit => "current limit",
            AlarmKind::VoltageSaturation => "voltage saturation",
            AlarmKind::SpeedTracking => "speed tracking",
            AlarmKind::Jam => "jam detected",
            AlarmKind::OverSpeed => "over-speed",
            AlarmKind::Stall => "stall",
            AlarmKind::EndStop => "end stop",
        }
    }
}

/// Which alarms are up for one sample, in [`AlarmKind::ALL`] order.
pub type AlarmFlags = [bool; ALARMS];

/// Streaming alarm detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlarmMonitor {
    ts: f64,
    /// The speed loop's designed lag behind a ramp per unit of ramp rate, s: (1 - b) / (z ws)
    /// for reference weight b and a PI zero at z ws.
    lag_s: f64,
    /// How much of the lag allowance is left each period once the ramp has ended: the decay
    /// of the loop's slowest pole over one period.
    lag_decay: f64,
    /// The lag the demand's recent ramps allow, rad/s.
    lag_allowance_rad_s: f64,
    /// The demand at the last sample, rad/s.
    last_demand_rad_s: f64,
    tracking_run_s: f64,
    stall_s: f64,
    still_s: f64,
    max_demand_rad_s: f64,
}

impl AlarmMonitor {
    /// A monitor for samples `ts` (s) apart from a drive whose speed loop does not lag a ramp
    /// (a 1DOF PI: its transient lag is within the tracking floor).
    pub fn new(ts: f64) -> Self {
        Self {
            ts,
            lag_s: 0.0,
            lag_decay: 0.0,
            lag_allowance_rad_s: 0.0,
            last_demand_rad_s: 0.0,
            tracking_run_s: 0.0,
            stall_s: 0.0,
            still_s: 0.0,
            max_demand_rad_s: 0.0,
        }
    }

    /// A monitor for drive `drive`: its control period, and the lag its speed loop is designed
    /// to have behind a ramp. A PI with reference weight b < 1 (2DOF) and its zero at z ws
    /// lags a ramp of rate a by (1 - b) a / (z ws) in steady state (the error's transfer
    /// function s (s + (1 - b) ws) / (s^2 + ws s + z ws^2) on a ramp), 136 rpm for a
    /// 6000 rpm/s ramp at b = 0.5, z = 0.25, ws = 100 rad/s: a design, not a fault, so the
    /// tracking band widens by it while the demand ramps and for the loop's settling after.
    pub fn for_drive(drive: &DriveParams) -> Self {
        let ws = drive.speed_bandwidth_rad_s;
        let z = drive.speed_pi_zero_ratio;
        // The slowest closed-loop pole: ws (1 - sqrt(1 - 4 z)) / 2, or the real part ws / 2
        // of a complex pair.
        let slow = ws * (1.0 - (1.0 - 4.0 * z).max(0.0).sqrt()) / 2.0;
        let ts = drive.sample_time_s();
        Self {
            lag_s: (1.0 - drive.speed_reference_weight) / (z * ws),
            lag_decay: (-slow * ts).exp(),
            ..Self::new(ts)
        }
    }

    /// The alarms up at sample `s`.
    #[inline(always)]
    pub fn push(&mut self, s: &Sample) -> AlarmFlags {
        // A 1DOF loop (the default) has no lag to allow for: the allowance stays 0.
        if self.lag_s > 0.0 {
            let ramp = (s.speed_ref_rad_s - self.last_demand_rad_s).abs() / self.ts;
            self.last_demand_rad_s = s.speed_ref_rad_s;
            self.lag_allowance_rad_s = (self.lag_s * ramp).max(self.lag_allowance_rad_s * self.lag_decay);
        }
        let err = (s.speed_ref_rad_s - s.speed_rad_s).abs();
        let band =
            TRACKING_FRACTION * s.speed_ref_rad_s.abs() + TRACKING_FLOOR_RAD_S + self.lag_allowance_rad_s;
        if err > band {
            self.tracking_run_s += self.ts;
        } else {
            self.tracking_run_s = 0.0;
        }
        let tracking = self.tracking_run_s > TRACKING_DELAY_S;
        let stall = stalled(s.current_limited, s.speed_ref_rad_s, s.speed_meas_rad_s);
        self.stall_s = if stall { self.stall_s + self.ts } else { 0.0 };
        // A jam is the motor held back from its demand at the limit: short of the demand in
        // its direction, the voltage not the cause. A motor driven past its demand (a runaway
        // under an aiding load) is over-speed, one out of voltage is voltage saturation.
        // The demand's sign by copysign: signum's NaN test is not needed under a comparison.
        let behind = s.speed_meas_rad_s * 1f64.copysign(s.speed_ref_rad_s) < s.speed_ref_rad_s.abs();
        let jam =
            (tracking && s.current_limited && behind && !s.voltage_saturated) || self.stall_s >= STALL_S;
        self.max_demand_rad_s = running_max(self.max_demand_rad_s, s.speed_ref_rad_s.abs());
        let overspeed =
            s.speed_meas_rad_s.abs() > OVERSPEED_FACTOR * self.max_demand_rad_s + OVERSPEED_FLOOR_RAD_S;
        let still = s.speed_ref_rad_s.abs() >= STALL_MIN_DEMAND_RAD_S
            && s.speed_meas_rad_s.abs() < STALL_ALARM_FRACTION * s.speed_ref_rad_s.abs();
        self.still_s = if still { self.still_s + self.ts } else { 0.0 };
        let stall = self.still_s >= STALL_ALARM_S;
        [s.current_limited, s.voltage_saturated, tracking, jam, overspeed, stall, s.at_end_stop]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(demand_rpm: f64, speed_rpm: f64, limited: bool) -> Sample {
        Sample {
            speed_ref_rad_s: rpm_to_rad_s(demand_rpm),
            speed_rad_s: rpm_to_rad_s(speed_rpm),
            speed_meas_rad_s: rpm_to_rad_s(speed_rpm),
            current_limited: limited,
            ..Sample::default()
        }
    }

    /// Feeds `s` for `seconds` at 10 kHz; returns when (s) each alarm first rose.
    fn feed(m: &mut AlarmMonitor, s: &Sample, seconds: f64) -> [Option<f64>; ALARMS] {
        let mut first = [None; ALARMS];
        for k in 0..(seconds * 1e4).round() as u64 {
            for (f, up) in first.iter_mut().zip(m.push(s)) {
                if up && f.is_none() {
                    *f = Some(k as f64 * 1e-4);
                }
            }
        }
        first
    }

    #[test]
    fn names_are_the_json_names() {
        for k in AlarmKind::ALL {
            assert_eq!(serde_json::to_value(k).unwrap(), k.name());
        }
    }

    #[test]
    fn tracking_band_is_five_percent_plus_fifty_rpm_for_150_ms() {
        let i = AlarmKind::SpeedTracking.index();
        // 3000 rpm: the band is 200 rpm. 190 rpm short never alarms; 210 rpm short does, after
        // 150 ms.
        let mut m = AlarmMonitor::new(1e-4);
        assert_eq!(feed(&mut m, &sample(3000.0, 2810.0, false), 1.0)[i], None);
        let mut m = AlarmMonitor::new(1e-4);
        let t = feed(&mut m, &sample(3000.0, 2790.0, false), 1.0)[i].unwrap();
        assert!((t - 0.15).abs() < 2e-4, "{t}");
    }

    #[test]
    fn over_speed_and_stall() {
        let mut m = AlarmMonitor::new(1e-4);
        feed(&mut m, &sample(1000.0, 1000.0, false), 0.1);
        // 1.2 x 1000 + 100 rpm = 1300 rpm: 1290 is tolerated, 1310 is a runaway, at once.
        assert_eq!(feed(&mut m, &sample(1000.0, 1290.0, false), 0.1)[AlarmKind::OverSpeed.index()], None);
        assert_eq!(
            feed(&mut m, &sample(1000.0, 1310.0, false), 0.1)[AlarmKind::OverSpeed.index()],
            Some(0.0)
        );
        // Not turning (under 5 % of the demand) for 0.2 s is a stall at any current; at the
        // current limit it is also the jam alarm, after 30 ms.
        let mut m = AlarmMonitor::new(1e-4);
        let f = feed(&mut m, &sample(1000.0, 10.0, false), 0.5);
        assert!((f[AlarmKind::Stall.index()].unwrap() - 0.2).abs() < 2e-4);
        assert_eq!(f[AlarmKind::Jam.index()], None);
        let mut m = AlarmMonitor::new(1e-4);
        let f = feed(&mut m, &sample(1000.0, 10.0, true), 0.5);
        assert!((f[AlarmKind::Jam.index()].unwrap() - STALL_S).abs() < 2e-4);
        // A slow but turning motor (10 % of the demand) is no stall.
        let mut m = AlarmMonitor::new(1e-4);
        assert_eq!(feed(&mut m, &sample(1000.0, 100.0, false), 0.5)[AlarmKind::Stall.index()], None);
    }
}
