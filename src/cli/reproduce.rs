//! `ema-twin reproduce`: every published cell of the paper's Tables 4-10 beside the twin's.

use super::exit::CmdResult;
use crate::analysis::reproduce::{Reproduction, reproduce};
use std::io::Write;
use std::process::ExitCode;

/// The arguments of `ema-twin reproduce`.
#[derive(Debug, clap::Args)]
pub(super) struct ReproduceArgs {
    /// Print the comparison as one JSON object.
    #[arg(long)]
    json: bool,
}

impl ReproduceArgs {
    /// Runs the command.
    pub(super) fn exec(self) -> CmdResult {
        cmd_reproduce(self.json)
    }
}

/// `ema-twin reproduce`.
pub(super) fn cmd_reproduce(json: bool) -> CmdResult {
    let interactive = !json && std::io::IsTerminal::is_terminal(&std::io::stderr());
    let r = reproduce(|done, total| {
        if interactive {
            let _ = write!(std::io::stderr(), "\rrunning paper cases {done}/{total}");
            if done == total {
                say!();
            }
        }
    });
    let mut out = super::out::stdout();
    if json {
        writeln!(out, "{}", serde_json::to_string(&r)?)?;
    } else {
        print_reproduction(&mut out, &r)?;
    }
    Ok(if r.pass { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

fn print_reproduction(out: &mut impl Write, r: &Reproduction) -> std::io::Result<()> {
    writeln!(
        out,
        "table case   rpm  bn/bs deg  eff %  condition    paper A   twin A  error %  tol %  result"
    )?;
    for c in &r.cells {
        let cond = match (&c.jam, c.load_factor != 1.0) {
            (Some(j), _) => format!("jam {j}"),
            (None, true) => format!("load x{}", c.load_factor),
            (None, false) => "-".to_string(),
        };
        writeln!(
            out,
            "{:>5} {:>4} {:>5} {:>5}/{:<4} {:>5} {:<14} {:>7.2} {:>8.3} {:>+8.2} {:>6.1}  {}",
            c.table,
            c.case,
            c.rpm,
            c.bn_deg,
            c.bs_deg,
            c.efficiency_pct,
            cond,
            c.paper,
            c.twin,
            c.error_pct,
            c.tolerance_pct,
            if c.pass { "pass" } else { "FAIL" }
        )?;
    }
    let worst = r.cells.iter().filter(|c| c.table != 9).map(|c| c.error_pct.abs()).fold(0.0, f64::max);
    let passed = r.cells.iter().filter(|c| c.pass).count();
    writeln!(
        out,
        "Table 9 order both > ball-screw > ball-nut: {}",
        if r.table9_order { "kept" } else { "BROKEN" }
    )?;
    writeln!(out, "largest |error| outside Table 9: {worst:.2} %")?;
    writeln!(out, "{passed} of {} cells pass: {}", r.cells.len(), if r.pass { "PASS" } else { "FAIL" })
}
