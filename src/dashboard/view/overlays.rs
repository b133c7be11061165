//! What opens over the screen: the help with every key, and the scenario picker.

use crate::dashboard::keys::HELP;
use crate::dashboard::picker::Picker;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};

/// The scenario picker: a window of the list around the selection, which is highlighted.
pub(super) fn draw_picker(frame: &mut Frame, area: Rect, p: &Picker) {
    let h = (p.entries.len() as u16 + 3).min(area.height);
    let w = area.width.min(72);
    let r = Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h };
    let rows = usize::from(h.saturating_sub(3)).max(1);
    let first = p.selected.saturating_sub(rows - 1).min(p.entries.len().saturating_sub(rows));
    let mut lines: Vec<Line> = p
        .entries
        .iter()
        .enumerate()
        .skip(first)
        .take(rows)
        .map(|(i, e)| {
            let text = format!(" {}", e.display());
            if i == p.selected {
                Line::styled(text, Style::new().add_modifier(Modifier::REVERSED))
            } else {
                Line::raw(text)
            }
        })
        .collect();
    lines.push(Line::styled(" up/down choose  Enter load  Esc close", Style::new().fg(Color::Gray)));
    let title = format!(" Open a scenario ({} of {}) ", p.selected + 1, p.entries.len());
    frame.render_widget(Clear, r);
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), r);
}

pub(super) fn draw_help(frame: &mut Frame, area: Rect) {
    let group_lines = |groups: &[(&str, &[(&str, &str)])], key_w: usize| {
        let mut lines = Vec::new();
        for (group, keys) in groups {
            lines.push(Line::styled(format!(" {group}"), Style::new().add_modifier(Modifier::BOLD)));
            for (k, what) in *keys {
                lines.push(Line::raw(format!(" {k:<key_w$} {what}")));
            }
        }
        lines
    };
    let close = Line::styled(" ?, Esc or q closes this help", Style::new().fg(Color::Gray));
    let one: usize = HELP.iter().map(|(_, k)| k.len() + 1).sum::<usize>() + 2;
    if one as u16 + 2 <= area.height {
        let mut lines = group_lines(HELP, 18);
        lines.push(Line::raw(""));
        lines.push(close);
        let h = lines.len() as u16 + 2;
        let w = 64.min(area.width);
        let r =
            Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h };
        frame.render_widget(Clear, r);
        frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(" Keys ")), r);
        return;
    }
    // Too short for one column (80 x 24): the faults beside the rest, the whole width.
    let (faults, rest): (Vec<_>, Vec<_>) = HELP.iter().copied().partition(|(g, _)| g.starts_with("Faults"));
    let mut left = group_lines(&rest, 16);
    left.push(close);
    let right = group_lines(&faults, 9);
    let h = (left.len().max(right.len()) as u16 + 2).min(area.height);
    let r = Rect { x: area.x, y: area.y + (area.height - h) / 2, width: area.width, height: h };
    frame.render_widget(Clear, r);
    let block = Block::bordered().title(" Keys ");
    let inner = block.inner(r);
    frame.render_widget(block, r);
    let [a, b] = Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(inner);
    frame.render_widget(Paragraph::new(left), a);
    frame.render_widget(Paragraph::new(right), b);
}
