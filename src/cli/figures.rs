//! `ema-twin figures DIR`: the paper's result figures from the twin, as SVG with their data.

use super::exit::CmdResult;
use super::progress::progress_bar;
use crate::analysis::figures;
use crate::health::classify::dataset;
use crate::health::classify::knn::TieRule;
use crate::health::classify::protocol::Protocol;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The arguments of `ema-twin figures`.
#[derive(Debug, clap::Args)]
pub(super) struct FiguresArgs {
    /// Output folder (created if missing).
    dir: PathBuf,
}

impl FiguresArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        cmd_figures(&self.dir)
    }
}

/// `ema-twin figures DIR`.
pub(super) fn cmd_figures(dir: &Path) -> CmdResult {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let t0 = Instant::now();
    let bar = progress_bar(7, "figures");
    type Make = fn() -> figures::Figure;
    let makers: [Make; 5] = [figures::fig12, figures::fig14, figures::fig15, figures::fig19, figures::fig20];
    // Every figure is renamed into place at the end, so that a failed or interrupted run
    // replaces none of the previous set.
    let mut files = crate::atomic::OutputSet::default();
    for make in makers {
        let f = make();
        super::plots::figure(&mut files, dir, &f)?;
        bar.inc(1);
    }
    let rows = dataset::default_dataset();
    super::plots::scatter(&mut files, &dir.join("fig21_scatter.svg"), &rows)?;
    bar.inc(1);
    // The paper protocol as `classify` runs it by default.
    let paper = Protocol::Paper.report(&rows, 1, TieRule::Smallest, 10, 20, false);
    super::plots::confusion(&mut files, &dir.join("fig22_confusion.svg"), &paper)?;
    files.commit()?;
    bar.finish_and_clear();
    writeln!(super::out::stdout(), "7 figures in {:.1} s -> {}", t0.elapsed().as_secs_f64(), dir.display())?;
    Ok(std::process::ExitCode::SUCCESS)
}
