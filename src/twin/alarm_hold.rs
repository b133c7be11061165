//! Alarms as a person reads them: each held a moment after it last fired, so that a flag that
//! flickers every period (the current limit at the edge of a step) is one raise and one clear,
//! on the dashboard and in a recording alike.

use super::alarms::{ALARMS, AlarmFlags, AlarmKind};

/// An alarm stays up this long after it last fired, s (simulated).
pub const HOLD_S: f64 = 0.2;

/// An alarm rising or falling, as held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Change {
    /// It rose.
    Raised(AlarmKind),
    /// It fell, after being up for this long, s (from its rise to when it last fired).
    Cleared(AlarmKind, f64),
}

/// Which alarms are up as held, and when each rose and last fired.
#[derive(Debug, Clone)]
pub struct AlarmHold {
    /// When each last fired, s.
    last_s: [f64; ALARMS],
    /// Whether each is up.
    up: AlarmFlags,
    /// When each alarm that is up rose, s.
    raised_s: [f64; ALARMS],
}

impl Default for AlarmHold {
    fn default() -> Self {
        Self { last_s: [f64::NEG_INFINITY; ALARMS], up: [false; ALARMS], raised_s: [0.0; ALARMS] }
    }
}

impl AlarmHold {
    /// Takes the alarms `flags` up at time `t_s` (s); `change` is told of each alarm that rises
    /// or falls as held.
    #[inline]
    pub fn update(&mut self, t_s: f64, flags: &AlarmFlags, mut change: impl FnMut(Change)) {
        for (k, &up) in flags.iter().enumerate() {
            if up {
                self.last_s[k] = t_s;
                if !self.up[k] {
                    self.up[k] = true;
                    self.raised_s[k] = t_s;
                    change(Change::Raised(AlarmKind::ALL[k]));
                }
            } else if self.up[k] && t_s - self.last_s[k] > HOLD_S {
                self.up[k] = false;
                change(Change::Cleared(AlarmKind::ALL[k], self.last_s[k] - self.raised_s[k]));
            }
        }
    }

    /// Whether alarm `k` fired within [`HOLD_S`] of time `now_s` (s).
    pub fn fired_within_hold(&self, k: AlarmKind, now_s: f64) -> bool {
        now_s - self.last_s[k.index()] <= HOLD_S
    }

    /// Which alarms are up, as held.
    pub fn up(&self) -> &AlarmFlags {
        &self.up
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flag_flickering_every_period_is_one_raise_and_one_clear() {
        let mut hold = AlarmHold::default();
        let mut changes = Vec::new();
        let k = AlarmKind::CurrentLimit.index();
        // 10 kHz, the flag on every other period for 50 ms, then off.
        for n in 0..10_000 {
            let t = n as f64 * 1e-4;
            let mut flags = [false; ALARMS];
            flags[k] = n < 500 && n % 2 == 0;
            hold.update(t, &flags, |c| changes.push((t, c)));
        }
        assert_eq!(changes.len(), 2, "{changes:?}");
        assert_eq!(changes[0], (0.0, Change::Raised(AlarmKind::CurrentLimit)));
        let (t, Change::Cleared(kind, lasted)) = changes[1] else { panic!("{changes:?}") };
        assert_eq!(kind, AlarmKind::CurrentLimit);
        // Last fired at period 498; cleared on the first period more than HOLD_S later.
        assert!((lasted - 0.0498).abs() < 1e-9, "{lasted}");
        assert!(t > 0.0498 + HOLD_S && t < 0.0498 + HOLD_S + 2e-4, "{t}");
    }

    #[test]
    fn two_firings_further_apart_than_the_hold_are_two_alarms() {
        let mut hold = AlarmHold::default();
        let mut raised = 0;
        for n in 0..10_000 {
            let t = n as f64 * 1e-4;
            let mut flags = [false; ALARMS];
            flags[AlarmKind::Jam.index()] = n == 100 || n == 100 + 2 * (HOLD_S / 1e-4) as i32 + 10;
            hold.update(t, &flags, |c| raised += usize::from(matches!(c, Change::Raised(_))));
        }
        assert_eq!(raised, 2);
        assert!(!hold.up()[AlarmKind::Jam.index()]);
    }
}
