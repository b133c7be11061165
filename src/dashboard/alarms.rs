//! The alarms as the operator sees them: each held on screen a moment after it last fired, so
//! that a flag that flickers every period is one raise and one clear, and acknowledged until a
//! new one rises.

use crate::twin::alarms::{ALARMS, AlarmFlags, AlarmKind};

/// An alarm stays shown this long after it last fired, s (simulated).
pub const HOLD_S: f64 = 0.2;

/// An alarm rising or falling, as shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Change {
    /// It rose.
    Raised(AlarmKind),
    /// It fell, after being shown for this long, s.
    Cleared(AlarmKind, f64),
}

/// The alarms shown, acknowledged, and when each last fired.
#[derive(Debug, Clone)]
pub struct AlarmBoard {
    /// When each last fired, s (session time).
    last_s: [f64; ALARMS],
    /// Whether each is shown.
    up: AlarmFlags,
    /// Whether the operator acknowledged it while it was shown.
    acked: AlarmFlags,
    /// When each shown alarm rose, s (session time).
    raised_s: [f64; ALARMS],
}

impl Default for AlarmBoard {
    fn default() -> Self {
        Self {
            last_s: [f64::NEG_INFINITY; ALARMS],
            up: [false; ALARMS],
            acked: [false; ALARMS],
            raised_s: [0.0; ALARMS],
        }
    }
}

impl AlarmBoard {
    /// Takes the alarms `flags` up at session time `t_s` (s); `change` is told of each alarm
    /// that rises or falls as shown.
    #[inline]
    pub fn update(&mut self, t_s: f64, flags: &AlarmFlags, mut change: impl FnMut(Change)) {
        for (k, &up) in flags.iter().enumerate() {
            if up {
                self.last_s[k] = t_s;
                if !self.up[k] {
                    self.up[k] = true;
                    self.acked[k] = false;
                    self.raised_s[k] = t_s;
                    change(Change::Raised(AlarmKind::ALL[k]));
                }
            } else if self.up[k] && t_s - self.last_s[k] > HOLD_S {
                self.up[k] = false;
                change(Change::Cleared(AlarmKind::ALL[k], self.last_s[k] - self.raised_s[k]));
            }
        }
    }

    /// Whether alarm `k` fired within [`HOLD_S`] of session time `now_s` (s).
    pub fn shown(&self, k: AlarmKind, now_s: f64) -> bool {
        now_s - self.last_s[k.index()] <= HOLD_S
    }

    /// The alarms shown, and whether each was acknowledged.
    pub fn up(&self) -> impl Iterator<Item = (AlarmKind, bool)> + '_ {
        AlarmKind::ALL.into_iter().filter(|k| self.up[k.index()]).map(|k| (k, self.acked[k.index()]))
    }

    /// Acknowledges every alarm shown; returns their labels (none: nothing to acknowledge).
    pub fn acknowledge(&mut self) -> Vec<&'static str> {
        let up: Vec<&str> = self.up().map(|(k, _)| k.label()).collect();
        if !up.is_empty() {
            self.acked = self.up;
        }
        up
    }
}
