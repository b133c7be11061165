//! `ema-twin check`: runs every scenario with expectations under the given paths, in
//! parallel, prints a pass/fail table and optionally writes JUnit XML.

use super::progress::progress_bar;
use crate::atomic::write_atomically;
use crate::scenario::Scenario;
use crate::scenario::checker::{Outcome, run_checked};
use crate::twin::Twin;
use rayon::prelude::*;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use super::exit::CmdResult;

/// The arguments of `ema-twin check`.
#[derive(Debug, clap::Args)]
pub(super) struct CheckArgs {
    /// Scenario files or folders (default: scenarios/).
    paths: Vec<PathBuf>,
    /// Also write the results as JUnit XML to this file (atomically).
    #[arg(long, value_name = "FILE")]
    junit: Option<PathBuf>,
    /// Worker threads (0 = one per core; at most 256).
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=256))]
    jobs: u16,
    /// List every expectation, not only the failed ones.
    #[arg(long, short)]
    verbose: bool,
}

impl CheckArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        cmd_check(&self.paths, self.junit.as_deref(), usize::from(self.jobs), self.verbose)
    }
}

/// What became of one scenario file.
#[derive(Debug)]
enum Verdict {
    /// Ran; one outcome per expectation.
    Ran { name: String, outcomes: Vec<Outcome>, sim_s: f64 },
    /// Valid but states no expectations: not run.
    NoExpectations,
    /// Not a valid scenario.
    Invalid(String),
}

#[derive(Debug)]
struct FileResult {
    path: PathBuf,
    verdict: Verdict,
    wall_s: f64,
}

impl FileResult {
    fn failed(&self) -> bool {
        match &self.verdict {
            Verdict::Ran { outcomes, .. } => outcomes.iter().any(|o| !o.pass),
            Verdict::NoExpectations => false,
            Verdict::Invalid(_) => true,
        }
    }
}

/// The `.toml` files under `paths` (folders recursively), sorted; a path given as a file is
/// taken whatever its extension.
fn discover(paths: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
        let entries =
            std::fs::read_dir(dir).map_err(|e| format!("{}: cannot read the folder: {e}", dir.display()))?;
        for entry in entries {
            let entry = entry.map_err(|e| format!("{}: {e}", dir.display()))?;
            let p = entry.path();
            // The entry's own type, links not followed: a linked folder could loop back on
            // itself, and a FIFO or device would block the read or never end.
            let kind = entry.file_type().map_err(|e| format!("{}: {e}", p.display()))?;
            let toml = p.extension().is_some_and(|x| x == "toml");
            if kind.is_dir() {
                walk(&p, out)?;
            } else if kind.is_file() && toml {
                out.push(p);
            } else if kind.is_symlink() && (toml || p.is_dir()) {
                let _ = writeln!(
                    std::io::stderr(),
                    "note: skipping {}: a symbolic link (give its target instead)",
                    p.display()
                );
            } else if toml {
                let _ = writeln!(std::io::stderr(), "note: skipping {}: not a regular file", p.display());
            }
        }
        Ok(())
    }
    let mut files = Vec::new();
    for p in paths {
        let meta = std::fs::metadata(p).map_err(|e| format!("{}: {e}", p.display()))?;
        if meta.is_dir() {
            walk(p, &mut files)?;
        } else {
            files.push(p.clone());
        }
    }
    files.sort();
    files.dedup();
    Ok(files)
}

fn check_file(
    path: &Path,
    training: &[crate::health::classify::dataset::Row],
    stop: &AtomicBool,
) -> FileResult {
    let t0 = Instant::now();
    let verdict = match Scenario::load(path) {
        Err(e) => Verdict::Invalid(e.to_string()),
        Ok(sc) if sc.expectations.is_empty() => Verdict::NoExpectations,
        Ok(sc) => {
            let mut twin = Twin::new(sc.config.clone());
            let (summary, outcomes) =
                run_checked(&mut twin, sc.duration_s, sc.windows, &sc.expectations, training, stop);
            Verdict::Ran { name: sc.name, outcomes, sim_s: summary.duration_s }
        }
    };
    FileResult { path: path.to_path_buf(), verdict, wall_s: t0.elapsed().as_secs_f64() }
}

/// `ema-twin check PATHS`.
pub fn cmd_check(paths: &[PathBuf], junit: Option<&Path>, jobs: usize, verbose: bool) -> CmdResult {
    let stop = super::stop::Stop::install()?;
    let default = [PathBuf::from("scenarios")];
    let paths = if paths.is_empty() { &default[..] } else { paths };
    let files = discover(paths)?;
    if files.is_empty() {
        return Err(format!("no scenario files (*.toml) under {}", show_paths(paths)).into());
    }
    if let Some(j) = junit {
        let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
        crate::atomic::check_outputs(&inputs, &[("--junit", j)])?;
    }
    let training = crate::health::classify::dataset::envelope_dataset();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(super::threads::worker_threads(jobs)).build()?;
    let bar = progress_bar(files.len() as u64, "checking");
    let t0 = Instant::now();
    let results: Vec<FileResult> = pool.install(|| {
        files
            .par_iter()
            .map(|f| {
                let r = check_file(f, &training, stop.flag());
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    if stop.raised() {
        say!("interrupted; no results reported and no JUnit file written");
        return Ok(stop.exit_code());
    }
    let wall = t0.elapsed().as_secs_f64();
    let mut out = super::out::stdout();
    print_table(&mut out, &results, verbose)?;
    let ran = results.iter().filter(|r| matches!(r.verdict, Verdict::Ran { .. })).count();
    let failed = results.iter().filter(|r| r.failed()).count();
    let skipped = results.iter().filter(|r| matches!(r.verdict, Verdict::NoExpectations)).count();
    let (held, total) = results.iter().fold((0, 0), |(h, t), r| match &r.verdict {
        Verdict::Ran { outcomes, .. } => (h + outcomes.iter().filter(|o| o.pass).count(), t + outcomes.len()),
        _ => (h, t),
    });
    writeln!(
        out,
        "{ran} scenarios run, {failed} failed, {skipped} without expectations skipped; {held} of {total} expectations held; {wall:.2} s"
    )?;
    if let Some(j) = junit {
        write_atomically(j, |f| write_junit(f, &results))?;
        writeln!(out, "JUnit XML -> {}", j.display())?;
    }
    Ok(if failed > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn show_paths(paths: &[PathBuf]) -> String {
    paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
}

fn print_table(out: &mut impl Write, results: &[FileResult], verbose: bool) -> std::io::Result<()> {
    writeln!(out, "result  held  wall s  scenario")?;
    for r in results {
        let file = r.path.display();
        match &r.verdict {
            Verdict::Ran { outcomes, sim_s, .. } => {
                let held = outcomes.iter().filter(|o| o.pass).count();
                let tag = if held == outcomes.len() { "pass" } else { "FAIL" };
                writeln!(
                    out,
                    "{tag:<6} {held:>3}/{:<3} {:>6.2}  {file} ({sim_s} s simulated)",
                    outcomes.len(),
                    r.wall_s
                )?;
                for o in outcomes.iter().filter(|o| verbose || !o.pass) {
                    let tag = if o.pass { "ok" } else { "FAILED" };
                    writeln!(out, "          {tag}: {}; measured {}", o.expectation, o.measured)?;
                }
            }
            Verdict::NoExpectations => {
                writeln!(out, "{:<6} {:>7} {:>6}  {file} (no expectations)", "skip", "-", "-")?
            }
            Verdict::Invalid(e) => {
                writeln!(out, "{:<6} {:>7} {:>6}  {file}", "ERROR", "-", "-")?;
                writeln!(out, "          {e}")?;
            }
        }
    }
    Ok(())
}

/// JUnit XML: one test suite per scenario, one test case per expectation; an invalid file is
/// a suite with one errored case. Written by hand: it is three elements and an escape, where
/// a JUnit crate would bring a date-time and an XML library along.
fn write_junit(f: &mut impl Write, results: &[FileResult]) -> std::io::Result<()> {
    let run: Vec<&FileResult> =
        results.iter().filter(|r| !matches!(r.verdict, Verdict::NoExpectations)).collect();
    let count = |r: &FileResult| match &r.verdict {
        Verdict::Ran { outcomes, .. } => (outcomes.len(), outcomes.iter().filter(|o| !o.pass).count(), 0),
        _ => (1, 0, 1),
    };
    let (tests, failures, errors) =
        run.iter().map(|r| count(r)).fold((0, 0, 0), |a, c| (a.0 + c.0, a.1 + c.1, a.2 + c.2));
    let time: f64 = run.iter().map(|r| r.wall_s).sum();
    writeln!(f, r#"<?xml version="1.0" encoding="UTF-8"?>"#)?;
    writeln!(
        f,
        r#"<testsuites name="ema-twin check" tests="{tests}" failures="{failures}" errors="{errors}" time="{time:.3}">"#
    )?;
    for r in run {
        let file = xml(&r.path.display().to_string());
        let (t, fl, er) = count(r);
        let name = match &r.verdict {
            Verdict::Ran { name, .. } => xml(name),
            _ => file.clone(),
        };
        writeln!(
            f,
            r#"  <testsuite name="{name}" file="{file}" tests="{t}" failures="{fl}" errors="{er}" time="{:.3}">"#,
            r.wall_s
        )?;
        match &r.verdict {
            Verdict::Ran { outcomes, .. } => {
                for o in outcomes {
                    let case = xml(&o.expectation);
                    if o.pass {
                        writeln!(f, r#"    <testcase name="{case}" classname="{name}"/>"#)?;
                    } else {
                        let m = xml(&format!("measured {}", o.measured));
                        writeln!(f, r#"    <testcase name="{case}" classname="{name}">"#)?;
                        writeln!(f, r#"      <failure message="{m}">{m}</failure>"#)?;
                        writeln!(f, "    </testcase>")?;
                    }
                }
            }
            Verdict::Invalid(e) => {
                let e = xml(e);
                writeln!(f, r#"    <testcase name="load scenario" classname="{name}">"#)?;
                writeln!(f, r#"      <error message="{e}">{e}</error>"#)?;
                writeln!(f, "    </testcase>")?;
            }
            Verdict::NoExpectations => {}
        }
        writeln!(f, "  </testsuite>")?;
    }
    writeln!(f, "</testsuites>")
}

/// Escapes text for XML attributes and content; drops characters XML 1.0 cannot carry.
fn xml(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\n' => o.push_str("&#10;"),
            '\t' | '\r' => o.push(' '),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => {}
            c => o.push(c),
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::xml;

    #[test]
    fn xml_escapes_markup_and_drops_control_characters() {
        assert_eq!(xml(r#"a<b & "c" > 'd'"#), "a&lt;b &amp; &quot;c&quot; &gt; &apos;d&apos;");
        assert_eq!(xml("x\u{1}y\nz"), "xy&#10;z");
    }
}
