//! `ema-twin fit TRACES... --out unit.toml`: a unit's nominal model from its healthy runs.

use super::exit::CmdResult;
use super::trace::TraceFile;
use crate::atomic::{check_outputs, write_atomically};
use crate::health::traces::derive::StandSample;
use crate::health::traces::motion::Direction;
use crate::health::traces::stand::StandReader;
use crate::health::unit::fit::{TraceInfo, Traces, fit};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `ema-twin fit`.
#[derive(Debug, clap::Args)]
pub(super) struct FitArgs {
    /// Healthy traces of one unit (the format of `analyse`).
    #[arg(required = true)]
    traces: Vec<PathBuf>,
    /// The unit model to write (TOML).
    #[arg(long, value_name = "UNIT.toml")]
    out: PathBuf,
    /// Print the fit as one JSON object.
    #[arg(long)]
    json: bool,
}

impl FitArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        cmd_fit(&self.traces, &self.out, self.json)
    }
}

/// Trace CSV files, read again on each pass of the fit (constant memory per file).
struct FileTraces {
    paths: Vec<PathBuf>,
    infos: Vec<TraceInfo>,
}

/// Reads `path` through a stand reader, every sample to `f`; returns the reader's account.
fn read(path: &Path, f: &mut dyn FnMut(&StandSample)) -> Result<TraceInfo, String> {
    let mut file = TraceFile::open(path)?;
    let mut reader = StandReader::new(&file.header).map_err(|e| format!("{}: {e}", path.display()))?;
    file.rows(path, |line, r| reader.push(line, r, &mut |s| f(&s)))?;
    reader.finish(&mut |s| f(&s)).map_err(|e| format!("{}: {e}", path.display()))?;
    let dt = reader.sample_time_s().map_err(|e| format!("{}: {e}", path.display()))?;
    let l = reader.layout();
    Ok(TraceInfo {
        name: path.display().to_string(),
        drive: l.drive(),
        speed_from: l.speed_from(),
        has_load: l.has_load(),
        sample_time_s: dt,
    })
}

impl FileTraces {
    fn open(paths: &[PathBuf]) -> Result<Self, String> {
        let infos = paths.iter().map(|p| read(p, &mut |_| {})).collect::<Result<_, _>>()?;
        Ok(Self { paths: paths.to_vec(), infos })
    }
}

impl Traces for FileTraces {
    fn count(&self) -> usize {
        self.paths.len()
    }
    fn info(&self, k: usize) -> &TraceInfo {
        &self.infos[k]
    }
    fn visit(&self, k: usize, f: &mut dyn FnMut(&StandSample)) -> Result<(), String> {
        read(&self.paths[k], f).map(|_| ())
    }
}

/// Fits `traces` and writes the model to `out`.
pub fn cmd_fit(traces: &[PathBuf], out: &Path, json: bool) -> CmdResult {
    let inputs: Vec<&Path> = traces.iter().map(PathBuf::as_path).collect();
    check_outputs(&inputs, &[("--out", out)])?;
    let set = FileTraces::open(traces)?;
    let model = fit(&set).map_err(|e| format!("cannot fit a unit model: {e}"))?;
    write_atomically(out, |f| f.write_all(model.to_toml().as_bytes()))?;
    let mut o = super::out::stdout();
    if json {
        /// What `fit --json` says: the model, and the file it was written to.
        #[derive(serde::Serialize)]
        struct Fitted<'a> {
            #[serde(flatten)]
            model: &'a crate::health::unit::model::UnitModel,
            out: String,
        }
        super::out::json_line(&mut o, &Fitted { model: &model, out: out.display().to_string() })?;
        return Ok(ExitCode::SUCCESS);
    }
    writeln!(
        o,
        "unit model          {} ({} healthy traces, {}, speed from {}, {} s apart)",
        out.display(),
        model.traces,
        match model.drive {
            crate::health::traces::layout::DriveKind::Foc => "torque current Iq",
            crate::health::traces::layout::DriveKind::Current => "one drive current",
        },
        match model.speed_from {
            crate::health::traces::layout::SpeedFrom::Motor => "the motor",
            crate::health::traces::layout::SpeedFrom::Position => "positions",
        },
        model.sample_time_s
    )?;
    let unit = model.speed_from.unit();
    for d in Direction::ALL {
        let Some(m) = model.direction(d) else {
            writeln!(
                o,
                "{:<19} not fitted: fewer than {} judged motions",
                d.name(),
                crate::health::unit::fit::MIN_MOTIONS
            )?;
            continue;
        };
        writeln!(
            o,
            "{:<19} I = {:.4} A + {:.4} A/({unit}) v + {:.4} A/({unit}/s) a + {:.3e} A/N load + {:.4} A breakaway",
            d.name(),
            m.intercept_a,
            m.a_per_speed,
            m.a_per_accel,
            m.a_per_n,
            m.breakaway_a
        )?;
        writeln!(
            o,
            "                    R^2 {:.3}, residual rms {:.4} A over {} samples; {} motions, spread of a motion's mean {:.4} A",
            m.r2, m.rms_a, m.samples, m.motions, m.spread_a
        )?;
        writeln!(
            o,
            "                    covers demands {:.4} to {:.4} {unit}, loads {:.0} to {:.0} N",
            m.judged_from, m.speed_max, m.load_min_n, m.load_max_n
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
