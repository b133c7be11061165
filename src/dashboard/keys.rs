//! Key bindings: one table from which the input mapping, the help overlay and the footer are
//! all derived, so that none of them can promise a key another does not honour.

use super::command::{Command, ProfileChoice};
use super::injections;
use crate::twin::actions::Action;
use crate::twin::faults::Contact;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// One key: its code, whether it is a Ctrl chord, and the command it asks for.
#[derive(Clone, Copy)]
pub struct Key {
    /// The key (shifted letters arrive as capitals).
    pub code: KeyCode,
    /// Pressed with Ctrl.
    pub ctrl: bool,
    /// What it asks for.
    pub command: fn() -> Command,
}

/// One row of the table: its keys and what they do. A row without keys is a note to the row
/// above it.
pub struct Binding {
    /// The keys of the row.
    pub keys: &'static [Key],
    /// What they do, as the help says it.
    pub does: &'static str,
    /// The footer's word for the row; `None` keeps it out of the footer.
    pub footer: Option<&'static str>,
}

/// A titled group of rows in the help.
pub struct Group {
    /// Heading.
    pub title: &'static str,
    /// Rows.
    pub rows: &'static [Binding],
}

/// Which table a key is looked up in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The dashboard itself.
    Main,
    /// The help overlay is open: reading it never changes the run.
    Help,
    /// The scenario picker is open.
    Picker,
    /// The event log fills the screen.
    Log,
    /// The terminal is smaller than the layout: nothing is shown, so nothing may be injected.
    TooSmall,
}

impl Mode {
    /// The mode of a screen: too small beats the picker, the picker the help, the help the
    /// full-screen log.
    pub fn of(too_small: bool, picker_open: bool, help_open: bool, log_open: bool) -> Self {
        match (too_small, picker_open, help_open, log_open) {
            (true, ..) => Mode::TooSmall,
            (_, true, ..) => Mode::Picker,
            (_, _, true, _) => Mode::Help,
            (.., true) => Mode::Log,
            _ => Mode::Main,
        }
    }

    /// Every mode.
    pub const ALL: [Mode; 5] = [Mode::Main, Mode::Help, Mode::Picker, Mode::Log, Mode::TooSmall];
}

const fn key(c: char, command: fn() -> Command) -> Key {
    Key { code: KeyCode::Char(c), ctrl: false, command }
}
const fn special(code: KeyCode, command: fn() -> Command) -> Key {
    Key { code, ctrl: false, command }
}
const fn ctrl(c: char, command: fn() -> Command) -> Key {
    Key { code: KeyCode::Char(c), ctrl: true, command }
}
const fn row(keys: &'static [Key], does: &'static str, footer: Option<&'static str>) -> Binding {
    Binding { keys, does, footer }
}
const fn note(does: &'static str) -> Binding {
    Binding { keys: &[], does, footer: None }
}

/// Keys that act whatever is open or shown.
pub const ALWAYS: &[Binding] = &[
    row(&[ctrl('c', || Command::Quit)], "quit", None),
    row(&[ctrl('z', || Command::Suspend)], "suspend (fg resumes)", None),
];

/// The dashboard's keys, in the help's groups.
pub const MAIN: &[Group] = &[
    Group {
        title: "Time",
        rows: &[
            row(&[key(' ', || Command::TogglePause)], "pause / resume", Some("pause")),
            row(&[key('.', || Command::Step)], "step 10 ms (pauses)", None),
            row(
                &[key('+', || Command::Faster), key('-', || Command::Slower)],
                "speed x0.1 ... x100",
                Some("speed"),
            ),
            row(&[key('m', || Command::ToggleMax)], "max speed / back", None),
            row(&[key('r', || Command::Restart)], "restart the cycle", Some("restart")),
            row(
                &[
                    key('1', || Command::Profile(ProfileChoice::Paper(500.0))),
                    key('2', || Command::Profile(ProfileChoice::Paper(1500.0))),
                    key('3', || Command::Profile(ProfileChoice::Paper(3000.0))),
                ],
                "paper 500/1500/3000 rpm",
                Some("rpm"),
            ),
            row(&[key('0', || Command::Profile(ProfileChoice::Scenario))], "scenario's profile", None),
            row(&[key('l', || Command::ToggleContinuous)], "loop extend/retract", None),
        ],
    },
    Group {
        title: "Faults (at the current time)",
        rows: &[
            row(
                &[
                    key('n', || Command::Act(injections::angle(Contact::Nut, -1.0))),
                    key('N', || Command::Act(injections::angle(Contact::Nut, 1.0))),
                ],
                "nut angle -1/+1 deg",
                Some("nut"),
            ),
            row(
                &[
                    key('s', || Command::Act(injections::angle(Contact::Screw, -1.0))),
                    key('S', || Command::Act(injections::angle(Contact::Screw, 1.0))),
                ],
                "screw angle -1/+1 deg",
                Some("screw"),
            ),
            row(&[key('e', || Command::Act(injections::efficiency()))], "efficiency -5 points", Some("eff")),
            row(
                &[
                    key('j', || Command::Jam(Contact::Nut)),
                    key('k', || Command::Jam(Contact::Screw)),
                    key('b', || Command::Jam(Contact::Both)),
                ],
                "jam nut/screw/both +1/3",
                Some("jam"),
            ),
            note("at full jam: seizure"),
            row(&[key('g', || Command::Act(injections::gust()))], "gust: load factor x1.2", Some("gust")),
            row(&[key('a', || Command::Act(injections::axial_gust()))], "axial gust 3 kN, 2 s", None),
            row(
                &[
                    key('f', || Command::Act(injections::stribeck())),
                    key('F', || Command::Act(injections::coulomb())),
                ],
                "Stribeck / Coulomb x1.5",
                None,
            ),
            row(
                &[key('c', || Command::ClearLast), key('C', || Command::Act(Action::Clear(None)))],
                "clear last kind / all",
                Some("clear"),
            ),
        ],
    },
    Group {
        title: "Screen",
        rows: &[
            row(&[key('x', || Command::Acknowledge)], "acknowledge alarms", Some("ack")),
            row(&[key('z', || Command::ToggleFreeze)], "freeze plots on alarm", None),
            row(&[key('p', || Command::Snapshot)], "snapshot CSV+screen", None),
            row(&[key('R', || Command::ToggleRecording)], "record start / stop", None),
            row(&[key('o', || Command::OpenPicker)], "open a scenario", None),
            row(
                &[
                    special(KeyCode::PageUp, || Command::ScrollLog(5)),
                    special(KeyCode::PageDown, || Command::ScrollLog(-5)),
                    special(KeyCode::End, || Command::FollowLog),
                ],
                "scroll log / follow",
                None,
            ),
            row(&[key('L', || Command::ToggleLog)], "event log full screen", Some("log")),
            row(&[key('?', || Command::ToggleHelp)], "this help", Some("help")),
            row(&[key('q', || Command::Quit)], "quit", Some("quit")),
        ],
    },
];

/// While the help is open.
pub const HELP_OPEN: &[Binding] = &[row(
    &[
        key('?', || Command::ToggleHelp),
        special(KeyCode::Esc, || Command::ToggleHelp),
        key('q', || Command::ToggleHelp),
    ],
    "close this help",
    Some("close"),
)];

/// While the event log fills the screen.
pub const LOG_OPEN: &[Binding] = &[
    row(
        &[
            special(KeyCode::Up, || Command::ScrollLog(1)),
            special(KeyCode::Down, || Command::ScrollLog(-1)),
            special(KeyCode::PageUp, || Command::ScrollLog(10)),
            special(KeyCode::PageDown, || Command::ScrollLog(-10)),
        ],
        "scroll",
        Some("scroll"),
    ),
    row(&[special(KeyCode::End, || Command::FollowLog)], "newest", Some("newest")),
    row(
        &[
            special(KeyCode::Esc, || Command::ToggleLog),
            key('L', || Command::ToggleLog),
            key('q', || Command::ToggleLog),
        ],
        "close",
        Some("close"),
    ),
];

/// While the scenario picker is open.
pub const PICKER: &[Binding] = &[
    row(
        &[
            special(KeyCode::Up, || Command::PickerStep(-1)),
            special(KeyCode::Down, || Command::PickerStep(1)),
            key('k', || Command::PickerStep(-1)),
            key('j', || Command::PickerStep(1)),
        ],
        "choose",
        Some("choose"),
    ),
    row(
        &[
            special(KeyCode::PageUp, || Command::PickerStep(-10)),
            special(KeyCode::PageDown, || Command::PickerStep(10)),
        ],
        "by 10",
        None,
    ),
    row(&[special(KeyCode::Enter, || Command::PickerChoose)], "load", Some("load")),
    row(
        &[
            special(KeyCode::Esc, || Command::ClosePicker),
            key('q', || Command::ClosePicker),
            key('o', || Command::ClosePicker),
        ],
        "close",
        Some("close"),
    ),
];

/// While the terminal is too small for the layout.
pub const TOO_SMALL: &[Binding] = &[row(&[key('q', || Command::Quit)], "quit", Some("quit"))];

/// The rows a mode looks keys up in, [`ALWAYS`] first.
pub fn rows(mode: Mode) -> impl Iterator<Item = &'static Binding> {
    let own: Box<dyn Iterator<Item = &'static Binding>> = match mode {
        Mode::Main => Box::new(MAIN.iter().flat_map(|g| g.rows.iter())),
        Mode::Help => Box::new(HELP_OPEN.iter()),
        Mode::Picker => Box::new(PICKER.iter()),
        Mode::Log => Box::new(LOG_OPEN.iter()),
        Mode::TooSmall => Box::new(TOO_SMALL.iter()),
    };
    ALWAYS.iter().chain(own)
}

/// The command a key press asks for in `mode`, if any. Ctrl chords other than the table's do
/// nothing (Ctrl-Q must not quit, Ctrl-S must not inject a fault), nor do Alt and Super ones.
pub fn command(key: KeyEvent, mode: Mode) -> Option<Command> {
    if key.modifiers.intersects(KeyModifiers::ALT | KeyModifiers::SUPER) {
        return None;
    }
    let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
    // Ctrl-C arrives as 'c' and, with Shift or Caps Lock, as 'C'.
    let code = match key.code {
        KeyCode::Char(c) if ctrl => KeyCode::Char(c.to_ascii_lowercase()),
        c => c,
    };
    rows(mode).flat_map(|b| b.keys).find(|k| k.code == code && k.ctrl == ctrl).map(|k| (k.command)())
}

/// How the help and footer name a key.
pub fn key_name(k: &Key) -> String {
    let base = match k.code {
        KeyCode::Char(' ') => "space".to_string(),
        KeyCode::Char(c) if k.ctrl => c.to_ascii_uppercase().to_string(),
        KeyCode::Char(c) => c.to_string(),
        KeyCode::PageUp => "PgUp".to_string(),
        KeyCode::PageDown => "PgDn".to_string(),
        KeyCode::End => "End".to_string(),
        KeyCode::Esc => "Esc".to_string(),
        KeyCode::Enter => "Enter".to_string(),
        KeyCode::Up => "up".to_string(),
        KeyCode::Down => "down".to_string(),
        other => format!("{other:?}"),
    };
    if k.ctrl { format!("Ctrl-{base}") } else { base }
}

/// A row's keys as the help and the footer show them ("j/k/b").
pub fn label(b: &Binding) -> String {
    b.keys.iter().map(key_name).collect::<Vec<_>>().join("/")
}

/// The footer's hints of a mode's rows, in table order: (keys, word).
pub fn footer(mode: Mode) -> Vec<(String, &'static str)> {
    rows(mode).filter_map(|b| Some((label(b), b.footer?))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn press(code: KeyCode, m: KeyModifiers, mode: Mode) -> Option<Command> {
        command(KeyEvent::new(code, m), mode)
    }

    #[test]
    fn every_key_of_the_table_dispatches_its_command_and_no_other_key_does_anything() {
        for mode in Mode::ALL {
            let keys: Vec<&Key> = rows(mode).flat_map(|b| b.keys).collect();
            for k in &keys {
                let m = if k.ctrl { KeyModifiers::CONTROL } else { KeyModifiers::NONE };
                assert_eq!(press(k.code, m, mode), Some((k.command)()), "{mode:?} {}", key_name(k));
                // No key is bound twice in one mode.
                assert_eq!(keys.iter().filter(|o| o.code == k.code && o.ctrl == k.ctrl).count(), 1);
            }
            // Every printable character and special key outside the table does nothing.
            let others = (' '..='~').map(KeyCode::Char).chain([
                KeyCode::Esc,
                KeyCode::Enter,
                KeyCode::Tab,
                KeyCode::Up,
                KeyCode::Down,
                KeyCode::Home,
            ]);
            for code in others {
                if !keys.iter().any(|k| k.code == code && !k.ctrl) {
                    assert_eq!(press(code, KeyModifiers::NONE, mode), None, "{mode:?} {code:?}");
                }
            }
        }
    }

    #[test]
    fn chords_do_nothing_but_ctrl_c_and_ctrl_z_in_every_mode() {
        for mode in Mode::ALL {
            assert_eq!(press(KeyCode::Char('c'), KeyModifiers::CONTROL, mode), Some(Command::Quit));
            assert_eq!(
                press(KeyCode::Char('C'), KeyModifiers::CONTROL | KeyModifiers::SHIFT, mode),
                Some(Command::Quit)
            );
            assert_eq!(press(KeyCode::Char('z'), KeyModifiers::CONTROL, mode), Some(Command::Suspend));
            for c in ['q', 's', 'j', 'e', ' ', 'r'] {
                assert_eq!(press(KeyCode::Char(c), KeyModifiers::CONTROL, mode), None, "Ctrl-{c}");
                assert_eq!(press(KeyCode::Char(c), KeyModifiers::ALT, mode), None, "Alt-{c}");
            }
        }
        // Shift is how capitals arrive: N and S keep their meaning.
        assert!(press(KeyCode::Char('N'), KeyModifiers::SHIFT, Mode::Main).is_some());
    }

    #[test]
    fn esc_never_quits_and_overlays_are_modal() {
        for mode in Mode::ALL {
            assert_ne!(press(KeyCode::Esc, KeyModifiers::NONE, mode), Some(Command::Quit), "{mode:?}");
        }
        assert_eq!(press(KeyCode::Esc, KeyModifiers::NONE, Mode::Help), Some(Command::ToggleHelp));
        assert_eq!(press(KeyCode::Esc, KeyModifiers::NONE, Mode::Picker), Some(Command::ClosePicker));
        assert_eq!(press(KeyCode::Esc, KeyModifiers::NONE, Mode::Log), Some(Command::ToggleLog));
        // With the help or the log open, or the screen too small, no key acts on the run.
        for mode in [Mode::Help, Mode::Log, Mode::TooSmall] {
            for c in ['j', 'e', ' ', 'r', '1', 'C', 'm', '+', 'g', 'p', 'R'] {
                assert_eq!(press(KeyCode::Char(c), KeyModifiers::NONE, mode), None, "{c:?} in {mode:?}");
            }
        }
        assert_eq!(press(KeyCode::Char('q'), KeyModifiers::NONE, Mode::TooSmall), Some(Command::Quit));
    }

    #[test]
    fn the_footer_names_only_keys_of_the_table() {
        for mode in Mode::ALL {
            let hints = footer(mode);
            assert!(!hints.is_empty(), "{mode:?}");
            for (keys, word) in hints {
                let row = rows(mode).find(|b| b.footer == Some(word)).expect("a row");
                assert_eq!(keys, label(row));
            }
        }
        assert!(footer(Mode::Main).iter().any(|h| h == &("q".to_string(), "quit")));
    }
}
