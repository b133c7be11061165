//! The Cranfield linear-actuator rig's data (Ruiz-Carcel and Starr, IEEE TIM 67(9), 2018; the
//! CORD record 5097649, as the per-state CSV tables of its trapezoidal profile): read into one
//! trace per out-and-back cycle, with its state, stage, load and test. The project never ships
//! the data; docs/real-data.md says where to get it.
//!
//! The rig is a 5 mm-lead ballscrew driven by a stepper under position control, logged at
//! 25 Hz: the position demand and error (mm) and one unsigned drive current (A). A cycle's
//! trace has the columns of docs/traces.md: `time_s`, `position_m` (demand minus error),
//! `position_demand_m`, `axial_load_n` (the external load, kgf as logged, times g) and
//! `current_a`.

use crate::health::traces::derive::StandSample;
use crate::health::traces::layout::{AXIAL_LOAD, DRIVE_CURRENT, POSITION_DEMAND};
use crate::health::traces::stand::StandReader;
use crate::health::unit::fit::{MemTrace, TraceInfo};
use crate::twin::signals::{POSITION, TIME};
use serde::Serialize;
use std::path::Path;

/// Standard gravity, m/s^2: the rig logs its load in kilograms-force.
const G: f64 = 9.80665;
/// The rig's per-state files, in the order reports list them.
pub const FILES: [&str; 13] = [
    "normal",
    "lackLubrication1",
    "lackLubrication2",
    "backlash1",
    "backlash2",
    "spalling1",
    "spalling2",
    "spalling3",
    "spalling4",
    "spalling5",
    "spalling6",
    "spalling7",
    "spalling8",
];
/// Columns of a cycle's trace.
pub const TRACE_COLUMNS: [&str; 5] = [TIME, POSITION.name, POSITION_DEMAND, AXIAL_LOAD, DRIVE_CURRENT];
/// Largest file read, bytes.
const MAX_FILE_BYTES: u64 = 256 << 20;
/// Largest magnitude a field may have (mm, A, kgf, s): the rig's are below 200.
const MAX_FIELD: f64 = 1e6;

/// The rig's fault families: what its diagnosis tells apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// No fault.
    Normal,
    /// Lubricant removed.
    LackOfLubrication,
    /// Undersized balls.
    Backlash,
    /// Ball-track defects.
    Spalling,
}

impl Family {
    /// All, in index order.
    pub const ALL: [Family; 4] =
        [Family::Normal, Family::LackOfLubrication, Family::Backlash, Family::Spalling];

    /// The name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            Family::Normal => "normal",
            Family::LackOfLubrication => "lack_of_lubrication",
            Family::Backlash => "backlash",
            Family::Spalling => "spalling",
        }
    }

    /// The family and stage of a file stem (`spalling3` -> spalling, 3).
    pub fn of_file(stem: &str) -> Option<(Family, u32)> {
        let digits = stem.trim_start_matches(|c: char| !c.is_ascii_digit());
        let stage: u32 = if digits.is_empty() { 0 } else { digits.parse().ok()? };
        let family = match &stem[..stem.len() - digits.len()] {
            "normal" => Family::Normal,
            "lackLubrication" => Family::LackOfLubrication,
            "backlash" => Family::Backlash,
            "spalling" => Family::Spalling,
            _ => return None,
        };
        Some((family, stage))
    }

    /// 0-3.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// One out-and-back cycle of the rig.
#[derive(Debug, Clone)]
pub struct Cycle {
    /// The file it came from, without `.csv`.
    pub file: String,
    /// Its fault family.
    pub family: Family,
    /// The stage within the family (0 normal, 1-8).
    pub stage: u32,
    /// External load, kgf as logged.
    pub load_kgf: f64,
    /// Test number within the load, 1-10 (a test is five consecutive cycles).
    pub test: u32,
    /// The cycle within its test, 1-5.
    pub cycle: u32,
    /// Rows: time (s), position (m), position demand (m), axial load (N), current (A).
    pub rows: Vec<[f64; 5]>,
}

impl Cycle {
    /// A name for reports and file names: `spalling3_load40_test2_cycle5`.
    pub fn name(&self) -> String {
        format!("{}_load{}_test{}_cycle{}", self.file, self.load_kgf, self.test, self.cycle)
    }

    /// The cycle as a trace CSV (docs/traces.md); values keep every digit.
    pub fn csv(&self) -> String {
        let mut s = TRACE_COLUMNS.join(",");
        s.push('\n');
        for r in &self.rows {
            let f: Vec<String> = r.iter().map(|v| v.to_string()).collect();
            s.push_str(&f.join(","));
            s.push('\n');
        }
        s
    }

    /// The cycle read as `analyse` reads its CSV: the same samples, speeds derived the same way.
    pub fn trace(&self) -> Result<MemTrace, String> {
        let header: Vec<String> = TRACE_COLUMNS.iter().map(|c| c.to_string()).collect();
        let mut reader = StandReader::new(&header).map_err(|e| e.to_string())?;
        let mut samples: Vec<StandSample> = Vec::with_capacity(self.rows.len());
        let mut record = csv::StringRecord::new();
        for (k, r) in self.rows.iter().enumerate() {
            record.clear();
            for v in r {
                record.push_field(&v.to_string());
            }
            reader
                .push(k as u64 + 2, &record, &mut |s| samples.push(s))
                .map_err(|e| format!("{}: {e}", self.name()))?;
        }
        reader.finish(&mut |s| samples.push(s)).map_err(|e| format!("{}: {e}", self.name()))?;
        let info = TraceInfo {
            name: self.name(),
            drive: reader.layout().drive(),
            speed_from: reader.layout().speed_from(),
            has_load: true,
            sample_time_s: reader.step_s().unwrap_or(0.0),
        };
        Ok(MemTrace { info, samples })
    }
}

/// Reads one of the rig's per-state files into cycles.
pub fn read_file(path: &Path) -> Result<Vec<Cycle>, String> {
    let shown = path.display();
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let (family, stage) = Family::of_file(stem)
        .ok_or_else(|| format!("{shown}: not one of the rig's files ({})", FILES.join(", ")))?;
    let meta = std::fs::metadata(path).map_err(|e| format!("{shown}: {e}"))?;
    if !meta.is_file() {
        return Err(format!("{shown}: not a regular file"));
    }
    // The rig's files are about 3 MB each; the whole file is held, so a larger one is refused.
    if meta.len() > MAX_FILE_BYTES {
        return Err(format!(
            "{shown}: {} bytes, far more than the rig's files (at most {MAX_FILE_BYTES})",
            meta.len()
        ));
    }
    let mut reader = csv::Reader::from_path(path).map_err(|e| format!("{shown}: {e}"))?;
    let header = reader.headers().map_err(|e| format!("{shown}: cannot read the header: {e}"))?.clone();
    let col = |name: &str| {
        header.iter().position(|h| h.trim() == name).ok_or_else(|| format!("{shown}: missing column {name}"))
    };
    let [sp, err, cur, load, run, stage_col, group, time] =
        ["set_point", "position_error", "current", "load", "run", "fault_type", "group", "time"].map(col);
    let (sp, err, cur, load, run, stage_col, group, time) =
        (sp?, err?, cur?, load?, run?, stage_col?, group?, time?);
    let mut cycles: Vec<Cycle> = Vec::new();
    let mut last_group = None;
    let mut per_test = std::collections::HashMap::new();
    for rec in reader.records() {
        let rec = rec.map_err(|e| format!("{shown}: not a CSV row ({e})"))?;
        let line = rec.position().map_or(0, |p| p.line());
        let num = |i: usize, name: &str| -> Result<f64, String> {
            let raw = rec.get(i).unwrap_or("");
            let v: f64 = raw.trim().parse().map_err(|_| {
                format!(
                    "{shown}: line {line}: field {name}: not a number: {:?}",
                    raw.chars().take(40).collect::<String>()
                )
            })?;
            if !v.is_finite() || v.abs() > MAX_FIELD {
                return Err(format!("{shown}: line {line}: field {name}: {v:e} is outside -1e6 to 1e6"));
            }
            Ok(v)
        };
        let g = num(group, "group")?;
        let row_stage = num(stage_col, "fault_type")?;
        if row_stage != f64::from(stage) {
            return Err(format!(
                "{shown}: line {line}: field fault_type: {row_stage} where the file's name says stage {stage}"
            ));
        }
        let load_kgf = num(load, "load")?;
        let test = num(run, "run")?;
        if last_group != Some(g) {
            last_group = Some(g);
            let n = per_test.entry((load_kgf.to_bits(), test.to_bits())).or_insert(0u32);
            *n += 1;
            cycles.push(Cycle {
                file: stem.to_string(),
                family,
                stage,
                load_kgf,
                test: test as u32,
                cycle: *n,
                rows: Vec::with_capacity(324),
            });
        }
        let c = cycles.last_mut().expect("a cycle was just opened");
        if c.load_kgf != load_kgf || f64::from(c.test) != test {
            return Err(format!("{shown}: line {line}: the load or test changes within cycle {g}"));
        }
        let (set_mm, err_mm) = (num(sp, "set_point")?, num(err, "position_error")?);
        c.rows.push([
            num(time, "time")?,
            (set_mm - err_mm) / 1000.0,
            set_mm / 1000.0,
            load_kgf * G,
            num(cur, "current")?,
        ]);
    }
    if cycles.is_empty() {
        return Err(format!("{shown}: no rows"));
    }
    Ok(cycles)
}

/// Reads every per-state file of the rig from `dir`.
pub fn read_dir(dir: &Path, mut progress: impl FnMut(&str)) -> Result<Vec<Cycle>, String> {
    if !dir.is_dir() {
        return Err(format!(
            "{}: not a folder (give the folder holding normal.csv, spalling1.csv, ...)",
            dir.display()
        ));
    }
    let mut all = Vec::new();
    for f in FILES {
        let path = dir.join(format!("{f}.csv"));
        if !path.exists() {
            return Err(format!(
                "{}: missing (the rig's data has 13 files: {})",
                path.display(),
                FILES.join(", ")
            ));
        }
        progress(f);
        all.extend(read_file(&path)?);
    }
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_give_family_and_stage() {
        assert_eq!(Family::of_file("normal"), Some((Family::Normal, 0)));
        assert_eq!(Family::of_file("lackLubrication2"), Some((Family::LackOfLubrication, 2)));
        assert_eq!(Family::of_file("spalling8"), Some((Family::Spalling, 8)));
        assert_eq!(Family::of_file("backlash1"), Some((Family::Backlash, 1)));
        assert_eq!(Family::of_file("wear3"), None);
        assert!(FILES.iter().all(|f| Family::of_file(f).is_some()));
    }

    #[test]
    fn a_cycle_reads_back_as_a_position_trace_with_its_speed() {
        // 25 Hz, the demand moving 0.96 mm per sample (24 mm/s), the measured position 1 mm
        // behind it throughout: both speeds are 24 mm/s.
        let rows: Vec<[f64; 5]> = (0..20)
            .map(|k| {
                let d = 0.02 + 0.00096 * k as f64;
                [0.04 * k as f64, d - 0.001, d, 196.0, 0.7]
            })
            .collect();
        let c = Cycle {
            file: "normal".into(),
            family: Family::Normal,
            stage: 0,
            load_kgf: 20.0,
            test: 1,
            cycle: 1,
            rows,
        };
        let t = c.trace().unwrap();
        assert_eq!(t.samples.len(), 20);
        assert!(t.samples.iter().all(|s| (s.speed - 0.024).abs() < 1e-9 && (s.demand - 0.024).abs() < 1e-9));
        assert!(c.csv().starts_with("time_s,position_m,position_demand_m,axial_load_n,current_a\n0,"));
    }
}
