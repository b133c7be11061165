//! The run loop: every run of the twin, headless or live, steps through here. Each control
//! period the drive's alarms are evaluated once, and the sample, the alarms and a context (the
//! twin that made them, for a bare run) go to the run's observer: a summary, a feature
//! extractor, the health pipeline and its outputs, or several of them at once as a tuple.

use super::Twin;
use super::alarms::{AlarmFlags, AlarmMonitor};
use super::sample::Sample;
use crate::model::params::DriveParams;
use std::sync::atomic::{AtomicBool, Ordering};

/// Control periods between two looks at the stop flag: a relaxed load every 1024 periods keeps
/// it off the hot path and still ends a run within a fraction of a millisecond of wall time.
const STOP_POLL: u64 = 1024;

/// What a run feeds, control period by control period.
pub trait Observer<C: ?Sized = Twin> {
    /// Takes one control period: its sample, the drive's alarms up at it, and the run's
    /// context (the twin itself, stepped past the sample, for a bare run).
    fn observe(&mut self, s: &Sample, alarms: &AlarmFlags, ctx: &C);
}

impl<C: ?Sized> Observer<C> for () {
    #[inline(always)]
    fn observe(&mut self, _: &Sample, _: &AlarmFlags, _: &C) {}
}

impl<C: ?Sized, O: Observer<C>> Observer<C> for Option<O> {
    #[inline(always)]
    fn observe(&mut self, s: &Sample, alarms: &AlarmFlags, ctx: &C) {
        if let Some(o) = self {
            o.observe(s, alarms, ctx);
        }
    }
}

impl<C: ?Sized, O: Observer<C> + ?Sized> Observer<C> for &mut O {
    #[inline(always)]
    fn observe(&mut self, s: &Sample, alarms: &AlarmFlags, ctx: &C) {
        (**self).observe(s, alarms, ctx);
    }
}

/// Tuples observe in order, first to last.
macro_rules! tuple_observer {
    ($($name:ident),+) => {
        impl<C: ?Sized, $($name: Observer<C>),+> Observer<C> for ($($name,)+) {
            #[inline(always)]
            #[allow(non_snake_case)]
            fn observe(&mut self, s: &Sample, alarms: &AlarmFlags, ctx: &C) {
                let ($($name,)+) = self;
                $($name.observe(s, alarms, ctx);)+
            }
        }
    };
}
tuple_observer!(A, B);
tuple_observer!(A, B, D);
tuple_observer!(A, B, D, E);
tuple_observer!(A, B, D, E, F);
tuple_observer!(A, B, D, E, F, G);

/// A closure over each sample, as an observer.
pub struct EachSample<F>(pub F);

impl<C: ?Sized, F: FnMut(&Sample)> Observer<C> for EachSample<F> {
    #[inline(always)]
    fn observe(&mut self, s: &Sample, _: &AlarmFlags, _: &C) {
        (self.0)(s);
    }
}

/// The drive's alarm logic beside the twins it steps. Kept across runs, so that a twin replaced
/// mid-session (the dashboard's next cycle) keeps its alarms' timers.
#[derive(Debug, Clone)]
pub struct Runner {
    alarms: AlarmMonitor,
}

impl Runner {
    /// A runner for twins on drive `drive`.
    pub fn new(drive: &DriveParams) -> Self {
        Self { alarms: AlarmMonitor::for_drive(drive) }
    }

    /// Steps `twin` through `periods` control periods, handing each sample with its alarms to
    /// `observer`; ends early, before a multiple of 1024 periods, once `stop` is raised.
    /// Returns the periods stepped.
    #[inline]
    pub fn run<O: Observer + ?Sized>(
        &mut self,
        twin: &mut Twin,
        periods: u64,
        stop: Option<&AtomicBool>,
        observer: &mut O,
    ) -> u64 {
        for k in 0..periods {
            if k % STOP_POLL == 0 && stop.is_some_and(|f| f.load(Ordering::Relaxed)) {
                return k;
            }
            let s = twin.step();
            let alarms = self.alarms.push(&s);
            observer.observe(&s, &alarms, twin);
        }
        periods
    }
}

/// Control periods of `ts` (s) from the start to `end_s` (s).
pub fn periods(end_s: f64, ts: f64) -> u64 {
    (end_s / ts).round() as u64
}

/// Runs a fresh `twin` from its start to `end_s` (s) into `observer` (see [`Runner::run`]);
/// returns the periods stepped.
pub fn run<O: Observer + ?Sized>(
    twin: &mut Twin,
    end_s: f64,
    stop: Option<&AtomicBool>,
    observer: &mut O,
) -> u64 {
    let ts = twin.sample_time_s();
    Runner::new(&twin.params().drive).run(twin, periods(end_s, ts), stop, observer)
}
