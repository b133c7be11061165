//! Key bindings: one table for the input mapping, the help overlay and the footer.

use super::command::{Command, ProfileChoice};
use super::injections;
use crate::twin::actions::Action;
use crate::twin::faults::Contact;
use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// (key, what it does) for the help overlay, in groups.
pub const HELP: &[(&str, &[(&str, &str)])] = &[
    (
        "Time",
        &[
            ("space", "pause / resume"),
            (".", "step 10 ms (pauses)"),
            ("+ / -", "speed x0.1 ... x100"),
            ("m", "max speed / back"),
            ("r", "restart the cycle"),
            ("1 2 3", "paper 500/1500/3000"),
            ("0", "scenario's profile"),
            ("l", "loop extend/retract"),
        ],
    ),
    (
        "Faults (at the current time)",
        &[
            ("n / N", "nut angle -1/+1 deg"),
            ("s / S", "screw angle -1/+1 deg"),
            ("e", "efficiency -5 points"),
            ("j / k / b", "jam nut/screw/both +1/3"),
            ("", "at full jam: seizure"),
            ("g", "gust: load factor x1.2"),
            ("a", "axial gust 3 kN, 2 s"),
            ("f / F", "Stribeck / Coulomb x1.5"),
            ("c / C", "clear last kind / all"),
        ],
    ),
    (
        "Screen",
        &[
            ("x", "acknowledge alarms"),
            ("z", "freeze plots on alarm"),
            ("p", "snapshot CSV+screen"),
            ("R", "record start / stop"),
            ("o", "open a scenario"),
            ("PgUp PgDn End", "scroll log / follow"),
            ("?", "this help"),
            ("q / Esc / Ctrl-C", "quit"),
        ],
    ),
];

/// The footer: the keys an operator needs most.
pub const FOOTER: &str = " space pause  +/- speed  r restart  1/2/3 rpm  n/s angle  e eff  j/k/b jam  g gust  c/C clear  x ack  ? help  q quit";

/// The command a key press asks for, if any, with the help overlay open or not.
///
/// Ctrl-C always quits. Other Ctrl and Alt chords do nothing (Ctrl-Q must not quit, Ctrl-S
/// must not inject a fault). While the help is open it is modal: `?`, Esc and `q` close it and
/// every other key is ignored, so reading the help never changes the run.
pub fn command(key: KeyEvent, help_open: bool) -> Option<Command> {
    let chord = key.modifiers.intersects(KeyModifiers::CONTROL | KeyModifiers::ALT | KeyModifiers::SUPER);
    if key.modifiers.contains(KeyModifiers::CONTROL) && matches!(key.code, KeyCode::Char('c' | 'C')) {
        return Some(Command::Quit);
    }
    if chord {
        return None;
    }
    if help_open {
        return match key.code {
            KeyCode::Char('?' | 'q') | KeyCode::Esc => Some(Command::ToggleHelp),
            _ => None,
        };
    }
    let act = |a: Action| Some(Command::Act(a));
    match key.code {
        KeyCode::Char(' ') => Some(Command::TogglePause),
        KeyCode::Char('.') => Some(Command::Step),
        KeyCode::Char('+') | KeyCode::Char('=') => Some(Command::Faster),
        KeyCode::Char('-') => Some(Command::Slower),
        KeyCode::Char('m') => Some(Command::ToggleMax),
        KeyCode::Char('r') => Some(Command::Restart),
        KeyCode::Char('1') => Some(Command::Profile(ProfileChoice::Paper(500.0))),
        KeyCode::Char('2') => Some(Command::Profile(ProfileChoice::Paper(1500.0))),
        KeyCode::Char('3') => Some(Command::Profile(ProfileChoice::Paper(3000.0))),
        KeyCode::Char('0') => Some(Command::Profile(ProfileChoice::Scenario)),
        KeyCode::Char('l') => Some(Command::ToggleContinuous),
        KeyCode::Char('n') => act(injections::angle(Contact::Nut, -1.0)),
        KeyCode::Char('N') => act(injections::angle(Contact::Nut, 1.0)),
        KeyCode::Char('s') => act(injections::angle(Contact::Screw, -1.0)),
        KeyCode::Char('S') => act(injections::angle(Contact::Screw, 1.0)),
        KeyCode::Char('e') => act(injections::efficiency()),
        KeyCode::Char('j') => Some(Command::Jam(Contact::Nut)),
        KeyCode::Char('k') => Some(Command::Jam(Contact::Screw)),
        KeyCode::Char('b') => Some(Command::Jam(Contact::Both)),
        KeyCode::Char('g') => act(injections::gust()),
        KeyCode::Char('a') => act(injections::axial_gust()),
        KeyCode::Char('f') => act(injections::stribeck()),
        KeyCode::Char('F') => act(injections::coulomb()),
        KeyCode::Char('c') => Some(Command::ClearLast),
        KeyCode::Char('C') => act(Action::Clear(None)),
        KeyCode::Char('x') => Some(Command::Acknowledge),
        KeyCode::Char('z') => Some(Command::ToggleFreeze),
        KeyCode::Char('p') => Some(Command::Snapshot),
        KeyCode::Char('R') => Some(Command::ToggleRecording),
        KeyCode::Char('o') => Some(Command::OpenPicker),
        KeyCode::PageUp => Some(Command::ScrollLog(5)),
        KeyCode::PageDown => Some(Command::ScrollLog(-5)),
        KeyCode::End => Some(Command::FollowLog),
        KeyCode::Char('?') => Some(Command::ToggleHelp),
        KeyCode::Char('q') | KeyCode::Esc => Some(Command::Quit),
        _ => None,
    }
}

/// The command a key asks for while the scenario picker is open: it is modal, as the help is.
pub fn picker_command(key: KeyEvent) -> Option<Command> {
    if key.modifiers.contains(KeyModifiers::CONTROL) && matches!(key.code, KeyCode::Char('c' | 'C')) {
        return Some(Command::Quit);
    }
    if key.modifiers.intersects(KeyModifiers::CONTROL | KeyModifiers::ALT | KeyModifiers::SUPER) {
        return None;
    }
    match key.code {
        KeyCode::Up | KeyCode::Char('k') => Some(Command::PickerStep(-1)),
        KeyCode::Down | KeyCode::Char('j') => Some(Command::PickerStep(1)),
        KeyCode::PageUp => Some(Command::PickerStep(-10)),
        KeyCode::PageDown => Some(Command::PickerStep(10)),
        KeyCode::Enter => Some(Command::PickerChoose),
        KeyCode::Esc | KeyCode::Char('q' | 'o') => Some(Command::ClosePicker),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_help_entry_has_a_binding() {
        // Each single-character key named in the help maps to a command.
        for (_, keys) in HELP {
            for (k, _) in *keys {
                for part in k.split([' ', '/']).filter(|p| p.chars().count() == 1) {
                    let c = part.chars().next().unwrap();
                    let ev = KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE);
                    assert!(command(ev, false).is_some() || c == ' ', "key {c:?} in the help does nothing");
                }
            }
        }
        let ctrl_c = KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL);
        assert_eq!(command(ctrl_c, false), Some(Command::Quit));
        assert_eq!(command(ctrl_c, true), Some(Command::Quit));
        assert_eq!(
            command(KeyEvent::new(KeyCode::Char(' '), KeyModifiers::NONE), false),
            Some(Command::TogglePause)
        );
    }

    #[test]
    fn chords_do_nothing_and_the_help_is_modal() {
        let key = |c: char, m: KeyModifiers| KeyEvent::new(KeyCode::Char(c), m);
        for c in ['q', 's', 'j', 'e', ' ', 'r'] {
            assert_eq!(command(key(c, KeyModifiers::CONTROL), false), None, "Ctrl-{c}");
            assert_eq!(command(key(c, KeyModifiers::ALT), false), None, "Alt-{c}");
        }
        // Shift is how capitals arrive: N and S keep their meaning.
        assert!(command(key('N', KeyModifiers::SHIFT), false).is_some());
        // With the help open, no key acts on the run; ?, Esc and q close the help, not the app.
        for c in ['j', 'e', ' ', 'r', '1', 'C', 'm', '+'] {
            assert_eq!(command(key(c, KeyModifiers::NONE), true), None, "{c:?} in the help");
        }
        for k in [KeyCode::Char('?'), KeyCode::Char('q'), KeyCode::Esc] {
            assert_eq!(command(KeyEvent::new(k, KeyModifiers::NONE), true), Some(Command::ToggleHelp));
        }
        assert_eq!(command(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE), false), Some(Command::Quit));
    }
}
