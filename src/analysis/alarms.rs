//! Alarms a drive raises from its own signals, sample by sample: current at the limit, voltage
//! saturation, speed tracking lost, and a jam (tracking lost while at the current limit, or a
//! stall at the limit for [`STALL_S`]: a seizure is reported within 100 ms).

use crate::twin::Sample;
use serde::Serialize;

/// Speed error that counts as a tracking alarm: this fraction of the demand plus a floor.
const TRACKING_FRACTION: f64 = 0.1;
const TRACKING_FLOOR_RAD_S: f64 = 10.0;
/// How long the error must last before the alarm rises, s.
const TRACKING_DELAY_S: f64 = 0.2;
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
    /// Tracking lost while at the current limit, or stalled there: the motor cannot overcome
    /// its load.
    Jam,
}

impl AlarmKind {
    /// All kinds, in index order.
    pub const ALL: [AlarmKind; 4] =
        [AlarmKind::CurrentLimit, AlarmKind::VoltageSaturation, AlarmKind::SpeedTracking, AlarmKind::Jam];

    /// Position in [`AlarmKind::ALL`] and in [`AlarmFlags`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Short label for displays.
    pub fn label(self) -> &'static str {
        match self {
            AlarmKind::CurrentLimit => "current limit",
            AlarmKind::VoltageSaturation => "voltage saturation",
            AlarmKind::SpeedTracking => "speed tracking",
            AlarmKind::Jam => "jam detected",
        }
    }
}

/// Which alarms are up for one sample, in [`AlarmKind::ALL`] order.
pub type AlarmFlags = [bool; 4];

/// Streaming alarm detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlarmMonitor {
    ts: f64,
    tracking_run_s: f64,
    stall_s: f64,
}

impl AlarmMonitor {
    /// A monitor for samples `ts` (s) apart.
    pub fn new(ts: f64) -> Self {
        Self { ts, tracking_run_s: 0.0, stall_s: 0.0 }
    }

    /// The alarms up at sample `s`.
    #[inline]
    pub fn push(&mut self, s: &Sample) -> AlarmFlags {
        let err = (s.speed_ref_rad_s - s.speed_rad_s).abs();
        if err > TRACKING_FRACTION * s.speed_ref_rad_s.abs() + TRACKING_FLOOR_RAD_S {
            self.tracking_run_s += self.ts;
        } else {
            self.tracking_run_s = 0.0;
        }
        let tracking = self.tracking_run_s > TRACKING_DELAY_S;
        let stall = stalled(s.current_limited, s.speed_ref_rad_s, s.speed_meas_rad_s);
        self.stall_s = if stall { self.stall_s + self.ts } else { 0.0 };
        let jam = (tracking && s.current_limited) || self.stall_s >= STALL_S;
        [s.current_limited, s.voltage_saturated, tracking, jam]
    }
}
