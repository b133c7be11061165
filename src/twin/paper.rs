//! The paper's cycle as a ready-made run, the fixture of its tables, its dataset and the
//! monitor's trials.

use super::TwinConfig;
use super::sensors::SensorConfig;
use crate::model::params::Params;
use crate::model::profile::{SpeedProfile, Windows, paper_cycle as cycle};
use crate::units::rpm_to_rad_s;

/// The paper's cycle at `rpm` (rpm) with default parameters and ideal sensors: configuration,
/// run length (s) and feature windows.
pub fn paper_cycle(rpm: f64) -> (TwinConfig, f64, Windows) {
    let windows = Windows::for_trapezoid(cycle::START_S, rpm / cycle::ACCEL_RPM_PER_S, cycle::DECEL_START_S);
    let config = TwinConfig {
        params: Params::default(),
        profile: SpeedProfile::paper_cycle(rpm_to_rad_s(rpm)),
        position: None,
        faults: Vec::new(),
        sensors: SensorConfig::IDEAL,
        seed: 0,
        actions: Vec::new(),
    };
    (config, cycle::DURATION_S, windows)
}
