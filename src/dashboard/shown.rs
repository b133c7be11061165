//! What the dashboard keeps of the run as it goes, sample by sample: the plotted histories,
//! the alarms as shown, the class history and session trend, the event log and the recording.
//! It is the dashboard's output of its session.

use super::alarms::AlarmBoard;
use super::history::{History, Ring, SessionTrend};
use super::log::EventLog;
use crate::health::monitor::verdict::ClassSet;
use crate::health::unit::monitor::UnitLive;
use crate::recording::Recorder;
use crate::session::Context;
use crate::twin::Sample;
use crate::twin::alarm_hold::Change;
use crate::twin::alarms::AlarmFlags;
use crate::twin::run::Observer;

/// The class history strip takes one entry this often, s (simulated) ...
const CLASS_PERIOD_S: f64 = 0.5;
/// ... and keeps this many.
pub const CLASS_HISTORY: usize = 60;

/// The run as the dashboard shows it.
pub struct Shown {
    /// Plotted signals.
    pub history: History,
    /// The alarms as shown.
    pub alarms: AlarmBoard,
    /// The worst class of the verdict every [`CLASS_PERIOD_S`], newest last.
    pub class_history: Ring<ClassSet>,
    /// The worst class over the whole session.
    pub session: SessionTrend,
    next_class_s: f64,
    /// The newest sample.
    pub last: Sample,
    /// The event log.
    pub log: EventLog,
    /// The recording, if one is running.
    pub recorder: Option<Recorder>,
    /// Freeze the plots when an alarm rises.
    pub freeze_on_alarm: bool,
    /// The plots as they were when an alarm froze them: (session time s, histories).
    pub frozen: Option<(f64, Box<History>)>,
    /// Travel of the nut in the cycles before this one, m (continuous cycles carry it over).
    pub position_offset_m: f64,
    /// Ring the terminal bell when an alarm rises.
    pub bell: bool,
    /// An alarm rose since the last frame, with the bell on: the frame loop rings it.
    pub bell_due: bool,
    /// A fitted unit model judging the twin beside the paper actuator's monitor.
    pub unit: Option<UnitLive>,
}

impl Default for Shown {
    fn default() -> Self {
        Self {
            history: History::default(),
            alarms: AlarmBoard::default(),
            class_history: Ring::new(CLASS_HISTORY),
            session: SessionTrend::default(),
            next_class_s: 0.0,
            last: Sample::default(),
            log: EventLog::default(),
            recorder: None,
            freeze_on_alarm: false,
            frozen: None,
            position_offset_m: 0.0,
            bell: false,
            bell_due: false,
            unit: None,
        }
    }
}

impl Observer<Context> for Shown {
    /// One control period: the alarms as shown (the log follows them as shown, held a moment
    /// after they last fired, so a flag that flickers every period is one raise and one clear),
    /// the plots, the recording and the class history.
    #[inline]
    fn observe(&mut self, s: &Sample, flags: &AlarmFlags, ctx: &Context) {
        let (t, now) = (ctx.t_s, ctx.now_s);
        let Self { alarms, log, history, frozen, .. } = self;
        let (freeze, bell, offset) = (self.freeze_on_alarm, self.bell, self.position_offset_m);
        let mut rang = false;
        alarms.update(t, flags, |change| match change {
            Change::Raised(k) => {
                rang = true;
                log.push(now, format!("ALARM {} raised", k.label()));
                if freeze && frozen.is_none() {
                    // Up to this period: the sample that raised it is recorded below.
                    let mut plots = history.clone();
                    plots.record(t, s, offset);
                    *frozen = Some((t, Box::new(plots)));
                    log.push(now, "plots frozen on the alarm (z releases)".to_string());
                }
            }
            Change::Cleared(k, lasted) => {
                log.push(now, format!("alarm {} cleared (up {lasted:.2} s)", k.label()));
            }
        });
        self.bell_due |= rang && bell;
        self.history.record(t, s, offset);
        self.recorder.observe(s, flags, ctx);
        if let Some(u) = &mut self.unit {
            u.push(t, s.speed_meas_rad_s, s.speed_ref_rad_s, s.position_m + offset, s.i_dq_meas.y);
        }
        if t >= self.next_class_s {
            self.next_class_s = t + CLASS_PERIOD_S;
            // The verdict as it was: a set the data cannot split stays a set.
            let classes = ctx.health.as_ref().map(|h| h.verdict().classes).unwrap_or_default();
            self.class_history.push(classes);
            self.session.push(classes);
        }
        self.last = *s;
    }
}
