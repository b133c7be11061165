//! `ema-twin analyse TRACE.csv`: a recorded or measured trace through the health pipeline.

use super::exit::CmdResult;
use super::render::{print_detectors, print_health, print_identification};
use super::trace::{analyse_file, analyse_unit};
use crate::health::reports::trace_report::{Judge, TraceReport};
use crate::health::unit::monitor::{MotionResult, Z_FLAG};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `ema-twin analyse`.
#[derive(Debug, clap::Args)]
pub(super) struct AnalyseArgs {
    /// Trace CSV: time_s; iq_a (or ia_a, ib_a with theta_e_rad) or current_a; speed_meas_rpm or speed_rpm, or position_m; optionally speed_demand_rpm or position_demand_m, axial_load_n, current_limited (docs/traces.md). Several with --batch.
    #[arg(required = true, num_args = 1..)]
    traces: Vec<PathBuf>,
    /// Analyse every trace given, in parallel, one result row each, to --out (CSV, or Parquet for a .parquet name).
    #[arg(long, requires = "out", conflicts_with_all = ["nominal", "json"])]
    batch: bool,
    /// The results of --batch.
    #[arg(long, value_name = "FILE", requires = "batch")]
    out: Option<PathBuf>,
    /// Worker threads of --batch (0 = one per core; at most 256).
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=256))]
    jobs: u16,
    /// Take the nominal parameters from this scenario file (default: the built-in ones).
    #[arg(long, value_name = "FILE", conflicts_with = "nominal")]
    scenario: Option<PathBuf>,
    /// Judge against this fitted unit model (from `ema-twin fit`) instead of the paper actuator's.
    #[arg(long, value_name = "UNIT.toml")]
    nominal: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

impl AnalyseArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        match (self.batch, self.out) {
            (true, Some(out)) => {
                super::batch::cmd_batch(&self.traces, self.scenario.as_deref(), &out, usize::from(self.jobs))
            }
            _ => match self.traces.as_slice() {
                [trace] => cmd_analyse(trace, self.scenario.as_deref(), self.nominal.as_deref(), self.json),
                _ => Err(format!(
                    "{} traces given: analyse takes one, or many with --batch --out FILE",
                    self.traces.len()
                )
                .into()),
            },
        }
    }
}

/// Reads `path` (CSV with a header) and analyses it: against the unit model `nominal` when
/// given, else against the nominal parameters of `scenario` (the built-in defaults when
/// `None`).
pub fn cmd_analyse(path: &Path, scenario: Option<&Path>, nominal: Option<&Path>, json: bool) -> CmdResult {
    let report = match nominal {
        Some(n) => analyse_unit(path, n)?,
        None => {
            let params = match scenario {
                Some(s) => crate::scenario::Scenario::load(s)?.config.params,
                None => crate::model::params::Params::default(),
            };
            analyse_file(path, scenario, params, &crate::health::classify::dataset::envelope_dataset())?
        }
    };
    let mut out = super::out::stdout();
    if json {
        super::out::json_line(&mut out, &report)?;
    } else {
        print(&mut out, &report)?;
    }
    Ok(ExitCode::SUCCESS)
}

fn print(out: &mut impl Write, r: &TraceReport) -> std::io::Result<()> {
    writeln!(
        out,
        "trace               {} ({} rows, {:.3e} s apart: {:.1} Hz, to {:.3} s)",
        r.trace,
        r.rows,
        r.sample_time_s,
        1.0 / r.sample_time_s,
        r.end_s
    )?;
    if r.judged_against == Judge::Unit {
        writeln!(
            out,
            "nominal             {} (a fitted unit model)",
            r.nominal.as_deref().unwrap_or_default()
        )?;
    }
    print_health(out, &r.health, r.mismatch.as_deref())?;
    let dash = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("-".to_string(), f);
    let h = &r.health;
    if let Some(windows) = r.windows_judged {
        writeln!(
            out,
            "residual            {windows} windows judged, mean {}, largest |z| {}",
            dash(r.residual_mean_a, &|x| format!("{x:+.3} A")),
            dash(r.residual_max_abs_z, &|x| format!("{x:.1}")),
        )?;
        writeln!(
            out,
            "identified          eta~ {}, jam~ {} (separable: {})",
            dash(h.efficiency_eq_pct, &|x| format!("{x:.0} %")),
            dash(h.jam_severity, &|x| format!("{x:.2}")),
            h.separable.unwrap_or_default()
        )?;
        match &r.knn {
            Some(k) => writeln!(
                out,
                "k-NN                {} at {:.0} rpm, peak Iq {:.2} A{}",
                k.prediction.class,
                k.rpm,
                k.peak_iq_a,
                if k.outside_training {
                    format!(" (outside its training range: nearest point {:.2} spreads away)", k.nearest_std)
                } else {
                    String::new()
                }
            )?,
            None => writeln!(out, "k-NN                - (the trace does not end on a steady plateau)")?,
        }
    }
    if r.judged_against == Judge::Unit {
        match h.z {
            Some(z) => writeln!(
                out,
                "excess              {z:+.2} spreads over the latest out-and-back (flagged beyond +-{Z_FLAG})"
            )?,
            None => writeln!(out, "excess              -")?,
        }
    }
    print_identification(out, &r.identification)?;
    if let Some(motions) = &r.motions {
        print_motions(out, motions)?;
    }
    if let Some(detectors) = &h.detectors {
        print_detectors(out, detectors)?;
    }
    writeln!(out, "verdict over time:")?;
    for (t, label) in &h.verdicts {
        writeln!(out, "  {t:9.3} s  {label}")?;
    }
    Ok(())
}

/// The motions a unit model judged, the last ten of them.
fn print_motions(out: &mut impl Write, motions: &[MotionResult]) -> std::io::Result<()> {
    writeln!(out, "motions judged      {}", motions.len())?;
    for m in &motions[motions.len().saturating_sub(10)..] {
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
    if motions.len() > 10 {
        writeln!(out, "  (the last 10 of {}; --json lists every motion)", motions.len())?;
    }
    Ok(())
}
