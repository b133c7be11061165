//! `ema-twin dataset`: the paper's Table 3 health-state dataset, generated in parallel, whole
//! or one shard of it with its manifest.

use super::exit::CmdResult;
use super::progress::progress_bar;
use super::table_files::{Format, csv_rows, manifest_path, write_rows};
use crate::atomic::OutputSet;
use crate::health::classify::dataset::{self, Design, DesignRecord, Manifest, Measurement, Row, Shard};
use crate::health::features::class::HealthClass;
use crate::units::{fraction_to_pct, pct_to_fraction};
use clap::Subcommand;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The arguments of `ema-twin dataset`.
#[derive(Debug, clap::Args)]
pub(super) struct DatasetArgs {
    #[command(subcommand)]
    action: Option<DatasetAction>,
    /// Output CSV (written atomically).
    #[arg(long, default_value = "dataset.csv")]
    out: PathBuf,
    /// Write only shard K of M (0-based: 0/4 is the first of four): its contiguous range of
    /// the rows, the same bytes as in the whole file, and a manifest beside it
    /// (OUT.manifest.json) for `dataset merge`.
    #[arg(long, value_name = "K/M", value_parser = parse_shard)]
    shard: Option<crate::health::classify::dataset::Shard>,
    /// Number of runs.
    #[arg(long, default_value_t = crate::health::classify::dataset::DEFAULT_RUNS, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1_000_000))]
    runs: usize,
    /// Seed of the condition draws.
    #[arg(long, default_value_t = crate::health::classify::dataset::DEFAULT_SEED)]
    seed: u64,
    /// Worker threads (0 = one per core; at most 256).
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=256))]
    jobs: u16,
    /// Demand speeds: the paper's three, or drawn over the 250-3000 rpm envelope.
    #[arg(long, value_enum, default_value_t = SpeedsArg::Paper)]
    speeds: SpeedsArg,
    /// Measure with ideal, noise-free sensors instead of a servo drive's (docs/dataset.md).
    #[arg(long)]
    ideal: bool,
    /// Unit-to-unit spread of every friction coefficient, +- percent of nominal (0-50).
    #[arg(long, default_value_t = fraction_to_pct(crate::health::classify::dataset::UNIT_SPREAD), value_parser = parse_unit_spread)]
    unit_spread_pct: f64,
}

impl DatasetArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        match self.action {
            Some(DatasetAction::Merge { parts, out }) => super::merge::cmd_merge(&parts, &out),
            None => {
                let measurement = if self.ideal { Measurement::Ideal } else { Measurement::Realistic };
                let unit_spread = pct_to_fraction(self.unit_spread_pct);
                let speeds = self.speeds.into();
                let design = Design { runs: self.runs, seed: self.seed, speeds, measurement, unit_spread };
                cmd_dataset(&self.out, &design, usize::from(self.jobs), self.shard)
            }
        }
    }
}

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
    crate::atomic::check_outputs(&[], &outputs)?;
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

/// What `dataset` does besides generating.
#[derive(Debug, Subcommand)]
pub(super) enum DatasetAction {
    /// Join shards written by `dataset --shard` into the whole dataset, after checking that
    /// their manifests agree and cover every run once.
    Merge {
        /// The shards' CSV files, each with its manifest beside it, in any order.
        #[arg(required = true, num_args = 1..)]
        parts: Vec<PathBuf>,
        /// Output CSV (written atomically, with its manifest).
        #[arg(long)]
        out: PathBuf,
    },
}

/// `--shard` of `dataset`.
fn parse_shard(text: &str) -> Result<crate::health::classify::dataset::Shard, String> {
    crate::health::classify::dataset::Shard::parse(text)
}

/// `--speeds` of `dataset`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum SpeedsArg {
    /// The paper's 500, 1500 and 3000 rpm.
    Paper,
    /// Drawn over the 250-3000 rpm envelope.
    Envelope,
}

impl From<SpeedsArg> for crate::health::classify::dataset::Speeds {
    fn from(a: SpeedsArg) -> Self {
        match a {
            SpeedsArg::Paper => Self::Paper,
            SpeedsArg::Envelope => Self::Envelope,
        }
    }
}

/// `--unit-spread-pct` of `dataset`: a finite percentage within 0 to
/// [`MAX_UNIT_SPREAD`](crate::health::classify::dataset::MAX_UNIT_SPREAD).
fn parse_unit_spread(s: &str) -> Result<f64, String> {
    let max = fraction_to_pct(crate::health::classify::dataset::MAX_UNIT_SPREAD);
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number (allowed: 0 to {max} %)"))?;
    if !(0.0..=max).contains(&v) {
        return Err(format!("{v} % is outside the allowed 0 to {max} %"));
    }
    Ok(v)
}
