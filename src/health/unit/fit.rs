//! Fitting a unit's nominal model to its healthy runs: least squares per direction over the
//! judged samples, terms the runs cannot determine left out, and the spread of a healthy
//! motion's mean residual from the runs themselves (docs/real-data.md).

use crate::health::traces::derive::StandSample;
use crate::health::traces::layout::{DriveKind, SpeedFrom};
use crate::health::traces::motion::{Direction, Motions};
use crate::health::unit::model::{DirectionModel, FORMAT, TERMS, UnitModel, regressors};
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// Judged motions a direction needs before it is fitted.
pub const MIN_MOTIONS: usize = 5;
/// A motion with fewer judged samples does not count.
pub const MIN_MOTION_SAMPLES: u64 = 3;
/// Demands from this fraction of the runs' top speed are judged.
pub const JUDGED_FRACTION: f64 = 1.0 / 3.0;
/// A term whose spread over the runs is below this share of its size is not determined by
/// them and is left out.
const MIN_TERM_SPREAD: f64 = 1e-3;
/// Loads varying by less than this are one load, N.
const ONE_LOAD_N: f64 = 1.0;
/// The breakaway term is kept only when its coefficient is this many standard errors from
/// zero (samples are correlated in time, so the bar is high).
const BREAKAWAY_T: f64 = 5.0;
/// Floor of the spread, as a share of the mean current plus 1 mA: a noiseless simulation
/// would otherwise call any rounding a fault.
const SPREAD_FLOOR_REL: f64 = 0.005;
/// See [`SPREAD_FLOOR_REL`].
const SPREAD_FLOOR_A: f64 = 1e-3;

/// What a trace is, from its header and first rows.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceInfo {
    /// A name for messages (the file).
    pub name: String,
    /// The current's kind.
    pub drive: DriveKind,
    /// The speed's source.
    pub speed_from: SpeedFrom,
    /// Whether the axial load is logged.
    pub has_load: bool,
    /// Sample period, s.
    pub sample_time_s: f64,
}

/// A set of traces the fit reads (several times: its passes).
pub trait Traces {
    /// How many.
    fn count(&self) -> usize;
    /// Trace `k`'s description.
    fn info(&self, k: usize) -> &TraceInfo;
    /// Feeds trace `k`'s samples to `f`, in order.
    fn visit(&self, k: usize, f: &mut dyn FnMut(&StandSample)) -> Result<(), String>;
}

/// A trace held in memory.
#[derive(Debug, Clone)]
pub struct MemTrace {
    /// Its description.
    pub info: TraceInfo,
    /// Its samples.
    pub samples: Vec<StandSample>,
}

impl Traces for Vec<MemTrace> {
    fn count(&self) -> usize {
        self.len()
    }
    fn info(&self, k: usize) -> &TraceInfo {
        &self[k].info
    }
    fn visit(&self, k: usize, f: &mut dyn FnMut(&StandSample)) -> Result<(), String> {
        self[k].samples.iter().for_each(f);
        Ok(())
    }
}

/// Normal equations of one direction.
#[derive(Debug, Clone, Copy)]
struct Normal {
    xtx: SMatrix<f64, TERMS, TERMS>,
    xty: SVector<f64, TERMS>,
    yty: f64,
    n: u64,
    load_min: f64,
    load_max: f64,
    motions: usize,
}

impl Default for Normal {
    fn default() -> Self {
        Self {
            xtx: SMatrix::zeros(),
            xty: SVector::zeros(),
            yty: 0.0,
            n: 0,
            load_min: f64::INFINITY,
            load_max: f64::NEG_INFINITY,
            motions: 0,
        }
    }
}

/// Why healthy runs cannot be fitted.
pub type FitError = String;

/// What a pass of the fit sees.
enum Event<'a> {
    /// A judged sample: its direction, regressors and current (A).
    Sample(Direction, &'a [f64; TERMS], f64),
    /// The end of a judged motion in this direction.
    End(Direction),
}

/// Every judged sample of every trace, and the motions' ends: what each pass of the fit walks.
fn walk(traces: &dyn Traces, floor: [f64; 2], each: &mut dyn FnMut(Event)) -> Result<(), FitError> {
    for k in 0..traces.count() {
        let mut m = Motions::new(floor);
        traces.visit(k, &mut |s| {
            let p = m.push(s);
            if let Some(d) = p.ended {
                each(Event::End(d));
            }
            if let Some(d) = p.judged {
                each(Event::Sample(d, &regressors(s, d, p.since_start_s), s.current_a));
            }
        })?;
        if let Some(d) = m.open() {
            each(Event::End(d));
        }
    }
    Ok(())
}

/// Fits a unit model to `traces`, all healthy runs of one unit.
pub fn fit(traces: &dyn Traces) -> Result<UnitModel, FitError> {
    let n = traces.count();
    if n == 0 {
        return Err("no traces given".into());
    }
    let first = traces.info(0).clone();
    for k in 1..n {
        let i = traces.info(k);
        if i.drive != first.drive {
            return Err(format!(
                "{} gives a {} current and {} a {} current: fit one kind of drive at a time",
                first.name,
                first.drive.name(),
                i.name,
                i.drive.name()
            ));
        }
        if i.speed_from != first.speed_from {
            return Err(format!(
                "{} and {}: one logs the motor speed, the other only positions; fit traces of one kind",
                first.name, i.name
            ));
        }
        if i.has_load != first.has_load {
            let (with, without) =
                if first.has_load { (&first.name, &i.name) } else { (&i.name, &first.name) };
            return Err(format!(
                "inconsistent loads: {with} logs axial_load_n and {without} does not; give every trace the load or none"
            ));
        }
        if (i.sample_time_s - first.sample_time_s).abs() > 0.01 * first.sample_time_s {
            return Err(format!(
                "{} is sampled every {} s and {} every {} s: fit runs of one rate",
                first.name, first.sample_time_s, i.name, i.sample_time_s
            ));
        }
    }
    // Pass 1: the top demand speed of each direction sets what is judged.
    let mut peak = [0.0f64; 2];
    for k in 0..n {
        traces.visit(k, &mut |s| {
            if let Some(d) = Direction::of(s.demand) {
                peak[d.index()] = peak[d.index()].max(s.demand.abs());
            }
        })?;
    }
    if peak == [0.0, 0.0] {
        return Err(format!(
            "no motion in {n} traces: the demand (or the measured speed) is zero throughout"
        ));
    }
    let floor = peak.map(|p| if p > 0.0 { JUDGED_FRACTION * p } else { f64::INFINITY });
    // Pass 2: the normal equations.
    let mut eq = [Normal::default(); 2];
    let mut in_motion = [0u64; 2];
    walk(traces, floor, &mut |ev| match ev {
        Event::Sample(d, x, y) => {
            let e = &mut eq[d.index()];
            let xv = SVector::from(*x);
            e.xtx += xv * xv.transpose();
            e.xty += xv * y;
            e.yty += y * y;
            e.n += 1;
            e.load_min = e.load_min.min(x[3]);
            e.load_max = e.load_max.max(x[3]);
            in_motion[d.index()] += 1;
        }
        Event::End(d) => {
            if in_motion[d.index()] >= MIN_MOTION_SAMPLES {
                eq[d.index()].motions += 1;
            }
            in_motion[d.index()] = 0;
        }
    })?;
    let counts = eq.map(|e| e.motions);
    if counts.iter().all(|&c| c < MIN_MOTIONS) {
        return Err(format!(
            "too few motions: {} extending and {} retracting in {n} traces; a direction needs at least {MIN_MOTIONS} healthy motions",
            counts[0], counts[1]
        ));
    }
    let mut solved: [Option<(SVector<f64, TERMS>, f64, f64)>; 2] = [None, None];
    for d in Direction::ALL {
        let e = &eq[d.index()];
        if e.motions < MIN_MOTIONS {
            continue;
        }
        solved[d.index()] = Some(solve(e, d)?);
    }
    // Pass 3: each motion's mean residual, whose spread is the unit's.
    let mut sums = [(0.0f64, 0u64); 2];
    let mut means: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
    let mut y_sum = [0.0f64; 2];
    walk(traces, floor, &mut |ev| match ev {
        Event::Sample(d, x, y) => {
            if let Some((theta, _, _)) = &solved[d.index()] {
                let s = &mut sums[d.index()];
                s.0 += y - SVector::from(*x).dot(theta);
                s.1 += 1;
                y_sum[d.index()] += y;
            }
        }
        Event::End(d) => {
            let (sum, count) = sums[d.index()];
            if count >= MIN_MOTION_SAMPLES {
                means[d.index()].push(sum / count as f64);
            }
            sums[d.index()] = (0.0, 0);
        }
    })?;
    let model_of = |d: Direction| -> Option<DirectionModel> {
        let (theta, rms, r2) = solved[d.index()]?;
        let e = &eq[d.index()];
        let m = &means[d.index()];
        let mean_current = y_sum[d.index()] / e.n as f64;
        let mu = m.iter().sum::<f64>() / m.len() as f64;
        let sd = (m.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / (m.len() as f64 - 1.0)).sqrt();
        let floor_a = SPREAD_FLOOR_REL * mean_current.abs() + SPREAD_FLOOR_A;
        Some(DirectionModel {
            intercept_a: theta[0],
            a_per_speed: theta[1],
            a_per_accel: theta[2],
            a_per_n: theta[3],
            breakaway_a: theta[4],
            current_sign: if mean_current < 0.0 { -1.0 } else { 1.0 },
            judged_from: floor[d.index()],
            speed_max: peak[d.index()],
            load_min_n: e.load_min,
            load_max_n: e.load_max,
            spread_a: sd.max(floor_a),
            motions: m.len(),
            samples: e.n,
            rms_a: rms,
            r2,
        })
    };
    Ok(UnitModel {
        format: FORMAT,
        drive: first.drive,
        speed_from: first.speed_from,
        load_logged: first.has_load,
        traces: n,
        sample_time_s: first.sample_time_s,
        extend: model_of(Direction::Extend),
        retract: model_of(Direction::Retract),
    })
}

/// Least squares over the terms the runs determine: the coefficients (0 for the others), the
/// residual rms and R^2.
fn solve(e: &Normal, d: Direction) -> Result<(SVector<f64, TERMS>, f64, f64), FitError> {
    let n = e.n as f64;
    let mean = |j: usize| e.xtx[(0, j)] / n;
    let spread = |j: usize| (e.xtx[(j, j)] / n - mean(j).powi(2)).max(0.0).sqrt();
    let size = |j: usize| (e.xtx[(j, j)] / n).sqrt();
    let mut active = vec![0usize];
    for j in 1..TERMS {
        let determined = if j == 3 { spread(j) >= ONE_LOAD_N } else { spread(j) > MIN_TERM_SPREAD * size(j) };
        if determined {
            active.push(j);
        }
    }
    let solve_on = |active: &[usize]| -> Result<(SVector<f64, TERMS>, f64, DMatrix<f64>), FitError> {
        let k = active.len();
        let a = DMatrix::from_fn(k, k, |r, c| e.xtx[(active[r], active[c])]);
        let b = DVector::from_fn(k, |r, _| e.xty[active[r]]);
        let inv = a.clone().try_inverse().ok_or_else(|| {
            format!("the {} motions do not determine the current model (degenerate runs)", d.name())
        })?;
        let sol = &inv * &b;
        let mut theta = SVector::<f64, TERMS>::zeros();
        for (r, &j) in active.iter().enumerate() {
            theta[j] = sol[r];
        }
        let rss = (e.yty - 2.0 * theta.dot(&e.xty) + (theta.transpose() * e.xtx * theta)[(0, 0)]).max(0.0);
        Ok((theta, rss, inv))
    };
    let (mut theta, mut rss, inv) = solve_on(&active)?;
    if let Some(pos) = active.iter().position(|&j| j == 4) {
        let dof = (n - active.len() as f64).max(1.0);
        let se = (rss / dof * inv[(pos, pos)]).max(0.0).sqrt();
        if theta[4].abs() < BREAKAWAY_T * se {
            active.remove(pos);
            (theta, rss, _) = solve_on(&active)?;
        }
    }
    let y_mean = e.xty[0] / n;
    let tss = (e.yty - n * y_mean * y_mean).max(0.0);
    let r2 = if tss > 0.0 { 1.0 - rss / tss } else { 1.0 };
    Ok((theta, (rss / n).sqrt(), r2))
}
