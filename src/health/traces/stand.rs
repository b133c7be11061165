//! Trace rows as test stands and drives log them, read into samples in SI units: the one
//! column reader under `analyse` and `fit` (the format is documented in docs/traces.md).
//!
//! A trace gives time, a current and a motion. The current is either the drive's torque
//! current (`iq_a`, or phase currents with the electrical angle: a field-oriented drive) or one
//! drive current of any other drive (`current_a`: a stepper's supply current, say). The motion
//! is either the motor's speed (`speed_meas_rpm` or `speed_rpm`) or the nut's position
//! (`position_m`), whose speed is then derived; the demand likewise (`speed_demand_rpm`, or
//! `position_demand_m`). Derived speeds and accelerations are least-squares slopes over the
//! samples within [`SLOPE_HALF_S`] either side (at least one): the acceleration is the slope of
//! the speed, the same way. A sample is so emitted up to twice that many samples late, and
//! memory stays constant over any length.

use crate::model::park::park;
use crate::twin::signals::{IQ, PHASES, POSITION, SPEED, SPEED_DEMAND, SPEED_MEAS, TIME};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Electrical-angle columns a trace with phase currents may give, rad or deg.
pub const THETA_RAD: &str = "theta_e_rad";
/// See [`THETA_RAD`].
pub const THETA_DEG: &str = "theta_e_deg";
/// The optional current-limit flag column, 0 or 1.
pub const LIMITED: &str = "current_limited";
/// One drive current of a drive that gives no torque current, A.
pub const DRIVE_CURRENT: &str = "current_a";
/// The nut's position demand, m.
pub const POSITION_DEMAND: &str = "position_demand_m";
/// The axial load on the screw, N (positive pushes the nut back along retraction; sign as the
/// stand logs it: a fitted unit model only needs it consistent).
pub const AXIAL_LOAD: &str = "axial_load_n";
/// Largest current a row may carry, A (a kiloampere servo is far beyond any EMA).
const MAX_A: f64 = 1e5;
/// Largest speed a row may carry, rpm.
const MAX_RPM: f64 = 1e6;
/// Largest position a row may carry, m.
const MAX_M: f64 = 1e3;
/// Largest axial load a row may carry, N.
const MAX_N: f64 = 1e8;
/// Sample times may differ from the sample period by this fraction, or by what the time
/// column's printed decimals round away, whichever is larger.
const STEP_TOLERANCE: f64 = 0.01;
/// The sample period is taken over as many first rows as make the time column's rounding at
/// most this fraction of it (one row when the times are printed finely enough)...
const PERIOD_ROUNDING: f64 = 1e-4;
/// ... but over this many rows at most.
const PERIOD_ROWS: usize = 4096;
/// Longest sample period a trace may have, s.
pub const MAX_STEP_S: f64 = 1.0;
/// Half-width of the slope fits that derive speed and acceleration, s.
pub const SLOPE_HALF_S: f64 = 0.02;

/// What kind of current a drive gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveKind {
    /// Field-oriented: the torque current Iq, so Kt Iq is the motor torque.
    Foc,
    /// One drive current with no known relation to torque (a stepper, a supply current).
    Current,
}

impl DriveKind {
    /// The name used in files.
    pub fn name(self) -> &'static str {
        match self {
            DriveKind::Foc => "foc",
            DriveKind::Current => "current",
        }
    }
}

/// Where a trace's speed comes from, and so its unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedFrom {
    /// The motor's speed column: rad/s.
    Motor,
    /// Derived from the nut's position: m/s.
    Position,
}

impl SpeedFrom {
    /// The SI unit of speeds of this kind.
    pub fn unit(self) -> &'static str {
        match self {
            SpeedFrom::Motor => "rad/s",
            SpeedFrom::Position => "m/s",
        }
    }
}

/// One sample of a trace, SI.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StandSample {
    /// CSV line of the row.
    pub line: u64,
    /// Time, s.
    pub t_s: f64,
    /// Measured speed: rad/s of the motor, or m/s of the nut (see [`SpeedFrom`]).
    pub speed: f64,
    /// Demanded speed, same unit (the measured one where the trace has no demand).
    pub demand: f64,
    /// Acceleration of the measured speed, speed unit per s.
    pub accel: f64,
    /// Nut position, m, when logged.
    pub position_m: Option<f64>,
    /// Nut position demand, m, when logged.
    pub position_demand_m: Option<f64>,
    /// Axial load, N (0 when not logged).
    pub load_n: f64,
    /// The current: Iq for a field-oriented drive, else the drive current, A.
    pub current_a: f64,
    /// Whether the drive held its current limit (from the flag column; else false, and the
    /// reader's user infers it).
    pub limited: Option<bool>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Current {
    Dq(usize),
    /// ia, ib, optional ic, angle column, angle in degrees.
    Phases(usize, usize, Option<usize>, usize, bool),
    Drive(usize),
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    Speed(usize),
    Position(usize),
}

/// Which columns a trace has, read from its header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    time: usize,
    motion: Motion,
    demand: Option<Motion>,
    position: Option<usize>,
    position_demand: Option<usize>,
    load: Option<usize>,
    limited: Option<usize>,
    current: Current,
}

impl Layout {
    /// The layout of a trace with `header`, or what is missing.
    pub fn read(header: &[String]) -> Result<Self, TraceError> {
        // A column the reader knows, given twice, is ambiguous: which one is meant cannot be told.
        let known = [
            TIME,
            SPEED_MEAS.name,
            SPEED.name,
            SPEED_DEMAND.name,
            POSITION.name,
            POSITION_DEMAND,
            IQ.name,
            DRIVE_CURRENT,
            PHASES[0].name,
            PHASES[1].name,
            PHASES[2].name,
            THETA_RAD,
            THETA_DEG,
            AXIAL_LOAD,
            LIMITED,
        ];
        for name in known {
            let at: Vec<usize> =
                (0..header.len()).filter(|&i| header[i].trim() == name).map(|i| i + 1).collect();
            if at.len() > 1 {
                return Err(TraceError::whole(format!(
                    "column {name} appears {} times (columns {}): which one is meant is ambiguous",
                    at.len(),
                    at.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
                )));
            }
        }
        if find(header, THETA_RAD).is_some() && find(header, THETA_DEG).is_some() {
            return Err(TraceError::whole(format!(
                "both {THETA_RAD} and {THETA_DEG}: give the rotor angle once, in radians or in degrees"
            )));
        }
        let time = find(header, TIME).ok_or_else(|| TraceError::whole(missing_time(header)))?;
        let position = find(header, POSITION.name);
        let motion = match find(header, SPEED_MEAS.name).or_else(|| find(header, SPEED.name)) {
            Some(i) => Motion::Speed(i),
            None => Motion::Position(position.ok_or_else(|| {
                TraceError::whole(format!(
                    "missing column {} (or {}): the measured speed, {}; or {}: the nut's position, m",
                    SPEED_MEAS.name, SPEED.name, SPEED.unit, POSITION.name
                ))
            })?),
        };
        let position_demand = find(header, POSITION_DEMAND);
        let demand = match (find(header, SPEED_DEMAND.name), position_demand) {
            (Some(i), _) => Some(Motion::Speed(i)),
            (None, Some(i)) => Some(Motion::Position(i)),
            (None, None) => None,
        };
        if let (Motion::Speed(_), Some(Motion::Position(_))) | (Motion::Position(_), Some(Motion::Speed(_))) =
            (motion, demand)
        {
            return Err(TraceError::whole(format!(
                "the measured motion and its demand must be of one kind: {} with {}, or {} with {}",
                SPEED_MEAS.name, SPEED_DEMAND.name, POSITION.name, POSITION_DEMAND
            )));
        }
        let [ia, ib, ic] = PHASES.map(|p| find(header, p.name));
        let current = match (find(header, IQ.name), find(header, DRIVE_CURRENT)) {
            (Some(_), Some(_)) => {
                return Err(TraceError::whole(format!(
                    "both {} and {DRIVE_CURRENT}: give the torque current of a field-oriented drive or one drive current, not both",
                    IQ.name
                )));
            }
            (Some(i), None) => Current::Dq(i),
            (None, Some(i)) => Current::Drive(i),
            (None, None) => {
                let angle = find(header, THETA_RAD)
                    .map(|i| (i, false))
                    .or_else(|| find(header, THETA_DEG).map(|i| (i, true)));
                match (ia, ib, angle) {
                    (Some(a), Some(b), Some((t, deg))) => Current::Phases(a, b, ic, t, deg),
                    _ => {
                        return Err(TraceError::whole(format!(
                            "missing current: column {}, or {} and {} with {THETA_RAD} (or {THETA_DEG}), or {DRIVE_CURRENT} (a drive that gives no torque current)",
                            IQ.name, PHASES[0].name, PHASES[1].name
                        )));
                    }
                }
            }
        };
        Ok(Self {
            time,
            motion,
            demand,
            position,
            position_demand,
            load: find(header, AXIAL_LOAD),
            limited: find(header, LIMITED),
            current,
        })
    }

    /// The drive kind the current column says.
    pub fn drive(&self) -> DriveKind {
        match self.current {
            Current::Drive(_) => DriveKind::Current,
            _ => DriveKind::Foc,
        }
    }

    /// Where the speed comes from.
    pub fn speed_from(&self) -> SpeedFrom {
        match self.motion {
            Motion::Speed(_) => SpeedFrom::Motor,
            Motion::Position(_) => SpeedFrom::Position,
        }
    }

    /// Whether the trace logs the axial load.
    pub fn has_load(&self) -> bool {
        self.load.is_some()
    }

    /// Whether the trace gives a demand (speed or position).
    pub fn has_demand(&self) -> bool {
        self.demand.is_some()
    }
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

/// Why a header without [`TIME`] has none: another separator, a comment line first, or simply
/// not there (with the columns it does have).
fn missing_time(header: &[String]) -> String {
    let first = header.first().map_or("", |h| h.trim());
    // Control characters from the file are shown escaped, never sent to the terminal.
    let shown = |s: &str| -> String {
        s.chars()
            .take(60)
            .flat_map(|c| if c.is_control() { c.escape_unicode().collect() } else { vec![c] })
            .collect()
    };
    if first.starts_with('#') {
        return format!(
            "missing column {TIME}: the first line, \"{}\", is a comment; the header row must be the first line",
            shown(first)
        );
    }
    if header.len() == 1
        && let Some(sep) = [';', '\t', '|'].into_iter().find(|&c| first.contains(c))
        && first.split(sep).any(|h| h.trim() == TIME)
    {
        let name = if sep == '\t' { "tabs".to_string() } else { format!("'{sep}'") };
        return format!(
            "missing column {TIME}: the header \"{}\" is separated by {name}; traces are comma-separated",
            shown(first)
        );
    }
    let names: Vec<String> = header.iter().take(8).map(|h| shown(h.trim())).collect();
    let more = if header.len() > 8 { ", ..." } else { "" };
    format!("missing column {TIME} (the header has {}{more})", names.join(", "))
}

fn find(header: &[String], name: &str) -> Option<usize> {
    header.iter().position(|h| h.trim() == name)
}

impl TraceError {
    /// An error of the whole trace (its header, its length), not of one row.
    pub fn whole(message: String) -> Self {
        TraceError { line: None, message }
    }
}

/// A row as read, before speeds are derived.
#[derive(Debug, Clone, Copy, Default)]
struct Raw {
    sample: StandSample,
    /// Measured motion: speed, or position to be differentiated.
    motion: f64,
    /// Demanded motion, same kind.
    demand: Option<f64>,
}

/// Reads rows into [`StandSample`]s: checks every field and the sample times, and derives the
/// speeds from positions where the trace logs no speed.
pub struct StandReader {
    layout: Layout,
    names: Vec<String>,
    first_t: Option<f64>,
    step_s: Option<f64>,
    last_t: f64,
    rows: u64,
    /// The first rows, until they give the sample period.
    first: Vec<Raw>,
    /// The coarsest rounding of the time column seen, s: half its last printed decimal.
    time_rounding_s: f64,
    deriver: Option<Deriver>,
    accel: bool,
}

/// The two slope stages: speeds (from positions, when derived) and accelerations, each over
/// [`SLOPE_HALF_S`] either side. Rows go in as read; samples come out complete, in order.
#[derive(Debug, Clone)]
pub struct Deriver {
    dt: f64,
    half: usize,
    derived: bool,
    /// Whether accelerations are wanted (the paper actuator's monitor takes its own).
    accel: bool,
    /// Rows waiting for their speed slope, with the history it needs.
    raw: VecDeque<Raw>,
    /// Index in `raw` of the next row to complete.
    next_raw: usize,
    /// Samples with speeds, waiting for their acceleration slope.
    mid: VecDeque<StandSample>,
    /// Index in `mid` of the next sample to complete.
    next_mid: usize,
}

/// Least-squares slope of `values` at equally spaced times `dt` apart.
fn slope(values: impl Iterator<Item = f64> + Clone, dt: f64) -> f64 {
    let n = values.clone().count();
    if n < 2 {
        return 0.0;
    }
    let k_mean = (n as f64 - 1.0) / 2.0;
    let v_mean = values.clone().sum::<f64>() / n as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for (k, v) in values.enumerate() {
        let dk = k as f64 - k_mean;
        num += dk * (v - v_mean);
        den += dk * dk;
    }
    num / (den * dt)
}

impl Deriver {
    /// Stages for samples `dt` s apart; `derived`: the motion is a position, whose slope is the
    /// speed (else it is the speed itself).
    pub fn new(dt: f64, derived: bool) -> Self {
        let half = ((SLOPE_HALF_S / dt).round() as usize).max(1);
        Self {
            dt,
            half,
            derived,
            accel: true,
            raw: VecDeque::with_capacity(2 * half + 2),
            next_raw: 0,
            mid: VecDeque::with_capacity(2 * half + 2),
            next_mid: 0,
        }
    }

    /// Takes the next sample (its speeds and acceleration to be filled in) with its measured
    /// motion (position, m, or speed) and demand of the same kind; completed samples go to
    /// `out`.
    #[inline]
    pub fn push(
        &mut self,
        sample: StandSample,
        motion: f64,
        demand: Option<f64>,
        out: &mut impl FnMut(StandSample),
    ) {
        self.push_raw(Raw { sample, motion, demand }, out);
    }

    fn push_raw(&mut self, raw: Raw, out: &mut impl FnMut(StandSample)) {
        self.raw.push_back(raw);
        self.drain(false, out);
    }

    /// Leaves accelerations at 0, for a reader that does not use them.
    pub fn without_acceleration(mut self) -> Self {
        self.accel = false;
        self
    }

    /// Emits every sample still waiting (their windows cut off at the end).
    pub fn finish(&mut self, out: &mut impl FnMut(StandSample)) {
        self.drain(true, out);
    }

    /// Moves rows whose slope windows are complete (all of them at the end) on.
    fn drain(&mut self, end: bool, out: &mut impl FnMut(StandSample)) {
        let (dt, h, derived) = (self.dt, self.half, self.derived);
        // Rows before `next_raw` are the history the next row's slope needs.
        while self.next_raw < self.raw.len() && (end || self.raw.len() > self.next_raw + h) {
            let idx = self.next_raw;
            let (lo, hi) = (idx.saturating_sub(h), (idx + h).min(self.raw.len() - 1));
            let r = self.raw[idx];
            let mut s = r.sample;
            if derived {
                s.speed = slope(self.raw.range(lo..=hi).map(|x| x.motion), dt);
                s.demand = match r.demand {
                    Some(_) => slope(self.raw.range(lo..=hi).map(|x| x.demand.unwrap_or(x.motion)), dt),
                    None => s.speed,
                };
            } else {
                s.speed = r.motion;
                s.demand = r.demand.unwrap_or(r.motion);
            }
            self.mid.push_back(s);
            self.next_raw += 1;
            if self.next_raw > h {
                self.raw.pop_front();
                self.next_raw -= 1;
            }
            self.drain_mid(dt, false, out);
        }
        if end {
            self.drain_mid(dt, true, out);
        }
    }

    /// The acceleration stage: the slope of the measured speed over the same half-width.
    fn drain_mid(&mut self, dt: f64, end: bool, out: &mut impl FnMut(StandSample)) {
        let h = self.half;
        while self.next_mid < self.mid.len() && (end || self.mid.len() > self.next_mid + h) {
            let idx = self.next_mid;
            let (lo, hi) = (idx.saturating_sub(h), (idx + h).min(self.mid.len() - 1));
            let mut s = self.mid[idx];
            if self.accel {
                s.accel = slope(self.mid.range(lo..=hi).map(|x| x.speed), dt);
            }
            out(s);
            self.next_mid += 1;
            if self.next_mid > h {
                self.mid.pop_front();
                self.next_mid -= 1;
            }
        }
    }
}

impl StandReader {
    /// A reader for a trace with `header`.
    pub fn new(header: &[String]) -> Result<Self, TraceError> {
        Ok(Self {
            layout: Layout::read(header)?,
            names: header.iter().map(|h| h.trim().to_string()).collect(),
            first_t: None,
            step_s: None,
            last_t: 0.0,
            rows: 0,
            first: Vec::new(),
            time_rounding_s: 0.0,
            deriver: None,
            accel: true,
        })
    }

    /// Leaves accelerations at 0 (saves their slope for a reader that does not use them).
    pub fn without_acceleration(mut self) -> Self {
        self.accel = false;
        self
    }

    /// The trace's columns.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The sample period, s, once two rows are in.
    pub fn step_s(&self) -> Option<f64> {
        self.step_s
    }

    /// The sample period, s, or why a trace this short has none.
    pub fn sample_time_s(&self) -> Result<f64, TraceError> {
        self.step_s
            .ok_or_else(|| TraceError::whole(format!("{} rows: a trace needs at least two", self.rows)))
    }

    /// Rows read.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Time of the last row, s.
    pub fn last_t(&self) -> f64 {
        self.last_t
    }

    /// Takes row `fields` from CSV line `line`; the samples it completes go to `out`.
    pub fn push(
        &mut self,
        line: u64,
        fields: &csv::StringRecord,
        out: &mut impl FnMut(StandSample),
    ) -> Result<(), TraceError> {
        let raw = self.parse(line, fields)?;
        self.rows += 1;
        let t = raw.sample.t_s;
        self.time_rounding_s = self.time_rounding_s.max(fields.get(self.layout.time).map_or(0.0, rounding_s));
        if self.first_t.is_some() {
            let step = t - self.last_t;
            let bad = match self.step_s {
                None => step <= 0.0 || step > MAX_STEP_S,
                Some(dt) => (step - dt).abs() > self.step_tolerance_s(dt),
            };
            if bad {
                return Err(self.uneven(line, step));
            }
        }
        self.first_t.get_or_insert(t);
        self.last_t = t;
        match &mut self.deriver {
            Some(d) => d.push_raw(raw, out),
            None => {
                self.first.push(raw);
                let span = t - self.first_t.unwrap_or(t);
                if 2.0 * self.time_rounding_s <= PERIOD_ROUNDING * span || self.first.len() > PERIOD_ROWS {
                    self.start_deriving(out)?;
                }
            }
        }
        Ok(())
    }

    /// How far a step may be from the sample period `dt`, s.
    fn step_tolerance_s(&self, dt: f64) -> f64 {
        // Two rounded times differ by up to twice the rounding from the true step.
        (STEP_TOLERANCE * dt).max(2.0 * self.time_rounding_s * (1.0 + 1e-9))
    }

    /// The error for a row `step` (s) after the one before.
    fn uneven(&self, line: u64, step: f64) -> TraceError {
        let message = match self.step_s {
            Some(dt) => format!(
                "field {TIME}: step {step:.3e} s differs from the trace's {dt:.3e} s by more than {:.1e} s (the samples must be evenly spaced)",
                self.step_tolerance_s(dt)
            ),
            None => format!(
                "field {TIME}: step {step:.6e} s from the row before; the samples need increasing times at most {MAX_STEP_S} s apart"
            ),
        };
        TraceError { line: Some(line), message }
    }

    /// Fixes the sample period from the first rows (the first step itself when they agree with
    /// it to within the rounding), checks them against it and starts the slope stages on them.
    fn start_deriving(&mut self, out: &mut impl FnMut(StandSample)) -> Result<(), TraceError> {
        let n = self.first.len();
        if n < 2 {
            return Ok(());
        }
        let t0 = self.first[0].sample.t_s;
        let first_step = self.first[1].sample.t_s - t0;
        // Every step must agree with the first to within the tolerance, as each later one will
        // with the period; the period itself is the mean step, unless the first is as good.
        self.step_s = Some(first_step);
        let tolerance = self.step_tolerance_s(first_step);
        if let Some(w) =
            self.first.windows(2).find(|w| (w[1].sample.t_s - w[0].sample.t_s - first_step).abs() > tolerance)
        {
            let (line, step) = (w[1].sample.line, w[1].sample.t_s - w[0].sample.t_s);
            return Err(self.uneven(line, step));
        }
        let mean = (self.last_t - t0) / (n - 1) as f64;
        let dt = if (mean - first_step).abs() <= PERIOD_ROUNDING * mean { first_step } else { mean };
        self.step_s = Some(dt);
        let mut d = Deriver::new(dt, matches!(self.layout.motion, Motion::Position(_)));
        if !self.accel {
            d = d.without_acceleration();
        }
        for r in self.first.drain(..) {
            d.push_raw(r, out);
        }
        self.deriver = Some(d);
        Ok(())
    }

    /// Emits the samples still waiting, once every row is in.
    pub fn finish(&mut self, out: &mut impl FnMut(StandSample)) -> Result<(), TraceError> {
        if self.deriver.is_none() && self.first.len() >= 2 {
            self.start_deriving(out)?;
        }
        if let Some(r) = self.first.pop() {
            // A one-row trace: nothing to differentiate.
            let mut s = r.sample;
            (s.speed, s.demand) = (r.motion, r.demand.unwrap_or(r.motion));
            out(s);
        }
        if let Some(d) = &mut self.deriver {
            d.finish(out);
        }
        Ok(())
    }

    /// Reads and checks one row's fields.
    fn parse(&self, line: u64, fields: &csv::StringRecord) -> Result<Raw, TraceError> {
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
        let c = self.layout;
        let t = num(c.time, -1e9, 1e9, "s")?;
        let motion = |m: Motion, signal: &crate::twin::signals::Signal| -> Result<f64, TraceError> {
            match m {
                Motion::Speed(i) => Ok(signal.to_si(num(i, -MAX_RPM, MAX_RPM, signal.unit)?)),
                Motion::Position(i) => num(i, -MAX_M, MAX_M, "m"),
            }
        };
        // A flag is 0 or 1: 0.5 would be read as raised, whatever the file meant.
        let flag = |i: usize, v: f64| {
            if v == 0.0 || v == 1.0 {
                Ok(v == 1.0)
            } else {
                Err(TraceError {
                    line: Some(line),
                    message: format!("field {}: {v} is neither 0 nor 1", names[i]),
                })
            }
        };
        let measured = motion(c.motion, SPEED)?;
        let demand = c.demand.map(|m| motion(m, SPEED_DEMAND)).transpose()?;
        let current_a = match c.current {
            Current::Dq(i) | Current::Drive(i) => num(i, -MAX_A, MAX_A, "A")?,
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
        let sample = StandSample {
            line,
            t_s: t,
            position_m: c.position.map(|i| num(i, -MAX_M, MAX_M, "m")).transpose()?,
            position_demand_m: c.position_demand.map(|i| num(i, -MAX_M, MAX_M, "m")).transpose()?,
            load_n: c.load.map(|i| num(i, -MAX_N, MAX_N, "N")).transpose()?.unwrap_or(0.0),
            current_a,
            limited: c.limited.map(|i| flag(i, num(i, 0.0, 1.0, "(0 or 1)")?)).transpose()?,
            ..StandSample::default()
        };
        Ok(Raw { sample, motion: measured, demand })
    }
}

/// How much a time printed as `field` may have been rounded, s: half its last decimal (0 for a
/// number in exponent form, whose precision it does not show).
fn rounding_s(field: &str) -> f64 {
    let f = field.trim();
    if f.contains(['e', 'E']) {
        return 0.0;
    }
    let decimals = f.split_once('.').map_or(0, |(_, frac)| frac.len());
    0.5 * 10f64.powi(-(decimals.min(300) as i32))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(header: &str, rows: &[String]) -> Result<Vec<StandSample>, TraceError> {
        let h: Vec<String> = header.split(',').map(str::to_string).collect();
        let mut r = StandReader::new(&h)?;
        let mut out = Vec::new();
        for (k, row) in rows.iter().enumerate() {
            let rec = csv::StringRecord::from(row.split(',').collect::<Vec<_>>());
            r.push(k as u64 + 2, &rec, &mut |s| out.push(s))?;
        }
        r.finish(&mut |s| out.push(s)).unwrap();
        Ok(out)
    }

    #[test]
    fn speed_and_acceleration_are_derived_from_positions() {
        // x = 0.5 a t^2 with a = 0.2 m/s^2, sampled at 1 kHz: the slope of a parabola over a
        // symmetric window is its exact derivative, so v = a t and the demand's slope is a.
        let a = 0.2;
        let rows: Vec<String> = (0..200)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let x = 0.5 * a * t * t;
                format!("{t},{x},{x},0.5")
            })
            .collect();
        let out = read("time_s,position_m,position_demand_m,current_a", &rows).unwrap();
        assert_eq!(out.len(), 200);
        for s in &out[40..160] {
            assert!((s.speed - a * s.t_s).abs() < 1e-9, "{s:?}");
            assert!((s.demand - a * s.t_s).abs() < 1e-9);
            assert!((s.accel - a).abs() < 1e-6, "{s:?}");
            assert_eq!(s.current_a, 0.5);
        }
        // Samples leave in order, each once.
        assert!(out.windows(2).all(|w| w[1].line == w[0].line + 1));
    }

    #[test]
    fn the_drive_kind_and_the_speed_source_come_from_the_columns() {
        let l = |h: &str| Layout::read(&h.split(',').map(str::to_string).collect::<Vec<_>>());
        let foc = l("time_s,iq_a,speed_rpm").unwrap();
        assert_eq!((foc.drive(), foc.speed_from()), (DriveKind::Foc, SpeedFrom::Motor));
        let stand = l("time_s,current_a,position_m,axial_load_n").unwrap();
        assert_eq!((stand.drive(), stand.speed_from()), (DriveKind::Current, SpeedFrom::Position));
        assert!(stand.has_load() && !stand.has_demand());
        assert!(l("time_s,iq_a,current_a,speed_rpm").unwrap_err().message.contains("not both"));
        assert!(l("time_s,iq_a").unwrap_err().message.contains(POSITION.name));
        assert!(l("time_s,iq_a,speed_rpm,position_demand_m").unwrap_err().message.contains("one kind"));
    }

    #[test]
    fn rows_out_of_range_name_the_field_and_line() {
        let rows = vec!["0,0,0.1".to_string(), "0.04,0,2e5".to_string()];
        let e = read("time_s,position_m,current_a", &rows).unwrap_err();
        assert_eq!(e.line, Some(3));
        assert!(e.message.contains("current_a"), "{e}");
    }
}
