//! `ema-twin monitor`: the health monitor's false alarms and detection delays, measured.

use super::exit::CmdResult;
use crate::health::features::class::HealthClass;
use crate::health::monitor::detectors::{self, Detector, MonitorState};
use crate::health::monitor::trials::{self, Outcome};
use std::io::Write;
use std::process::ExitCode;

/// The arguments of `ema-twin monitor`.
#[derive(Debug, clap::Args)]
pub(super) struct MonitorArgs {
    /// Dataset runs whose healthy units are tried (a third of them are healthy).
    #[arg(long, default_value_t = 300, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(3..=100000))]
    runs: usize,
    /// Dataset seed.
    #[arg(long, default_value_t = crate::health::classify::dataset::DEFAULT_SEED)]
    seed: u64,
    /// Print one JSON object with every trial.
    #[arg(long)]
    json: bool,
}

impl MonitorArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        cmd_monitor(self.runs, self.seed, self.json)
    }
}

fn det(first: Option<f64>) -> String {
    first.map_or("-".to_string(), |t| format!("{:.2}", t))
}

fn f_any(s: &MonitorState, f: &dyn Fn(HealthClass) -> bool) -> bool {
    s.verdict.classes.classes().any(f)
}

fn verdict(s: &MonitorState) -> String {
    let v = s.verdict;
    let jam = s.jam_severity.map_or("-".to_string(), |j| format!("{j:.2}"));
    let eff = s.efficiency_eq_pct.map_or("-".to_string(), |e| format!("{e:.0}"));
    format!("{} (eta~{eff} % jam~{jam})", v.classes.label())
}

/// Runs the trials and prints them.
pub fn cmd_monitor(runs: usize, seed: u64, json: bool) -> CmdResult {
    say!("monitor: healthy units of a {runs}-run realistic dataset (seed {seed}) ...");
    let bar = super::progress::progress_bar(runs.div_ceil(3) as u64, "healthy units");
    let healthy = trials::healthy(runs, seed, || bar.inc(1));
    bar.finish_and_clear();
    let grid = trials::grid();
    say!("monitor: {} fault cases ...", grid.len());
    let bar = super::progress::progress_bar(grid.len() as u64, "fault cases");
    let faults: Vec<Outcome> = {
        use rayon::prelude::*;
        grid.par_iter()
            .enumerate()
            .map(|(i, c)| {
                let o = trials::fault(c, i as u64 + 1);
                bar.inc(1);
                o
            })
            .collect()
    };
    bar.finish_and_clear();
    let mut out = super::out::stdout();
    if json {
        #[derive(serde::Serialize)]
        struct MonitorTrials<'a> {
            /// Each healthy unit's two cycles.
            healthy: &'a [Outcome],
            /// Each case of the fault grid.
            faults: &'a [Outcome],
        }
        super::out::json_line(&mut out, &MonitorTrials { healthy: &healthy, faults: &faults })?;
        return Ok(ExitCode::SUCCESS);
    }
    let false_alarms: Vec<u32> = (0..detectors::DETECTORS)
        .map(|k| healthy.iter().map(|o| o.early[k] + u32::from(o.first_s[k].is_some())).sum())
        .collect();
    let zmax = healthy.iter().map(|o| o.max_z).fold(0.0, f64::max);
    let imax = healthy.iter().map(|o| o.max_innovation).fold(0.0, f64::max);
    writeln!(out, "healthy units: {}", healthy.len())?;
    for (k, d) in Detector::ALL.iter().enumerate() {
        writeln!(out, "  false alarms {:8}: {}", d.name(), false_alarms[k])?;
    }
    writeln!(out, "  largest |z| of the residual: {zmax:.2} (excess threshold {})", detectors::Z_EXCESS)?;
    writeln!(out, "  largest |innovation|: {imax:.2} (change threshold {})", detectors::Z_CHANGE)?;
    let ratios: Vec<f64> = healthy.iter().filter_map(|o| o.breakaway_ratio).collect();
    writeln!(
        out,
        "  breakaway ratio at the second start: {} units judged, {:.3} to {:.3} (breakaway threshold {})",
        ratios.len(),
        ratios.iter().copied().fold(f64::INFINITY, f64::min),
        ratios.iter().copied().fold(0.0, f64::max),
        1.0 + detectors::BREAKAWAY_RISE
    )?;
    let verdicts = |f: &dyn Fn(HealthClass) -> bool| healthy.iter().filter(|o| f_any(&o.end, f)).count();
    writeln!(
        out,
        "  verdict at the end: Healthy alone {}, naming Degrading too {}, naming Faulty {}",
        healthy.iter().filter(|o| o.end.verdict.classes.single() == Some(HealthClass::Healthy)).count(),
        verdicts(&|c| c == HealthClass::Degrading),
        verdicts(&|c| c == HealthClass::Faulty),
    )?;
    writeln!(
        out,
        "\nfaults switched in at {} s, a Stribeck rise at standstill at {} s before a second cycle \
         starting {} s later (detection delay from then, s):",
        trials::INJECT_S,
        crate::model::profile::paper_cycle::DURATION_S,
        crate::model::profile::paper_cycle::START_S
    )?;
    let mut families: Vec<String> = faults.iter().map(|o| o.case.clone()).collect();
    families.dedup();
    families.sort();
    families.dedup();
    for f in &families {
        let of: Vec<&Outcome> = faults.iter().filter(|o| &o.case == f).collect();
        let mut delays: Vec<f64> = of.iter().filter_map(|o| o.delay_s()).collect();
        delays.sort_by(f64::total_cmp);
        let median = delays.get(delays.len() / 2).copied();
        let early: u32 = of.iter().map(|o| o.early.iter().sum::<u32>()).sum();
        let faulty =
            of.iter().filter(|o| o.end.verdict.classes.single() == Some(HealthClass::Faulty)).count();
        writeln!(
            out,
            "  {f:24} {:3} cases, detected {:3} (within 1 s {:3}), delay median {} max {}, false alarms before {early}, Faulty at the end {faulty}",
            of.len(),
            delays.len(),
            delays.iter().filter(|&&d| d <= 1.0).count(),
            det(median),
            det(delays.last().copied()),
        )?;
    }
    let header =
        ["rpm", "eff", "fault", "excess", "change", "jam", "seize", "break", "verdict on the plateau"];
    writeln!(
        out,
        "\n{:>5} {:>4} {:24} {:>6} {:>6} {:>6} {:>6} {:>6}  {:40} after the ramp down",
        header[0], header[1], header[2], header[3], header[4], header[5], header[6], header[7], header[8]
    )?;
    for o in &faults {
        writeln!(
            out,
            "{:>5} {:>4} {:24} {:>6} {:>6} {:>6} {:>6} {:>6}  {:40} {}",
            o.rpm,
            o.efficiency_pct,
            o.case,
            det(o.first_s[0]),
            det(o.first_s[1]),
            det(o.first_s[2]),
            det(o.first_s[3]),
            det(o.first_s[4]),
            verdict(&o.plateau),
            verdict(&o.end)
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
