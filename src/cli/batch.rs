//! `ema-twin analyse --batch TRACES... --out FILE`: many traces through the health pipeline in
//! parallel, one row each (a fleet's actuators, a test campaign's runs). Each trace is judged
//! alone, as `analyse` judges it; a trace that cannot be read is a row with its error, and the
//! batch goes on.

use super::exit::CmdResult;
use super::table_files::Format;
use super::trace::analyse_file;
use crate::atomic::write_atomically;
use crate::health::monitor::detectors::Detector;
use crate::health::reports::trace_report::TraceReport;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A column's type.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Text,
    Number,
    Count,
}

/// A cell: `None` when the result has no such value (an empty cell, a null in Parquet).
enum Cell {
    Text(Option<String>),
    Number(Option<f64>),
    Count(Option<u64>),
}

impl Cell {
    /// An absent value of a column of kind `k`.
    fn empty(k: Kind) -> Self {
        match k {
            Kind::Text => Cell::Text(None),
            Kind::Number => Cell::Number(None),
            Kind::Count => Cell::Count(None),
        }
    }

    /// As CSV text: empty when absent, numbers as JSON writes them.
    fn text(&self) -> String {
        match self {
            Cell::Text(t) => t.clone().unwrap_or_default(),
            Cell::Number(x) => x
                .filter(|x| x.is_finite())
                .map(|x| serde_json::Value::from(x).to_string())
                .unwrap_or_default(),
            Cell::Count(n) => n.map(|n| n.to_string()).unwrap_or_default(),
        }
    }
}

/// A row: a trace's report, or why it could not be read.
type Row = (String, Result<TraceReport, String>);

/// How a column reads its cell off a report.
type Read = Box<dyn Fn(&TraceReport) -> Cell>;

/// A column: its name, kind and reading.
type Column = (String, Kind, Read);

fn text(name: &str, f: impl Fn(&TraceReport) -> Option<String> + 'static) -> Column {
    (name.to_string(), Kind::Text, Box::new(move |r| Cell::Text(f(r))))
}

fn number(name: &str, f: impl Fn(&TraceReport) -> Option<f64> + 'static) -> Column {
    (name.to_string(), Kind::Number, Box::new(move |r| Cell::Number(f(r))))
}

fn count(name: &str, f: impl Fn(&TraceReport) -> Option<u64> + 'static) -> Column {
    (name.to_string(), Kind::Count, Box::new(move |r| Cell::Count(f(r))))
}

/// A value's name as the JSON has it (a reason's snake-case name, a class).
fn name_of(v: impl serde::Serialize) -> Option<String> {
    match serde_json::to_value(v).ok()? {
        serde_json::Value::String(s) => Some(s),
        serde_json::Value::Object(o) => o.get("reason").and_then(|r| r.as_str()).map(str::to_string),
        _ => None,
    }
}

/// The result columns after `file` and `error`: a table over [`TraceReport`].
fn columns() -> Vec<Column> {
    let mut c: Vec<Column> = vec![
        count("rows", |r| Some(r.rows)),
        number("sample_time_s", |r| Some(r.sample_time_s)),
        number("end_s", |r| Some(r.end_s)),
        text("verdict", |r| r.health.verdict.clone()),
        text("classes", |r| (!r.health.classes.is_empty()).then(|| r.health.classes.join("|"))),
        number("confidence", |r| r.health.confidence),
        text("reason", |r| r.health.reason.and_then(name_of)),
        text("reason_text", |r| r.health.reason_text.clone()),
        text("mismatch", |r| r.mismatch.clone()),
        number("residual_a", |r| r.health.residual_a),
        number("residual_z", |r| r.health.z),
        number("residual_mean_a", |r| r.residual_mean_a),
        number("residual_mean_z", |r| r.residual_mean_z),
        number("residual_max_abs_z", |r| r.residual_max_abs_z),
        count("windows_judged", |r| r.windows_judged),
        number("efficiency_eq_pct", |r| r.health.efficiency_eq_pct),
        number("jam_severity", |r| r.health.jam_severity),
    ];
    for d in Detector::ALL {
        let n = d.name();
        let det = move |r: &TraceReport| r.health.detectors.as_ref().and_then(|m| m.get(n).copied());
        c.push(number(&format!("detector_{n}_first_s"), move |r| det(r).and_then(|d| d.first_s)));
        c.push(count(&format!("detector_{n}_rises"), move |r| det(r).map(|d| u64::from(d.rises))));
    }
    let friction = |r: &TraceReport| r.identification.friction;
    c.extend([
        text("knn_class", |r| r.knn.and_then(|k| name_of(k.prediction.class))),
        number("knn_rpm", |r| r.knn.map(|k| k.rpm)),
        number("knn_peak_iq_a", |r| r.knn.map(|k| k.peak_iq_a)),
        number("coulomb_nm", move |r| friction(r).map(|f| f.coulomb_nm)),
        number("coulomb_se_nm", move |r| friction(r).map(|f| f.coulomb_se_nm)),
        number("viscous_nm_s_per_rad", move |r| friction(r).map(|f| f.viscous_nm_s_per_rad)),
        number("viscous_se_nm_s_per_rad", move |r| friction(r).map(|f| f.viscous_se_nm_s_per_rad)),
        number("stribeck_nm", move |r| friction(r).map(|f| f.stribeck_nm)),
        text("friction_reason", |r| r.identification.friction_reason.map(|w| w.code().to_string())),
        number("efficiency_est_pct", |r| r.identification.efficiency_est_pct),
        text("efficiency_reason", |r| r.identification.efficiency_reason.map(|w| w.code().to_string())),
    ]);
    c
}

/// The table: header names with their kinds (`file` and `error` first, then [`columns`]),
/// and a row of cells per trace; a trace not read has empty cells but its file and error.
fn table(rows: &[Row]) -> (Vec<(String, Kind)>, Vec<Vec<Cell>>) {
    let cols = columns();
    let mut header = vec![("file".to_string(), Kind::Text), ("error".to_string(), Kind::Text)];
    header.extend(cols.iter().map(|(n, k, _)| (n.clone(), *k)));
    let cells = rows
        .iter()
        .map(|(file, r)| {
            let mut row = vec![Cell::Text(Some(file.clone())), Cell::Text(r.as_ref().err().cloned())];
            row.extend(cols.iter().map(|(_, k, read)| r.as_ref().map_or(Cell::empty(*k), read)));
            row
        })
        .collect();
    (header, cells)
}

/// `ema-twin analyse --batch`.
pub fn cmd_batch(traces: &[PathBuf], scenario: Option<&Path>, out: &Path, jobs: usize) -> CmdResult {
    let mut inputs: Vec<&Path> = traces.iter().map(PathBuf::as_path).collect();
    inputs.extend(scenario);
    crate::atomic::check_outputs(&inputs, &[("--out", out)])?;
    let params = match scenario {
        Some(s) => crate::scenario::Scenario::load(s)?.config.params,
        None => crate::model::params::Params::default(),
    };
    let training = crate::health::classify::dataset::envelope_dataset();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(super::threads::worker_threads(jobs)).build()?;
    let bar = super::progress::progress_bar(traces.len() as u64, "analysing");
    let results: Vec<Row> = pool.install(|| {
        traces
            .par_iter()
            .map(|p| {
                let r = analyse_file(p, scenario, params.clone(), &training);
                bar.inc(1);
                (p.display().to_string(), r)
            })
            .collect()
    });
    bar.finish_and_clear();
    let (header, cells) = table(&results);
    match Format::of_output(out) {
        Format::Csv => write_atomically(out, |f| {
            let mut w = csv::Writer::from_writer(f);
            w.write_record(header.iter().map(|c| c.0.as_str())).map_err(std::io::Error::other)?;
            for row in &cells {
                w.write_record(row.iter().map(Cell::text)).map_err(std::io::Error::other)?;
            }
            w.flush()
        })?,
        Format::Parquet => write_atomically(out, |f| write_parquet(&header, &cells, f))?,
    }
    let errors = results.iter().filter(|(_, r)| r.is_err()).count();
    let mut counts: Vec<(String, usize)> = Vec::new();
    for r in results.iter().filter_map(|(_, r)| r.as_ref().ok()) {
        let label = r.health.verdict.clone().unwrap_or_else(|| "none".to_string());
        match counts.iter_mut().find(|(l, _)| *l == label) {
            Some((_, n)) => *n += 1,
            None => counts.push((label, 1)),
        }
    }
    let verdicts: Vec<String> = counts.iter().map(|(l, n)| format!("{l} {n}")).collect();
    writeln!(
        super::out::stdout(),
        "{} traces: {}; {errors} not read -> {}",
        traces.len(),
        if verdicts.is_empty() { "no verdict".to_string() } else { verdicts.join(", ") },
        out.display()
    )?;
    Ok(std::process::ExitCode::SUCCESS)
}

#[cfg(feature = "parquet")]
fn write_parquet(
    header: &[(String, Kind)],
    table: &[Vec<Cell>],
    out: &mut impl Write,
) -> std::io::Result<()> {
    use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for (j, (name, kind)) in header.iter().enumerate() {
        let column = table.iter().map(|r| &r[j]);
        let (ty, array): (DataType, ArrayRef) = match kind {
            Kind::Text => (
                DataType::Utf8,
                Arc::new(StringArray::from(
                    column
                        .map(|c| if let Cell::Text(t) = c { t.as_deref() } else { None })
                        .collect::<Vec<_>>(),
                )),
            ),
            Kind::Number => (
                DataType::Float64,
                Arc::new(Float64Array::from(
                    column.map(|c| if let Cell::Number(x) = c { *x } else { None }).collect::<Vec<_>>(),
                )),
            ),
            Kind::Count => (
                DataType::UInt64,
                Arc::new(UInt64Array::from(
                    column.map(|c| if let Cell::Count(n) = c { *n } else { None }).collect::<Vec<_>>(),
                )),
            ),
        };
        fields.push(Field::new(name, ty, true));
        arrays.push(array);
    }
    let schema = Arc::new(Schema::new(fields));
    let batch = RecordBatch::try_new(schema, arrays).map_err(std::io::Error::other)?;
    let mut buf = Vec::new();
    crate::health::classify::dataset::write_batch(&batch, &[], &mut buf).map_err(std::io::Error::other)?;
    out.write_all(&buf)
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(_: &[(String, Kind)], _: &[Vec<Cell>], _: &mut impl Write) -> std::io::Result<()> {
    Err(std::io::Error::other(
        "this ema-twin was built without Parquet (feature `parquet`); write a .csv instead",
    ))
}
