//! `ema-twin dataset`: the paper's Table 3 health-state dataset, generated in parallel, whole
//! or one shard of it with its manifest.

use super::atomic::OutputSet;
use super::exit::CmdResult;
use super::progress::progress_bar;
use super::table_files::{Format, csv_rows, manifest_path, write_rows};
use crate::health::classify::dataset::{self, Design, DesignRecord, Manifest, Measurement, Row, Shard};
use crate::health::features::class::HealthClass;
use std::io::Write;
use std::path::Path;
use std::time::Instant;

/// Generates `shard` of the dataset of `design` with `jobs` threads (0 = all cores).
fn generate(design: &Design, shard: Shard, jobs: usize) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(super::threads::worker_threads(jobs)).build()?;
    let runs = shard.rows(design.runs);
    let bar = progress_bar(runs.len() as u64, "simulating");
    let rows = pool.install(|| dataset::generate_runs(design, runs, || bar.inc(1)));
    bar.finish_and_clear();
    Ok(rows)
}

/// `ema-twin dataset`: the whole dataset, or with `shard` that shard of it and its manifest.
pub fn cmd_dataset(out: &Path, design: &Design, jobs: usize, shard: Option<Shard>) -> CmdResult {
    let manifest = shard.map(|_| manifest_path(out));
    let mut outputs = vec![("--out", out)];
    if let (Some(s), Some(m)) = (shard, manifest.as_deref()) {
        s.check(design.runs).map_err(|e| format!("--shard: {e}"))?;
        outputs.push(("the manifest", m));
    }
    // A target that cannot be written is refused before minutes of generation.
    super::atomic::check_outputs(&[], &outputs)?;
    let t0 = Instant::now();
    let rows = generate(design, shard.unwrap_or(Shard::WHOLE), jobs)?;
    let secs = t0.elapsed().as_secs_f64();
    let format = Format::of_output(out);
    let range = shard.unwrap_or(Shard::WHOLE).rows(design.runs);
    let record = DesignRecord::from(design);
    let mut set = OutputSet::default();
    set.write(out, |f| write_rows(&rows, format, &record, range, f))?;
    if let (Some(s), Some(m)) = (shard, manifest) {
        let manifest = Manifest::new(design, s, dataset::sha256_hex(&csv_rows(&rows)?));
        set.write(&m, |f| {
            writeln!(f, "{}", serde_json::to_string_pretty(&manifest).map_err(std::io::Error::other)?)
        })?;
    }
    set.commit()?;
    let count = |c: HealthClass| rows.iter().filter(|r| r.class == c).count();
    let how = match design.measurement {
        Measurement::Realistic => "realistic measurement",
        Measurement::Ideal => "ideal measurement",
    };
    let part = match shard {
        Some(s) => {
            let r = s.rows(design.runs);
            format!("shard {}/{} (runs {}..{} of {}): ", s.index, s.count, r.start, r.end, design.runs)
        }
        None => String::new(),
    };
    writeln!(
        super::out::stdout(),
        "{part}{} runs (Healthy {}, Degrading {}, Faulty {}), seed {}, {how}, units +-{} %, in {secs:.2} s -> {}",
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
