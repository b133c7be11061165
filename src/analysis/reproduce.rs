//! Reproduction of the paper's Tables 4-10: every published cell run through the twin on the
//! paper's cycle and compared with the published peak steady-state Iq.

use super::summary::{Summary, run};
use crate::model::params::Params;
use crate::model::profile::Windows;
use crate::twin::faults::{Contact, Fault, FaultKind};
use crate::twin::paper::paper_cycle;
use crate::twin::{Twin, TwinConfig};
use crate::units::pct_to_fraction;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The paper's published numbers, compiled in.
pub const PAPER_TABLES_TOML: &str = include_str!("../../assets/paper_tables.toml");

/// Relative tolerance of Tables 4-8 and 10, %.
pub const TOLERANCE_PCT: f64 = 3.0;
/// Relative tolerance of Table 9 (onset of jamming), %.
pub const JAM_TOLERANCE_PCT: f64 = 10.0;

#[derive(Debug, Deserialize)]
struct TableFile {
    rpm: Option<f64>,
    bn: Option<f64>,
    bs: Option<f64>,
    efficiency: Option<f64>,
    rows: Vec<RowFile>,
}

#[derive(Debug, Deserialize)]
struct RowFile {
    rpm: Option<f64>,
    bn: Option<f64>,
    bs: Option<f64>,
    efficiency: Option<f64>,
    iq: f64,
    jam: Option<String>,
    #[serde(default)]
    external_load: bool,
    /// The health state a row names itself (Table 10), when it does.
    state: Option<String>,
}

/// One published cell and the twin's value for it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// Paper table number.
    pub table: u32,
    /// Test case (1-based row) in that table.
    pub case: usize,
    /// Demand speed, rpm.
    pub rpm: f64,
    /// Ball-nut contact angle, deg.
    pub bn_deg: f64,
    /// Ball-screw contact angle, deg.
    pub bs_deg: f64,
    /// Mechanical efficiency, %.
    pub efficiency_pct: f64,
    /// Jammed contact(s), if any.
    pub jam: Option<String>,
    /// Load factor (1.2 with the paper's external load).
    pub load_factor: f64,
    /// Published peak steady-state Iq, A.
    pub paper: f64,
    /// The twin's peak steady-state Iq, A.
    pub twin: f64,
    /// (twin - paper) / paper, %.
    pub error_pct: f64,
    /// Allowed |error|, %.
    pub tolerance_pct: f64,
    /// |error| within tolerance.
    pub pass: bool,
}

/// The whole reproduction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reproduction {
    /// Every cell passes and Table 9 keeps the paper's order (both > ball-screw > ball-nut).
    pub pass: bool,
    /// Table 9's order holds.
    pub table9_order: bool,
    /// All cells in table order.
    pub cells: Vec<Cell>,
}

/// A case to run: the paper's cycle at `rpm` with the given condition.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Demand speed, rpm.
    pub rpm: f64,
    /// Contact angles (nut, screw), deg.
    pub angles_deg: (f64, f64),
    /// Efficiency, %.
    pub efficiency_pct: f64,
    /// Jammed contact(s) (full jam from the start), if any.
    pub jam: Option<Contact>,
    /// Load factor.
    pub load_factor: f64,
}

impl Case {
    /// The case on the paper's 20 s cycle with the current limit off (the paper's drive had
    /// none): configuration, run length (s) and windows.
    pub fn config(&self) -> (TwinConfig, f64, Windows) {
        let (mut config, duration_s, windows) = paper_cycle(self.rpm);
        let p: &mut Params = &mut config.params;
        p.drive.current_limit_enabled = false;
        p.ballscrew.contact_angle_nut_rad = self.angles_deg.0.to_radians();
        p.ballscrew.contact_angle_screw_rad = self.angles_deg.1.to_radians();
        p.ballscrew.efficiency = pct_to_fraction(self.efficiency_pct);
        p.ballscrew.load_factor = self.load_factor;
        if let Some(contact) = self.jam {
            config.faults.push(Fault {
                kind: FaultKind::Jam { contact, severity: 1.0 },
                at_s: 0.0,
                ramp_s: 0.0,
                until_s: None,
            });
        }
        (config, duration_s, windows)
    }

    /// Runs the case and returns the summary.
    pub fn run(&self) -> Summary {
        let (config, duration_s, windows) = self.config();
        let mut twin = Twin::new(config);
        run(&mut twin, duration_s, windows, |_| {})
    }
}

fn contact_of(name: &str) -> Option<Contact> {
    match name {
        "both" => Some(Contact::Both),
        "ball_screw" => Some(Contact::Screw),
        "ball_nut" => Some(Contact::Nut),
        _ => None,
    }
}

/// Every published cell with the case that reproduces it, in table order.
pub fn cases() -> Vec<(u32, usize, Case, f64, Option<String>)> {
    let tables: BTreeMap<String, TableFile> =
        toml::from_str(PAPER_TABLES_TOML).expect("assets/paper_tables.toml is valid");
    let mut numbered: Vec<(u32, &TableFile)> = tables
        .iter()
        .map(|(name, t)| (name.trim_start_matches("table").parse().expect("tables are named tableN"), t))
        .collect();
    numbered.sort_by_key(|&(n, _)| n);
    let mut out = Vec::new();
    for (table, t) in numbered {
        for (i, r) in t.rows.iter().enumerate() {
            let get = |row: Option<f64>, tab: Option<f64>, what: &str| {
                row.or(tab).unwrap_or_else(|| panic!("table {table} row {} lacks {what}", i + 1))
            };
            let case = Case {
                rpm: get(r.rpm, t.rpm, "rpm"),
                angles_deg: (get(r.bn, t.bn, "bn"), get(r.bs, t.bs, "bs")),
                efficiency_pct: get(r.efficiency, t.efficiency, "efficiency"),
                jam: r.jam.as_deref().and_then(contact_of),
                load_factor: if r.external_load { 1.2 } else { 1.0 },
            };
            out.push((table, i + 1, case, r.iq, r.jam.clone()));
        }
    }
    out
}

/// Every published cell as (table, demand rpm, peak steady Iq A, the state the row names, if it
/// names one): what the paper's own tables say about a speed and a current.
pub fn published_cells() -> Vec<(u32, f64, f64, Option<String>)> {
    let tables: BTreeMap<String, TableFile> =
        toml::from_str(PAPER_TABLES_TOML).expect("assets/paper_tables.toml is valid");
    let mut out = Vec::new();
    for (name, t) in &tables {
        let table: u32 = name.trim_start_matches("table").parse().expect("tables are named tableN");
        for r in &t.rows {
            let rpm = r.rpm.or(t.rpm).expect("every row has a speed");
            out.push((table, rpm, r.iq, r.state.clone()));
        }
    }
    out.sort_by_key(|c| c.0);
    out
}

/// Runs every cell; `progress` is told (done, total) after each.
pub fn reproduce(mut progress: impl FnMut(usize, usize)) -> Reproduction {
    let all = cases();
    let total = all.len();
    let mut cells = Vec::with_capacity(total);
    for (n, (table, case_no, case, paper, jam)) in all.into_iter().enumerate() {
        let twin = case.run().peak_iq_steady_a;
        let error_pct = (twin - paper) / paper * 100.0;
        let tolerance_pct = if table == 9 { JAM_TOLERANCE_PCT } else { TOLERANCE_PCT };
        cells.push(Cell {
            table,
            case: case_no,
            rpm: case.rpm,
            bn_deg: case.angles_deg.0,
            bs_deg: case.angles_deg.1,
            efficiency_pct: case.efficiency_pct,
            jam,
            load_factor: case.load_factor,
            paper,
            twin,
            error_pct,
            tolerance_pct,
            pass: error_pct.abs() <= tolerance_pct,
        });
        progress(n + 1, total);
    }
    let jam = |name: &str| cells.iter().find(|c| c.jam.as_deref() == Some(name)).map(|c| c.twin);
    let table9_order = matches!(
        (jam("both"), jam("ball_screw"), jam("ball_nut")),
        (Some(b), Some(s), Some(n)) if b > s && s > n
    );
    Reproduction { pass: table9_order && cells.iter().all(|c| c.pass), table9_order, cells }
}
