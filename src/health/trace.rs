//! Recorded or measured traces through the same health pipeline as a live run: the
//! model-based monitor, the k-NN with its features and the friction identification, fed row
//! by row (a trace of any length takes constant memory). `ema-twin analyse` reads the CSV.
//!
//! Columns, by header name (any order, others ignored; docs/health.md):
//! - `time_s`: evenly spaced sample times, s (required);
//! - Iq: `iq_a`, or the phase currents `ia_a`, `ib_a` (`ic_a` optional) with the electrical
//!   angle `theta_e_rad` or `theta_e_deg`;
//! - speed: `speed_meas_rpm` (what the drive measured), else `speed_rpm` (required);
//! - `speed_demand_rpm` (optional: without it the measured speed stands in, and a stall
//!   cannot be told from a stop);
//! - `current_limited` (optional, 0 or 1: else inferred from Iq at the drive's current limit).
//!
//! `run --csv` writes all of these but the angle and the limit flag.

use super::dataset::Row;
use super::pipeline::HealthPipeline;
use super::report::MonitorReport;
use super::stream::LiveState;
use super::verdict::Verdict;
use crate::model::params::Params;
use crate::model::park::park;
use crate::twin::signals::{IQ, PHASES, SPEED, SPEED_DEMAND, SPEED_MEAS, TIME};
use nalgebra::Vector3;
use serde::Serialize;

/// Electrical-angle columns a trace with phase currents may give, rad or deg.
const THETA_RAD: &str = "theta_e_rad";
/// See [`THETA_RAD`].
const THETA_DEG: &str = "theta_e_deg";
/// The optional current-limit flag column, 0 or 1.
const LIMITED: &str = "current_limited";
/// Largest current a row may carry, A (a kiloampere servo is far beyond any EMA).
const MAX_A: f64 = 1e5;
/// Largest speed a row may carry, rpm.
const MAX_RPM: f64 = 1e6;
/// Sample times may differ from the first step by this fraction (the CSV's 6 decimals).
const STEP_TOLERANCE: f64 = 0.01;
/// Iq within this of the current limit counts as limited when the trace has no flag, A (four
/// times the measured Iq's noise of a servo drive, docs/dataset.md).
const LIMIT_MARGIN_A: f64 = 0.5;

/// Where each signal is in a row.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Columns {
    time: usize,
    speed: usize,
    demand: Option<usize>,
    limited: Option<usize>,
    current: Current,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Current {
    Dq(usize),
    /// ia, ib, optional ic, angle column, angle in degrees.
    Phases(usize, usize, Option<usize>, usize, bool),
}

/// A trace that cannot be analysed: what and where (1-based line of the CSV).
#[derive(Debug, Clone, PartialEq)]
pub struct TraceError {
    /// Line, when a row is at fault.
    pub line: Option<u64>,
    /// What is wrong, naming the column.
    pub message: String,
}

impl std::fmt::Display for TraceError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(l) => write!(f, "line {l}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

fn header_error(message: String) -> TraceError {
    TraceError { line: None, message }
}

/// The analysis of a whole trace.
#[derive(Debug, Clone, Serialize)]
pub struct Analysis {
    /// Rows read.
    pub rows: u64,
    /// Sample period, s.
    pub sample_time_s: f64,
    /// Time of the last row, s.
    pub end_s: f64,
    /// The verdict at the end, fused with the k-NN.
    #[serde(skip)]
    pub verdict: Verdict,
    /// The monitor's history.
    #[serde(skip)]
    pub report: MonitorReport,
    /// The k-NN's features, class and identified friction at the end.
    pub live: LiveState,
    /// Windows the monitor judged.
    pub windows_judged: u64,
    /// Mean residual over the judged windows, A.
    pub residual_mean_a: Option<f64>,
    /// Largest |z| over the judged windows.
    pub residual_max_abs_z: Option<f64>,
}

/// Feeds a trace's rows through the pipeline.
pub struct TraceAnalyser {
    cols: Columns,
    names: Vec<String>,
    params: Params,
    training: Vec<Row>,
    started: Option<Started>,
    first_t: Option<f64>,
    rows: u64,
    last_t: f64,
    limit_a: f64,
    judged: u64,
    residual_sum: f64,
    max_z: f64,
    last_residual: Option<f64>,
}

struct Started {
    dt: f64,
    health: HealthPipeline,
    report: MonitorReport,
}

fn find(header: &[String], name: &str) -> Option<usize> {
    header.iter().position(|h| h.trim() == name)
}

impl TraceAnalyser {
    /// An analyser for a trace with `header`, judged against nominal parameters `params`, the
    /// k-NN trained on `training`.
    pub fn new(header: &[String], params: Params, training: &[Row]) -> Result<Self, TraceError> {
        let time = find(header, TIME).ok_or_else(|| header_error(format!("missing column {TIME}")))?;
        let speed = find(header, SPEED_MEAS.name).or_else(|| find(header, SPEED.name)).ok_or_else(|| {
            header_error(format!(
                "missing column {} (or {}): the measured speed, {}",
                SPEED_MEAS.name, SPEED.name, SPEED.unit
            ))
        })?;
        let [ia, ib, ic] = PHASES.map(|p| find(header, p.name));
        let current = match find(header, IQ.name) {
            Some(i) => Current::Dq(i),
            None => {
                let angle = find(header, THETA_RAD)
                    .map(|i| (i, false))
                    .or_else(|| find(header, THETA_DEG).map(|i| (i, true)));
                match (ia, ib, angle) {
                    (Some(a), Some(b), Some((t, deg))) => Current::Phases(a, b, ic, t, deg),
                    _ => {
                        return Err(header_error(format!(
                            "missing current: column {}, or {} and {} with {THETA_RAD} (or {THETA_DEG})",
                            IQ.name, PHASES[0].name, PHASES[1].name
                        )));
                    }
                }
            }
        };
        let cols = Columns {
            time,
            speed,
            demand: find(header, SPEED_DEMAND.name),
            limited: find(header, LIMITED),
            current,
        };
        let limit_a = params.drive.effective_current_limit_a();
        Ok(Self {
            cols,
            names: header.iter().map(|h| h.trim().to_string()).collect(),
            params,
            training: training.to_vec(),
            started: None,
            first_t: None,
            rows: 0,
            last_t: 0.0,
            limit_a,
            judged: 0,
            residual_sum: 0.0,
            max_z: 0.0,
            last_residual: None,
        })
    }

    /// Takes row `fields` from CSV line `line`.
    pub fn push(&mut self, line: u64, fields: &csv::StringRecord) -> Result<(), TraceError> {
        let names = &self.names;
        let num = |i: usize, lo: f64, hi: f64, unit: &str| -> Result<f64, TraceError> {
            let name = names[i].as_str();
            let bad = |message: String| TraceError { line: Some(line), message };
            let raw = fields.get(i).ok_or_else(|| bad(format!("missing field {name}")))?;
            let shown: String = raw.chars().take(40).filter(|c| !c.is_control()).collect();
            let v: f64 =
                raw.trim().parse().map_err(|_| bad(format!("field {name}: not a number: {shown:?}")))?;
            if !v.is_finite() {
                return Err(bad(format!("field {name}: not finite ({shown})")));
            }
            if !(lo..=hi).contains(&v) {
                return Err(bad(format!(
                    "field {name}: {v:.6e} is outside the allowed range {lo:e} to {hi:e} {unit}"
                )));
            }
            Ok(v)
        };
        let c = self.cols;
        let t = num(c.time, -1e9, 1e9, "s")?;
        let speed = SPEED.to_si(num(c.speed, -MAX_RPM, MAX_RPM, SPEED.unit)?);
        let demand = match c.demand {
            Some(i) => SPEED_DEMAND.to_si(num(i, -MAX_RPM, MAX_RPM, SPEED_DEMAND.unit)?),
            None => speed,
        };
        let iq = match c.current {
            Current::Dq(i) => num(i, -MAX_A, MAX_A, "A")?,
            Current::Phases(a, b, cc, th, deg) => {
                let (ia, ib) = (num(a, -MAX_A, MAX_A, "A")?, num(b, -MAX_A, MAX_A, "A")?);
                let ic = match cc {
                    Some(k) => num(k, -MAX_A, MAX_A, "A")?,
                    None => -ia - ib,
                };
                let theta = num(th, -1e9, 1e9, if deg { "deg" } else { "rad" })?;
                let theta = if deg { theta.to_radians() } else { theta };
                park(&Vector3::new(ia, ib, ic), theta).y
            }
        };
        let limited = match c.limited {
            Some(i) => num(i, 0.0, 1.0, "(0 or 1)")? != 0.0,
            None => iq.abs() >= self.limit_a - LIMIT_MARGIN_A,
        };
        self.rows += 1;
        match (self.first_t, &mut self.started) {
            (None, _) => self.first_t = Some(t),
            (Some(t0), None) => {
                let dt = t - t0;
                if dt <= 0.0 || dt > 0.1 {
                    return Err(TraceError {
                        line: Some(line),
                        message: format!(
                            "field {TIME}: step {dt:.6e} s from the first row; the monitor needs increasing times at most 0.1 s apart"
                        ),
                    });
                }
                self.started = Some(Started {
                    dt,
                    health: HealthPipeline::new(&self.params, dt, &self.training),
                    report: MonitorReport::default(),
                });
            }
            (Some(_), Some(s)) => {
                let step = t - self.last_t;
                if (step - s.dt).abs() > STEP_TOLERANCE * s.dt {
                    return Err(TraceError {
                        line: Some(line),
                        message: format!(
                            "field {TIME}: step {step:.6} s differs from the trace's {:.6} s (the samples must be evenly spaced)",
                            s.dt
                        ),
                    });
                }
            }
        }
        self.last_t = t;
        if let Some(s) = &mut self.started {
            s.health.push(demand, speed, iq, limited);
            let st = s.health.monitor();
            if st.residual_a != self.last_residual {
                self.last_residual = st.residual_a;
                if let (Some(r), Some(z)) = (st.residual_a, st.z) {
                    self.judged += 1;
                    self.residual_sum += r;
                    self.max_z = self.max_z.max(z.abs());
                }
            }
            s.report.push(t, st, &s.health.verdict());
        }
        Ok(())
    }

    /// The analysis, once every row is in.
    pub fn finish(self) -> Result<Analysis, TraceError> {
        let Some(s) = self.started else {
            return Err(header_error(format!("{} rows: a trace needs at least two", self.rows)));
        };
        let live = *s.health.live();
        let verdict = s.health.verdict();
        Ok(Analysis {
            rows: self.rows,
            sample_time_s: s.dt,
            end_s: self.last_t,
            verdict,
            report: s.report,
            live,
            windows_judged: self.judged,
            residual_mean_a: (self.judged > 0).then(|| self.residual_sum / self.judged as f64),
            residual_max_abs_z: (self.judged > 0).then_some(self.max_z),
        })
    }
}
