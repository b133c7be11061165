//! Checking expectations sample by sample as the twin runs, allocation-free per sample: the
//! checker is one of a session's outputs.

use super::expectation::{Check, Expectation, Quantity, Stat, When, fmt_num};
use crate::analysis::summary::{Summary, SummaryBuilder};
use crate::health::classify::dataset::Row;
use crate::health::classify::stream::LiveState;
use crate::health::features::class::HealthClass;
use crate::health::monitor::detectors::MonitorState;
use crate::health::monitor::pipeline::HealthPipeline;
use crate::health::monitor::verdict::{ClassSet, fuse};
use crate::model::profile::Windows;
use crate::session::{Context, Session};
use crate::twin::alarms::AlarmFlags;
use crate::twin::run::Observer;
use crate::twin::{Sample, Twin};
use serde::Serialize;
use std::sync::atomic::AtomicBool;

/// The result of one expectation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Outcome {
    /// The expectation, described in file units.
    pub expectation: String,
    /// Whether it held.
    pub pass: bool,
    /// What was measured, in file units.
    pub measured: String,
}

/// Running state of one expectation.
#[derive(Debug, Clone, Copy)]
struct Acc {
    /// Samples that gave a value (or were classified).
    n: u64,
    sum: f64,
    lo: f64,
    lo_t: f64,
    hi: f64,
    hi_t: f64,
    /// First sample that broke the expectation: (time s, value or class index).
    first_bad: Option<(f64, f64)>,
    /// Samples that broke it.
    bad: u64,
    /// Samples whose value was NaN or infinite, and the first one's time, s.
    non_finite: (u64, f64),
    /// Whether an `At` expectation has seen its sample.
    done: bool,
    /// The last verdict that broke a verdict expectation.
    verdict: ClassSet,
}

impl Default for Acc {
    fn default() -> Self {
        Self {
            n: 0,
            sum: 0.0,
            lo: f64::INFINITY,
            lo_t: f64::NAN,
            hi: f64::NEG_INFINITY,
            hi_t: f64::NAN,
            first_bad: None,
            bad: 0,
            non_finite: (0, f64::NAN),
            done: false,
            verdict: ClassSet::NONE,
        }
    }
}

/// Checks a set of expectations sample by sample, allocation-free per sample.
#[derive(Debug, Clone)]
pub struct Checker {
    expectations: Vec<Expectation>,
    /// The expectations as written (before an end time is moved onto the last sample).
    labels: Vec<String>,
    acc: Vec<Acc>,
    ts: f64,
    half_ts: f64,
}

impl Checker {
    /// A checker for `expectations` on samples `ts` (s) apart of a run lasting `end_s` (s).
    pub fn new(expectations: &[Expectation], ts: f64, end_s: f64) -> Self {
        // Samples are taken at the start of each period, so the run's end time has none: an
        // expectation at the end means the last sample.
        let last_s = ((end_s / ts).round() - 1.0).max(0.0) * ts;
        let clamp = |e: &Expectation| match e.when {
            When::At(t) => Expectation { when: When::At(t.min(last_s)), ..e.clone() },
            When::Window(..) => e.clone(),
        };
        Self {
            expectations: expectations.iter().map(clamp).collect(),
            labels: expectations.iter().map(Expectation::describe).collect(),
            acc: vec![Acc::default(); expectations.len()],
            ts,
            half_ts: 0.5 * ts,
        }
    }

    /// Whether any expectation needs the live classifier's state.
    pub fn needs_live(&self) -> bool {
        self.expectations.iter().any(Expectation::needs_live)
    }

    /// Whether any expectation needs the model-based monitor.
    pub fn needs_monitor(&self) -> bool {
        self.expectations.iter().any(Expectation::needs_monitor)
    }

    /// Takes one sample with the alarms up at it and, if running, the live classifier's and
    /// the monitor's states.
    #[inline]
    pub fn push(
        &mut self,
        s: &Sample,
        alarms: &AlarmFlags,
        live: Option<&LiveState>,
        monitor: Option<&MonitorState>,
    ) {
        let t = s.t_s;
        for (e, acc) in self.expectations.iter().zip(self.acc.iter_mut()) {
            let inside = match e.when {
                When::At(at) => !acc.done && t >= at - self.half_ts,
                When::Window(a, b) => t >= a - self.half_ts && t <= b + self.half_ts,
            };
            if !inside {
                continue;
            }
            if let When::At(_) = e.when {
                acc.done = true;
            }
            match &e.check {
                Check::Bounds { signal, min, max, .. } => {
                    let Some(v) = signal.value(s, live) else { continue };
                    acc.n += 1;
                    acc.sum += v;
                    if v < acc.lo || acc.n == 1 {
                        (acc.lo, acc.lo_t) = (v, t);
                    }
                    if v > acc.hi || acc.n == 1 {
                        (acc.hi, acc.hi_t) = (v, t);
                    }
                    if !v.is_finite() {
                        if acc.non_finite.0 == 0 {
                            acc.non_finite.1 = t;
                        }
                        acc.non_finite.0 += 1;
                    }
                    let ok = min.is_none_or(|m| v >= m) && max.is_none_or(|m| v <= m) && v.is_finite();
                    if !ok {
                        acc.bad += 1;
                        acc.first_bad.get_or_insert((t, v));
                    }
                }
                Check::Health { any_of } => {
                    let Some(class) = live.and_then(LiveState::class) else { continue };
                    acc.n += 1;
                    if !any_of.contains(&class) {
                        acc.bad += 1;
                        acc.first_bad.get_or_insert((t, class.index() as f64));
                    }
                }
                Check::Verdict { within } => {
                    let Some(m) = monitor else { continue };
                    let v = fuse(m.verdict, live.and_then(|l| l.prediction));
                    if v.classes.is_empty() {
                        continue;
                    }
                    acc.n += 1;
                    if let Some(bad) = v.classes.classes().find(|c| !within.contains(c)) {
                        acc.bad += 1;
                        acc.first_bad.get_or_insert((t, bad.index() as f64));
                        acc.verdict = v.classes;
                    }
                }
                Check::Alarm { kind, .. } => {
                    acc.n += 1;
                    let up = alarms[kind.index()];
                    if up {
                        acc.bad += 1;
                        acc.first_bad.get_or_insert((t, 1.0));
                    }
                }
                Check::Detector { detector, .. } => {
                    let Some(m) = monitor else { continue };
                    acc.n += 1;
                    if m.detector(*detector) {
                        acc.bad += 1;
                        acc.first_bad.get_or_insert((t, 1.0));
                    }
                }
            }
        }
    }

    /// The outcomes, in the order of the expectations.
    pub fn finish(&self) -> Vec<Outcome> {
        let each = self.expectations.iter().zip(&self.acc).zip(&self.labels);
        each.map(|((e, a), label)| outcome(e, a, label, self.ts)).collect()
    }
}

fn outcome(e: &Expectation, a: &Acc, label: &str, ts: f64) -> Outcome {
    let (pass, measured) = match &e.check {
        Check::Bounds { signal, stat, min, max } => bounds_outcome(e.when, *signal, *stat, *min, *max, a),
        Check::Health { any_of } => {
            if a.n == 0 {
                (false, "no health class (the demand was not on a steady plateau)".to_string())
            } else if let Some((t, idx)) = a.first_bad {
                let class = HealthClass::ALL[idx as usize];
                let share = 100.0 * a.bad as f64 / a.n as f64;
                match e.when {
                    When::At(_) => (false, format!("{class:?}")),
                    When::Window(..) => {
                        (false, format!("{class:?} from {t:.3} s ({share:.1} % of classified samples)"))
                    }
                }
            } else {
                let names: Vec<String> = any_of.iter().map(|c| format!("{c:?}")).collect();
                (true, names.join(" or "))
            }
        }
        Check::Verdict { within } => {
            if a.n == 0 {
                (false, "no verdict (nothing judged: standstill all along)".to_string())
            } else if let Some((t, _)) = a.first_bad {
                let seen = a.verdict.label();
                let share = 100.0 * a.bad as f64 / a.n as f64;
                match e.when {
                    When::At(_) => (false, seen),
                    When::Window(..) => {
                        (false, format!("{seen} from {t:.3} s ({share:.1} % of judged samples)"))
                    }
                }
            } else {
                let names: Vec<String> = within.iter().map(|c| format!("{c:?}")).collect();
                (true, format!("within {}", names.join(", ")))
            }
        }
        Check::Alarm { raised, .. } | Check::Detector { raised, .. } => {
            if a.n == 0 {
                (false, "no sample in the run at that time".to_string())
            } else {
                let up_s = a.bad as f64 * ts;
                let text = match (e.when, a.first_bad) {
                    (When::At(_), Some(_)) => "up".to_string(),
                    (When::At(_), None) => "down".to_string(),
                    (_, Some((t, _))) => format!("up {up_s:.4} s, first at {t:.4} s"),
                    (_, None) => "never up".to_string(),
                };
                (a.first_bad.is_some() == *raised, text)
            }
        }
    };
    Outcome { expectation: label.to_string(), pass, measured }
}

fn bounds_outcome(
    when: When,
    signal: Quantity,
    stat: Stat,
    min: Option<f64>,
    max: Option<f64>,
    a: &Acc,
) -> (bool, String) {
    let (k, unit) = (signal.scale(), signal.unit());
    if a.n == 0 {
        let why = if signal.needs_live() {
            "no estimate (the identification had too little data)"
        } else {
            "no sample"
        };
        return (false, why.to_string());
    }
    // NaN or infinity anywhere fails every statistic, not only `all`.
    if a.non_finite.0 > 0 {
        return (
            false,
            format!("{} non-finite samples, the first at {:.4} s", a.non_finite.0, a.non_finite.1),
        );
    }
    let within = |v: f64| min.is_none_or(|m| v >= m) && max.is_none_or(|m| v <= m) && v.is_finite();
    let at = |v: f64, t: f64| format!("{} {unit} at {t:.4} s", fmt_num(v * k));
    match (when, stat) {
        (When::At(_), _) => (within(a.hi), at(a.hi, a.hi_t)),
        (_, Stat::All) => {
            let range = format!("{} to {} {unit}", fmt_num(a.lo * k), fmt_num(a.hi * k));
            match a.first_bad {
                None => (true, range),
                Some((t, v)) => {
                    (false, format!("{range}; first outside {}, {} samples outside", at(v, t), a.bad))
                }
            }
        }
        (_, Stat::Max) => (within(a.hi), format!("max {}", at(a.hi, a.hi_t))),
        (_, Stat::Min) => (within(a.lo), format!("min {}", at(a.lo, a.lo_t))),
        (_, Stat::Mean) => {
            let m = a.sum / a.n as f64;
            (within(m), format!("mean {} {unit}", fmt_num(m * k)))
        }
    }
}

impl Observer<Context> for Checker {
    #[inline(always)]
    fn observe(&mut self, s: &Sample, alarms: &AlarmFlags, ctx: &Context) {
        let h = ctx.health.as_ref();
        self.push(s, alarms, h.map(HealthPipeline::live), h.map(HealthPipeline::monitor));
    }
}

/// Runs `twin` to `end_s` (s) checking `expectations`, with the dashboard's health pipeline
/// (trained on `training`) when an expectation needs it; ends early once `stop` is set.
pub fn run_checked(
    twin: &mut Twin,
    end_s: f64,
    windows: Windows,
    expectations: &[Expectation],
    training: &[Row],
    stop: &AtomicBool,
) -> (Summary, Vec<Outcome>) {
    let ts = twin.sample_time_s();
    let checker = Checker::new(expectations, ts, end_s);
    let health = (checker.needs_live() || checker.needs_monitor())
        .then(|| HealthPipeline::new(twin.params(), ts, training));
    let mut session = Session::new(health, (SummaryBuilder::new(windows, ts), checker));
    crate::twin::run::run(twin, end_s, Some(stop), &mut session);
    let (summary, checker) = &session.outputs;
    (summary.finish(), checker.finish())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::health::classify::knn::Prediction;
    use crate::twin::alarms::{ALARMS, AlarmKind};
    use crate::twin::signals::IQ;

    const TS: f64 = 0.1;

    /// Ten samples 0.1 s apart with Iq = 10 t (A) and the jam alarm up from 0.5 s.
    fn feed(expectations: &[Expectation], live: Option<&LiveState>) -> Vec<Outcome> {
        let mut c = Checker::new(expectations, TS, 1.0);
        for k in 0..10 {
            let t = k as f64 * TS;
            let mut s = Sample { t_s: t, ..Sample::default() };
            s.i_dq_meas.y = 10.0 * t;
            let mut alarms = [false; ALARMS];
            alarms[AlarmKind::Jam.index()] = t >= 0.45;
            c.push(&s, &alarms, live, None);
        }
        c.finish()
    }

    fn iq(when: When, stat: Stat, min: Option<f64>, max: Option<f64>) -> Expectation {
        Expectation { when, check: Check::Bounds { signal: Quantity::Signal(IQ), stat, min, max } }
    }

    #[test]
    fn a_time_takes_the_nearest_sample_and_the_end_takes_the_last() {
        let o = feed(
            &[
                iq(When::At(0.32), Stat::All, Some(2.9), Some(3.1)),
                iq(When::At(1.0), Stat::All, Some(9.0), None),
            ],
            None,
        );
        assert!(o[0].pass && o[0].measured == "3 A at 0.3000 s", "{o:?}");
        assert!(o[1].pass && o[1].measured == "9 A at 0.9000 s", "{o:?}");
        assert_eq!(o[1].expectation, "iq_a at 1 s >= 9 A");
    }

    #[test]
    fn windows_reduce_then_bound() {
        let w = When::Window(0.2, 0.6);
        let o = feed(
            &[
                iq(w, Stat::All, None, Some(5.0)),
                iq(w, Stat::Max, Some(5.99), Some(6.01)),
                iq(w, Stat::Min, Some(1.99), Some(2.01)),
                iq(w, Stat::Mean, Some(3.99), Some(4.01)),
            ],
            None,
        );
        assert!(!o[0].pass);
        assert_eq!(o[0].measured, "2 to 6 A; first outside 6 A at 0.6000 s, 1 samples outside");
        assert!(o[1].pass && o[2].pass && o[3].pass, "{o:?}");
        assert_eq!(o[3].measured, "mean 4 A");
    }

    #[test]
    fn nan_breaks_every_bound_and_statistic() {
        let w = When::Window(0.0, 1.0);
        let e: Vec<Expectation> =
            [Stat::All, Stat::Max, Stat::Min, Stat::Mean].map(|st| iq(w, st, None, Some(1.0))).into();
        let mut c = Checker::new(&e, TS, 1.0);
        let mut s = Sample::default();
        c.push(&s, &[false; ALARMS], None, None);
        s.t_s = 0.1;
        s.i_dq_meas.y = f64::NAN;
        c.push(&s, &[false; ALARMS], None, None);
        for o in c.finish() {
            assert!(!o.pass && o.measured == "1 non-finite samples, the first at 0.1000 s", "{o:?}");
        }
    }

    #[test]
    fn alarms_raised_or_not() {
        let alarm = |when, raised| Expectation { when, check: Check::Alarm { kind: AlarmKind::Jam, raised } };
        let o = feed(
            &[
                alarm(When::Window(0.0, 0.4), false),
                alarm(When::Window(0.0, 1.0), true),
                alarm(When::Window(0.0, 1.0), false),
                alarm(When::At(0.7), true),
            ],
            None,
        );
        assert_eq!(o.iter().map(|o| o.pass).collect::<Vec<_>>(), [true, true, false, true]);
        assert_eq!(o[2].measured, "up 0.5000 s, first at 0.5000 s");
    }

    #[test]
    fn health_needs_a_class_and_the_right_one() {
        let health = |when, any_of: &[HealthClass]| Expectation {
            when,
            check: Check::Health { any_of: any_of.to_vec() },
        };
        let e = [
            health(When::At(0.5), &[HealthClass::Healthy]),
            health(When::Window(0.0, 1.0), &[HealthClass::Faulty]),
        ];
        let o = feed(&e, Some(&LiveState::default()));
        assert!(!o[0].pass && o[0].measured.starts_with("no health class"), "{o:?}");
        let degrading = LiveState {
            prediction: Some(Prediction {
                class: HealthClass::Degrading,
                votes: [0, 5, 0],
                nearest_distance: 0.0,
            }),
            ..LiveState::default()
        };
        let o = feed(&e, Some(&degrading));
        assert!(!o[0].pass && o[0].measured == "Degrading", "{o:?}");
        assert_eq!(o[1].measured, "Degrading from 0.000 s (100.0 % of classified samples)");
        let e = [health(When::At(0.5), &[HealthClass::Faulty, HealthClass::Degrading])];
        assert!(feed(&e, Some(&degrading))[0].pass);
    }
}
