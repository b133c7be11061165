//! The signals of a run, each defined once: its name in files, its unit there, its scale from
//! SI, how it is read off a sample, whether the time-series CSV carries it and where recordings
//! plot it. The CSV, the recording's fields and views, scenario expectations, dashboard
//! snapshots and the trace reader all take their signals from [`SIGNALS`]; adding a signal is
//! adding an entry.

use super::Sample;
use crate::units::{MM_PER_M, RPM_PER_RAD_S};

/// The time axis' column in files, s.
pub const TIME: &str = "time_s";
/// Decimals of the time column in the time-series CSV: microseconds, enough for any row
/// interval that is a whole number of them (10 kHz and every divisor of 1 MHz).
pub const TIME_DECIMALS: usize = 6;
/// Decimals of the time column when the row interval is not a whole number of microseconds
/// (30 kHz, 70 kHz): nanoseconds, so that the rows read back evenly spaced to 1e-4 of a step.
pub const TIME_DECIMALS_FINE: usize = 9;

/// The time column's decimals for rows `interval_s` (s) apart.
pub fn time_decimals(interval_s: f64) -> usize {
    let us = interval_s * 1e6;
    if (us - us.round()).abs() <= 1e-6 * us.max(1.0) { TIME_DECIMALS } else { TIME_DECIMALS_FINE }
}

/// One signal.
#[derive(Debug, Clone, Copy)]
pub struct Signal {
    /// Name in files (CSV columns, recorded fields, expectations), its unit suffixed.
    pub name: &'static str,
    /// Unit in files.
    pub unit: &'static str,
    /// File units per SI unit: the file value is the SI value times this.
    pub scale: f64,
    /// Its SI value at a sample.
    pub value: fn(&Sample) -> f64,
    /// Decimals in the time-series CSV; `None`: not a CSV column.
    pub csv_decimals: Option<usize>,
    /// Where recordings plot it; `None`: not recorded.
    pub plot: Option<Plot>,
}

impl Signal {
    /// Its value at `s` in file units.
    #[inline]
    pub fn file_value(&self, s: &Sample) -> f64 {
        (self.value)(s) * self.scale
    }

    /// A file value as SI (the inverse scale is exact for rpm: 1 / (30 / pi) is pi / 30).
    #[inline]
    pub fn to_si(&self, file_value: f64) -> f64 {
        file_value * (1.0 / self.scale)
    }
}

/// A view of a recording: signals of one unit plotted together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum View {
    /// dq currents and the q-current reference, A.
    Currents,
    /// Phase currents, A.
    Phases,
    /// dq voltages, V.
    Voltages,
    /// Speed and its demand, rpm.
    Speed,
    /// Torques at the motor's shaft, N m.
    MotorTorques,
    /// Powers, W.
    Power,
    /// Torques the ballscrew puts on the motor, N m.
    ScrewTorques,
    /// Nut position, m.
    Position,
}

impl View {
    /// Every view.
    pub const ALL: [View; 8] = [
        View::Currents,
        View::Phases,
        View::Voltages,
        View::Speed,
        View::MotorTorques,
        View::Power,
        View::ScrewTorques,
        View::Position,
    ];

    /// Its title, with the unit.
    pub fn title(self) -> &'static str {
        match self {
            View::Currents => "Iq, Id and iq* (A)",
            View::Phases => "Phase currents (A)",
            View::Voltages => "Voltages (V)",
            View::Speed => "Speed (rpm)",
            View::MotorTorques => "Motor torques (N m)",
            View::Power => "Power (W)",
            View::ScrewTorques => "Ballscrew torques (N m)",
            View::Position => "Nut position (m)",
        }
    }
}

/// How a recording plots a signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plot {
    /// The view it is drawn in.
    pub view: View,
    /// Its series name there.
    pub label: &'static str,
    /// Its colour (RGB).
    pub colour: [u8; 3],
    /// Whether it is a demand or reference (grey), drawn beneath its view's measured lines so
    /// that a measured signal tracking it stays visible.
    pub demand: bool,
}

const BLUE: [u8; 3] = [31, 119, 180];
const RED: [u8; 3] = [214, 39, 40];
const GREEN: [u8; 3] = [44, 160, 44];
const GREY: [u8; 3] = [128, 128, 128];

const fn plot(view: View, label: &'static str, colour: [u8; 3]) -> Option<Plot> {
    Some(Plot { view, label, colour, demand: false })
}

const fn demand(view: View, label: &'static str) -> Option<Plot> {
    Some(Plot { view, label, colour: GREY, demand: true })
}

/// A signal in SI units (scale 1), in the CSV with `decimals` and recorded as `plot`.
const fn si(
    name: &'static str,
    unit: &'static str,
    value: fn(&Sample) -> f64,
    decimals: usize,
    plot: Option<Plot>,
) -> Signal {
    Signal { name, unit, scale: 1.0, value, csv_decimals: Some(decimals), plot }
}

/// Every signal, in the CSV's column order (the columns first, then the signals only
/// expectations read).
pub static SIGNALS: &[Signal] = &[
    Signal {
        name: "speed_demand_rpm",
        unit: "rpm",
        scale: RPM_PER_RAD_S,
        value: |s| s.speed_ref_rad_s,
        csv_decimals: Some(4),
        plot: demand(View::Speed, "demand"),
    },
    Signal {
        name: "speed_rpm",
        unit: "rpm",
        scale: RPM_PER_RAD_S,
        value: |s| s.speed_rad_s,
        csv_decimals: Some(4),
        plot: plot(View::Speed, "actual", GREEN),
    },
    Signal {
        name: "speed_meas_rpm",
        unit: "rpm",
        scale: RPM_PER_RAD_S,
        value: |s| s.speed_meas_rad_s,
        csv_decimals: Some(4),
        plot: None,
    },
    si("id_a", "A", |s| s.i_dq_meas.x, 5, plot(View::Currents, "id", RED)),
    si("iq_a", "A", |s| s.i_dq_meas.y, 5, plot(View::Currents, "iq", BLUE)),
    si("ia_a", "A", |s| s.phase_currents().x, 5, plot(View::Phases, "ia", BLUE)),
    si("ib_a", "A", |s| s.phase_currents().y, 5, plot(View::Phases, "ib", RED)),
    si("ic_a", "A", |s| s.phase_currents().z, 5, plot(View::Phases, "ic", GREEN)),
    si("friction_torque_nm", "N m", |s| s.friction_torque_nm, 5, plot(View::ScrewTorques, "friction", BLUE)),
    si("load_torque_nm", "N m", |s| s.load_torque_nm, 5, plot(View::ScrewTorques, "load", RED)),
    si("position_m", "m", |s| s.position_m, 7, plot(View::Position, "position", GREEN)),
    // A speed profile's demand is its position, so the column is the error's other half.
    si("position_demand_m", "m", |s| s.position_demand_m, 7, demand(View::Position, "demand")),
    Signal {
        name: "position_error_mm",
        unit: "mm",
        scale: MM_PER_M,
        // Its size, as the tracking error's: the signed error is the demand less the position.
        value: |s| (s.position_demand_m - s.position_m).abs(),
        csv_decimals: Some(4),
        plot: None,
    },
    si("end_stop_force_n", "N", |s| s.end_stop_force_n, 3, None),
    si("vd_v", "V", |s| s.v_dq.x, 4, plot(View::Voltages, "vd", BLUE)),
    si("vq_v", "V", |s| s.v_dq.y, 4, plot(View::Voltages, "vq", RED)),
    si("iq_ref_a", "A", |s| s.iq_ref_a, 5, demand(View::Currents, "iq*")),
    si("torque_nm", "N m", |s| s.torque_nm, 5, plot(View::MotorTorques, "electromagnetic", BLUE)),
    si("motor_viscous_nm", "N m", |s| s.motor_viscous_nm, 5, plot(View::MotorTorques, "motor viscous", RED)),
    si("input_power_w", "W", |s| s.input_power_w, 4, plot(View::Power, "input", BLUE)),
    si("copper_loss_w", "W", |s| s.copper_loss_w, 4, plot(View::Power, "copper loss", RED)),
    si("mech_power_w", "W", |s| s.mech_power_w, 4, plot(View::Power, "mechanical", GREEN)),
    si("stored_energy_j", "J", |s| s.stored_energy_j, 7, None),
    Signal {
        name: "phase_current_a",
        unit: "A",
        scale: 1.0,
        value: |s| s.i_dq_meas.norm(),
        csv_decimals: None,
        plot: None,
    },
    Signal {
        name: "tracking_error_rpm",
        unit: "rpm",
        scale: RPM_PER_RAD_S,
        value: |s| (s.speed_ref_rad_s - s.speed_rad_s).abs(),
        csv_decimals: None,
        plot: None,
    },
];

/// The signal named `name`, which must be in [`SIGNALS`]: for the few signals code reads by
/// name (a typo fails every test that reads it).
pub const fn by_name(name: &str) -> &'static Signal {
    let mut i = 0;
    while i < SIGNALS.len() {
        if eq(SIGNALS[i].name.as_bytes(), name.as_bytes()) {
            return &SIGNALS[i];
        }
        i += 1;
    }
    panic!("no such signal")
}

const fn eq(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// Measured q current, A.
pub const IQ: &Signal = by_name("iq_a");
/// Torque-current demand iq*, A.
pub const IQ_REF: &Signal = by_name("iq_ref_a");
/// Measured d current, A.
pub const ID: &Signal = by_name("id_a");
/// Phase currents, A.
pub const PHASES: [&Signal; 3] = [by_name("ia_a"), by_name("ib_a"), by_name("ic_a")];
/// Speed demand, rpm in files.
pub const SPEED_DEMAND: &Signal = by_name("speed_demand_rpm");
/// Actual speed, rpm in files.
pub const SPEED: &Signal = by_name("speed_rpm");
/// Measured speed, rpm in files.
pub const SPEED_MEAS: &Signal = by_name("speed_meas_rpm");
/// Friction torque at the motor, N m.
pub const FRICTION: &Signal = by_name("friction_torque_nm");
/// External-load torque at the motor, N m.
pub const LOAD: &Signal = by_name("load_torque_nm");
/// Nut position, m.
pub const POSITION: &Signal = by_name("position_m");

/// The time-series CSV's columns, in order.
pub fn csv_columns() -> impl Iterator<Item = &'static Signal> {
    SIGNALS.iter().filter(|s| s.csv_decimals.is_some())
}

/// The signals recordings carry, in order, with how they plot them.
pub fn recorded() -> impl Iterator<Item = (&'static Signal, Plot)> {
    SIGNALS.iter().filter_map(|s| s.plot.map(|p| (s, p)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_is_unique_and_carries_its_unit() {
        let mut names: Vec<&str> = SIGNALS.iter().map(|s| s.name).collect();
        names.push(TIME);
        let n = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), n, "a name used twice");
        let suffix = |unit: &str| match unit {
            "rpm" => "_rpm",
            "A" => "_a",
            "N m" => "_nm",
            "m" => "_m",
            "mm" => "_mm",
            "V" => "_v",
            "W" => "_w",
            "J" => "_j",
            "N" => "_n",
            other => panic!("unit {other} has no suffix"),
        };
        for s in SIGNALS {
            assert!(s.name.ends_with(suffix(s.unit)), "{} in {}", s.name, s.unit);
            assert!(s.scale > 0.0 && s.scale.is_finite());
        }
    }

    #[test]
    fn file_values_are_si_scaled_and_read_back() {
        let s = Sample { speed_rad_s: 100.0 * std::f64::consts::PI, position_m: 0.1, ..Sample::default() };
        // 100 pi rad/s is 3000 rpm; 10 cm off a demand at 0 is 100 mm.
        assert!((SPEED.file_value(&s) - 3000.0).abs() < 1e-9);
        assert!((by_name("position_error_mm").file_value(&s) - 100.0).abs() < 1e-12);
        assert_eq!(SPEED.to_si(3000.0), crate::units::rpm_to_rad_s(3000.0));
    }

    #[test]
    fn every_view_plots_something() {
        for v in View::ALL {
            assert!(recorded().any(|(_, p)| p.view == v), "{v:?} is empty");
        }
    }
}
