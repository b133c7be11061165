//! The event log: what happened in the session, newest last, with a scroll position.

use std::collections::VecDeque;

/// Event-log length.
pub const EVENTS: usize = 200;

/// The last [`EVENTS`] events, each stamped with its session time.
#[derive(Debug, Clone)]
pub struct EventLog {
    events: VecDeque<String>,
    /// Lines the view is scrolled back from the newest (0 follows new events).
    scroll: usize,
}

impl Default for EventLog {
    fn default() -> Self {
        Self { events: VecDeque::with_capacity(EVENTS), scroll: 0 }
    }
}

impl EventLog {
    /// Notes `text` at session time `t_s` (s).
    pub fn push(&mut self, t_s: f64, text: String) {
        if self.events.len() == EVENTS {
            self.events.pop_front();
        }
        self.events.push_back(format!("{t_s:8.3} s  {text}"));
        // Scrolled back, the view stays on the lines being read.
        if self.scroll > 0 {
            self.scroll = (self.scroll + 1).min(self.events.len().saturating_sub(1));
        }
    }

    /// Events, oldest first.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &String> {
        self.events.iter()
    }

    /// Lines the view is scrolled back (0: following the newest).
    pub fn scroll(&self) -> usize {
        self.scroll
    }

    /// Scrolls back (positive) or forward (negative) by `lines`, within the log.
    pub fn scroll_by(&mut self, lines: i32) {
        let max = self.events.len().saturating_sub(1);
        self.scroll = self.scroll.saturating_add_signed(lines as isize).min(max);
    }

    /// Back to the newest events.
    pub fn follow(&mut self) {
        self.scroll = 0;
    }
}
