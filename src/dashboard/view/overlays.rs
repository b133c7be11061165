//! What opens over the screen: the help with every key, and the scenario picker.

use super::style::{DOES_STYLE, KEY_STYLE};
use crate::dashboard::keys::{self, ALWAYS, Binding, HELP_OPEN, MAIN};
use crate::dashboard::picker::Picker;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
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
    lines.push(hint_line(keys::PICKER));
    let title = format!(" Open a scenario ({} of {}) ", p.selected + 1, p.entries.len());
    frame.render_widget(Clear, r);
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), r);
}

/// A mode's rows on one line: each row's keys, then what they do.
fn hint_line(rows: &[Binding]) -> Line<'static> {
    let mut spans = vec![Span::raw(" ")];
    for b in rows.iter().filter(|b| !b.keys.is_empty()) {
        spans.push(Span::styled(keys::label(b), KEY_STYLE));
        spans.push(Span::styled(format!(" {}  ", b.does), DOES_STYLE));
    }
    Line::from(spans)
}

/// The help's groups: the main table's, with the keys that act everywhere under the last.
fn help_groups() -> Vec<(&'static str, Vec<&'static Binding>)> {
    let mut groups: Vec<(&str, Vec<&Binding>)> =
        MAIN.iter().map(|g| (g.title, g.rows.iter().collect())).collect();
    if let Some(last) = groups.last_mut() {
        last.1.extend(ALWAYS.iter());
    }
    groups
}

/// What the health panel's abbreviations mean: (as shown, meaning), each meaning at most 28
/// characters so that the help's half of an 80-column screen holds it.
fn legend() -> Vec<(String, String)> {
    use crate::health::monitor::detectors::{Detector, Z_EXCESS};
    let mut rows = vec![
        ("resid".to_string(), "Iq above the model's, A".to_string()),
        ("z".to_string(), format!("resid in spreads (exc at {Z_EXCESS:.0})")),
        ("eta~ jam~".to_string(), "eff., jam the fit implies".to_string()),
    ];
    let meaning = |d: Detector| match d {
        Detector::Excess => "load over the nominal model",
        Detector::Change => "load changed, same speed",
        Detector::Jam => "jam severity reached Faulty",
        Detector::Seizure => "stalled at the limit: locked",
        Detector::Breakaway => "breakaway peak rose",
    };
    rows.extend(Detector::ALL.map(|d| (d.short().to_string(), meaning(d).to_string())));
    rows.push(("b Fc".to_string(), "viscous, Coulomb fit".to_string()));
    rows.push(("\u{2588} \u{2592} \u{b7}".to_string(), "one class, a set, not judged".to_string()));
    rows
}

fn legend_lines(key_w: usize) -> Vec<Line<'static>> {
    let mut lines = vec![Line::styled(" Health panel", Style::new().add_modifier(Modifier::BOLD))];
    for (k, what) in legend() {
        lines.push(Line::from(vec![
            Span::styled(format!(" {k:<key_w$}"), KEY_STYLE),
            Span::raw(format!(" {what}")),
        ]));
    }
    lines
}

pub(super) fn draw_help(frame: &mut Frame, area: Rect) {
    let group_lines = |groups: &[(&str, Vec<&Binding>)], key_w: usize| {
        let mut lines = Vec::new();
        for (group, rows) in groups {
            lines.push(Line::styled(format!(" {group}"), Style::new().add_modifier(Modifier::BOLD)));
            for b in rows {
                lines.push(Line::from(vec![
                    Span::styled(format!(" {:<key_w$}", keys::label(b)), KEY_STYLE),
                    Span::raw(format!(" {}", b.does)),
                ]));
            }
        }
        lines
    };
    let close = hint_line(HELP_OPEN);
    let groups = help_groups();
    let one: usize = groups.iter().map(|(_, k)| k.len() + 1).sum::<usize>() + legend().len() + 1 + 2;
    if one as u16 + 2 <= area.height {
        let mut lines = group_lines(&groups, 18);
        lines.extend(legend_lines(18));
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
    let (faults, rest): (Vec<_>, Vec<_>) = groups.into_iter().partition(|(g, _)| g.starts_with("Faults"));
    let mut left = group_lines(&rest, 13);
    left.push(close);
    let mut right = group_lines(&faults, 9);
    right.extend(legend_lines(9));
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
