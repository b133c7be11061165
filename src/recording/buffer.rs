//! Rows waiting to be sent as one column chunk per entity: logging row by row costs a row id, a
//! time and a message per value, sending columns costs the message once per chunk, and a
//! struct per row costs the row id and time once for all its fields.

use re_sdk::log::TimeColumn;
use re_sdk::{ComponentDescriptor, SerializedComponentBatch, SerializedComponentColumn};
use re_sdk_types::archetypes::{Scalars, TextLog};
use re_sdk_types::components::TextLogLevel;
use std::sync::Arc;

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
            let array = Arc::new(re_sdk::external::arrow::array::Float64Array::from(std::mem::take(v)));
            let batch = SerializedComponentBatch::new(array, Scalars::descriptor_scalars());
            let cols = batch.partitioned(std::iter::repeat_n(w, rows)).map(|c| vec![c]).unwrap_or_default();
            v.reserve(rows * w);
            out.push((time.clone(), cols));
        }
        out
    }
}

/// Rows of one entity whose component is a struct of named `f64` fields, one struct per row.
pub struct StructRows {
    times_ns: Vec<i64>,
    /// One column per field.
    columns: Vec<Vec<f64>>,
    fields: re_sdk::external::arrow::datatypes::Fields,
    descriptor: ComponentDescriptor,
}

impl StructRows {
    /// Empty rows of a struct with these field names, component `component` of archetype
    /// `archetype`, room reserved for `rows` rows.
    pub fn new(archetype: &'static str, component: &'static str, names: &[&str], rows: usize) -> Self {
        use re_sdk::external::arrow::datatypes::{DataType, Field};
        Self {
            times_ns: Vec::with_capacity(rows),
            columns: names.iter().map(|_| Vec::with_capacity(rows)).collect(),
            fields: names.iter().map(|n| Field::new(*n, DataType::Float64, false)).collect(),
            descriptor: ComponentDescriptor {
                archetype: Some(archetype.into()),
                component: component.into(),
                component_type: None,
            },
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

    /// Appends one row at `t_ns`: one value per field, in order.
    pub fn push(&mut self, t_ns: i64, row: &[f64]) {
        self.times_ns.push(t_ns);
        for (c, &v) in self.columns.iter_mut().zip(row) {
            c.push(v);
        }
    }

    /// The held rows as a time column and the struct column; empties the buffer and keeps its
    /// capacity.
    pub fn take(&mut self, timeline: &'static str) -> (TimeColumn, Vec<SerializedComponentColumn>) {
        use re_sdk::external::arrow::array::{ArrayRef, Float64Array, StructArray};
        let time = TimeColumn::new_duration_nanos(timeline, self.times_ns.iter().copied());
        let rows = self.times_ns.len();
        self.times_ns.clear();
        let arrays: Vec<ArrayRef> = self
            .columns
            .iter_mut()
            .map(|c| {
                let a: ArrayRef = Arc::new(Float64Array::from(std::mem::take(c)));
                c.reserve(rows);
                a
            })
            .collect();
        // Infallible: the fields and arrays are built together, all of one length.
        let cols = StructArray::try_new(self.fields.clone(), arrays, None)
            .ok()
            .and_then(|a| {
                SerializedComponentBatch::new(Arc::new(a), self.descriptor.clone())
                    .partitioned(std::iter::repeat_n(1, rows))
                    .ok()
            })
            .map(|c| vec![c])
            .unwrap_or_default();
        (time, cols)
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
    fn struct_rows_keep_each_field_in_its_column() {
        use re_sdk::external::arrow::array::{Array, AsArray};
        use re_sdk::external::arrow::datatypes::Float64Type;
        let mut b = StructRows::new("ema", "ema:s", &["a_v", "b_a"], 4);
        b.push(10, &[1.0, 2.0]);
        b.push(20, &[3.0, 4.0]);
        b.push(30, &[5.0, 6.0]);
        assert_eq!(b.len(), 3);
        let (time, cols) = b.take("t");
        assert!(b.is_empty());
        assert_eq!(time.times_raw(), &[10, 20, 30]);
        assert_eq!(cols.len(), 1);
        assert_eq!(cols[0].descriptor.component.as_str(), "ema:s");
        // One struct per row.
        let list = &cols[0].list_array;
        assert_eq!(list.value_offsets(), &[0, 1, 2, 3]);
        let st = list.values().as_struct();
        let field =
            |name: &str| st.column_by_name(name).unwrap().as_primitive::<Float64Type>().values().to_vec();
        assert_eq!(field("a_v"), vec![1.0, 3.0, 5.0]);
        assert_eq!(field("b_a"), vec![2.0, 4.0, 6.0]);
        assert_eq!(st.null_count(), 0);
        // The buffer is reusable.
        b.push(40, &[7.0, 8.0]);
        assert_eq!(b.take("t").0.times_raw(), &[40]);
    }

    #[test]
    fn simulated_seconds_round_to_the_nearest_nanosecond() {
        assert_eq!(nanos(0.6144), 614_400_000);
        assert_eq!(nanos(1e-10), 0);
        assert_eq!(nanos(2.0000000006), 2_000_000_001);
    }
}
