//! `ema-twin run`: a scenario headless, as fast as the machine allows, with the dashboard's
//! health pipeline, and optionally its time series as CSV and its recording.

use super::exit::CmdResult;
use super::record::RecordArgs;
use super::render;
use super::stop::Stop;
use super::trace::TraceCsv;
use crate::analysis::summary::{Summary, SummaryBuilder};
use crate::health::classify::dataset::envelope_dataset;
use crate::health::features::extractor::FeatureExtractor;
use crate::health::features::identify::reference_viscous_nm_s_per_rad;
use crate::health::monitor::pipeline::HealthPipeline;
use crate::health::monitor::report::{HealthReport, MonitorReport};
use crate::health::reports::run_report::RunReport;
use crate::model::mechanics::total_inertia_kg_m2;
use crate::recording::{Closed, Recorder};
use crate::scenario::Scenario;
use crate::session::Session;
use crate::twin::Twin;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `ema-twin run`.
#[derive(Debug, clap::Args)]
pub(super) struct RunArgs {
    /// Scenario file (TOML); the built-in default scenario if omitted.
    scenario: Option<PathBuf>,
    /// Write the time series to this CSV file (atomically).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// One CSV row every N control periods (overrides the scenario's output.csv_every).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=crate::scenario::MAX_EVERY))]
    every: Option<u64>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    rec: RecordArgs,
}

impl RunArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        cmd_run(self.scenario, self.csv, self.every, self.json, &self.rec)
    }
}

pub(super) fn cmd_run(
    path: Option<PathBuf>,
    csv_path: Option<PathBuf>,
    every: Option<u64>,
    json: bool,
    rec: &RecordArgs,
) -> CmdResult {
    // Before any output exists, so that a signal at any moment finds a handler.
    let stop = Stop::install()?;
    let mut outputs: Vec<(&str, &Path)> = Vec::new();
    if let Some(c) = csv_path.as_deref() {
        outputs.push(("--csv", c));
    }
    if let Some(r) = rec.record.as_deref() {
        outputs.push(("--record", r));
    }
    crate::atomic::check_outputs(path.as_deref().as_slice(), &outputs)?;
    let scenario = Scenario::load_or_builtin(path.as_deref())?;
    let every = every.unwrap_or(scenario.output.csv_every);
    let mut twin = Twin::new(scenario.config.clone());
    let ts = twin.sample_time_s();
    let writer = csv_path.as_deref().map(|p| TraceCsv::create(p, every, ts)).transpose()?;
    let recorder = rec.start(&scenario)?;
    if let Some(note) = rec.size_note(scenario.duration_s, ts) {
        say!("{note}");
    }
    // The health pipeline of the dashboard (k-NN and monitor against the scenario's nominal
    // parameters); the recording carries it and the alarms, as the dashboard shows them.
    let health = HealthPipeline::new(twin.params(), ts, &envelope_dataset());
    // Friction identified from what the drive measures, as the health layer does.
    let p = twin.params();
    let features = FeatureExtractor::new(
        scenario.windows,
        ts,
        p.motor.torque_constant_nm_per_a(),
        total_inertia_kg_m2(&p.motor, &p.ballscrew),
    );
    let summary = SummaryBuilder::new(scenario.windows, ts);
    let mut session =
        Session::new(Some(health), (summary, features, MonitorReport::default(), writer, recorder));
    crate::twin::run::run(&mut twin, scenario.duration_s, Some(stop.flag()), &mut session);
    let verdict = session.health().map(HealthPipeline::verdict).unwrap_or_default();
    let (summary, features, report, writer, recorder) = session.into_outputs();
    let summary = summary.finish();
    let interrupted = stop.raised();
    // Closed even when interrupted (the file holds every row logged up to here), but put in
    // place only once nothing else can fail: a run that fails replaces none of its outputs.
    let closed = recorder.map(Recorder::finish).transpose()?;
    let viewer_error = closed.as_ref().and_then(|c| c.viewer_error.clone());
    let commit_recording = |closed: Option<Closed>| -> Result<(), Box<dyn std::error::Error>> {
        if let Some(p) = closed.map(Closed::commit).transpose()?.flatten() {
            say!("recorded {} s to {}", super::out::short(summary.duration_s), p.display());
        }
        if let Some(e) = &viewer_error {
            say!("ema-twin: {e}");
        }
        Ok(())
    };
    if interrupted {
        commit_recording(closed)?;
        // A partial run is not the scenario's time series: the CSV is not written.
        say!("interrupted at {:.3} s of {:.3} s; no CSV written", summary.duration_s, scenario.duration_s);
        return Ok(stop.exit_code());
    }
    if let Some(w) = writer {
        w.commit()?;
    }
    commit_recording(closed)?;
    let result = RunReport {
        scenario: scenario.name.clone(),
        summary,
        identification: features.finish().identification(reference_viscous_nm_s_per_rad()),
        health: HealthReport::of_monitor(&report, &verdict),
    };
    let mut out = super::out::stdout();
    if json {
        super::out::json_line(&mut out, &result)?;
    } else {
        print_summary(&mut out, &scenario, &result.summary)?;
        render::print_identification(&mut out, &result.identification)?;
        print_monitor(&mut out, &result.health)?;
    }
    // The viewer's failure was reported with the recording; the status says a requested output
    // was not delivered.
    Ok(if viewer_error.is_some() { ExitCode::FAILURE } else { ExitCode::SUCCESS })
}

fn print_monitor(out: &mut impl Write, h: &HealthReport) -> std::io::Result<()> {
    render::print_health(out, h, None)?;
    let dash = |x: Option<f64>, f: &dyn Fn(f64) -> String| x.map_or("-".to_string(), f);
    writeln!(
        out,
        "monitor             residual {} (z {}), eta~ {}, jam~ {}",
        dash(h.residual_a, &|x| format!("{x:+.3} A")),
        dash(h.z, &|x| format!("{x:.1}")),
        dash(h.efficiency_eq_pct, &|x| format!("{x:.0} %")),
        dash(h.jam_severity, &|x| format!("{x:.2}")),
    )?;
    if let Some(d) = &h.detectors {
        render::print_detectors(out, d)?;
    }
    Ok(())
}

fn print_summary(out: &mut impl Write, sc: &Scenario, s: &Summary) -> std::io::Result<()> {
    writeln!(out, "scenario            {} ({})", sc.name, sc.file.display())?;
    if !sc.description.is_empty() {
        writeln!(out, "                    {}", sc.description)?;
    }
    let (a, b) = s.windows.steady_s;
    writeln!(out, "peak Iq, steady     {:.3} A   ({a:.2}-{b:.2} s)", s.peak_iq_steady_a)?;
    let (a, b) = s.windows.start_s;
    writeln!(out, "peak Iq, start-up   {:.3} A   ({a:.2}-{b:.2} s)", s.peak_iq_start_a)?;
    writeln!(out, "peak phase current  {:.3} A", s.peak_phase_current_a)?;
    writeln!(out, "final speed         {:.1} rpm", s.final_speed_rpm)?;
    writeln!(out, "max tracking error  {:.2} rpm (steady window)", s.max_tracking_error_rpm)?;
    if let Some(e) = s.max_position_error_mm {
        writeln!(out, "max position error  {e:.3} mm (demand minus position, whole run)")?;
    }
    writeln!(out, "simulated           {:.3} s in {} control periods", s.duration_s, s.steps)?;
    if s.alarms.is_empty() {
        writeln!(out, "alarms              none")?;
    }
    for a in &s.alarms {
        writeln!(
            out,
            "alarm               {}: first at {:.4} s, {:.4} s in all",
            a.kind.name(),
            a.first_s,
            a.duration_s
        )?;
    }
    Ok(())
}
