//! `ema-twin analyse --batch TRACES... --out FILE`: many traces through the health pipeline in
//! parallel, one row each (a fleet's actuators, a test campaign's runs). Each trace is judged
//! alone, as `analyse` judges it; a trace that cannot be read is a row with its error, and the
//! batch goes on.

use super::analyse::{analyse_file, outcome_json};
use super::atomic::write_atomically;
use super::dataset_file::Format;
use super::exit::CmdResult;
use crate::health::monitor::Detector;
use rayon::prelude::*;
use serde_json::Value;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A column's type.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Text,
    Number,
    Count,
}

/// The result columns: name, type, and where `analyse --json` holds the value.
fn columns() -> Vec<(String, Kind, String)> {
    let mut c: Vec<(String, Kind, String)> = [
        ("file", Kind::Text, "/trace"),
        ("error", Kind::Text, "/error"),
        ("rows", Kind::Count, "/rows"),
        ("sample_time_s", Kind::Number, "/sample_time_s"),
        ("end_s", Kind::Number, "/end_s"),
        ("verdict", Kind::Text, "/health/verdict"),
        ("classes", Kind::Text, "/health/classes"),
        ("confidence", Kind::Number, "/health/confidence"),
        ("reason", Kind::Text, "/health/reason"),
        ("reason_text", Kind::Text, "/health/reason_text"),
        ("mismatch", Kind::Text, "/mismatch"),
        ("residual_a", Kind::Number, "/health/residual_a"),
        ("residual_z", Kind::Number, "/health/z"),
        ("residual_mean_a", Kind::Number, "/residual_mean_a"),
        ("residual_mean_z", Kind::Number, "/residual_mean_z"),
        ("residual_max_abs_z", Kind::Number, "/residual_max_abs_z"),
        ("windows_judged", Kind::Count, "/windows_judged"),
        ("efficiency_eq_pct", Kind::Number, "/health/efficiency_eq_pct"),
        ("jam_severity", Kind::Number, "/health/jam_severity"),
    ]
    .into_iter()
    .map(|(n, k, p)| (n.to_string(), k, p.to_string()))
    .collect();
    for d in Detector::ALL {
        let n = d.name();
        c.push((format!("detector_{n}_first_s"), Kind::Number, format!("/health/detectors/{n}/first_s")));
        c.push((format!("detector_{n}_rises"), Kind::Count, format!("/health/detectors/{n}/rises")));
    }
    for (n, k, p) in [
        ("knn_class", Kind::Text, "/live/prediction/class"),
        ("knn_rpm", Kind::Number, "/live/rpm"),
        ("knn_peak_iq_a", Kind::Number, "/live/peak_iq_a"),
        ("coulomb_nm", Kind::Number, "/live/friction/coulomb_nm"),
        ("coulomb_se_nm", Kind::Number, "/live/friction/coulomb_se_nm"),
        ("viscous_nm_s_per_rad", Kind::Number, "/live/friction/viscous_nm_s_per_rad"),
        ("viscous_se_nm_s_per_rad", Kind::Number, "/live/friction/viscous_se_nm_s_per_rad"),
        ("stribeck_nm", Kind::Number, "/live/friction/stribeck_nm"),
        ("friction_reason", Kind::Text, "/live/friction_reason/reason"),
        ("efficiency_est_pct", Kind::Number, "/live/efficiency_est_pct"),
        ("efficiency_reason", Kind::Text, "/live/efficiency_reason/reason"),
    ] {
        c.push((n.to_string(), k, p.to_string()));
    }
    c
}

/// A cell as text (empty when absent): classes joined with `|`, numbers as JSON writes them.
fn cell(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => String::new(),
        Some(Value::String(s)) => s.clone(),
        Some(Value::Array(a)) => a.iter().map(|x| cell(Some(x))).collect::<Vec<_>>().join("|"),
        Some(other) => other.to_string(),
    }
}

/// `ema-twin analyse --batch`.
pub fn cmd_batch(traces: &[PathBuf], scenario: Option<&Path>, out: &Path, jobs: usize) -> CmdResult {
    let inputs: Vec<&Path> = traces.iter().map(PathBuf::as_path).collect();
    super::atomic::check_outputs(&inputs, &[("--out", out)])?;
    let params = match scenario {
        Some(s) => crate::scenario::Scenario::load(s)?.config.params,
        None => crate::model::params::Params::default(),
    };
    let training = crate::health::dataset::envelope_dataset();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(super::threads::worker_threads(jobs)).build()?;
    let bar = super::progress::progress_bar(traces.len() as u64, "analysing");
    let results: Vec<Value> = pool.install(|| {
        traces
            .par_iter()
            .map(|p| {
                let v = analyse_file(p, params.clone(), &training)
                    .and_then(|o| outcome_json(p, &o).map_err(|e| e.to_string()))
                    .unwrap_or_else(|e| serde_json::json!({ "trace": p.display().to_string(), "error": e }));
                bar.inc(1);
                v
            })
            .collect()
    });
    bar.finish_and_clear();
    let cols = columns();
    let table: Vec<Vec<String>> =
        results.iter().map(|v| cols.iter().map(|(_, _, p)| cell(v.pointer(p))).collect()).collect();
    match Format::of_output(out) {
        Format::Csv => write_atomically(out, |f| {
            let mut w = csv::Writer::from_writer(f);
            w.write_record(cols.iter().map(|c| c.0.as_str())).map_err(std::io::Error::other)?;
            for row in &table {
                w.write_record(row).map_err(std::io::Error::other)?;
            }
            w.flush()
        })?,
        Format::Parquet => write_atomically(out, |f| write_parquet(&cols, &table, f))?,
    }
    let errors = results.iter().filter(|v| v.get("error").is_some()).count();
    let mut counts: Vec<(String, usize)> = Vec::new();
    for v in results.iter().filter(|v| v.get("error").is_none()) {
        let label = cell(v.pointer("/health/verdict"));
        let label = if label.is_empty() { "none".to_string() } else { label };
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
    cols: &[(String, Kind, String)],
    table: &[Vec<String>],
    out: &mut impl Write,
) -> std::io::Result<()> {
    use arrow_array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt64Array};
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;
    let mut fields = Vec::new();
    let mut arrays: Vec<ArrayRef> = Vec::new();
    for (j, (name, kind, _)) in cols.iter().enumerate() {
        let cells = table.iter().map(|r| Some(r[j].as_str()).filter(|c| !c.is_empty()));
        let (ty, array): (DataType, ArrayRef) = match kind {
            Kind::Text => (DataType::Utf8, Arc::new(StringArray::from(cells.collect::<Vec<_>>()))),
            Kind::Number => (
                DataType::Float64,
                Arc::new(Float64Array::from(
                    cells.map(|c| c.and_then(|c| c.parse().ok())).collect::<Vec<_>>(),
                )),
            ),
            Kind::Count => (
                DataType::UInt64,
                Arc::new(UInt64Array::from(
                    cells.map(|c| c.and_then(|c| c.parse().ok())).collect::<Vec<_>>(),
                )),
            ),
        };
        fields.push(Field::new(name, ty, true));
        arrays.push(array);
    }
    let schema = Arc::new(Schema::new(fields));
    let batch = RecordBatch::try_new(schema, arrays).map_err(std::io::Error::other)?;
    let mut buf = Vec::new();
    crate::health::dataset::write_batch(&batch, &[], &mut buf).map_err(std::io::Error::other)?;
    out.write_all(&buf)
}

#[cfg(not(feature = "parquet"))]
fn write_parquet(_: &[(String, Kind, String)], _: &[Vec<String>], _: &mut impl Write) -> std::io::Result<()> {
    Err(std::io::Error::other(
        "this ema-twin was built without Parquet (feature `parquet`); write a .csv instead",
    ))
}
