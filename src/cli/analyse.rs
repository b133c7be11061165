//! `ema-twin analyse TRACE.csv`: a recorded or measured trace through the health pipeline.

use super::exit::CmdResult;
use crate::health::monitor::Detector;
use crate::health::report::MonitorReport;
use crate::health::trace::{Analysis, TraceAnalyser};
use crate::health::verdict::Verdict;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// Reads `path` (CSV with a header) and analyses it against the nominal parameters of
/// `scenario` (the built-in defaults when `None`).
pub fn cmd_analyse(path: &Path, scenario: Option<&Path>, json: bool) -> CmdResult {
    let params = match scenario {
        Some(s) => crate::scenario::Scenario::load(s)?.config.params,
        None => crate::model::params::Params::default(),
    };
    let shown = path.display();
    // A device or a pipe could stream forever (/dev/zero is one endless row) or block at open
    // (a FIFO without a writer): only regular files are read, checked before opening.
    let meta = std::fs::metadata(path).map_err(|e| format!("{shown}: {e}"))?;
    if meta.is_dir() {
        return Err(format!("{shown}: is a folder, not a trace CSV").into());
    }
    if !meta.is_file() {
        return Err(format!("{shown}: not a regular file (a device or a pipe); give a trace CSV file").into());
    }
    let file = std::fs::File::open(path).map_err(|e| format!("{shown}: {e}"))?;
    let mut reader =
        csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(std::io::BufReader::new(file));
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| format!("{shown}: cannot read the header: {e}"))?
        .iter()
        .map(|h| h.trim_start_matches('\u{feff}').to_string())
        .collect();
    let training = crate::health::dataset::envelope_dataset();
    let mut a = TraceAnalyser::new(&header, params, &training).map_err(|e| format!("{shown}: {e}"))?;
    let mut record = csv::StringRecord::new();
    loop {
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {
                let line = record.position().map_or(0, |p| p.line());
                a.push(line, &record).map_err(|e| format!("{shown}: {e}"))?;
            }
            Err(e) => {
                let line = e.position().map_or(String::new(), |p| format!("line {}: ", p.line()));
                return Err(format!("{shown}: {line}not a CSV row ({e})").into());
            }
        }
    }
    let analysis = a.finish().map_err(|e| format!("{shown}: {e}"))?;
    let mut out = std::io::stdout().lock();
    if json {
        let mut v = serde_json::to_value(&analysis)?;
        v["trace"] = serde_json::Value::String(path.display().to_string());
        v["health"] = analysis.report.to_json(&analysis.verdict);
        writeln!(out, "{v}")?;
    } else {
        print(&mut out, path, &analysis)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn print(out: &mut impl Write, path: &Path, a: &Analysis) -> std::io::Result<()> {
    let v = a.verdict;
    writeln!(
        out,
        "trace               {} ({} rows, {:.6} s apart, to {:.3} s)",
        path.display(),
        a.rows,
        a.sample_time_s,
        a.end_s
    )?;
    print_verdict(out, &v)?;
    let dash = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("-".to_string(), f);
    let m = &a.report.last;
    writeln!(
        out,
        "residual            {} windows judged, mean {}, largest |z| {}",
        a.windows_judged,
        dash(a.residual_mean_a, &|x| format!("{x:+.3} A")),
        dash(a.residual_max_abs_z, &|x| format!("{x:.1}")),
    )?;
    writeln!(
        out,
        "identified          eta~ {}, jam~ {} (separable: {})",
        dash(m.efficiency_eq_pct, &|x| format!("{x:.0} %")),
        dash(m.jam_severity, &|x| format!("{x:.2}")),
        m.separable
    )?;
    let l = &a.live;
    match l.prediction {
        Some(p) => writeln!(
            out,
            "k-NN                {} at {:.0} rpm, peak Iq {:.2} A",
            p.class, l.rpm, l.peak_iq_a
        )?,
        None => writeln!(out, "k-NN                - (the trace does not end on a steady plateau)")?,
    }
    match (l.friction, l.friction_reason) {
        (Some(f), _) => writeln!(
            out,
            "friction            Coulomb {:.3} N m, viscous {:.5} N m s/rad, Stribeck {:.3} N m",
            f.coulomb_nm, f.viscous_nm_s_per_rad, f.stribeck_nm
        )?,
        (None, why) => {
            writeln!(out, "friction            - ({})", why.map_or("not identified", |w| w.short()))?
        }
    }
    print_detectors(out, &a.report)?;
    writeln!(out, "verdict over time:")?;
    for (t, label) in &a.report.verdicts {
        writeln!(out, "  {t:9.3} s  {label}")?;
    }
    Ok(())
}

/// The verdict line of `run` and `analyse`.
pub(super) fn print_verdict(out: &mut impl Write, v: &Verdict) -> std::io::Result<()> {
    let (label, confidence) = (v.classes.label(), 100.0 * v.confidence);
    writeln!(out, "verdict             {label} ({confidence:.0} %): {}", v.reason.text())
}

/// When each detector first rose and how often, for `run` and `analyse`.
pub(super) fn print_detectors(out: &mut impl Write, r: &MonitorReport) -> std::io::Result<()> {
    for (k, d) in Detector::ALL.iter().enumerate() {
        let when =
            r.first_s[k].map_or("never".to_string(), |t| format!("first at {t:.3} s, {} times", r.rises[k]));
        writeln!(out, "  detector {:<9}  {when}", d.name())?;
    }
    Ok(())
}
