//! `dataset` and `classify`: the paper's health-state dataset and its k-NN classification.

use super::atomic::write_atomically;
use crate::analysis::crossval::Evaluation;
use crate::analysis::dataset::{self, Row, Speeds};
use crate::analysis::figures;
use crate::analysis::health::HealthClass;
use crate::analysis::knn::TieRule;
use crate::analysis::protocol::Protocol;
use crate::analysis::queries::{self, QueryComparison};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

type CmdResult = Result<std::process::ExitCode, Box<dyn std::error::Error>>;

/// A progress bar on stderr when it is a terminal, hidden otherwise.
pub fn progress_bar(len: u64, what: &str) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed}, {eta} left)") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Generates the dataset with `jobs` threads (0 = all cores).
pub fn generate(
    runs: usize,
    seed: u64,
    speeds: Speeds,
    jobs: usize,
) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
    let bar = progress_bar(runs as u64, "simulating");
    let rows = pool.install(|| dataset::generate(runs, seed, speeds, || bar.inc(1)));
    bar.finish_and_clear();
    Ok(rows)
}

/// `ema-twin dataset`.
pub fn cmd_dataset(out: &Path, runs: usize, seed: u64, speeds: Speeds, jobs: usize) -> CmdResult {
    let t0 = Instant::now();
    let rows = generate(runs, seed, speeds, jobs)?;
    let secs = t0.elapsed().as_secs_f64();
    write_atomically(out, |f| dataset::write_csv(&rows, f).map_err(std::io::Error::other))?;
    let count = |c: HealthClass| rows.iter().filter(|r| r.class == c).count();
    println!(
        "{} runs (Healthy {}, Degrading {}, Faulty {}), seed {seed}, in {secs:.2} s -> {}",
        rows.len(),
        count(HealthClass::Healthy),
        count(HealthClass::Degrading),
        count(HealthClass::Faulty),
        out.display()
    );
    Ok(std::process::ExitCode::SUCCESS)
}

/// Options of `ema-twin classify`.
#[derive(Debug, Clone)]
pub struct ClassifyArgs {
    /// Dataset CSV; the shipped default if `None`.
    pub data: Option<PathBuf>,
    /// Neighbourhood size of the paper protocol.
    pub k: usize,
    /// Neighbourhood size of the improved protocol.
    pub k_improved: usize,
    /// Cross-validation folds.
    pub folds: usize,
    /// Shuffle seed of the folds.
    pub seed: u64,
    /// Tie rule.
    pub tie: TieRule,
    /// Classify the paper's Table 11 queries instead.
    pub queries: bool,
    /// Write SVG plots here.
    pub plots: Option<PathBuf>,
    /// JSON output.
    pub json: bool,
}

fn load(data: &Option<PathBuf>) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let rows = match data {
        None => dataset::default_dataset(),
        Some(p) => {
            let f = std::fs::File::open(p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            dataset::read_csv(f).map_err(|e| format!("{}: {e}", p.display()))?
        }
    };
    if rows.is_empty() {
        return Err("the dataset has no rows".into());
    }
    Ok(rows)
}

/// `ema-twin classify`.
pub fn cmd_classify(a: &ClassifyArgs) -> CmdResult {
    let rows = load(&a.data)?;
    let mut out = std::io::stdout().lock();
    if a.queries {
        let q = queries::compare(&rows, a.tie);
        if a.json {
            writeln!(out, "{}", serde_json::to_string(&q)?)?;
        } else {
            print_queries(&mut out, &q)?;
        }
        return Ok(std::process::ExitCode::SUCCESS);
    }
    if a.folds < 2 || a.folds > rows.len() {
        return Err(format!("--folds {} is outside 2 to {} (the number of rows)", a.folds, rows.len()).into());
    }
    let paper = Protocol::Paper.evaluate(&rows, a.k, a.tie, a.folds, a.seed);
    let improved = Protocol::Improved.evaluate(&rows, a.k_improved, a.tie, a.folds, a.seed);
    if let Some(dir) = &a.plots {
        super::plots::classification(dir, &rows, &paper)?;
    }
    if a.json {
        let mut v = serde_json::to_value(&paper)?;
        v["rows"] = rows.len().into();
        v["protocol"] = "paper".into();
        v["paper_accuracy"] = queries::paper_accuracy().into();
        v["improved"] = serde_json::to_value(&improved)?;
        v["improved"]["features"] = serde_json::to_value(Protocol::Improved.feature_names())?;
        writeln!(out, "{v}")?;
    } else {
        writeln!(
            out,
            "{} rows, stratified {}-fold cross-validation (seed {}), k = {}, ties: {:?}",
            rows.len(),
            a.folds,
            a.seed,
            a.k,
            a.tie
        )?;
        writeln!(
            out,
            "\nPaper protocol: [demand rpm, peak steady Iq], raw Euclidean (paper: {:.1} %)",
            100.0 * queries::paper_accuracy()
        )?;
        print_evaluation(&mut out, &paper)?;
        writeln!(
            out,
            "\nImproved: standardised {:?}, k = {}",
            Protocol::Improved.feature_names(),
            a.k_improved
        )?;
        print_evaluation(&mut out, &improved)?;
    }
    Ok(std::process::ExitCode::SUCCESS)
}

fn print_evaluation(out: &mut impl Write, e: &Evaluation) -> std::io::Result<()> {
    writeln!(
        out,
        "accuracy {:.1} %   Healthy<->Faulty confusions: {}",
        100.0 * e.accuracy,
        e.healthy_faulty_confusions()
    )?;
    writeln!(
        out,
        "{:>22} {:>16} {:>16} {:>16}   recall",
        "true \\ predicted", "Healthy", "Degrading", "Faulty"
    )?;
    let pct = e.confusion_pct();
    for c in HealthClass::ALL {
        let i = c.index();
        write!(out, "{:>22}", c.to_string())?;
        for (count, p) in e.confusion[i].iter().zip(pct[i]) {
            write!(out, " {count:>7} ({p:>5.1}%)")?;
        }
        writeln!(out, "   {:.1} %", 100.0 * e.recall[i])?;
    }
    write!(out, "{:>22}", "precision")?;
    for j in 0..3 {
        write!(out, " {:>15.1}%", 100.0 * e.precision[j])?;
    }
    writeln!(out)
}

fn print_queries(out: &mut impl Write, q: &QueryComparison) -> std::io::Result<()> {
    write!(out, "query   rpm    Iq A")?;
    for k in &q.k {
        write!(out, "  k={k:<2} paper/twin")?;
    }
    writeln!(out)?;
    for r in &q.rows {
        write!(out, "{:>5} {:>5} {:>7.1}", r.query, r.rpm, r.iq)?;
        for (p, t) in r.paper.iter().zip(&r.twin) {
            let mark = if p == t { ' ' } else { '*' };
            write!(out, "       {}/{}{mark}   ", p.letter(), t.letter())?;
        }
        writeln!(out)?;
    }
    writeln!(
        out,
        "agreement with the paper's Tables 12-13: {} of {} (* marks a difference)",
        q.agree, q.total
    )
}

/// `ema-twin figures DIR`.
pub fn cmd_figures(dir: &Path) -> CmdResult {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let t0 = Instant::now();
    let bar = progress_bar(7, "figures");
    type Make = fn() -> crate::analysis::figures::Figure;
    let makers: [Make; 5] = [figures::fig12, figures::fig14, figures::fig15, figures::fig19, figures::fig20];
    for make in makers {
        let f = make();
        super::plots::figure(dir, &f)?;
        bar.inc(1);
    }
    let rows = dataset::default_dataset();
    super::plots::scatter(&dir.join("fig21_scatter.svg"), &rows)?;
    bar.inc(1);
    let e = Protocol::Paper.evaluate(&rows, 1, TieRule::Smallest, 10, 1);
    super::plots::confusion(&dir.join("fig22_confusion.svg"), &e, "k-NN (k = 1), paper protocol, 10-fold")?;
    bar.finish_and_clear();
    println!("7 figures in {:.1} s -> {}", t0.elapsed().as_secs_f64(), dir.display());
    Ok(std::process::ExitCode::SUCCESS)
}
