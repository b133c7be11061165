//! Styles shared by the footer and the overlays: a key's name apart from what it does.

use ratatui::style::{Color, Modifier, Style};

/// Style of a key's name in the footer and the help.
pub(super) const KEY_STYLE: Style = Style::new().fg(Color::Cyan).add_modifier(Modifier::BOLD);
/// Style of what a key does.
pub(super) const DOES_STYLE: Style = Style::new().fg(Color::Gray);
