//! `ema-twin dataset`: the paper's Table 3 health-state dataset, generated in parallel.

use super::atomic::write_atomically;
use super::exit::CmdResult;
use super::progress::progress_bar;
use crate::health::class::HealthClass;
use crate::health::dataset::{self, Design, Measurement, Row};
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Generates the dataset of `design` with `jobs` threads (0 = all cores).
pub fn generate(design: &Design, jobs: usize) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(super::threads::worker_threads(jobs)).build()?;
    let bar = progress_bar(design.runs as u64, "simulating");
    let rows = pool.install(|| dataset::generate(design, || bar.inc(1)));
    bar.finish_and_clear();
    Ok(rows)
}

/// `ema-twin dataset`.
pub fn cmd_dataset(out: &Path, design: &Design, jobs: usize) -> CmdResult {
    // A target that cannot be written is refused before minutes of generation.
    super::atomic::check_outputs(&[], &[("--out", out)])?;
    let t0 = Instant::now();
    let rows = generate(design, jobs)?;
    let secs = t0.elapsed().as_secs_f64();
    write_atomically(out, |f| dataset::write_csv(&rows, f).map_err(std::io::Error::other))?;
    let count = |c: HealthClass| rows.iter().filter(|r| r.class == c).count();
    let how = match design.measurement {
        Measurement::Realistic => "realistic measurement",
        Measurement::Ideal => "ideal measurement",
    };
    writeln!(
        super::out::stdout(),
        "{} runs (Healthy {}, Degrading {}, Faulty {}), seed {}, {how}, units +-{} %, in {secs:.2} s -> {}",
        rows.len(),
        count(HealthClass::Healthy),
        count(HealthClass::Degrading),
        count(HealthClass::Faulty),
        design.seed,
        crate::units::fraction_to_pct(design.unit_spread),
        out.display()
    )?;
    Ok(std::process::ExitCode::SUCCESS)
}
