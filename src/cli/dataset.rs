//! `ema-twin dataset`: the paper's Table 3 health-state dataset, generated in parallel, whole
//! or one shard of it with its manifest.

use super::atomic::{OutputSet, write_atomically};
use super::exit::CmdResult;
use super::progress::progress_bar;
use crate::health::class::HealthClass;
use crate::health::dataset::{self, Design, Manifest, Measurement, Row, Shard};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Generates `shard` of the dataset of `design` with `jobs` threads (0 = all cores).
fn generate(
    design: &Design,
    shard: Shard,
    jobs: usize,
) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(super::threads::worker_threads(jobs)).build()?;
    let runs = shard.rows(design.runs);
    let bar = progress_bar(runs.len() as u64, "simulating");
    let rows = pool.install(|| dataset::generate_runs(design, runs, || bar.inc(1)));
    bar.finish_and_clear();
    Ok(rows)
}

/// Where the manifest of the dataset file `data` is: beside it, `data` + `.manifest.json`.
pub(super) fn manifest_path(data: &Path) -> PathBuf {
    let mut name = data.as_os_str().to_os_string();
    name.push(".manifest.json");
    PathBuf::from(name)
}

/// The bytes after a CSV's header line.
pub(super) fn after_header(csv: &[u8]) -> &[u8] {
    csv.iter().position(|&b| b == b'\n').map_or(&[], |i| &csv[i + 1..])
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
    match (shard, manifest) {
        (Some(s), Some(m)) => {
            let mut csv = Vec::new();
            dataset::write_csv(&rows, &mut csv)?;
            let record = Manifest::new(design, s, dataset::sha256_hex(after_header(&csv)));
            let mut set = OutputSet::default();
            set.write(out, |f| f.write_all(&csv))?;
            set.write(&m, |f| {
                writeln!(f, "{}", serde_json::to_string_pretty(&record).map_err(std::io::Error::other)?)
            })?;
            set.commit()?;
        }
        _ => write_atomically(out, |f| dataset::write_csv(&rows, f).map_err(std::io::Error::other))?,
    }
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
