//! What a recording holds and how it opens: the signals struct (one field per recorded signal
//! of the twin's signal table), the health entities, and the blueprint of views that plots each
//! field with its name and colour.

use crate::twin::Sample;
use crate::twin::signals::{self, SIGNALS, Signal, View};
use re_sdk::blueprint::{
    Blueprint, ContainerLike, Horizontal, TextLogView, TimeSeriesView, Vertical, VisualizableArchetype as _,
    VisualizerComponentMapping,
};
use re_sdk_types::archetypes::{Scalars, SeriesLines};

/// A scalar entity of its own (Rerun's `Scalars`): its path, series names and colours (one per
/// value per row).
pub struct Series {
    /// Entity path.
    pub path: &'static str,
    /// Series names, one per value in a row.
    pub names: &'static [&'static str],
    /// Series colours (RGB), one per value in a row.
    pub colours: &'static [[u8; 3]],
}

/// The entity holding every signal: one struct of [`SIGNAL_VALUES`] fields per row. One entity
/// because each entity's row costs a row id, a time and an offset (about 14 bytes on disk after
/// compression, more than a noisy value's 8), whatever its width.
pub const SIGNALS_ENTITY: &str = "signals";
/// The archetype name of its component.
pub const SIGNALS_ARCHETYPE: &str = "ema";
/// Its component, as Rerun names it (`archetype:field`).
pub const SIGNALS_COMPONENT: &str = "ema:signals";

/// Values per signal row: the recorded signals of the table.
pub const SIGNAL_VALUES: usize = {
    let mut n = 0;
    let mut i = 0;
    while i < SIGNALS.len() {
        if SIGNALS[i].plot.is_some() {
            n += 1;
        }
        i += 1;
    }
    n
};

/// Every field of the signals struct, in order: the recorded signals, named as the CSV names
/// them.
pub fn fields() -> impl Iterator<Item = &'static Signal> {
    signals::recorded().map(|(s, _)| s)
}

/// The live k-NN vote shares, logged at 10 Hz.
pub const VOTES: Series = Series {
    path: "health/votes",
    names: &["Healthy", "Degrading", "Faulty"],
    colours: &[[46, 139, 87], [230, 145, 30], [200, 40, 40]],
};

/// The monitor's residual in healthy spreads, logged at 10 Hz.
pub const RESIDUAL_Z: Series =
    Series { path: "health/residual_z", names: &["z"], colours: &[[31, 119, 180]] };

/// One row of the signals in [`fields`] order, in file units (the CSV's).
pub fn signal_values(s: &Sample) -> [f64; SIGNAL_VALUES] {
    let mut row = [0.0; SIGNAL_VALUES];
    for (v, f) in row.iter_mut().zip(fields()) {
        *v = f.file_value(s);
    }
    row
}

/// The text-log entities, in the order the recorder keeps them.
pub const TEXT_LOGS: [&str; 5] = ["faults", "alarms", "health/class", "health/verdict", "health/detectors"];

/// A time-series view of the signals: one line per recorded signal of `view`, its scalars read
/// from the field of the signals struct (the entity has no `Scalars` of its own, so nothing
/// else is drawn).
fn signal_view(view: View) -> ContainerLike {
    let lines = view_lines(view).map(|(s, p)| {
        SeriesLines::new()
            .with_names([p.label])
            .with_colors([p.colour])
            .with_widths([if p.demand { DEMAND_WIDTH } else { MEASURED_WIDTH }])
            .visualizer()
            .with_mappings(vec![
                VisualizerComponentMapping::new_source_component_with_selector(
                    Scalars::descriptor_scalars().component.as_str(),
                    SIGNALS_COMPONENT,
                    format!(".{}", s.name),
                )
                .into(),
            ])
    });
    TimeSeriesView::new(view.title())
        .with_contents([SIGNALS_ENTITY])
        .with_overrides(SIGNALS_ENTITY, lines)
        .into()
}

/// Line widths (UI points): a measured line wider than its demand, so that where the two
/// coincide the measured one still shows, even in a viewer that drew the demand on top.
const MEASURED_WIDTH: f32 = 1.5;
const DEMAND_WIDTH: f32 = 0.75;

/// The lines of `view` in drawing order: demands first, so that the measured lines are drawn
/// over them (a later line hides an earlier one where they coincide).
fn view_lines(view: View) -> impl Iterator<Item = (&'static Signal, signals::Plot)> {
    let of =
        move |demand: bool| signals::recorded().filter(move |(_, p)| p.view == view && p.demand == demand);
    of(true).chain(of(false))
}

/// The signal views' rows in the blueprint, top to bottom.
const VIEW_ROWS: [&[View]; 2] = [
    &[View::Currents, View::Phases, View::Voltages],
    &[View::Speed, View::ScrewTorques, View::Position, View::MotorTorques, View::Power],
];

/// The layout the file opens on: currents and voltages above, speed, torques, power and screw
/// in the middle, health and logs below.
pub fn blueprint() -> Blueprint {
    let row =
        |views: &[View]| -> ContainerLike { Horizontal::new(views.iter().map(|&v| signal_view(v))).into() };
    Blueprint::new(Vertical::new([
        row(VIEW_ROWS[0]),
        row(VIEW_ROWS[1]),
        Horizontal::new([
            // Apart: the vote shares run 0 to 1, z up to 8 and more; on one axis the votes
            // would read as a sliver.
            TimeSeriesView::new("k-NN vote shares (0-1)").with_contents([VOTES.path]).into(),
            TimeSeriesView::new("Residual z (spreads)").with_contents([RESIDUAL_Z.path]).into(),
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
    fn every_recorded_field_is_a_csv_column_and_every_view_is_laid_out() {
        for f in fields() {
            assert!(f.csv_decimals.is_some(), "{} is not a CSV column", f.name);
        }
        // The blueprint places each view once.
        let placed: Vec<View> = VIEW_ROWS.iter().flat_map(|r| r.iter().copied()).collect();
        assert_eq!(placed.len(), View::ALL.len());
        assert!(View::ALL.iter().all(|v| placed.contains(v)));
    }

    #[test]
    fn demands_are_drawn_beneath_the_measured_lines_of_their_view() {
        let currents: Vec<&str> = view_lines(View::Currents).map(|(_, p)| p.label).collect();
        assert_eq!(currents, ["iq*", "id", "iq"]);
        for view in View::ALL {
            let order: Vec<bool> = view_lines(view).map(|(_, p)| p.demand).collect();
            assert!(order.windows(2).all(|w| w[0] || !w[1]), "{view:?}: {order:?}");
            assert_eq!(order.len(), signals::recorded().filter(|(_, p)| p.view == view).count());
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
