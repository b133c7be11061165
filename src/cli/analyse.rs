//! `ema-twin analyse TRACE.csv`: a recorded or measured trace through the health pipeline.

use super::exit::CmdResult;
use super::trace::TraceFile;
use crate::health::monitor::Detector;
use crate::health::report::MonitorReport;
use crate::health::stand::{DRIVE_CURRENT, DriveKind, Layout};
use crate::health::trace::{Analysis, TraceAnalyser, TraceError};
use crate::health::unit_model::UnitModel;
use crate::health::unit_monitor::{UnitAnalyser, UnitAnalysis, Z_FLAG};
use crate::health::verdict::Verdict;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

/// Every row of the trace at `path` (opened already as `file`, or now) through the analyser
/// `make` builds from its header; errors name the file.
fn feed<A>(
    path: &Path,
    file: Option<TraceFile>,
    make: impl FnOnce(&[String]) -> Result<A, TraceError>,
    mut push: impl FnMut(&mut A, u64, &csv::StringRecord) -> Result<(), TraceError>,
) -> Result<A, String> {
    let mut file = match file {
        Some(f) => f,
        None => TraceFile::open(path)?,
    };
    let mut a = make(&file.header).map_err(|e| format!("{}: {e}", path.display()))?;
    file.rows(path, |line, r| push(&mut a, line, r))?;
    Ok(a)
}

/// What `analyse` says in place of a verdict when the trace does not match the model.
fn no_match(why: &str) -> String {
    format!("trace does not match the nominal model ({why}): fit one with `ema-twin fit`")
}

/// The same, against a fitted unit model: a refit is not the first answer there.
fn no_unit_match(why: &str) -> String {
    format!(
        "trace does not match the unit model ({why}): the unit no longer draws what its healthy runs drew, or it runs in conditions they did not cover"
    )
}

/// Reads `path` (CSV with a header) and analyses it: against the unit model `nominal` when
/// given, else against the nominal parameters of `scenario` (the built-in defaults when
/// `None`).
pub fn cmd_analyse(path: &Path, scenario: Option<&Path>, nominal: Option<&Path>, json: bool) -> CmdResult {
    let shown = path.display();
    if let Some(n) = nominal {
        let model = UnitModel::load(n)?;
        let a = feed(path, None, |h| UnitAnalyser::new(h, model), UnitAnalyser::push)?;
        let analysis = a.finish().map_err(|e| format!("{shown}: {e}"))?;
        let mut out = super::out::stdout();
        if json {
            let mut v = serde_json::to_value(&analysis)?;
            v["trace"] = serde_json::Value::String(path.display().to_string());
            v["nominal"] = serde_json::Value::String(n.display().to_string());
            v["verdict"] = analysis.verdict.map(|x| x.to_json()).into();
            v["mismatch"] = analysis.mismatch.as_deref().map(no_unit_match).into();
            writeln!(out, "{v}")?;
        } else {
            print_unit(&mut out, path, n, &analysis)?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    let params = match scenario {
        Some(s) => crate::scenario::Scenario::load(s)?.config.params,
        None => crate::model::params::Params::default(),
    };
    let training = crate::health::dataset::envelope_dataset();
    let outcome = analyse_file(path, params, &training)?;
    let mut out = super::out::stdout();
    if json {
        writeln!(out, "{}", outcome_json(path, &outcome)?)?;
        return Ok(ExitCode::SUCCESS);
    }
    match &outcome {
        Outcome::NoTorque(why) => {
            writeln!(out, "trace               {}", path.display())?;
            writeln!(out, "verdict             none: {why}")?;
        }
        Outcome::Done(analysis) => print(&mut out, path, analysis)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// What analysing one trace against the paper actuator's model gives.
pub(super) enum Outcome {
    /// The drive gives no torque current, so the model says nothing (why, as shown).
    NoTorque(String),
    /// The analysis.
    Done(Box<Analysis>),
}

/// Analyses the trace at `path` against `params`, the live classifier trained on `training`.
pub(super) fn analyse_file(
    path: &Path,
    params: crate::model::params::Params,
    training: &[crate::health::dataset::Row],
) -> Result<Outcome, String> {
    let shown = path.display();
    let file = TraceFile::open(path)?;
    let layout = Layout::read(&file.header).map_err(|e| format!("{shown}: {e}"))?;
    if layout.drive() == DriveKind::Current {
        // The paper actuator's model is in torque; a drive current says nothing about it.
        return Ok(Outcome::NoTorque(no_match(&format!(
            "the drive gives no torque current ({DRIVE_CURRENT}), and the paper actuator's model is in Kt Iq; friction and efficiency not identified: the drive gives no torque current"
        ))));
    }
    let a = feed(path, Some(file), |h| TraceAnalyser::new(h, params, training), TraceAnalyser::push)?;
    Ok(Outcome::Done(Box::new(a.finish().map_err(|e| format!("{shown}: {e}"))?)))
}

/// The JSON of `analyse --json` for the trace at `path`.
pub(super) fn outcome_json(path: &Path, outcome: &Outcome) -> Result<serde_json::Value, serde_json::Error> {
    let trace = path.display().to_string();
    let analysis = match outcome {
        Outcome::NoTorque(why) => {
            return Ok(serde_json::json!({ "trace": trace, "verdict": null, "mismatch": why }));
        }
        Outcome::Done(a) => a,
    };
    let mut v = serde_json::to_value(analysis)?;
    v["trace"] = serde_json::Value::String(trace);
    v["health"] = analysis.report.to_json(&analysis.verdict);
    if let Some(why) = &analysis.mismatch {
        let h = &mut v["health"];
        h["verdict"] = "none".into();
        h["classes"] = serde_json::json!([]);
        h["reason"] = "mismatch".into();
        h["reason_text"] = no_match(why).into();
        v["mismatch"] = no_match(why).into();
    }
    Ok(v)
}

/// The first line of `analyse`: the trace, its rows, sample period (s) and end (s).
fn print_trace(out: &mut impl Write, path: &Path, rows: u64, dt_s: f64, end_s: f64) -> std::io::Result<()> {
    // Four significant figures of the period, whatever the rate, and the rate it means.
    writeln!(
        out,
        "trace               {} ({rows} rows, {dt_s:.3e} s apart: {:.1} Hz, to {end_s:.3} s)",
        path.display(),
        1.0 / dt_s
    )
}

fn print_unit(out: &mut impl Write, path: &Path, nominal: &Path, a: &UnitAnalysis) -> std::io::Result<()> {
    print_trace(out, path, a.rows, a.sample_time_s, a.end_s)?;
    writeln!(out, "nominal             {} (a fitted unit model)", nominal.display())?;
    match (&a.verdict, &a.mismatch) {
        (_, Some(why)) => writeln!(out, "verdict             none: {}", no_unit_match(why))?,
        (Some(v), None) => print_verdict(out, v)?,
        (None, None) => writeln!(out, "verdict             none")?,
    }
    match a.z {
        Some(z) => writeln!(
            out,
            "excess              {z:+.2} spreads over the latest out-and-back (flagged beyond +-{Z_FLAG})"
        )?,
        None => writeln!(out, "excess              -")?,
    }
    let why = match a.drive {
        DriveKind::Current => "the drive gives no torque current",
        DriveKind::Foc => "a fitted unit model is in current, not in friction terms",
    };
    writeln!(out, "identified          friction and efficiency not identified: {why}")?;
    writeln!(out, "motions judged      {}", a.motions.len())?;
    for m in a.motions.iter().rev().take(10).collect::<Vec<_>>().into_iter().rev() {
        let z = m.z.map_or_else(|| "not covered".to_string(), |z| format!("z {z:+.2}"));
        writeln!(
            out,
            "  {:7} {:9.3}-{:.3} s  excess {:+.4} A, ripple {:.4} A, {z}",
            m.direction.name(),
            m.start_s,
            m.end_s,
            m.excess_a,
            m.ripple_a
        )?;
    }
    if a.motions.len() > 10 {
        writeln!(out, "  (the last 10 of {}; --json lists every motion)", a.motions.len())?;
    }
    writeln!(out, "verdict over time:")?;
    for (t, label) in &a.verdicts {
        writeln!(out, "  {t:9.3} s  {label}")?;
    }
    Ok(())
}

fn print(out: &mut impl Write, path: &Path, a: &Analysis) -> std::io::Result<()> {
    let v = a.verdict;
    print_trace(out, path, a.rows, a.sample_time_s, a.end_s)?;
    match &a.mismatch {
        Some(why) => writeln!(out, "verdict             none: {}", no_match(why))?,
        None => print_verdict(out, &v)?,
    }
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
            "k-NN                {} at {:.0} rpm, peak Iq {:.2} A{}",
            p.class,
            l.rpm,
            l.peak_iq_a,
            if l.outside_training {
                format!(" (outside its training range: nearest point {:.2} spreads away)", l.nearest_std)
            } else {
                String::new()
            }
        )?,
        None => writeln!(out, "k-NN                - (the trace does not end on a steady plateau)")?,
    }
    let term = |x: f64, se: f64, unit: &str, decimals: usize| {
        if se > x.abs() {
            format!("not identified (standard error {se:.decimals$} exceeds {x:.decimals$} {unit})")
        } else {
            format!("{x:.decimals$} +- {se:.decimals$} {unit}")
        }
    };
    match (l.friction, l.friction_reason) {
        (Some(f), _) => writeln!(
            out,
            "friction            Coulomb {}, viscous {}, Stribeck {}",
            term(f.coulomb_nm, f.coulomb_se_nm, "N m", 3),
            term(f.viscous_nm_s_per_rad, f.viscous_se_nm_s_per_rad, "N m s/rad", 5),
            term(f.stribeck_nm, f.stribeck_se_nm, "N m", 3)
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
