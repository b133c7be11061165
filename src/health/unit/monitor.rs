//! A trace judged against a unit's fitted nominal model ([`UnitModel`]): each judged motion's
//! mean excess current over the model, in the unit's own healthy spread; the verdict from the
//! latest motion of each direction (one out-and-back), and a plain "does not match" where the
//! trace lies outside what the model covers or far below it (docs/real-data.md).

use crate::health::features::class::HealthClass;
use crate::health::monitor::verdict::{ClassSet, Reason, Verdict};
use crate::health::traces::derive::{Deriver, StandSample};
use crate::health::traces::layout::TraceError;
use crate::health::traces::layout::{AXIAL_LOAD, DriveKind, SpeedFrom};
use crate::health::traces::motion::{Direction, Motions};
use crate::health::traces::stand::StandReader;
use crate::health::unit::fit::MIN_MOTION_SAMPLES;
use crate::health::unit::model::{UnitModel, regressors};
use serde::Serialize;

/// Mean z over the latest out-and-back above which the unit is flagged, and below minus
/// which the trace is said not to match (set from the held-out healthy cycles of the rig
/// benchmark, docs/real-data.md).
pub const Z_FLAG: f64 = 3.0;
/// A motion's top demand may exceed the fit's by this factor and still be covered.
pub const SPEED_MARGIN: f64 = 1.2;
/// At most this many motions are kept for the report (the verdict uses the latest only).
const KEPT_MOTIONS: usize = 100_000;

/// One judged motion.
#[derive(Debug, Clone, Serialize)]
pub struct MotionResult {
    /// Its direction.
    pub direction: Direction,
    /// Time of its first judged sample, s.
    pub start_s: f64,
    /// Time of its last judged sample, s.
    pub end_s: f64,
    /// Judged samples.
    pub samples: u64,
    /// Mean current above the model, along the direction's current sign, A.
    pub excess_a: f64,
    /// Standard deviation of the excess within the motion, A: ripple the mean does not show.
    pub ripple_a: f64,
    /// The excess in the unit's healthy spreads (None when the motion is not covered).
    pub z: Option<f64>,
    /// Why the model does not cover it, when it does not.
    pub not_covered: Option<String>,
}

#[derive(Debug, Clone, Copy, Default)]
struct Open {
    start_s: f64,
    end_s: f64,
    sum: f64,
    sum_sq: f64,
    n: u64,
    peak_demand: f64,
    load_min: f64,
    load_max: f64,
}

/// The streaming judge.
#[derive(Debug, Clone)]
pub struct UnitMonitor {
    model: UnitModel,
    motions: Motions,
    open: [Open; 2],
    latest: [Option<MotionResult>; 2],
    results: Vec<MotionResult>,
    verdicts: Vec<(f64, String)>,
    unmatched: Option<String>,
    verdict: Option<Verdict>,
}

impl UnitMonitor {
    /// A judge of traces against `model`.
    pub fn new(model: UnitModel) -> Self {
        let floor = Direction::ALL.map(|d| model.direction(d).map_or(f64::INFINITY, |m| m.judged_from));
        let fresh = Open { load_min: f64::INFINITY, load_max: f64::NEG_INFINITY, ..Open::default() };
        Self {
            model,
            motions: Motions::new(floor),
            open: [fresh; 2],
            latest: [None, None],
            results: Vec::new(),
            verdicts: Vec::new(),
            unmatched: None,
            verdict: None,
        }
    }

    /// The model judged against.
    pub fn model(&self) -> &UnitModel {
        &self.model
    }

    /// Takes the next sample.
    pub fn push(&mut self, s: &StandSample) {
        let p = self.motions.push(s);
        if let Some(d) = p.ended {
            self.close(d, s.t_s);
        }
        let Some(d) = p.judged else { return };
        let Some(m) = self.model.direction(d) else { return };
        let excess = m.current_sign * (s.current_a - m.current_a(&regressors(s, d, p.since_start_s)));
        let o = &mut self.open[d.index()];
        if o.n == 0 {
            o.start_s = s.t_s;
        }
        o.end_s = s.t_s;
        o.sum += excess;
        o.sum_sq += excess * excess;
        o.n += 1;
        o.peak_demand = o.peak_demand.max(s.demand.abs());
        o.load_min = o.load_min.min(s.load_n);
        o.load_max = o.load_max.max(s.load_n);
    }

    /// Closes a motion in direction `d` and judges it.
    fn close(&mut self, d: Direction, t_s: f64) {
        let o = std::mem::replace(
            &mut self.open[d.index()],
            Open { load_min: f64::INFINITY, load_max: f64::NEG_INFINITY, ..Open::default() },
        );
        if o.n < MIN_MOTION_SAMPLES {
            return;
        }
        let Some(m) = self.model.direction(d) else { return };
        let excess = o.sum / o.n as f64;
        let tol = m.load_tolerance_n();
        let not_covered = if o.peak_demand > SPEED_MARGIN * m.speed_max {
            Some(format!(
                "{} at {:.4} {}, above the {:.4} the unit model was fitted up to",
                d.name(),
                o.peak_demand,
                self.model.speed_from.unit(),
                m.speed_max
            ))
        } else if o.load_min < m.load_min_n - tol || o.load_max > m.load_max_n + tol {
            Some(format!(
                "{} under {:.0} to {:.0} N, outside the {:.0} to {:.0} N the unit model was fitted on",
                d.name(),
                o.load_min,
                o.load_max,
                m.load_min_n,
                m.load_max_n
            ))
        } else {
            None
        };
        let z = not_covered.is_none().then(|| excess / m.spread_a);
        let r = MotionResult {
            direction: d,
            start_s: o.start_s,
            end_s: o.end_s,
            samples: o.n,
            excess_a: excess,
            ripple_a: (o.sum_sq / o.n as f64 - excess * excess).max(0.0).sqrt(),
            z,
            not_covered,
        };
        if self.results.len() < KEPT_MOTIONS {
            self.results.push(r.clone());
        }
        self.latest[d.index()] = Some(r);
        self.judge(t_s);
    }

    /// The verdict from the latest motion of each direction.
    fn judge(&mut self, t_s: f64) {
        use HealthClass::*;
        let latest: Vec<&MotionResult> = self.latest.iter().flatten().collect();
        let (verdict, unmatched) = if let Some(r) = latest.iter().find(|r| r.not_covered.is_some()) {
            (
                None,
                Some(format!(
                    "outside what the unit model covers: {}",
                    r.not_covered.as_deref().unwrap_or("")
                )),
            )
        } else {
            let z = latest.iter().filter_map(|r| r.z).sum::<f64>() / latest.len() as f64;
            if z < -Z_FLAG {
                (None, Some(format!("the current is {:.1} spreads below the unit's healthy model", -z)))
            } else if z > Z_FLAG {
                let v = Verdict {
                    classes: ClassSet::of(Degrading).with(Faulty),
                    confidence: 0.5,
                    reason: Reason::UnitExcess,
                };
                (Some(v), None)
            } else {
                let v = Verdict {
                    classes: ClassSet::of(Healthy),
                    confidence: 1.0 - 0.5 * z.abs() / Z_FLAG,
                    reason: Reason::UnitNominal,
                };
                (Some(v), None)
            }
        };
        let label = match (&verdict, &unmatched) {
            (Some(v), _) => v.classes.label(),
            (None, _) => "does not match the unit model".to_string(),
        };
        if self.verdicts.last().is_none_or(|(_, l)| *l != label) && self.verdicts.len() < KEPT_MOTIONS {
            self.verdicts.push((t_s, label));
        }
        self.verdict = verdict;
        self.unmatched = unmatched;
    }

    /// Closes the motions still open at the end of the trace.
    pub fn finish(&mut self, t_s: f64) {
        if let Some(d) = self.motions.open() {
            self.close(d, t_s);
        }
    }

    /// The verdict now (None when nothing is judged or the trace does not match).
    pub fn verdict(&self) -> Option<Verdict> {
        self.verdict
    }

    /// Why the trace does not match the model, when it does not.
    pub fn unmatched(&self) -> Option<&str> {
        self.unmatched.as_deref()
    }

    /// The mean z of the latest motion of each direction, when all are covered.
    pub fn latest_z(&self) -> Option<f64> {
        let z: Vec<f64> = self.latest.iter().flatten().map(|r| r.z).collect::<Option<_>>()?;
        (!z.is_empty()).then(|| z.iter().sum::<f64>() / z.len() as f64)
    }

    /// Every judged motion.
    pub fn motions(&self) -> &[MotionResult] {
        &self.results
    }

    /// When the verdict changed, and to what.
    pub fn verdicts(&self) -> &[(f64, String)] {
        &self.verdicts
    }
}

/// A whole trace judged against a unit model.
#[derive(Debug, Clone, Serialize)]
pub struct UnitAnalysis {
    /// The kind of current judged (the model's).
    pub drive: DriveKind,
    /// Rows read.
    pub rows: u64,
    /// Sample period, s.
    pub sample_time_s: f64,
    /// Time of the last row, s.
    pub end_s: f64,
    /// The verdict at the end; None when nothing was judged or the trace does not match.
    pub verdict: Option<Verdict>,
    /// Why the trace does not match the model, when it does not.
    pub mismatch: Option<String>,
    /// Mean z of the latest motion of each direction.
    pub z: Option<f64>,
    /// Every judged motion.
    pub motions: Vec<MotionResult>,
    /// When the verdict changed, and to what.
    pub verdicts: Vec<(f64, String)>,
}

/// Feeds a trace's rows through a [`UnitMonitor`].
pub struct UnitAnalyser {
    reader: StandReader,
    monitor: UnitMonitor,
}

impl UnitAnalyser {
    /// An analyser for a trace with `header` against `model`; refused when the trace is of
    /// another kind than the model's runs.
    pub fn new(header: &[String], model: UnitModel) -> Result<Self, TraceError> {
        let reader = StandReader::new(header)?;
        let l = reader.layout();
        let bad = TraceError::whole;
        if l.drive() != model.drive {
            return Err(bad(format!(
                "the trace gives a {} current and the unit model was fitted to a {} current: the trace does not match the nominal model",
                l.drive().name(),
                model.drive.name()
            )));
        }
        if l.speed_from() != model.speed_from {
            return Err(bad(format!(
                "the trace's speed comes from {} and the unit model's from {}: the trace does not match the nominal model",
                speed_source(l.speed_from()),
                speed_source(model.speed_from)
            )));
        }
        if model.load_logged && !l.has_load() {
            return Err(bad(format!(
                "the unit model was fitted with the axial load ({AXIAL_LOAD}) and the trace has none"
            )));
        }
        Ok(Self { reader, monitor: UnitMonitor::new(model) })
    }

    /// Takes row `fields` from CSV line `line`.
    pub fn push(&mut self, line: u64, fields: &csv::StringRecord) -> Result<(), TraceError> {
        let m = &mut self.monitor;
        self.reader.push(line, fields, &mut |s| m.push(&s))
    }

    /// The analysis, once every row is in.
    pub fn finish(mut self) -> Result<UnitAnalysis, TraceError> {
        let m = &mut self.monitor;
        self.reader.finish(&mut |s| m.push(&s))?;
        let rows = self.reader.rows();
        let dt = self.reader.sample_time_s()?;
        let end_s = self.reader.last_t();
        let mut m = self.monitor;
        m.finish(end_s);
        let mismatch = match (m.verdict(), m.unmatched()) {
            (_, Some(why)) => Some(why.to_string()),
            (None, None) => Some(
                "no motion the unit model judges (no demand at or above its judged speed in a fitted direction)"
                    .to_string(),
            ),
            _ => None,
        };
        Ok(UnitAnalysis {
            drive: m.model().drive,
            rows,
            sample_time_s: dt,
            end_s,
            verdict: m.verdict(),
            mismatch,
            z: m.latest_z(),
            motions: m.motions().to_vec(),
            verdicts: m.verdicts().to_vec(),
        })
    }
}

fn speed_source(s: SpeedFrom) -> &'static str {
    match s {
        SpeedFrom::Motor => "the motor's speed column",
        SpeedFrom::Position => "positions",
    }
}

/// A unit model judging the twin as it runs (the dashboard's): the twin's samples, taken at
/// the rate the model was fitted at, through the same slope stages and judge as a trace.
#[derive(Debug, Clone)]
pub struct UnitLive {
    deriver: Deriver,
    monitor: UnitMonitor,
    from_position: bool,
    stride: u32,
    count: u32,
    pending: Vec<StandSample>,
}

impl UnitLive {
    /// A live judge for a twin stepping `dt_s` apart; refused for a model the twin cannot feed.
    pub fn new(model: UnitModel, dt_s: f64) -> Result<Self, String> {
        if model.drive != DriveKind::Foc {
            return Err(
                "the unit model was fitted to a drive current (drive = \"current\"); the twin is a field-oriented drive, whose current is Iq: fit the model to Iq traces"
                    .into(),
            );
        }
        if model.load_logged {
            return Err(format!(
                "the unit model was fitted with the axial load ({AXIAL_LOAD}), which the twin does not log: fit it without"
            ));
        }
        let stride = ((model.sample_time_s / dt_s).round() as u32).max(1);
        let from_position = model.speed_from == SpeedFrom::Position;
        Ok(Self {
            deriver: Deriver::new(f64::from(stride) * dt_s, from_position),
            monitor: UnitMonitor::new(model),
            from_position,
            stride,
            count: 0,
            pending: Vec::with_capacity(4),
        })
    }

    /// Takes one twin sample: time (s), measured motor speed and its demand (rad/s), nut
    /// position (m) and measured Iq (A).
    #[inline]
    pub fn push(&mut self, t_s: f64, speed_rad_s: f64, demand_rad_s: f64, position_m: f64, iq_a: f64) {
        self.count += 1;
        if self.count < self.stride {
            return;
        }
        self.count = 0;
        let sample =
            StandSample { t_s, current_a: iq_a, position_m: Some(position_m), ..StandSample::default() };
        let (motion, demand) =
            if self.from_position { (position_m, None) } else { (speed_rad_s, Some(demand_rad_s)) };
        let Self { deriver, monitor, pending, .. } = self;
        pending.clear();
        deriver.push(sample, motion, demand, &mut |s| pending.push(s));
        for s in pending.iter() {
            monitor.push(s);
        }
    }

    /// The judge.
    pub fn monitor(&self) -> &UnitMonitor {
        &self.monitor
    }
}
