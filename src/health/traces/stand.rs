//! Trace rows as test stands and drives log them, read into samples in SI units: the one
//! column reader under `analyse` and `fit` (the format is documented in docs/traces.md).
//!
//! A trace gives time, a current and a motion. The current is either the drive's torque
//! current (`iq_a`, or phase currents with the electrical angle: a field-oriented drive) or one
//! drive current of any other drive (`current_a`: a stepper's supply current, say). The motion
//! is either the motor's speed (`speed_meas_rpm` or `speed_rpm`) or the nut's position
//! (`position_m`), whose speed is then derived; the demand likewise (`speed_demand_rpm`, or
//! `position_demand_m`). Derived speeds and accelerations are least-squares slopes over the
//! samples within [`SLOPE_HALF_S`](super::layout::SLOPE_HALF_S) either side (at least one): the
//! acceleration is the slope of the speed, the same way ([`super::derive`]). A sample is so
//! emitted up to twice that many samples late, and memory stays constant over any length.

use super::derive::{Deriver, Raw, StandSample};
use super::layout::{
    Current, Layout, MAX_A, MAX_M, MAX_N, MAX_RPM, MAX_STEP_S, Motion, PERIOD_ROUNDING, PERIOD_ROWS,
    STEP_TOLERANCE, TraceError,
};
use crate::model::park::park;
use crate::twin::signals::{SPEED, SPEED_DEMAND, TIME};
use nalgebra::Vector3;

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
        self.step_s.ok_or_else(|| {
            let rows = if self.rows == 1 { "1 row".to_string() } else { format!("{} rows", self.rows) };
            TraceError::whole(format!("{rows}: a trace needs at least two"))
        })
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
    use crate::health::traces::layout::{DriveKind, SpeedFrom};
    use crate::twin::signals::POSITION;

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
