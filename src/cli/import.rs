//! `ema-twin import cranfield DIR --out DIR`: the rig's per-state tables as one trace CSV per
//! cycle, with `index.csv` naming each cycle's state, stage, load, test and cycle.

use super::exit::CmdResult;
use crate::atomic::{AtomicFile, regular_target};
use crate::health::unit::cranfield;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `ema-twin import`.
#[derive(Debug, clap::Args)]
pub(super) struct ImportArgs {
    /// The data's format.
    #[arg(value_enum)]
    format: ImportFormat,
    /// Folder holding the rig's files (for cranfield: normal.csv, spalling1.csv, ...).
    dir: PathBuf,
    /// Folder to write the traces and index.csv into (created; must not hold them already).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

impl ImportArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        match self.format {
            ImportFormat::Cranfield => cmd_import_cranfield(&self.dir, &self.out),
        }
    }
}

/// Reads the rig's files from `dir` and writes the traces into `out`.
pub fn cmd_import_cranfield(dir: &Path, out: &Path) -> CmdResult {
    let cycles = cranfield::read_dir(dir, |f| eprintln_quiet(&format!("reading {f}.csv")))?;
    let shown = out.display();
    if let Ok(m) = std::fs::symlink_metadata(out)
        && !m.is_dir()
    {
        return Err(format!("--out {shown}: exists and is not a folder").into());
    }
    std::fs::create_dir_all(out).map_err(|e| format!("--out {shown}: {e}"))?;
    let index = out.join("index.csv");
    let names: Vec<String> = cycles.iter().map(|c| format!("{}.csv", c.name())).collect();
    // Nothing is replaced: an import goes into a fresh folder or beside other files.
    for n in names.iter().map(String::as_str).chain(["index.csv"]) {
        let p = out.join(n);
        regular_target(&p)?;
        if p.exists() {
            return Err(format!("{}: exists already; import into an empty folder", p.display()).into());
        }
    }
    let bar = super::progress::progress_bar(cycles.len() as u64, "writing traces");
    // Each trace is committed whole as it is written; index.csv comes last, so a folder without
    // it is an import that did not finish (a failure removes what this import wrote).
    let mut written = Vec::with_capacity(cycles.len());
    let result = (|| -> std::io::Result<()> {
        for (c, n) in cycles.iter().zip(&names) {
            let p = out.join(n);
            let mut f = AtomicFile::create(&p)?;
            f.write_all(c.csv().as_bytes())?;
            f.commit()?;
            written.push(p);
            bar.inc(1);
        }
        let mut f = AtomicFile::create(&index)?;
        writeln!(f, "file,state,family,stage,load_kgf,test,cycle,rows")?;
        for (c, n) in cycles.iter().zip(&names) {
            let (family, rows) = (c.family.name(), c.rows.len());
            writeln!(f, "{n},{},{family},{},{},{},{},{rows}", c.file, c.stage, c.load_kgf, c.test, c.cycle)?;
        }
        f.commit()
    })();
    if let Err(e) = result {
        for p in &written {
            let _ = std::fs::remove_file(p);
        }
        return Err(e.into());
    }
    bar.finish_and_clear();
    writeln!(
        super::out::stdout(),
        "{} cycles from {} into {} (index.csv lists them)",
        cycles.len(),
        dir.display(),
        shown
    )?;
    Ok(ExitCode::SUCCESS)
}

/// A progress line on stderr when it is a terminal.
fn eprintln_quiet(msg: &str) {
    use std::io::IsTerminal;
    if std::io::stderr().is_terminal() {
        let _ = writeln!(std::io::stderr(), "{msg}");
    }
}

/// A rig's published data format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum ImportFormat {
    /// The Cranfield linear-actuator rig (CORD record 5097649, per-state CSV tables).
    Cranfield,
}
