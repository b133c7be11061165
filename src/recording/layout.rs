//! What a recording holds and how it opens: the signals struct with its fields, the health
//! entities, and the blueprint of views that plots each field with its name and colour.

use crate::twin::Sample;
use re_sdk::blueprint::{
    Blueprint, ContainerLike, Horizontal, TextLogView, TimeSeriesView, Vertical, VisualizableArchetype as _,
    VisualizerComponentMapping,
};
use re_sdk_types::archetypes::{Scalars, SeriesLines};

/// A scalar entity of its own (Rerun's `Scalars`): its path, series names and colours (one per
/// value per row).
pub struct Signal {
    /// Entity path.
    pub path: &'static str,
    /// Series names, one per value in a row.
    pub names: &'static [&'static str],
    /// Series colours (RGB), one per value in a row.
    pub colours: &'static [[u8; 3]],
}

/// One field of the [`SIGNALS_ENTITY`] struct: a series of one view.
pub struct Field {
    /// Struct field name, the `run --csv` column of the same value (unit suffixed).
    pub name: &'static str,
    /// Series name in the view.
    pub label: &'static str,
    /// Series colour (RGB).
    pub colour: [u8; 3],
}

/// One time-series view of the signals: its title (with the unit) and its series.
pub struct SignalView {
    /// View title.
    pub title: &'static str,
    /// The fields it plots.
    pub fields: &'static [Field],
}

const BLUE: [u8; 3] = [31, 119, 180];
const RED: [u8; 3] = [214, 39, 40];
const GREEN: [u8; 3] = [44, 160, 44];
const GREY: [u8; 3] = [128, 128, 128];

/// The entity holding every signal: one struct of [`SIGNAL_VALUES`] fields per row. One entity
/// because each entity's row costs a row id, a time and an offset (about 14 bytes on disk after
/// compression, more than a noisy value's 8), whatever its width.
pub const SIGNALS_ENTITY: &str = "signals";
/// The archetype name of its component.
pub const SIGNALS_ARCHETYPE: &str = "ema";
/// Its component, as Rerun names it (`archetype:field`).
pub const SIGNALS_COMPONENT: &str = "ema:signals";

/// Values per signal row, summed over [`VIEWS`].
pub const SIGNAL_VALUES: usize = 18;

const fn field(name: &'static str, label: &'static str, colour: [u8; 3]) -> Field {
    Field { name, label, colour }
}

/// The views of the signals, in the order [`signal_values`] fills the fields.
pub const VIEWS: [SignalView; 8] = [
    SignalView {
        title: "Iq, Id and iq* (A)",
        fields: &[field("iq_a", "iq", BLUE), field("id_a", "id", RED), field("iq_ref_a", "iq*", GREY)],
    },
    SignalView {
        title: "Phase currents (A)",
        fields: &[field("ia_a", "ia", BLUE), field("ib_a", "ib", RED), field("ic_a", "ic", GREEN)],
    },
    SignalView { title: "Voltages (V)", fields: &[field("vd_v", "vd", BLUE), field("vq_v", "vq", RED)] },
    SignalView {
        title: "Speed (rpm)",
        fields: &[field("speed_demand_rpm", "demand", GREY), field("speed_rpm", "actual", GREEN)],
    },
    SignalView {
        title: "Motor torques (N m)",
        fields: &[
            field("torque_nm", "electromagnetic", BLUE),
            field("motor_viscous_nm", "motor viscous", RED),
        ],
    },
    SignalView {
        title: "Power (W)",
        fields: &[
            field("input_power_w", "input", BLUE),
            field("copper_loss_w", "copper loss", RED),
            field("mech_power_w", "mechanical", GREEN),
        ],
    },
    SignalView {
        title: "Ballscrew torques (N m)",
        fields: &[field("friction_torque_nm", "friction", BLUE), field("load_torque_nm", "load", RED)],
    },
    SignalView { title: "Nut position (m)", fields: &[field("position_m", "position", GREEN)] },
];

/// Every field of the signals struct, in order.
pub fn fields() -> impl Iterator<Item = &'static Field> {
    VIEWS.iter().flat_map(|v| v.fields.iter())
}

/// The live k-NN vote shares, logged at 10 Hz.
pub const VOTES: Signal = Signal {
    path: "health/votes",
    names: &["Healthy", "Degrading", "Faulty"],
    colours: &[[46, 139, 87], [230, 145, 30], [200, 40, 40]],
};

/// The monitor's residual in healthy spreads, logged at 10 Hz.
pub const RESIDUAL_Z: Signal = Signal { path: "health/residual_z", names: &["z"], colours: &[BLUE] };

/// One row of the signals in [`fields`] order (currents A, voltages V, speeds rpm, torques
/// N m, powers W, position m).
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

/// A time-series view of the signals: one line per field, its scalars read from the field of
/// the signals struct (the entity has no `Scalars` of its own, so nothing else is drawn).
fn signal_view(v: &SignalView) -> ContainerLike {
    let lines = v.fields.iter().map(|f| {
        SeriesLines::new().with_names([f.label]).with_colors([f.colour]).visualizer().with_mappings(vec![
            VisualizerComponentMapping::new_source_component_with_selector(
                Scalars::descriptor_scalars().component.as_str(),
                SIGNALS_COMPONENT,
                format!(".{}", f.name),
            )
            .into(),
        ])
    });
    TimeSeriesView::new(v.title).with_contents([SIGNALS_ENTITY]).with_overrides(SIGNALS_ENTITY, lines).into()
}

/// The layout the file opens on: currents and voltages above, speed, torques, power and screw
/// in the middle, health and logs below.
pub fn blueprint() -> Blueprint {
    let [dq, abc, volts, speed, torque, power, screw, position] = &VIEWS;
    Blueprint::new(Vertical::new([
        Horizontal::new([signal_view(dq), signal_view(abc), signal_view(volts)]).into(),
        Horizontal::new([
            signal_view(speed),
            signal_view(screw),
            signal_view(position),
            signal_view(torque),
            signal_view(power),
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
    fn every_field_is_named_once_and_every_signal_has_a_colour_per_value() {
        let names: Vec<&str> = fields().map(|f| f.name).collect();
        assert_eq!(names.len(), SIGNAL_VALUES);
        let mut unique = names.clone();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), names.len(), "{names:?}");
        for s in [&VOTES, &RESIDUAL_Z] {
            assert_eq!(s.names.len(), s.colours.len(), "{}", s.path);
        }
    }

    #[test]
    fn the_field_names_are_the_csv_columns_of_the_same_values() {
        let columns: Vec<&str> = crate::cli::trace::HEADER.split(',').collect();
        for f in fields() {
            assert!(columns.contains(&f.name), "{} is not a CSV column", f.name);
        }
    }

    #[test]
    fn the_component_is_named_as_rerun_names_a_dynamic_archetype_field() {
        use re_sdk::AsComponents as _;
        let array: re_sdk::external::arrow::array::ArrayRef =
            std::sync::Arc::new(re_sdk::external::arrow::array::Float64Array::from(vec![1.0]));
        let batches = re_sdk_types::DynamicArchetype::new(SIGNALS_ARCHETYPE)
            .with_component_from_data("signals", array)
            .as_serialized_batches();
        assert_eq!(batches[0].descriptor.component.as_str(), SIGNALS_COMPONENT);
    }
}
