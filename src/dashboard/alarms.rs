//! The alarms as the operator sees them: held as in a recording (`twin::alarm_hold`), and
//! acknowledged until a new one rises.

use crate::twin::alarm_hold::{AlarmHold, Change};
use crate::twin::alarms::{AlarmFlags, AlarmKind};

/// The alarms shown and acknowledged.
#[derive(Debug, Clone, Default)]
pub struct AlarmBoard {
    hold: AlarmHold,
    /// Whether the operator acknowledged it while it was shown.
    acked: AlarmFlags,
}

impl AlarmBoard {
    /// Takes the alarms `flags` up at session time `t_s` (s); `change` is told of each alarm
    /// that rises or falls as shown.
    #[inline]
    pub fn update(&mut self, t_s: f64, flags: &AlarmFlags, mut change: impl FnMut(Change)) {
        let acked = &mut self.acked;
        self.hold.update(t_s, flags, |c| {
            if let Change::Raised(k) = c {
                acked[k.index()] = false;
            }
            change(c);
        });
    }

    /// Whether alarm `k` fired within [`HOLD_S`](crate::twin::alarm_hold::HOLD_S) of session time `now_s` (s).
    pub fn shown(&self, k: AlarmKind, now_s: f64) -> bool {
        self.hold.fired_within_hold(k, now_s)
    }

    /// The alarms shown, and whether each was acknowledged.
    pub fn up(&self) -> impl Iterator<Item = (AlarmKind, bool)> + '_ {
        let up = self.hold.up();
        AlarmKind::ALL.into_iter().filter(|k| up[k.index()]).map(|k| (k, self.acked[k.index()]))
    }

    /// Acknowledges every alarm shown; returns their labels (none: nothing to acknowledge).
    pub fn acknowledge(&mut self) -> Vec<&'static str> {
        let up: Vec<&str> = self.up().map(|(k, _)| k.label()).collect();
        if !up.is_empty() {
            self.acked = *self.hold.up();
        }
        up
    }
}
