//! Datasets as Parquet: the CSV's columns, names and units, with an explicit schema (integers,
//! floats that are null where the CSV cell is empty, names and reasons always as strings) and
//! the design in the file's key-value metadata. The rows go through their CSV form both ways, so
//! that a Parquet dataset says exactly what the CSV says and is read with the same checks.

use super::rows::{Row, read_csv, write_csv};
use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use std::sync::Arc;

/// How a column is typed.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// A count or index.
    Count,
    /// A value every row has.
    Value,
    /// A value that is null where it was not identified.
    Maybe,
    /// A name.
    Name,
    /// A reason, null where there is none.
    Reason,
}

/// Every column of a dataset, in the CSV's order, with its type.
const COLUMNS: [(&str, Kind); 31] = [
    ("run", Kind::Count),
    ("class", Kind::Name),
    ("subtype", Kind::Name),
    ("demand_rpm", Kind::Value),
    ("bn_deg", Kind::Value),
    ("bs_deg", Kind::Value),
    ("efficiency_pct", Kind::Value),
    ("load_factor", Kind::Value),
    ("jam_site", Kind::Name),
    ("jam_severity", Kind::Value),
    ("unit_viscous_nut_factor", Kind::Value),
    ("unit_viscous_screw_factor", Kind::Value),
    ("unit_breakaway_nut_factor", Kind::Value),
    ("unit_breakaway_screw_factor", Kind::Value),
    ("unit_preload_factor", Kind::Value),
    ("unit_stribeck_speed_factor", Kind::Value),
    ("measurement", Kind::Name),
    ("peak_iq_steady_a", Kind::Maybe),
    ("peak_iq_start_a", Kind::Maybe),
    ("coulomb_nm", Kind::Maybe),
    ("viscous_nm_s_per_rad", Kind::Maybe),
    ("stribeck_nm", Kind::Maybe),
    ("stribeck_speed_rad_s", Kind::Maybe),
    ("coulomb_se_nm", Kind::Maybe),
    ("viscous_se_nm_s_per_rad", Kind::Maybe),
    ("coulomb_fraction", Kind::Maybe),
    ("friction_reason", Kind::Reason),
    ("efficiency_est_pct", Kind::Maybe),
    ("efficiency_est_se_pct", Kind::Maybe),
    ("efficiency_reason", Kind::Reason),
    ("alarm_count", Kind::Count),
];

/// The dataset schema, with `metadata` (key, value) on it.
fn schema(metadata: &[(String, String)]) -> Schema {
    let fields: Vec<Field> = COLUMNS
        .iter()
        .map(|&(name, kind)| {
            let (ty, nullable) = match kind {
                Kind::Count => (DataType::UInt64, false),
                Kind::Value => (DataType::Float64, false),
                Kind::Maybe => (DataType::Float64, true),
                Kind::Name => (DataType::Utf8, false),
                Kind::Reason => (DataType::Utf8, true),
            };
            Field::new(name, ty, nullable)
        })
        .collect();
    Schema::new(fields).with_metadata(metadata.iter().cloned().collect())
}

/// Writes `rows` as Parquet (Snappy-compressed), with `metadata` (key, value) in the file.
pub fn write_parquet<W: std::io::Write + Send>(
    rows: &[Row],
    metadata: &[(String, String)],
    out: W,
) -> Result<(), String> {
    let mut text = Vec::new();
    write_csv(rows, &mut text).map_err(|e| e.to_string())?;
    let mut reader = csv::Reader::from_reader(text.as_slice());
    let header = reader.headers().map_err(|e| e.to_string())?.clone();
    let names: Vec<&str> = COLUMNS.iter().map(|c| c.0).collect();
    if header.iter().collect::<Vec<_>>() != names {
        return Err(format!("the dataset's columns changed: {header:?}"));
    }
    let records: Vec<csv::StringRecord> =
        reader.records().collect::<Result<_, _>>().map_err(|e| e.to_string())?;
    let number = |cell: &str| cell.parse::<f64>().map_err(|e| format!("`{cell}`: {e}"));
    let mut columns: Vec<ArrayRef> = Vec::with_capacity(COLUMNS.len());
    for (j, &(_, kind)) in COLUMNS.iter().enumerate() {
        let cells = records.iter().map(|r| &r[j]);
        columns.push(match kind {
            Kind::Count => Arc::new(UInt64Array::from(
                cells
                    .map(|c| c.parse::<u64>().map_err(|e| format!("`{c}`: {e}")))
                    .collect::<Result<Vec<_>, _>>()?,
            )),
            Kind::Value => Arc::new(Float64Array::from(cells.map(number).collect::<Result<Vec<_>, _>>()?)),
            Kind::Maybe => Arc::new(Float64Array::from(
                cells
                    .map(|c| if c.is_empty() { Ok(None) } else { number(c).map(Some) })
                    .collect::<Result<Vec<_>, _>>()?,
            )),
            Kind::Name => Arc::new(StringArray::from(cells.collect::<Vec<_>>())),
            Kind::Reason => {
                Arc::new(StringArray::from(cells.map(|c| (!c.is_empty()).then_some(c)).collect::<Vec<_>>()))
            }
        });
    }
    let schema = Arc::new(schema(metadata));
    let batch = RecordBatch::try_new(schema, columns).map_err(|e| e.to_string())?;
    write_batch(&batch, metadata, out)
}

/// Writes `batch` as one Snappy-compressed Parquet file stamped with this build and carrying
/// `metadata` as its key-value metadata: the writer of datasets and of batch results alike.
pub fn write_batch<W: std::io::Write + Send>(
    batch: &RecordBatch,
    metadata: &[(String, String)],
    out: W,
) -> Result<(), String> {
    let kv: Vec<parquet::file::metadata::KeyValue> =
        metadata.iter().map(|(k, v)| parquet::file::metadata::KeyValue::new(k.clone(), v.clone())).collect();
    let props = parquet::file::properties::WriterProperties::builder()
        .set_compression(parquet::basic::Compression::SNAPPY)
        .set_key_value_metadata((!kv.is_empty()).then_some(kv))
        .set_created_by(super::shard::build_name())
        .build();
    let mut writer =
        parquet::arrow::ArrowWriter::try_new(out, batch.schema(), Some(props)).map_err(|e| e.to_string())?;
    writer.write(batch).map_err(|e| e.to_string())?;
    writer.close().map_err(|e| e.to_string())?;
    Ok(())
}

/// A file's key-value metadata: (key, value) pairs.
pub type Metadata = Vec<(String, String)>;

/// Reads a Parquet dataset written by [`write_parquet`] (or any file of the same columns and
/// types): its rows, checked as a CSV dataset's are, and its key-value metadata.
pub fn read_parquet(file: std::fs::File) -> Result<(Vec<Row>, Metadata), String> {
    use arrow_array::Array;
    let builder = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(|e| format!("not a readable Parquet file: {e}"))?;
    let metadata: Metadata = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default();
    let found = builder.schema().clone();
    let expected = schema(&[]);
    for (&(name, _), want) in COLUMNS.iter().zip(expected.fields()) {
        let got = found.field_with_name(name).map_err(|_| format!("no column {name}"))?;
        if got.data_type() != want.data_type() {
            return Err(format!("column {name} is {}, not {}", got.data_type(), want.data_type()));
        }
    }
    let reader = builder.build().map_err(|e| e.to_string())?;
    // Back to the CSV form, so that the rows are read and checked by the one CSV reader.
    let mut text = COLUMNS.iter().map(|c| c.0).collect::<Vec<_>>().join(",");
    text.push('\n');
    for batch in reader {
        let batch = batch.map_err(|e| e.to_string())?;
        let cols: Vec<&ArrayRef> =
            COLUMNS.iter().map(|c| batch.column_by_name(c.0).expect("checked above")).collect();
        for i in 0..batch.num_rows() {
            for (j, (col, &(_, kind))) in cols.iter().zip(&COLUMNS).enumerate() {
                if j > 0 {
                    text.push(',');
                }
                if col.is_null(i) {
                    continue;
                }
                match kind {
                    Kind::Count => {
                        let a = col.as_any().downcast_ref::<UInt64Array>().expect("checked above");
                        text.push_str(&a.value(i).to_string());
                    }
                    Kind::Value | Kind::Maybe => {
                        let a = col.as_any().downcast_ref::<Float64Array>().expect("checked above");
                        // Shortest text that reads back as the same f64.
                        text.push_str(&format!("{:?}", a.value(i)));
                    }
                    Kind::Name | Kind::Reason => {
                        let a = col.as_any().downcast_ref::<StringArray>().expect("checked above");
                        let v = a.value(i);
                        if v.contains([',', '"', '\n', '\r']) {
                            return Err(format!("row {i}, column {}: `{v}` is not a name", COLUMNS[j].0));
                        }
                        text.push_str(v);
                    }
                }
            }
            text.push('\n');
        }
    }
    Ok((read_csv(text.as_bytes())?, metadata))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schema_names_the_csv_columns_in_order() {
        let rows = super::super::rows::default_dataset();
        let mut text = Vec::new();
        write_csv(&rows[..1], &mut text).unwrap();
        let header = String::from_utf8(text).unwrap().lines().next().unwrap().to_string();
        assert_eq!(header, COLUMNS.map(|c| c.0).join(","));
    }

    #[test]
    fn rows_round_trip_value_for_value_with_their_metadata() {
        let rows = super::super::rows::default_dataset();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("d.parquet");
        let meta = vec![("ema-twin.design".to_string(), "{\"runs\": 667}".to_string())];
        write_parquet(&rows, &meta, std::fs::File::create(&path).unwrap()).unwrap();
        let mut head = [0u8; 4];
        std::io::Read::read_exact(&mut std::fs::File::open(&path).unwrap(), &mut head).unwrap();
        assert_eq!(&head, b"PAR1");
        let (back, got) = read_parquet(std::fs::File::open(&path).unwrap()).unwrap();
        assert_eq!(back, rows);
        assert!(got.contains(&meta[0]), "{got:?}");
        // Some rows have no efficiency estimate: a reason, and a null where the value would be.
        assert!(rows.iter().any(|r| r.efficiency_reason.is_some() && r.efficiency_est_pct.is_none()));
    }
}
