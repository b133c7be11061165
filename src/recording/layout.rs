//! What a recording holds and how it opens: the signal entities with their series names and
//! colours, and the blueprint of views.

use crate::twin::Sample;
use re_sdk::blueprint::{Blueprint, Horizontal, TextLogView, TimeSeriesView, Vertical};

/// One time-series entity: its path, series names and colours (one per value per row).
pub struct Signal {
    /// Entity path.
    pub path: &'static str,
    /// Series names, one per value in a row.
    pub names: &'static [&'static str],
    /// Series colours (RGB), one per value in a row.
    pub colours: &'static [[u8; 3]],
}

const BLUE: [u8; 3] = [31, 119, 180];
const RED: [u8; 3] = [214, 39, 40];
const GREEN: [u8; 3] = [44, 160, 44];
const GREY: [u8; 3] = [128, 128, 128];

/// Values per signal row, summed over [`SIGNALS`].
pub const SIGNAL_VALUES: usize = 18;

/// The signals logged every N control periods, in the order [`signal_values`] fills them: one
/// entity per view, because each entity's row costs a row id, a time and an offset whatever
/// its width (about 12 bytes on disk after compression, more than a noise-free value).
pub const SIGNALS: [Signal; 8] = [
    Signal { path: "motor/current/dq", names: &["iq", "id", "iq*"], colours: &[BLUE, RED, GREY] },
    Signal { path: "motor/current/abc", names: &["ia", "ib", "ic"], colours: &[BLUE, RED, GREEN] },
    Signal { path: "motor/voltage/dq", names: &["vd", "vq"], colours: &[BLUE, RED] },
    Signal { path: "motor/speed", names: &["demand", "actual"], colours: &[GREY, GREEN] },
    Signal { path: "motor/torque", names: &["electromagnetic", "motor viscous"], colours: &[BLUE, RED] },
    Signal {
        path: "motor/power",
        names: &["input", "copper loss", "mechanical"],
        colours: &[BLUE, RED, GREEN],
    },
    Signal { path: "ballscrew/torque", names: &["friction", "load"], colours: &[BLUE, RED] },
    Signal { path: "ballscrew/position", names: &["position"], colours: &[GREEN] },
];

/// The live k-NN vote shares, logged at 10 Hz.
pub const VOTES: Signal = Signal {
    path: "health/votes",
    names: &["Healthy", "Degrading", "Faulty"],
    colours: &[[46, 139, 87], [230, 145, 30], [200, 40, 40]],
};

/// The monitor's residual in healthy spreads, logged at 10 Hz.
pub const RESIDUAL_Z: Signal = Signal { path: "health/residual_z", names: &["z"], colours: &[BLUE] };

/// One row of every signal in [`SIGNALS`] order (currents A, speeds rpm, torques N m,
/// position m, voltages V, powers W).
pub fn signal_values(s: &Sample) -> [f64; SIGNAL_VALUES] {
    let rpm = 30.0 / std::f64::consts::PI;
    let abc = s.phase_currents();
    [
        s.i_dq_meas.y,
        s.i_dq_meas.x,
        s.iq_ref_a,
        abc.x,
        abc.y,
        abc.z,
        s.v_dq.x,
        s.v_dq.y,
        s.speed_ref_rad_s * rpm,
        s.speed_rad_s * rpm,
        s.torque_nm,
        s.motor_viscous_nm,
        s.input_power_w,
        s.copper_loss_w,
        s.mech_power_w,
        s.friction_torque_nm,
        s.load_torque_nm,
        s.position_m,
    ]
}

/// The text-log entities, in the order the recorder keeps them.
pub const TEXT_LOGS: [&str; 5] = ["faults", "alarms", "health/class", "health/verdict", "health/detectors"];

/// The layout the file opens on: currents, speed and screw above, health and logs below.
pub fn blueprint() -> Blueprint {
    let view = |s: &Signal, name: &str| TimeSeriesView::new(name).with_contents([s.path]).into();
    let [dq, abc, volts, speed, torque, power, screw, position] = &SIGNALS;
    Blueprint::new(Vertical::new([
        Horizontal::new([
            view(dq, "Iq, Id and iq* (A)"),
            view(abc, "Phase currents (A)"),
            view(volts, "Voltages (V)"),
        ])
        .into(),
        Horizontal::new([
            view(speed, "Speed (rpm)"),
            view(screw, "Ballscrew torques (N m)"),
            view(position, "Nut position (m)"),
            view(torque, "Motor torques (N m)"),
            view(power, "Power (W)"),
        ])
        .into(),
        Horizontal::new([
            TimeSeriesView::new("Health votes and residual z")
                .with_contents([VOTES.path, RESIDUAL_Z.path])
                .into(),
            TextLogView::new("Events").with_contents(TEXT_LOGS).into(),
        ])
        .into(),
    ]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_signal_has_one_name_and_colour_per_value() {
        let total: usize = SIGNALS.iter().map(|s| s.names.len()).sum();
        assert_eq!(total, SIGNAL_VALUES);
        for s in SIGNALS.iter().chain([&VOTES, &RESIDUAL_Z]) {
            assert_eq!(s.names.len(), s.colours.len(), "{}", s.path);
        }
    }
}
