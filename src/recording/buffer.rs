//! Rows waiting to be sent as one column chunk per entity: logging row by row costs a row id, a
//! time and a message per value, sending columns costs them once per chunk.

use re_sdk::log::TimeColumn;
use re_sdk::{SerializedComponentBatch, SerializedComponentColumn};
use re_sdk_types::archetypes::{Scalars, TextLog};
use re_sdk_types::components::TextLogLevel;

/// Nanoseconds of simulated time `t_s` (s), as the `sim_time` duration timeline holds it.
pub fn nanos(t_s: f64) -> i64 {
    (t_s * 1e9).round() as i64
}

/// Scalar rows of one or more entities sharing their times: `widths[e]` values per row for
/// entity `e`.
pub struct ScalarRows {
    times_ns: Vec<i64>,
    values: Vec<Vec<f64>>,
    widths: Vec<usize>,
}

impl ScalarRows {
    /// Empty rows of entities with these widths, room reserved for `rows` rows.
    pub fn new(widths: &[usize], rows: usize) -> Self {
        Self {
            times_ns: Vec::with_capacity(rows),
            values: widths.iter().map(|w| Vec::with_capacity(rows * w)).collect(),
            widths: widths.to_vec(),
        }
    }

    /// Rows held.
    pub fn len(&self) -> usize {
        self.times_ns.len()
    }

    /// Whether no row is held.
    pub fn is_empty(&self) -> bool {
        self.times_ns.is_empty()
    }

    /// Appends one row at `t_ns`: `row` holds every entity's values, in order.
    pub fn push(&mut self, t_ns: i64, row: &[f64]) {
        self.times_ns.push(t_ns);
        let mut rest = row;
        for (v, &w) in self.values.iter_mut().zip(&self.widths) {
            let (mine, tail) = rest.split_at(w);
            v.extend_from_slice(mine);
            rest = tail;
        }
    }

    /// The held rows as (time column, component columns) per entity, in order; empties the
    /// buffer and keeps its capacity.
    pub fn take(&mut self, timeline: &'static str) -> Vec<(TimeColumn, Vec<SerializedComponentColumn>)> {
        let time = TimeColumn::new_duration_nanos(timeline, self.times_ns.iter().copied());
        let rows = self.times_ns.len();
        self.times_ns.clear();
        let mut out = Vec::with_capacity(self.values.len());
        for (v, &w) in self.values.iter_mut().zip(&self.widths) {
            // Straight into an Arrow array: the archetype's builder goes through optional values.
            let array =
                std::sync::Arc::new(re_sdk::external::arrow::array::Float64Array::from(std::mem::take(v)));
            let batch = SerializedComponentBatch::new(array, Scalars::descriptor_scalars());
            let cols = batch.partitioned(std::iter::repeat_n(w, rows)).map(|c| vec![c]).unwrap_or_default();
            v.reserve(rows * w);
            out.push((time.clone(), cols));
        }
        out
    }
}

/// Text-log rows of one entity.
#[derive(Default)]
pub struct TextRows {
    times_ns: Vec<i64>,
    texts: Vec<String>,
    levels: Vec<TextLogLevel>,
}

impl TextRows {
    /// Appends one message at `t_ns`.
    pub fn push(&mut self, t_ns: i64, text: String, level: &str) {
        self.times_ns.push(t_ns);
        self.texts.push(text);
        self.levels.push(TextLogLevel::from(level));
    }

    /// Whether no row is held.
    pub fn is_empty(&self) -> bool {
        self.times_ns.is_empty()
    }

    /// The held rows as a time column and component columns; empties the buffer.
    pub fn take(&mut self, timeline: &'static str) -> (TimeColumn, Vec<SerializedComponentColumn>) {
        let time = TimeColumn::new_duration_nanos(timeline, self.times_ns.drain(..));
        let cols = TextLog::update_fields()
            .with_many_text(self.texts.drain(..))
            .with_many_level(self.levels.drain(..))
            .columns_of_unit_batches()
            .map(Iterator::collect)
            .unwrap_or_default();
        (time, cols)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_split_into_their_entities_in_order() {
        let mut b = ScalarRows::new(&[1, 3], 4);
        b.push(10, &[1.0, 2.0, 3.0, 4.0]);
        b.push(20, &[5.0, 6.0, 7.0, 8.0]);
        assert_eq!(b.len(), 2);
        let out = b.take("t");
        assert!(b.is_empty());
        assert_eq!(out.len(), 2);
        assert_eq!(out[0].0.num_rows(), 2);
        assert_eq!(out[1].0.times_raw(), &[10, 20]);
        // Two rows of three values each: offsets 0, 3, 6.
        let list = &out[1].1[0].list_array;
        assert_eq!(list.value_offsets(), &[0, 3, 6]);
        assert_eq!(list.values().len(), 6);
    }

    #[test]
    fn simulated_seconds_round_to_the_nearest_nanosecond() {
        assert_eq!(nanos(0.6144), 614_400_000);
        assert_eq!(nanos(1e-10), 0);
        assert_eq!(nanos(2.0000000006), 2_000_000_001);
    }
}
