//! Recorded or measured traces through the same health pipeline as a live run: the
//! model-based monitor, the k-NN with its features and the friction identification, fed row
//! by row (a trace of any length takes constant memory). `ema-twin analyse` reads the CSV.
//!
//! The columns are read by [`crate::health::traces::stand`] (docs/traces.md). The monitor needs the torque
//! current (a field-oriented drive) and at least 100 Hz; a speed derived from positions is
//! turned into the motor's through the nominal screw lead. Traces of other drives, or slower
//! ones, are judged against a fitted unit model instead ([`crate::health::unit::monitor`]).

use crate::health::classify::dataset::Row;
use crate::health::classify::stream::LiveState;
use crate::health::monitor::detectors::Z_EXCESS;
use crate::health::monitor::pipeline::HealthPipeline;
use crate::health::monitor::report::MonitorReport;
use crate::health::monitor::verdict::Verdict;
use crate::health::traces::derive::StandSample;
use crate::health::traces::layout::TraceError;
use crate::health::traces::layout::{DRIVE_CURRENT, DriveKind, SpeedFrom};
use crate::health::traces::stand::StandReader;
use crate::model::params::Params;
use crate::twin::signals::TIME;

/// Longest sample period the model-based monitor judges, s: its 20 ms blocks need two samples
/// each (the acceleration is a difference within the block).
pub const MAX_MONITOR_STEP_S: f64 = 0.01;
/// Iq within this of the current limit counts as limited when the trace has no flag, A (four
/// times the measured Iq's noise of a servo drive, docs/dataset.md).
const LIMIT_MARGIN_A: f64 = 0.5;

/// How a rig or drive's motion column reaches the motor: rad/s per m/s of nut travel.
fn motor_per_nut(params: &Params) -> f64 {
    std::f64::consts::TAU / params.ballscrew.lead_m
}

/// The analysis of a whole trace.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// The kind of current the trace gives.
    pub drive: DriveKind,
    /// Rows read.
    pub rows: u64,
    /// Sample period, s.
    pub sample_time_s: f64,
    /// Time of the last row, s.
    pub end_s: f64,
    /// What the health pipeline made of it; `None` when the drive gives no torque current, so
    /// that the paper actuator's model (in Kt Iq) cannot judge it.
    pub monitored: Option<Monitored>,
    /// Why the trace does not match the nominal model, when it does not: then the verdict is
    /// not to be read.
    pub mismatch: Option<String>,
}

/// What the health pipeline made of a trace.
#[derive(Debug, Clone)]
pub struct Monitored {
    /// The verdict at the end, fused with the k-NN.
    pub verdict: Verdict,
    /// The monitor's history.
    pub report: MonitorReport,
    /// The k-NN's features, class and identified friction at the end.
    pub live: LiveState,
    /// Windows the monitor judged.
    pub windows_judged: u64,
    /// Mean residual over the judged windows, A.
    pub residual_mean_a: Option<f64>,
    /// Largest |z| over the judged windows.
    pub residual_max_abs_z: Option<f64>,
    /// Mean z over the judged windows.
    pub residual_mean_z: Option<f64>,
}

/// Why the paper actuator's model cannot judge a trace of a drive with no torque current.
pub fn no_torque_mismatch() -> String {
    format!("the drive gives no torque current ({DRIVE_CURRENT}), and the paper actuator's model is in Kt Iq")
}

/// Judged windows needed before a residual far below the model says the model does not fit.
const MISMATCH_WINDOWS: u64 = 5;
/// A logged axial load this far from the nominal model's constant one is outside what the
/// model covers, N (100 N is 0.06 A of the paper motor's Iq).
const LOAD_TOLERANCE_N: f64 = 100.0;

/// Feeds a trace's rows through the pipeline.
pub struct TraceAnalyser {
    reader: StandReader,
    /// Samples the last row completed (reused: no allocation per row).
    pending: Vec<StandSample>,
    params: Params,
    training: Vec<Row>,
    started: Option<Started>,
    /// Motor rad/s per unit of the trace's speed (1 for a motor speed column).
    speed_scale: f64,
    /// CSV line of the first row.
    first_line: Option<u64>,
    /// The logged axial load farthest from the nominal one, N, when the trace logs it.
    load_off_n: Option<f64>,
    limit_a: f64,
    judged: u64,
    residual_sum: f64,
    z_sum: f64,
    max_z: f64,
    last_residual: Option<f64>,
}

struct Started {
    dt: f64,
    health: HealthPipeline,
    report: MonitorReport,
}

impl TraceAnalyser {
    /// An analyser for a trace with `header`, judged against nominal parameters `params`, the
    /// k-NN trained on `training`. The model-based monitor reads Kt Iq as torque, so a trace
    /// of a drive that gives no torque current is read but not judged (its analysis says why;
    /// a fitted unit model judges it).
    pub fn new(header: &[String], params: Params, training: &[Row]) -> Result<Self, TraceError> {
        // The monitor takes its accelerations from its own blocks.
        let reader = StandReader::new(header)?.without_acceleration();
        let speed_scale = match reader.layout().speed_from() {
            SpeedFrom::Motor => 1.0,
            SpeedFrom::Position => motor_per_nut(&params),
        };
        let limit_a = params.drive.effective_current_limit_a();
        Ok(Self {
            reader,
            pending: Vec::with_capacity(4),
            params,
            training: training.to_vec(),
            started: None,
            speed_scale,
            first_line: None,
            load_off_n: None,
            limit_a,
            judged: 0,
            residual_sum: 0.0,
            z_sum: 0.0,
            max_z: 0.0,
            last_residual: None,
        })
    }

    /// Takes row `fields` from CSV line `line`.
    pub fn push(&mut self, line: u64, fields: &csv::StringRecord) -> Result<(), TraceError> {
        let mut pending = std::mem::take(&mut self.pending);
        pending.clear();
        let pushed = self.reader.push(line, fields, &mut |s| pending.push(s));
        self.pending = pending;
        pushed?;
        if self.no_torque() {
            return Ok(());
        }
        self.start_if_ready()?;
        for k in 0..self.pending.len() {
            let s = self.pending[k];
            self.take(&s);
        }
        Ok(())
    }

    /// Whether the drive gives no torque current, so that the pipeline does not run.
    fn no_torque(&self) -> bool {
        self.reader.layout().drive() == DriveKind::Current
    }

    /// Starts the health pipeline once the reader knows the sample period.
    fn start_if_ready(&mut self) -> Result<(), TraceError> {
        if self.started.is_none()
            && let Some(dt) = self.reader.step_s()
        {
            if dt > MAX_MONITOR_STEP_S {
                return Err(TraceError {
                    line: None,
                    message: format!(
                        "column {TIME}: {:.1} Hz ({dt} s apart) is too slow for the model-based monitor, which needs at least {:.0} Hz for its 20 ms blocks; fit a unit model with `ema-twin fit` and pass it with --nominal to judge the trace at its own rate",
                        1.0 / dt,
                        1.0 / MAX_MONITOR_STEP_S
                    ),
                });
            }
            self.started = Some(Started {
                dt,
                health: HealthPipeline::new(&self.params, dt, &self.training),
                report: MonitorReport::default(),
            });
        }
        Ok(())
    }

    fn take(&mut self, s: &StandSample) {
        // The first row starts the monitor's clock (its time advances one period per sample
        // pushed), so that clock reads the trace's time since that row.
        if s.line == *self.first_line.get_or_insert(s.line) {
            return;
        }
        if self.reader.layout().has_load() {
            let off = s.load_n - self.params.ballscrew.external_force_n;
            if self.load_off_n.is_none_or(|o: f64| off.abs() > o.abs()) {
                self.load_off_n = Some(off);
            }
        }
        let Some(st) = &mut self.started else { return };
        let (speed, demand) = (s.speed * self.speed_scale, s.demand * self.speed_scale);
        let iq = s.current_a;
        let limited = s.limited.unwrap_or(iq.abs() >= self.limit_a - LIMIT_MARGIN_A);
        st.health.push(demand, speed, iq, limited);
        let m = st.health.monitor();
        if m.residual_a != self.last_residual {
            self.last_residual = m.residual_a;
            if let (Some(r), Some(z)) = (m.residual_a, m.z) {
                self.judged += 1;
                self.residual_sum += r;
                self.z_sum += z;
                self.max_z = self.max_z.max(z.abs());
            }
        }
        st.report.push(s.t_s, m, &st.health.verdict());
    }

    /// The analysis, once every row is in.
    pub fn finish(mut self) -> Result<Analysis, TraceError> {
        let mut rest = Vec::new();
        self.reader.finish(&mut |s| rest.push(s))?;
        let rows = self.reader.rows();
        let end_s = self.reader.last_t();
        if self.no_torque() {
            return Ok(Analysis {
                drive: DriveKind::Current,
                rows,
                sample_time_s: self.reader.sample_time_s()?,
                end_s,
                monitored: None,
                mismatch: Some(no_torque_mismatch()),
            });
        }
        self.start_if_ready()?;
        for s in &rest {
            self.take(s);
        }
        // The pipeline starts with the sample period, so it runs unless the trace is too short
        // to have one.
        let Some(s) = self.started else {
            return Err(self
                .reader
                .sample_time_s()
                .err()
                .unwrap_or_else(|| TraceError::whole("no sample period".into())));
        };
        let live = *s.health.live();
        let verdict = s.health.verdict();
        let mean_z = (self.judged > 0).then(|| self.z_sum / self.judged as f64);
        let nominal_n = self.params.ballscrew.external_force_n;
        let mismatch = match mean_z {
            _ if self.load_off_n.is_some_and(|o| o.abs() > LOAD_TOLERANCE_N) => Some(format!(
                "the axial load reaches {:.0} N where the nominal model has a constant {nominal_n:.0} N",
                nominal_n + self.load_off_n.unwrap_or(0.0)
            )),
            Some(z) if self.judged >= MISMATCH_WINDOWS && z < -Z_EXCESS => Some(format!(
                "the current stays {:.1} spreads below the model on average over {} judged windows",
                -z, self.judged
            )),
            _ if live.outside_training && live.prediction.is_some() => Some(format!(
                "the k-NN's operating point, {:.0} rpm and {:.2} A, is outside its training range",
                live.rpm, live.peak_iq_a
            )),
            _ => None,
        };
        Ok(Analysis {
            drive: DriveKind::Foc,
            rows,
            sample_time_s: s.dt,
            end_s,
            monitored: Some(Monitored {
                verdict,
                report: s.report,
                live,
                windows_judged: self.judged,
                residual_mean_a: (self.judged > 0).then(|| self.residual_sum / self.judged as f64),
                residual_max_abs_z: (self.judged > 0).then_some(self.max_z),
                residual_mean_z: mean_z,
            }),
            mismatch,
        })
    }
}
