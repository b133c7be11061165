//! The model-based health monitor: the nominal [`Reference`] beside the actuator, residuals
//! over sliding windows, detectors with thresholds set from the realistic healthy dataset, and
//! an identification of the excess load that says whether it is an efficiency loss (or a
//! gust: a load scaled at every speed) or a jam (friction lifted towards breakaway, far more at
//! low speed than at high). Allocation-free per sample. See docs/health.md.
//!
//! Pipeline, from what the drive measures (speed demand, measured speed, measured Iq):
//! 1. every 1 ms the reference is evaluated at the millisecond's middle speed;
//! 2. every 20 ms block gives the excess load torque dT = Kt mean(Iq) - J dw/dt - expected;
//! 3. the last [`WINDOW_BLOCKS`] valid blocks (100 ms) give the residual and its z-score
//!    against the healthy spread, which the `excess` detector compares with its threshold;
//! 4. the blocks since the last detected change are fitted, weighted by their spread, as
//!    dT = a T_screw + b_nut L_nut + b_screw L_screw (a free, b >= 0), the excess read as a
//!    proportional rise a (efficiency eta0 / (1 + a), or a gust) and jam severities b; windows
//!    the fit does not predict are a `change`, which restarts the fit;
//! 5. a stall at the current limit is a `seizure` after [`STALL_S`];
//! 6. each start's breakaway peak, over the running load's rise, against the first start's is
//!    the `breakaway` detector (a risen Stribeck friction).

use crate::health::features::class::HealthClass;
use crate::health::monitor::fault_fit::Fit;
use crate::health::monitor::reference::{Expected, Reference};
use crate::health::monitor::verdict::{ClassSet, Reason, Verdict, band_confidence, efficiency_classes};
use crate::model::params::Params;
use crate::twin::alarms::{STALL_S, stalled};
use crate::units::fraction_to_pct;
use nalgebra::Vector4;
use serde::Serialize;

/// Reference evaluation period, s.
const SUB_S: f64 = 0.001;
/// Residual block, s.
const BLOCK_S: f64 = 0.02;
/// Blocks in the sliding residual window (100 ms).
pub const WINDOW_BLOCKS: usize = 5;
/// Blocks slower than this (rad/s) are not judged: the friction law's sign change at
/// standstill makes the expected torque meaningless there.
const MIN_SPEED_RAD_S: f64 = 15.0;
/// Expected spread of the excess torque of a healthy unit: floor (N m) ...
pub const SIGMA_FLOOR_NM: f64 = 0.05;
/// ... plus this fraction of the expected screw load (unit-to-unit friction spread).
pub const SIGMA_REL: f64 = 0.08;
/// z-score above which the `excess` detector rises (set from the healthy dataset,
/// docs/health.md) ...
pub const Z_EXCESS: f64 = 3.0;
/// ... and below which it clears.
const Z_EXCESS_CLEAR: f64 = 2.0;
/// Innovation, in measurement spreads, that counts as a change of condition ...
pub const Z_CHANGE: f64 = 8.0;
/// ... over this many consecutive windows (sliding by one block: a glitch in one block
/// touches five windows, so three means it lasted at least three blocks).
const CHANGE_WINDOWS: u32 = 3;
/// How well the inertia is known, as a fraction of the torque it takes to accelerate: the
/// spread of the excess and of the change detector's innovations grow by this share of
/// |J a|, so that ramps weigh the inertia term by what the data can say. A drive's load
/// inertia is rarely known better (0.7 to 1.5 times nominal is a plausible spread), and a
/// current sensor's gain error (a 2 % one is common) scales the acceleration torque too: with
/// the inertia taken as exact, 1.18 times the paper's inertia read Faulty on every ramp-up (z
/// 6.3), and a 2 % gain error raised `change` on the ramp down.
pub const INERTIA_SPREAD: f64 = 0.5;
/// Spread of a window's excess around the unit's own fit: floor (N m) plus a fraction of the
/// expected load; what the change detector's innovations are measured in.
pub const CHANGE_FLOOR_NM: f64 = 0.01;
/// See [`CHANGE_FLOOR_NM`].
pub const CHANGE_REL: f64 = 0.001;
/// A proportional rise smaller than this after a change is read as no change.
const SMALL_RISE: f64 = 0.01;
/// A `change` stays shown this long, s.
const CHANGE_HOLD_S: f64 = 2.0;
/// Jam severity from which a jam onset is Faulty (Table 3: its jam onsets start at 0.3) ...
pub const JAM_FAULTY: f64 = 0.3;
/// ... and the identified severity read as one: the identification's error on the grid of
/// docs/health.md is within 0.05.
const JAM_FAULTY_IDENTIFIED: f64 = JAM_FAULTY - 0.05;
/// An identified jam from this severity makes the actuator at least Degrading.
const JAM_DEGRADING: f64 = 0.1;
/// A start's breakaway is judged over this long from the demand leaving zero, s.
const START_S: f64 = 0.5;
/// A breakaway peak this much above the first start's raises the `breakaway` detector.
pub const BREAKAWAY_RISE: f64 = 0.08;

/// Detectors, in index order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Detector {
    /// The load exceeds the nominal model by more than a healthy unit's spread.
    Excess,
    /// The load departed from what the actuator drew before at the same speeds.
    Change,
    /// The identified jam severity reaches [`JAM_FAULTY`].
    Jam,
    /// Stalled at the current limit: the screw is locked.
    Seizure,
    /// A start's breakaway peak exceeds the first start's, beyond what the running load's
    /// rise explains: the Stribeck friction has risen.
    Breakaway,
}

/// Number of detectors.
pub const DETECTORS: usize = 5;

impl Detector {
    /// All detectors, in index order.
    pub const ALL: [Detector; DETECTORS] =
        [Detector::Excess, Detector::Change, Detector::Jam, Detector::Seizure, Detector::Breakaway];

    /// The name used in scenario files and JSON.
    pub fn name(self) -> &'static str {
        match self {
            Detector::Excess => "excess",
            Detector::Change => "change",
            Detector::Jam => "jam",
            Detector::Seizure => "seizure",
            Detector::Breakaway => "breakaway",
        }
    }

    /// At most 5 characters, for the dashboard's narrow panel.
    pub fn short(self) -> &'static str {
        match self {
            Detector::Excess => "exc",
            Detector::Change => "chg",
            Detector::Jam => "jam",
            Detector::Seizure => "seize",
            Detector::Breakaway => "brk",
        }
    }

    /// The detector of a name.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.name() == s)
    }
}

/// What the monitor knows now.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MonitorState {
    /// Excess Iq over the nominal model in the last window, A (None: no valid window yet).
    pub residual_a: Option<f64>,
    /// The residual in healthy spreads.
    pub z: Option<f64>,
    /// Efficiency that would explain the excess as a loss, % (None: not judged).
    pub efficiency_eq_pct: Option<f64>,
    /// Identified jam severity (largest of the two contacts), when the fit has seen enough
    /// speeds to tell a jam from an efficiency loss.
    pub jam_severity: Option<f64>,
    /// Whether the windows since the last change span enough speeds to separate the two.
    pub separable: bool,
    /// Proportional rise of the load identified since the last change (0.2 for a x1.2 gust).
    pub load_rise: Option<f64>,
    /// Latest window's departure from the unit's own fit, in measurement spreads.
    pub innovation: f64,
    /// The last start's breakaway peak over the first start's (load rise taken out).
    pub breakaway_ratio: Option<f64>,
    /// Changes of condition detected so far.
    pub changes: u32,
    /// Detector states, in [`Detector::ALL`] order.
    pub detectors: [bool; DETECTORS],
    /// The verdict.
    pub verdict: Verdict,
}

impl MonitorState {
    /// Whether detector `d` is up.
    pub fn detector(&self, d: Detector) -> bool {
        self.detectors[d as usize]
    }
}

/// The streaming monitor.
#[derive(Debug, Clone)]
pub struct HealthMonitor {
    reference: Reference,
    ts: f64,
    sub_len: u32,
    subs_per_block: u32,
    // 1 ms accumulator.
    in_sub: u32,
    sub_speed: f64,
    sub_iq: f64,
    // 20 ms block accumulator.
    in_block: u32,
    block_iq: f64,
    block_exp: Expected,
    block_speed: f64,
    first_speed: f64,
    last_speed: f64,
    /// The demand at the block's first millisecond and now, rad/s: the ramp the drive was
    /// asked for, free of the measured speed's noise.
    first_demand: f64,
    demand: f64,
    /// Previous 1 ms mean speed, rad/s.
    prev_sub_speed: f64,
    block_min_speed: f64,
    block_sign: f64,
    block_valid: bool,
    // Sliding window of valid blocks: (excess, screw, jam nut, jam screw, speed), signed
    // along the motion.
    window: [[f64; 7]; WINDOW_BLOCKS],
    filled: usize,
    next: usize,
    fit: Fit,
    change_run: u32,
    change_until_s: f64,
    excess_up: bool,
    jam_possible: bool,
    /// Time since the present start from standstill, s (None: not in a start).
    start_s: Option<f64>,
    /// The demand was zero at the last sample.
    was_still: bool,
    start_peak: f64,
    /// Direction of the present start: +1 or -1.
    start_sign: f64,
    start_limited: bool,
    /// The first start's breakaway peak, the nominal axial load's share taken out, over
    /// (1 + a), A.
    start_baseline: Option<f64>,
    /// The last window's excess and the smaller of its two full-jam lifts, N m.
    window_excess: (f64, f64),
    seized: bool,
    stall_s: f64,
    t_s: f64,
    state: MonitorState,
}

impl HealthMonitor {
    /// A monitor for an actuator whose nominal parameters are `nominal`, sampled `ts` s apart.
    pub fn new(nominal: &Params, ts: f64) -> Self {
        let sub_len = ((SUB_S / ts).round() as u32).max(1);
        Self {
            reference: Reference::new(nominal),
            ts,
            sub_len,
            subs_per_block: ((BLOCK_S / (f64::from(sub_len) * ts)).round() as u32).max(2),
            in_sub: 0,
            sub_speed: 0.0,
            sub_iq: 0.0,
            in_block: 0,
            block_iq: 0.0,
            block_exp: Expected::default(),
            block_speed: 0.0,
            first_speed: 0.0,
            last_speed: 0.0,
            first_demand: 0.0,
            demand: 0.0,
            prev_sub_speed: 0.0,
            block_min_speed: f64::INFINITY,
            block_sign: 0.0,
            block_valid: true,
            window: [[0.0; 7]; WINDOW_BLOCKS],
            filled: 0,
            next: 0,
            fit: Fit::EMPTY,
            change_run: 0,
            change_until_s: f64::NEG_INFINITY,
            excess_up: false,
            jam_possible: false,
            start_s: None,
            was_still: true,
            start_peak: 0.0,
            start_sign: 1.0,
            start_limited: false,
            start_baseline: None,
            window_excess: (0.0, 0.0),
            seized: false,
            stall_s: 0.0,
            t_s: 0.0,
            state: MonitorState::default(),
        }
    }

    /// The latest state.
    pub fn state(&self) -> &MonitorState {
        &self.state
    }

    /// The nominal reference.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// Takes one sample: speed demand and measured speed (rad/s), measured Iq (A), and whether
    /// the drive held the current limit.
    #[inline]
    pub fn push(&mut self, speed_ref: f64, speed: f64, iq: f64, current_limited: bool) {
        self.t_s += self.ts;
        self.demand = speed_ref;
        // Seizure: at the limit while far below a demand that asks for motion.
        // The same rule as the drive's jam alarm.
        let stall = stalled(current_limited, speed_ref, speed);
        self.stall_s = if stall { self.stall_s + self.ts } else { 0.0 };
        // A locked screw stays a seizure until it turns again (a valid window clears it), not
        // when the demand returns to zero.
        let seized = self.stall_s >= STALL_S || (self.seized && self.filled == 0);
        self.seized = seized;
        if seized != self.state.detectors[Detector::Seizure as usize] {
            self.state.detectors[Detector::Seizure as usize] = seized;
            self.judge();
        }
        self.track_start(speed_ref, iq, current_limited);
        self.block_valid &= !current_limited;
        self.sub_speed += speed;
        self.sub_iq += iq;
        self.in_sub += 1;
        if self.in_sub == self.sub_len {
            self.end_sub();
        }
    }

    /// Follows the breakaway of each start from standstill: the largest |Iq| in the first
    /// [`START_S`], compared with the first start's, both divided by the running load's rise
    /// (1 + a) at the time, so that a gust or an efficiency loss, which scale the breakaway too,
    /// do not count.
    #[inline]
    fn track_start(&mut self, speed_ref: f64, iq: f64, current_limited: bool) {
        if speed_ref == 0.0 {
            self.start_s = None;
            self.was_still = true;
            return;
        }
        let Some(since) = self.start_s.as_mut() else {
            if self.was_still {
                self.start_s = Some(0.0);
                self.start_peak = 0.0;
                self.start_limited = false;
                self.start_sign = speed_ref.signum();
            }
            self.was_still = false;
            return;
        };
        *since += self.ts;
        self.start_peak = self.start_peak.max(iq.abs());
        self.start_limited |= current_limited;
        if *since >= START_S {
            self.start_s = None;
            self.was_still = false;
            // At the current limit the peak is the limit's, not the friction's: a lower bound
            // of what the friction asked for. It can still show a rise (a Stribeck rise of x1.8
            // at 1000 rpm touches the limit for 3 ms and reads at least 1.6 times the first
            // start), but it is no baseline, and a bound under the threshold says nothing.
            let limited = self.start_limited;
            if limited && self.start_baseline.is_none() {
                return;
            }
            // A nominal axial load adds to one direction's breakaway and takes from the other's:
            // its share (at a speed past the regularisation band, where it is reflected
            // through the efficiency its direction has) is taken out before comparing.
            let r = &self.reference;
            let load_a = r.external_nm(self.start_sign * MIN_SPEED_RAD_S) / r.kt_nm_per_a;
            let net = (self.start_sign * self.start_peak - load_a).abs();
            let rise = 1.0 + self.state.load_rise.unwrap_or(0.0);
            let peak = net / rise.max(0.5);
            match self.start_baseline {
                None => self.start_baseline = Some(peak),
                Some(b) => {
                    let ratio = peak / b;
                    let risen = ratio > 1.0 + BREAKAWAY_RISE;
                    if limited && !risen {
                        return;
                    }
                    self.state.breakaway_ratio = Some(ratio);
                    self.state.detectors[Detector::Breakaway as usize] = risen;
                    self.judge();
                }
            }
        }
    }

    fn end_sub(&mut self) {
        let n = f64::from(self.sub_len);
        let w = self.sub_speed / n;
        // The mean measured speed is the speed at the millisecond's start; the reference is
        // taken at its middle, half a millisecond's change later, which matters on the steep
        // Stribeck fall near standstill.
        let w_mid = w + 0.5 * (w - self.prev_sub_speed);
        self.prev_sub_speed = w;
        // The block's last millisecond only closes its speed span (see `end_block`).
        if self.in_block + 1 < self.subs_per_block {
            let e = self.reference.at(w_mid);
            let b = &mut self.block_exp;
            b.screw_nm += e.screw_nm;
            b.motor_nm += e.motor_nm;
            b.jam_nut_nm += e.jam_nut_nm;
            b.jam_screw_nm += e.jam_screw_nm;
            self.block_iq += self.sub_iq / n;
            self.block_speed += w;
        }
        if self.in_block == 0 {
            self.first_speed = w;
            self.first_demand = self.demand;
            self.block_sign = w.signum();
        }
        self.last_speed = w;
        self.block_min_speed = self.block_min_speed.min(w.abs());
        self.block_valid &= w.signum() == self.block_sign;
        (self.in_sub, self.sub_speed, self.sub_iq) = (0, 0.0, 0.0);
        self.in_block += 1;
        if self.in_block == self.subs_per_block {
            self.end_block();
        }
    }

    fn end_block(&mut self) {
        let m = f64::from(self.subs_per_block);
        let r = &self.reference;
        // A 1 ms mean of the measured speed (itself the angle's change over the last 1 ms) is
        // the speed at the start of its millisecond; so the first and last means bound the
        // block's first m - 1 milliseconds exactly, and the means of Iq and of the expected
        // torques are taken over those, leaving the last millisecond out (n = m - 1).
        let sub_s = f64::from(self.sub_len) * self.ts;
        let accel = (self.last_speed - self.first_speed) / ((m - 1.0) * sub_s);
        let m = m - 1.0;
        let e = self.block_exp;
        let excess =
            r.kt_nm_per_a * self.block_iq / m - r.inertia_kg_m2 * accel - (e.screw_nm + e.motor_nm) / m;
        // The spreads' inertia share is taken on the demand's ramp, which the measured speed's
        // noise does not blur (on the measured one it slowed the plateau's detections); the
        // fit's inertia term needs the acceleration the excess was computed with.
        let demand_accel = (self.demand - self.first_demand) / (m * sub_s);
        let valid = self.block_valid && self.block_min_speed >= MIN_SPEED_RAD_S;
        let s = self.block_sign;
        let row = [
            s * excess,
            s * e.screw_nm / m,
            s * e.jam_nut_nm / m,
            s * e.jam_screw_nm / m,
            (self.block_speed / m).abs(),
            s * r.inertia_kg_m2 * accel,
            (r.inertia_kg_m2 * demand_accel).abs(),
        ];
        (self.in_block, self.block_iq, self.block_speed) = (0, 0.0, 0.0);
        self.block_exp = Expected::default();
        self.block_min_speed = f64::INFINITY;
        self.block_valid = true;
        if !valid {
            // A window is consecutive valid blocks: standstill, the limit or a reversal
            // starts it afresh.
            self.filled = 0;
            return;
        }
        self.window[self.next] = row;
        self.next = (self.next + 1) % WINDOW_BLOCKS;
        self.filled = (self.filled + 1).min(WINDOW_BLOCKS);
        let changed = self.filled == WINDOW_BLOCKS && self.evaluate();
        // The fault fit takes every block, not only window means: a ramp of a few hundred
        // milliseconds then still spans enough speeds to tell a jam from a loss. After a
        // change it restarts from the window that showed it.
        if changed {
            for k in 0..WINDOW_BLOCKS {
                let r = self.window[k];
                self.fit_block(&r);
            }
        } else {
            self.fit_block(&row);
        }
        self.fit.solve();
        self.interpret();
    }

    fn fit_block(&mut self, row: &[f64; 7]) {
        let [excess, screw, jam_nut, jam_screw, speed, inertia, _] = *row;
        let own = CHANGE_FLOOR_NM + CHANGE_REL * screw.abs();
        self.fit.add(&Vector4::new(screw, jam_nut, jam_screw, inertia), excess, own.powi(-2), speed);
    }

    /// Judges the full window: residual, excess detector, change detector. Returns whether
    /// it saw a change (the fit is then emptied).
    fn evaluate(&mut self) -> bool {
        let mut mean = [0.0; 7];
        for row in &self.window {
            for (m, v) in mean.iter_mut().zip(row) {
                *m += v / WINDOW_BLOCKS as f64;
            }
        }
        let [excess, screw, jam_nut, jam_screw, speed, inertia, ramp] = mean;
        let sigma = SIGMA_FLOOR_NM + SIGMA_REL * screw.abs() + INERTIA_SPREAD * ramp;
        let z = excess / sigma;
        self.excess_up = if self.excess_up { z > Z_EXCESS_CLEAR } else { z > Z_EXCESS };
        self.state.residual_a = Some(excess / self.reference.kt_nm_per_a);
        self.state.z = Some(z);
        self.window_excess = (excess, jam_nut.min(jam_screw));

        let x = Vector4::new(screw, jam_nut, jam_screw, inertia);
        // The change detector compares the actuator with itself, so its spread is the
        // measurement's alone, not the unit-to-unit spread.
        let own = CHANGE_FLOOR_NM + CHANGE_REL * screw.abs() + INERTIA_SPREAD * ramp;
        // A fit from one speed cannot predict another: there a misfit is news, not a change.
        if self.fit.n > 0 && (self.fit.separable() || self.fit.covers(speed)) {
            let innovation = (excess - x.dot(&self.fit.theta)) / own;
            self.state.innovation = innovation;
            self.change_run = if innovation.abs() > Z_CHANGE { self.change_run + 1 } else { 0 };
        } else {
            self.change_run = 0;
        }
        if self.change_run >= CHANGE_WINDOWS {
            self.fit = Fit::EMPTY;
            self.change_run = 0;
            self.change_until_s = self.t_s + CHANGE_HOLD_S;
            self.state.changes += 1;
            return true;
        }
        false
    }

    /// Reads the fit: efficiency, jam, separability, and the verdict.
    fn interpret(&mut self) {
        if self.state.residual_a.is_none() {
            return;
        }
        let r = &self.reference;
        self.state.separable = self.fit.separable();
        let a = self.fit.theta[0];
        self.state.load_rise = Some(a);
        // The efficiency that explains the proportional part (the whole excess at one speed).
        let eff = fraction_to_pct(r.efficiency) / (1.0 + a).max(1e-3);
        self.state.efficiency_eq_pct = Some(eff.min(100.0));
        self.state.jam_severity = self.state.separable.then_some(self.fit.jam);
        // One speed: could a jam of Faulty severity at either contact explain the excess?
        let (excess, min_lift) = self.window_excess;
        self.jam_possible = !self.state.separable && excess >= JAM_FAULTY_IDENTIFIED * min_lift;
        self.judge();
    }

    /// Sets the detectors and the verdict from what is known now.
    fn judge(&mut self) {
        use HealthClass::*;
        let st = &mut self.state;
        let seized = st.detectors[Detector::Seizure as usize];
        let jam = st.jam_severity.filter(|&s| s >= JAM_FAULTY_IDENTIFIED);
        st.detectors[Detector::Excess as usize] = self.excess_up;
        st.detectors[Detector::Change as usize] = self.t_s < self.change_until_s;
        st.detectors[Detector::Jam as usize] = seized || jam.is_some();
        st.verdict = if seized {
            Verdict { classes: ClassSet::of(Faulty), confidence: 1.0, reason: Reason::Seized }
        } else if let Some(sev) = jam {
            let confidence = (0.5 + (sev - JAM_FAULTY) / 0.2).min(1.0);
            Verdict { classes: ClassSet::of(Faulty), confidence, reason: Reason::Jam }
        } else if let (Some(eff), Some(a)) = (st.efficiency_eq_pct, st.load_rise) {
            let mut classes = efficiency_classes(eff);
            let mut reason = if self.excess_up {
                Reason::Proportional
            } else if a.abs() < SMALL_RISE || st.changes == 0 {
                Reason::Nominal
            } else if classes == ClassSet::of(Healthy) {
                Reason::SmallChange
            } else {
                Reason::Proportional
            };
            if reason == Reason::SmallChange {
                classes = classes.with(Degrading);
            }
            if st.jam_severity.is_some_and(|j| j >= JAM_DEGRADING) && classes.contains(Healthy) {
                classes = ClassSet::of(Degrading);
                reason = Reason::Jam;
            }
            if st.detectors[Detector::Breakaway as usize] && classes.contains(Healthy) {
                classes = ClassSet::of(Degrading);
                reason = Reason::Breakaway;
            }
            if self.jam_possible && (self.excess_up || st.changes > 0) {
                classes = classes.with(Faulty);
                reason = Reason::OneSpeed;
            }
            let confidence = if classes.single().is_some() { band_confidence(eff) } else { 0.5 };
            Verdict { classes, confidence, reason }
        } else {
            Verdict::default()
        };
    }
}
