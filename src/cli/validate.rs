//! `ema-twin validate cranfield DIR`: the real-data benchmark (docs/real-data.md).

use super::exit::CmdResult;
use super::import::ImportFormat;
use crate::health::unit::cranfield::{self, Family};
use crate::health::unit::rig_benchmark::{self, Benchmark};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `ema-twin validate`.
#[derive(Debug, clap::Args)]
pub(super) struct ValidateArgs {
    /// The data's format.
    #[arg(value_enum)]
    format: ImportFormat,
    /// Folder holding the rig's files.
    dir: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

impl ValidateArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        match self.format {
            ImportFormat::Cranfield => cmd_validate_cranfield(&self.dir, self.json),
        }
    }
}

/// Faults the benchmark must flag in at least 90 % of their cycles at +20 and +40 kgf.
pub const MUST_FLAG: [&str; 3] = ["lackLubrication1", "lackLubrication2", "backlash2"];
/// Loads the targets hold at, kgf.
pub const TARGET_LOADS: [f64; 2] = [20.0, 40.0];
/// Largest share of held-out normal cycles that may be flagged there.
pub const MAX_FALSE: f64 = 0.05;
/// Smallest share of a must-flag fault's cycles that must be flagged.
pub const MIN_DETECTED: f64 = 0.9;
/// The published 4-class accuracy on this data (NanoEdge AI Studio case study).
const PUBLISHED_ACCURACY: f64 = 0.9065;

/// Whether the benchmark meets its targets, with the misses named.
pub fn targets(b: &Benchmark) -> Vec<String> {
    let mut misses = Vec::new();
    for n in b.normal.iter().filter(|n| TARGET_LOADS.contains(&n.load_kgf)) {
        if n.rate > MAX_FALSE {
            misses.push(format!(
                "normal at {:+} kgf: {:.1} % of held-out cycles flagged",
                n.load_kgf,
                100.0 * n.rate
            ));
        }
    }
    for s in b
        .states
        .iter()
        .filter(|s| TARGET_LOADS.contains(&s.load_kgf) && MUST_FLAG.contains(&s.state.as_str()))
    {
        if s.rate < MIN_DETECTED {
            misses.push(format!("{} at {:+} kgf: {:.1} % flagged", s.state, s.load_kgf, 100.0 * s.rate));
        }
    }
    misses
}

/// Runs the benchmark on the rig's files in `dir`.
pub fn cmd_validate_cranfield(dir: &Path, json: bool) -> CmdResult {
    let cycles = cranfield::read_dir(dir, |_| {})?;
    let mut loads: Vec<u64> = cycles.iter().map(|c| c.load_kgf.to_bits()).collect();
    loads.sort_unstable();
    loads.dedup();
    let bar = super::progress::progress_bar(loads.len() as u64, "fitting and judging per load");
    let b = rig_benchmark::run(&cycles, |what| {
        bar.set_message(what.to_string());
        bar.inc(1);
    })?;
    bar.finish_and_clear();
    let misses = targets(&b);
    let mut o = super::out::stdout();
    if json {
        /// What `validate --json` says: the benchmark, its data and the targets it missed.
        #[derive(serde::Serialize)]
        struct Validation<'a> {
            #[serde(flatten)]
            benchmark: &'a Benchmark,
            data: String,
            targets_met: bool,
            target_misses: &'a [String],
        }
        let data = dir.display().to_string();
        let result =
            Validation { benchmark: &b, data, targets_met: misses.is_empty(), target_misses: &misses };
        super::out::json_line(&mut o, &result)?;
        return Ok(ExitCode::SUCCESS);
    }
    writeln!(
        o,
        "Cranfield rig, {} cycles from {}; unit model fitted per load on 9 of 10 normal tests, rotated",
        cycles.len(),
        dir.display()
    )?;
    writeln!(o, "cycles flagged (not Healthy), per load:")?;
    let loads: Vec<f64> = b.normal.iter().map(|n| n.load_kgf).collect();
    write!(o, "  {:<18}", "state")?;
    for l in &loads {
        write!(o, " {:>12}", format!("{l:+} kgf"))?;
    }
    writeln!(o)?;
    write!(o, "  {:<18}", "normal (held out)")?;
    for n in &b.normal {
        write!(o, " {:>12}", format!("{:.1} %", 100.0 * n.rate))?;
    }
    writeln!(o)?;
    for f in cranfield::FILES.iter().skip(1) {
        write!(o, "  {f:<18}")?;
        for l in &loads {
            match b.states.iter().find(|s| s.state == *f && s.load_kgf == *l) {
                Some(s) => write!(o, " {:>12}", format!("{:.1} %", 100.0 * s.rate))?,
                None => write!(o, " {:>12}", "-")?,
            }
        }
        writeln!(o)?;
    }
    for q in &b.fits {
        writeln!(
            o,
            "fit at {:+} kgf      R^2 {:.2}/{:.2}, rms {:.3}/{:.3} A, spread of a motion's mean {:.4}/{:.4} A (extend/retract)",
            q.load_kgf, q.r2[0], q.r2[1], q.rms_a[0], q.rms_a[1], q.spread_a[0], q.spread_a[1]
        )?;
    }
    if misses.is_empty() {
        writeln!(
            o,
            "targets             met: +20/+40 kgf normal <= 5 %, lack of lubrication 1-2 and backlash 2 >= 90 %"
        )?;
    } else {
        writeln!(o, "targets             missed: {}", misses.join("; "))?;
    }
    writeln!(
        o,
        "diagnosis           {:.1} % of cycles named in the right family ({:.1} % balanced over the four), k-NN k={} cross-validated by test; published: {:.2} %",
        100.0 * b.diagnosis_accuracy,
        100.0 * b.diagnosis_balanced_accuracy,
        rig_benchmark::K,
        100.0 * PUBLISHED_ACCURACY
    )?;
    for (l, a) in &b.diagnosis_by_load {
        writeln!(o, "  at {l:+} kgf         {:.1} %", 100.0 * a)?;
    }
    writeln!(o, "confusion (rows true, columns named: {}):", Family::ALL.map(|f| f.name()).join(", "))?;
    for (f, row) in Family::ALL.iter().zip(&b.diagnosis_confusion) {
        writeln!(o, "  {:<20} {}", f.name(), row.iter().map(|n| format!("{n:>5}")).collect::<String>())?;
    }
    Ok(ExitCode::SUCCESS)
}
