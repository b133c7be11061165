//! Alarms a drive raises from its own signals, sample by sample: current at the limit, voltage
//! saturation, speed tracking lost, and a jam (tracking lost while at the current limit).

use crate::twin::Sample;
use serde::Serialize;

/// Speed error that counts as a tracking alarm: this fraction of the demand plus a floor.
const TRACKING_FRACTION: f64 = 0.1;
const TRACKING_FLOOR_RAD_S: f64 = 10.0;
/// How long the error must last before the alarm rises, s.
const TRACKING_DELAY_S: f64 = 0.2;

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
    /// Tracking lost while at the current limit: the motor cannot overcome its load.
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
}

impl AlarmMonitor {
    /// A monitor for samples `ts` (s) apart.
    pub fn new(ts: f64) -> Self {
        Self { ts, tracking_run_s: 0.0 }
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
        [s.current_limited, s.voltage_saturated, tracking, tracking && s.current_limited]
    }
}
