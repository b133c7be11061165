//! `ema-twin classify`: k-NN on a dataset with the paper's protocol and the improved one, or the
//! paper's Table 11 queries.

use super::exit::CmdResult;
use crate::health::classify::crossval::{Assessment, NestedAssessment};
use crate::health::classify::dataset::{self, Row};
use crate::health::classify::forest::ForestAssessment;
use crate::health::classify::knn::TieRule;
use crate::health::classify::protocol::{Protocol, ProtocolReport};
use crate::health::classify::queries::{self, QueryComparison};
use crate::health::features::class::HealthClass;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The arguments of `ema-twin classify`.
#[derive(Debug, clap::Args)]
pub(super) struct ClassifyArgs {
    /// Dataset CSV (default: the shipped assets/dataset.csv).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Neighbourhood size.
    #[arg(long, default_value_t = 1, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
    k: usize,
    /// Neighbourhood size of the improved protocol (31: what nested cross-validation chooses most on the shipped design; `--nested` chooses it per fold).
    #[arg(long, default_value_t = 31, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100))]
    k_improved: usize,
    /// Cross-validation folds.
    #[arg(long, default_value_t = 10)]
    folds: usize,
    /// Fold seeds: accuracy is the mean and standard deviation over seeds 1 to N.
    #[arg(long, default_value_t = 20, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1000))]
    seeds: usize,
    /// How a tied vote is broken.
    #[arg(long, value_enum, default_value_t = TieArg::Smallest)]
    tie: TieArg,
    /// Classify the paper's Table 11 queries for k = 1, 2, 3, 5, 10 instead.
    #[arg(long)]
    queries: bool,
    /// Write each protocol's confusion matrix and the Figure 21 scatter as SVG into this folder.
    #[arg(long, value_name = "DIR")]
    plots: Option<PathBuf>,
    /// Also cross-validate a random forest on each protocol's features, on the same folds.
    #[arg(long)]
    forest: bool,
    /// Also cross-validate the improved protocol with its k chosen in each fold by an inner
    /// 5-fold cross-validation on the training rows (k in 1, 3, 5, 7, 9, 11, 15, 21).
    #[arg(long)]
    nested: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

fn load(data: &Option<PathBuf>) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let rows = match data {
        None => dataset::default_dataset(),
        Some(p) => {
            let rows = super::table_files::read_rows(p)?;
            if rows.is_empty() {
                return Err(format!("{}: the dataset has no rows (a header alone)", p.display()).into());
            }
            rows
        }
    };
    Ok(rows)
}

/// `ema-twin classify`.
pub(super) fn cmd_classify(a: &ClassifyArgs) -> CmdResult {
    let tie: TieRule = a.tie.into();
    if let Some(dir) = &a.plots {
        let files = super::plots::classification_files(dir);
        let outputs: Vec<(&str, &Path)> = files.iter().map(|f| ("--plots", f.as_path())).collect();
        let inputs: Vec<&Path> = a.data.iter().map(PathBuf::as_path).collect();
        crate::atomic::check_outputs(&inputs, &outputs)?;
    }
    let rows = load(&a.data)?;
    let mut out = super::out::stdout();
    if a.queries {
        let q = queries::compare(&rows, tie).ok_or("no row of the dataset has a steady-state peak Iq")?;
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
    let paper = Protocol::Paper.report(&rows, a.k, tie, a.folds, a.seeds, a.forest);
    let improved = Protocol::Improved.report(&rows, a.k_improved, tie, a.folds, a.seeds, a.forest);
    if let Some(dir) = &a.plots {
        super::plots::classification(dir, &rows, &[&paper, &improved])?;
    }
    let nested = a.nested.then(|| Protocol::Improved.assess_nested(&rows, tie, a.folds, a.seeds));
    if a.json {
        let ceiling = crate::health::classify::ceiling::ceiling(&rows);
        let result = ClassifyReport {
            paper: ProtocolJson::of(&paper),
            improved: ProtocolJson::of(&improved),
            improved_nested: nested.as_ref(),
            rows: rows.len(),
            tie,
            paper_accuracy: queries::paper_accuracy(),
            ceiling_accuracy: ceiling.ok().flatten(),
            ceiling_note: ceiling.err().map(ceiling_note),
        };
        super::out::json_line(&mut out, &result)?;
    } else {
        writeln!(
            out,
            "{} rows; stratified {}-fold cross-validation over fold seeds 1 to {} (mean +- sd), and \
             leave-one-out; ties: {:?}",
            rows.len(),
            a.folds,
            a.seeds,
            tie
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
            "\nImproved: k-NN (k = {}) on {:?}, currents normalised for speed and weighed into one \
             discriminant score",
            a.k_improved,
            Protocol::Improved.feature_names()
        )?;
        print_report(&mut out, &improved)?;
        if let Some(n) = &nested {
            writeln!(
                out,
                "  k by nested CV (inner 5-fold on each training set, k in {:?}): {:.1} +- {:.1} % ({:.1} to \
                 {:.1} %), Healthy<->Faulty {} over all seeds; k chosen {}",
                crate::health::classify::crossval::NESTED_K,
                100.0 * n.accuracy,
                100.0 * n.accuracy_sd,
                100.0 * n.accuracy_range.0,
                100.0 * n.accuracy_range.1,
                n.healthy_faulty,
                k_counts(&n.k_chosen)
            )?;
        }
        match crate::health::classify::ceiling::ceiling(&rows) {
            Ok(Some(c)) => writeln!(
                out,
                "\nCeiling: a classifier told each run's efficiency / load factor and whether it jams \
                 (more than motor current can tell) reaches at most {:.1} % on data drawn like these \
                 (docs/dataset.md)",
                100.0 * c
            )?,
            Ok(None) => {}
            Err(spread) => writeln!(out, "\nCeiling: {}", ceiling_note(spread))?,
        }
    }
    Ok(std::process::ExitCode::SUCCESS)
}

/// "k = 5 x 12, k = 7 x 8" for the ks chosen.
fn k_counts(ks: &[usize]) -> String {
    let mut out: Vec<String> = Vec::new();
    for k in crate::health::classify::crossval::NESTED_K {
        let n = ks.iter().filter(|&&c| c == k).count();
        if n > 0 {
            out.push(format!("k = {k} x {n}"));
        }
    }
    out.join(", ")
}

/// Why no ceiling is stated for a dataset whose units scatter by `spread` (fraction).
fn ceiling_note(spread: f64) -> String {
    format!(
        "none stated: these units scatter by at most {:.1} % (under {:.0} %), so current shows the \
         contact angles and no bound that grants them nothing holds (docs/dataset.md)",
        100.0 * spread,
        100.0 * crate::health::classify::ceiling::ANGLES_HIDDEN_SPREAD
    )
}

/// What `classify --json` says: the paper protocol's report at the top level, the improved
/// protocol's beside it, the ceiling.
#[derive(serde::Serialize)]
struct ClassifyReport<'a> {
    #[serde(flatten)]
    paper: ProtocolJson<'a>,
    improved: ProtocolJson<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    improved_nested: Option<&'a NestedAssessment>,
    rows: usize,
    tie: TieRule,
    paper_accuracy: f64,
    /// `None` when no ceiling is stated for these data, `ceiling_note` saying why.
    ceiling_accuracy: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ceiling_note: Option<String>,
}

/// One protocol's report: its assessment, features and confusions.
#[derive(serde::Serialize)]
struct ProtocolJson<'a> {
    #[serde(flatten)]
    assessment: &'a Assessment,
    protocol: Protocol,
    features: &'static [&'static str],
    left_out: usize,
    healthy_faulty_confusions: usize,
    degrading_faulty_confusions: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    forest: Option<&'a ForestAssessment>,
}

impl<'a> ProtocolJson<'a> {
    fn of(r: &'a ProtocolReport) -> Self {
        Self {
            assessment: &r.assessment,
            protocol: r.protocol,
            features: r.protocol.feature_names(),
            left_out: r.left_out,
            healthy_faulty_confusions: r.assessment.healthy_faulty_confusions(),
            degrading_faulty_confusions: r.assessment.degrading_faulty_confusions(),
            forest: r.forest.as_ref(),
        }
    }
}

fn print_report(out: &mut impl Write, r: &ProtocolReport) -> std::io::Result<()> {
    let e = &r.assessment;
    if r.left_out > 0 {
        writeln!(
            out,
            "({} rows left out: a feature was not identified, or a current the protocol takes the log of was not positive)",
            r.left_out
        )?;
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
    )?;
    writeln!(
        out,
        "the paper's own Tables 4-10 (the same k-NN on their published cells) give the paper's answer in \
         {} of {} and the twin's in {} of {}",
        q.paper_supported, q.total, q.twin_supported, q.total
    )
}

/// `--tie` of `classify`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum TieArg {
    /// MATLAB's default: the tied class whose name sorts first.
    Smallest,
    /// The tied class of the nearest neighbour.
    Nearest,
}

impl From<TieArg> for crate::health::classify::knn::TieRule {
    fn from(a: TieArg) -> Self {
        match a {
            TieArg::Smallest => Self::Smallest,
            TieArg::Nearest => Self::Nearest,
        }
    }
}
