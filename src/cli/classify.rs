//! `dataset` and `classify`: the paper's health-state dataset and its k-NN classification.

use super::atomic::write_atomically;
use crate::analysis::figures;
use crate::health::class::HealthClass;
use crate::health::crossval::{Assessment, assess};
use crate::health::dataset::{self, Design, Measurement, Row};
use crate::health::forest::{ForestAssessment, assess_forest};
use crate::health::knn::TieRule;
use crate::health::protocol::Protocol;
use crate::health::queries::{self, QueryComparison};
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

/// Generates the dataset of `design` with `jobs` threads (0 = all cores).
pub fn generate(design: &Design, jobs: usize) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?;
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
        std::io::stdout(),
        "{} runs (Healthy {}, Degrading {}, Faulty {}), seed {}, {how}, units +-{} %, in {secs:.2} s -> {}",
        rows.len(),
        count(HealthClass::Healthy),
        count(HealthClass::Degrading),
        count(HealthClass::Faulty),
        design.seed,
        design.unit_spread * 100.0,
        out.display()
    )?;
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
    /// Fold seeds 1..=seeds.
    pub seeds: usize,
    /// Tie rule.
    pub tie: TieRule,
    /// Classify the paper's Table 11 queries instead.
    pub queries: bool,
    /// Write SVG plots here.
    pub plots: Option<PathBuf>,
    /// Also cross-validate a random forest on each protocol's features, same folds.
    pub forest: bool,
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

/// One protocol's figures, as `classify` reports them.
#[derive(Debug, Clone)]
pub struct ProtocolReport {
    /// Which protocol.
    pub protocol: Protocol,
    /// Its assessment.
    pub assessment: Assessment,
    /// Rows without every feature, left out.
    pub left_out: usize,
    /// A random forest on the same features and folds, when asked for.
    pub forest: Option<ForestAssessment>,
}

/// Assesses one protocol on `rows`.
pub fn report(rows: &[Row], protocol: Protocol, k: usize, a: &ClassifyArgs) -> ProtocolReport {
    let design = protocol.design(rows);
    let assessment = assess(&design.x, &design.y, protocol.spec(k, a.tie), a.folds, a.seeds);
    let forest = if a.forest { assess_forest(&design.x, &design.y, a.folds, a.seeds) } else { None };
    ProtocolReport { protocol, assessment, left_out: design.left_out, forest }
}

/// `ema-twin classify`.
pub fn cmd_classify(a: &ClassifyArgs) -> CmdResult {
    if let Some(dir) = &a.plots {
        let files = super::plots::classification_files(dir);
        let outputs: Vec<(&str, &Path)> = files.iter().map(|f| ("--plots", f.as_path())).collect();
        let inputs: Vec<&Path> = a.data.iter().map(PathBuf::as_path).collect();
        super::atomic::check_outputs(&inputs, &outputs)?;
    }
    let rows = load(&a.data)?;
    let mut out = std::io::stdout().lock();
    if a.queries {
        let q = queries::compare(&rows, a.tie).ok_or("no row of the dataset has a steady-state peak Iq")?;
        if a.json {
            writeln!(out, "{}", serde_json::to_string(&q)?)?;
        } else {
            print_queries(&mut out, &q)?;
        }
        return Ok(std::process::ExitCode::SUCCESS);
    }
    for p in [Protocol::Paper, Protocol::Improved] {
        let usable = p.design(&rows).x.len();
        // Each fold needs a row to test, and cross-validation needs two folds.
        if usable < 2 {
            return Err(format!(
                "the dataset has {usable} row(s) with every feature of the {p:?} protocol; cross-validation needs at least 2"
            )
            .into());
        }
        if a.folds < 2 || a.folds > usable {
            return Err(format!(
                "--folds {} is outside 2 to {usable} (the rows with every feature of the {p:?} protocol)",
                a.folds
            )
            .into());
        }
    }
    let paper = report(&rows, Protocol::Paper, a.k, a);
    let improved = report(&rows, Protocol::Improved, a.k_improved, a);
    if let Some(dir) = &a.plots {
        super::plots::classification(dir, &rows, &[&paper, &improved])?;
    }
    if a.json {
        let mut v = json_of(&paper)?;
        v["rows"] = rows.len().into();
        v["tie"] = serde_json::to_value(a.tie)?;
        v["paper_accuracy"] = queries::paper_accuracy().into();
        v["improved"] = json_of(&improved)?;
        v["ceiling_accuracy"] = crate::health::ceiling::bayes_accuracy(&rows).into();
        writeln!(out, "{v}")?;
    } else {
        writeln!(
            out,
            "{} rows; stratified {}-fold cross-validation over fold seeds 1 to {} (mean +- sd), and \
             leave-one-out; ties: {:?}",
            rows.len(),
            a.folds,
            a.seeds,
            a.tie
        )?;
        writeln!(
            out,
            "\nPaper protocol: k-NN (k = {}) on {:?}, raw Euclidean (paper: {:.1} %, validation not stated)",
            a.k,
            Protocol::Paper.feature_names(),
            100.0 * queries::paper_accuracy()
        )?;
        print_report(&mut out, &paper)?;
        writeln!(
            out,
            "\nImproved: k-NN (k = {}) on standardised {:?}",
            a.k_improved,
            Protocol::Improved.feature_names()
        )?;
        print_report(&mut out, &improved)?;
        if let Some(c) = crate::health::ceiling::bayes_accuracy(&rows) {
            writeln!(
                out,
                "\nCeiling: a classifier told each run's efficiency / load factor and whether it jams \
                 (more than motor current can tell) reaches at most {:.1} % on data drawn like these \
                 (docs/dataset.md)",
                100.0 * c
            )?;
        }
    }
    Ok(std::process::ExitCode::SUCCESS)
}

fn json_of(r: &ProtocolReport) -> Result<serde_json::Value, serde_json::Error> {
    let mut v = serde_json::to_value(&r.assessment)?;
    v["protocol"] = serde_json::to_value(r.protocol)?;
    v["features"] = serde_json::to_value(r.protocol.feature_names())?;
    v["left_out"] = r.left_out.into();
    v["healthy_faulty_confusions"] = r.assessment.healthy_faulty_confusions().into();
    v["degrading_faulty_confusions"] = r.assessment.degrading_faulty_confusions().into();
    if let Some(f) = &r.forest {
        v["forest"] = serde_json::to_value(f)?;
    }
    Ok(v)
}

fn print_report(out: &mut impl Write, r: &ProtocolReport) -> std::io::Result<()> {
    let e = &r.assessment;
    if r.left_out > 0 {
        writeln!(out, "({} rows left out: a feature was not identified)", r.left_out)?;
    }
    writeln!(
        out,
        "accuracy {:.1} +- {:.1} % over {} seeds ({:.1} to {:.1} %), leave-one-out {:.1} %",
        100.0 * e.accuracy,
        100.0 * e.accuracy_sd,
        e.seeds,
        100.0 * e.accuracy_range.0,
        100.0 * e.accuracy_range.1,
        100.0 * e.loo_accuracy
    )?;
    writeln!(
        out,
        "leave-one-out confusion (Healthy<->Faulty: {}, Degrading<->Faulty: {}):",
        e.healthy_faulty_confusions(),
        e.degrading_faulty_confusions()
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
    writeln!(out)?;
    if let Some(f) = &r.forest {
        let hf = f.confusion[0][2] + f.confusion[2][0];
        writeln!(
            out,
            "random forest ({} trees), same features and folds: {:.1} +- {:.1} % over {} seeds \
             (Healthy<->Faulty over all seeds: {hf})",
            f.trees,
            100.0 * f.accuracy,
            100.0 * f.accuracy_sd,
            f.seeds
        )?;
    }
    Ok(())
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
    let (f, nf) = q.faulty_agreement();
    writeln!(
        out,
        "agreement with the paper's Tables 12-13: {} of {} (* marks a difference); of the paper's {nf} \
         Faulty answers the twin gives {f}",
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
    // Every figure is renamed into place at the end, so that a failed or interrupted run
    // replaces none of the previous set.
    let mut files = super::atomic::OutputSet::default();
    for make in makers {
        let f = make();
        super::plots::figure(&mut files, dir, &f)?;
        bar.inc(1);
    }
    let rows = dataset::default_dataset();
    super::plots::scatter(&mut files, &dir.join("fig21_scatter.svg"), &rows)?;
    bar.inc(1);
    let args = ClassifyArgs {
        data: None,
        k: 1,
        k_improved: 5,
        folds: 10,
        seeds: 20,
        tie: TieRule::Smallest,
        queries: false,
        plots: None,
        forest: false,
        json: false,
    };
    let paper = report(&rows, Protocol::Paper, 1, &args);
    super::plots::confusion(&mut files, &dir.join("fig22_confusion.svg"), &paper)?;
    files.commit()?;
    bar.finish_and_clear();
    writeln!(std::io::stdout(), "7 figures in {:.1} s -> {}", t0.elapsed().as_secs_f64(), dir.display())?;
    Ok(std::process::ExitCode::SUCCESS)
}
