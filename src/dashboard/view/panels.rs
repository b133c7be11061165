//! The side panels: mechanics, health (verdict, monitor, k-NN, identification, class strip),
//! alarms, faults in force and the event log.

use crate::dashboard::app::App;
use crate::dashboard::shown::CLASS_HISTORY;
use crate::health::features::class::HealthClass;
use crate::health::monitor::detectors::{self, Detector};
use crate::health::monitor::verdict::ClassSet;
use crate::health::unit::monitor::UnitMonitor;
use crate::twin::alarms::AlarmKind;
use crate::twin::fault_states::FaultState;
use crate::units::MM_PER_M;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

/// The Mechanics panel's text rows in a panel `width` columns wide (borders included).
pub(super) fn mechanics_lines(app: &App, width: u16) -> Vec<String> {
    let s = app.last();
    let c = &app.twin().scheduled_condition();
    let screw = &app.twin().params().ballscrew;
    let nut_m = app.plots().position.last().map_or(0.0, |p| p.1);
    // Without end stops the paper's cycle runs the nut far past the stroke: say so.
    let past = if !screw.end_stops && !(0.0..=screw.length_m).contains(&nut_m) {
        " past stroke".to_string()
    } else {
        String::new()
    };
    // What faults change first, so that a narrow screen keeps it; a line breaks between
    // items, never inside one.
    let items = [
        format!("eta {:.0} %", c.efficiency * 100.0),
        format!("jam {:.2}/{:.2}", c.jam_nut, c.jam_screw),
        format!(
            "angles {:.1}/{:.1} deg",
            c.contact_angle_nut_rad.to_degrees(),
            c.contact_angle_screw_rad.to_degrees()
        ),
        format!("friction {:.2} N m", s.friction_torque_nm),
        format!("load {:.2} N m", s.load_torque_nm),
        format!("nut {:.1} mm{past}", nut_m * MM_PER_M),
    ];
    let width = usize::from(width.saturating_sub(3));
    let mut lines: Vec<String> = vec![String::new()];
    for item in items {
        let row = lines.last_mut().expect("a row");
        if row.is_empty() {
            row.push_str(&item);
        } else if row.chars().count() + 2 + item.chars().count() <= width {
            row.push_str("  ");
            row.push_str(&item);
        } else {
            lines.push(item);
        }
    }
    lines
}

/// The Mechanics panel with its rows from [`mechanics_lines`] at the panel's width.
pub(super) fn draw_mechanics(frame: &mut Frame, lines: Vec<String>, area: Rect) {
    let lines: Vec<Line> = lines.into_iter().map(|l| Line::raw(format!(" {l}"))).collect();
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(" Mechanics ")), area);
}

pub(super) fn draw_health(frame: &mut Frame, app: &App, area: Rect) {
    let h = app.health();
    let m = app.monitor();
    let v = app.verdict();
    let mut lines = Vec::new();
    let name = match v.classes.single() {
        _ if v.classes.is_empty() => "- (not judged)".to_string(),
        Some(c) => c.to_string().to_uppercase(),
        // Two or three classes current cannot tell apart: in full when they fit beside the
        // confidence, else as letters.
        None if v.classes.label().len() + 8 <= area.width.saturating_sub(2) as usize => {
            v.classes.label().to_uppercase()
        }
        None => format!("{} NOT SEPARABLE", v.classes.letters()),
    };
    lines.push(Line::from(vec![
        Span::styled(
            format!(" {name} "),
            Style::new().fg(Color::Black).bg(verdict_colour(v.classes)).add_modifier(Modifier::BOLD),
        ),
        Span::raw(if v.classes.is_empty() {
            String::new()
        } else {
            format!(" {:.0} %", 100.0 * v.confidence)
        }),
    ]));
    lines.push(Line::styled(format!(" {}", v.reason.short()), Style::new().fg(Color::Gray)));
    let dash = || "-".to_string();
    let resid = m.residual_a.map_or_else(dash, |r| format!("{r:+.2} A"));
    let z = m.z.map_or_else(dash, |z| format!("{z:.1}"));
    lines.push(Line::raw(format!(" resid {resid}  z {z} / {:.0}", detectors::Z_EXCESS)));
    let eta = m.efficiency_eq_pct.map_or_else(dash, |e| format!("{e:.0} %"));
    let jam = m.jam_severity.map_or_else(dash, |j| format!("{j:.2}"));
    lines.push(Line::raw(format!(" eta~ {eta}  jam~ {jam}")));
    let mut det = vec![Span::raw(" ")];
    for d in Detector::ALL {
        let style = if m.detector(d) {
            Style::new().fg(Color::Red).add_modifier(Modifier::BOLD)
        } else {
            Style::new().fg(Color::DarkGray)
        };
        det.push(Span::styled(d.short(), style));
        det.push(Span::raw(" "));
    }
    lines.push(Line::from(det));
    let knn = match h.prediction {
        Some(p) => format!(
            " k-NN {} {:.0} %{}",
            p.class,
            100.0 * p.shares()[p.class.index()],
            if h.outside_training { " (outside data)" } else { "" }
        ),
        None => " k-NN - (not steady)".to_string(),
    };
    lines.push(Line::raw(knn));
    // A value the data do not determine is shown as "-", with why, never as a number.
    let id = &h.identification;
    let eta = id.efficiency_est_pct.map_or_else(|| "-".to_string(), |e| format!("{e:.0} %"));
    let narrow = area.width < 46;
    let friction = match (id.friction, id.friction_reason, id.efficiency_reason) {
        // Narrow, the efficiency is left to the monitor's eta~ above.
        (Some(f), _, _) if narrow => {
            format!(" b {:.4} Nms/rad  Fc {:.2} Nm", f.viscous_nm_s_per_rad, f.coulomb_nm)
        }
        (Some(f), _, None) => {
            format!(" b {:.4} N m s/rad  Fc {:.2} N m  eta {eta}", f.viscous_nm_s_per_rad, f.coulomb_nm)
        }
        (Some(f), _, Some(why)) => {
            format!(
                " b {:.4} N m s/rad  Fc {:.2} N m  eta - ({})",
                f.viscous_nm_s_per_rad,
                f.coulomb_nm,
                why.short()
            )
        }
        (None, why, _) => format!(" b -  Fc -  eta -  ({})", why.map_or("identifying", |w| w.short())),
    };
    lines.push(Line::raw(friction));
    if let Some((u, _)) = app.unit() {
        lines.push(unit_line(u, usize::from(area.width.saturating_sub(2))));
    }
    // The newest entries that fit, then the whole session's worst classes beside them.
    let inner = usize::from(area.width.saturating_sub(2));
    let recent_cells = CLASS_HISTORY.min(inner.saturating_sub(8) / 2).max(1);
    let cell = |c: ClassSet| Span::styled(verdict_glyph(c), Style::new().fg(verdict_colour(c)));
    let history: Vec<ClassSet> = app.class_history().copied().collect();
    let recent = &history[history.len().saturating_sub(recent_cells)..];
    let mut strip_line = vec![Span::raw(" ")];
    strip_line.extend(recent.iter().map(|&c| cell(c)));
    strip_line.push(Span::styled(" | all ", Style::new().fg(Color::DarkGray)));
    let session_cells = inner.saturating_sub(recent_cells + 8);
    strip_line.extend(app.session_trend().cells(session_cells).into_iter().map(cell));
    lines.push(Line::from(strip_line));
    let title = format!(" Health (last {} s | session) ", recent_cells / 2);
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
}

/// The alarm panel: every alarm, one a row; `compact`, only those up, two a row (" none up"
/// when none is).
pub(super) fn draw_alarms(frame: &mut Frame, app: &App, area: Rect, compact: bool) {
    let per_row = if compact { 2 } else { 1 };
    let width = (area.width.saturating_sub(2) as usize / per_row).max(1);
    let cell = |k: AlarmKind| {
        let label = if k.label().len() + 3 > width { k.short_label() } else { k.label() };
        if app.alarm(k) {
            let text = format!(" \u{25a0} {}", label.to_uppercase());
            Span::styled(format!("{text:<width$}"), Style::new().fg(Color::Red).add_modifier(Modifier::BOLD))
        } else {
            let text = format!(" \u{b7} {label}");
            Span::styled(format!("{text:<width$}"), Style::new().fg(Color::DarkGray))
        }
    };
    let shown: Vec<AlarmKind> = AlarmKind::ALL.into_iter().filter(|&k| !compact || app.alarm(k)).collect();
    let mut lines: Vec<Line> = shown
        .chunks(per_row)
        .map(|row| Line::from(row.iter().map(|&k| cell(k)).collect::<Vec<_>>()))
        .collect();
    if lines.is_empty() {
        lines.push(Line::styled(" none up", Style::new().fg(Color::DarkGray)));
    }
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(" Alarms ")), area);
}

/// The Faults panel: the state per kind in force and when it last changed, then what is
/// scheduled; the newest rows when they do not all fit.
pub(super) fn draw_faults(frame: &mut Frame, faults: &[FaultState], area: Rect) {
    let rows = area.height.saturating_sub(2) as usize;
    let mut lines: Vec<Line> = faults
        .iter()
        .rev()
        .take(rows)
        .map(|f| {
            let when = match (f.scheduled, f.until_s) {
                (true, _) => format!("at {:.1} s", f.changed_s),
                (false, Some(u)) => format!("{:.1}-{u:.1} s", f.changed_s),
                (false, None) => format!("since {:.1} s", f.changed_s),
            };
            let style = if f.scheduled { Style::new().fg(Color::DarkGray) } else { Style::new() };
            Line::styled(format!(" {}  {when}", f.what), style)
        })
        .collect();
    lines.reverse();
    if lines.is_empty() {
        lines.push(Line::styled(" none", Style::new().fg(Color::DarkGray)));
    }
    let title = if faults.len() > rows {
        format!(" Faults ({}, newest shown) ", faults.len())
    } else {
        " Faults ".to_string()
    };
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
}

/// The event log, newest last, each event wrapped whole onto as many rows as it needs (its
/// continuation indented), so that no value or file name is cut. Scrolled back, the view stops
/// where the oldest event reaches the top.
pub(super) fn draw_log(frame: &mut Frame, app: &App, area: Rect) {
    let rows = usize::from(area.height.saturating_sub(2));
    // A column of margin inside the border, as the other panels have.
    let width = usize::from(area.width.saturating_sub(3)).max(8);
    let events: Vec<&str> = app.events().map(|e| e.trim_start()).collect();
    // Scrolled back, the view may start at most this many events back: where the oldest events
    // just fill the rows (only wrapped when scrolled, so following costs nothing per frame).
    let back = match app.log_scroll() {
        0 => 0,
        asked => {
            let mut used = 0;
            let fit_from_oldest = events
                .iter()
                .take_while(|e| {
                    used += wrap(e, width).len();
                    used <= rows
                })
                .count();
            asked.min(events.len().saturating_sub(fit_from_oldest.max(1)))
        }
    };
    let mut lines: Vec<Line> = Vec::new();
    let mut cut = false;
    for e in events.iter().rev().skip(back) {
        let mut wrapped = wrap(e, width);
        if lines.len() + wrapped.len() > rows {
            if !lines.is_empty() {
                break;
            }
            // Taller than the panel: its head, with its time, and a mark that more follows.
            wrapped.truncate(rows);
            if let Some(last) = wrapped.last_mut() {
                // The mark must show, so it takes the row's last columns if need be.
                while last.chars().count() + 2 > width {
                    last.pop();
                }
                last.push_str(" \u{2026}");
            }
            cut = true;
        }
        lines.extend(wrapped.into_iter().rev().map(|r| Line::raw(format!(" {r}"))));
    }
    lines.reverse();
    let title = match (back, cut) {
        (0, false) => " Events ".to_string(),
        (0, true) => " Events (L shows all) ".to_string(),
        _ => format!(" Events ({back} newer below; End follows) "),
    };
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
}

/// `text` in rows of at most `width` characters, broken between words where it can be; rows
/// after the first indented by two.
pub(super) fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut rows = vec![String::new()];
    for word in text.split(' ') {
        let len = rows.last().expect("a row").chars().count();
        // Nothing on the row yet (a continuation row starts with its indent).
        let fresh = len == if rows.len() > 1 { 2 } else { 0 };
        if !fresh && len + 1 + word.chars().count() > width {
            rows.push("  ".to_string());
        } else if !fresh {
            rows.last_mut().expect("a row").push(' ');
        }
        push_hard(&mut rows, word, width);
    }
    rows
}

/// Appends `word` to the last row, continuing on new indented rows where it is longer than the
/// row has room for (`width` above 2).
fn push_hard(rows: &mut Vec<String>, word: &str, width: usize) {
    for ch in word.chars() {
        if rows.last().expect("a row").chars().count() >= width {
            rows.push("  ".to_string());
        }
        rows.last_mut().expect("a row").push(ch);
    }
}

/// The fitted unit model's word in `width` columns: its verdict and z, or why there is none.
fn unit_line(u: &UnitMonitor, width: usize) -> Line<'static> {
    let z = u.latest_z().map_or_else(String::new, |z| format!("  z {z:+.1}"));
    let (word, colour) = match (u.verdict(), u.unmatched()) {
        (_, Some(_)) => ("does not match".to_string(), Color::Yellow),
        // Red only for Faulty alone: "Degrading or Faulty" is a flag, not a diagnosis.
        (Some(v), None) if v.classes.single().is_none() => {
            let label = v.classes.label();
            let word = if label.len() + z.len() + 6 <= width { label } else { v.classes.letters() };
            (word, AMBIGUOUS)
        }
        (Some(v), None) => (v.classes.label(), class_colour(v.classes.worst())),
        (None, None) => ("not judged yet".to_string(), Color::DarkGray),
    };
    Line::from(vec![Span::raw(" unit "), Span::styled(word, Style::new().fg(colour)), Span::raw(z)])
}

/// Amber: a verdict naming more than one class, which current cannot tell apart. Never red:
/// red is for Faulty alone (and for a raised alarm).
pub(super) const AMBIGUOUS: Color = Color::Indexed(214);

/// The colour of a verdict: its class's when it names one, amber when it names several.
pub(super) fn verdict_colour(c: ClassSet) -> Color {
    match c.single() {
        Some(one) => class_colour(Some(one)),
        None if c.is_empty() => class_colour(None),
        None => AMBIGUOUS,
    }
}

/// A strip cell: solid for one class, shaded for a set, a dot when not judged, so that the
/// strip reads the same without colour.
fn verdict_glyph(c: ClassSet) -> &'static str {
    match c.single() {
        Some(_) => "█",
        None if c.is_empty() => "·",
        None => "▒",
    }
}

fn class_colour(c: Option<HealthClass>) -> Color {
    match c {
        Some(HealthClass::Healthy) => Color::Green,
        Some(HealthClass::Degrading) => Color::Yellow,
        Some(HealthClass::Faulty) => Color::Red,
        None => Color::DarkGray,
    }
}

#[cfg(test)]
mod tests {
    use super::wrap;

    #[test]
    fn wrapping_keeps_every_character_and_breaks_between_words() {
        let text = "  12.500 s  inject gust: load factor x1.2 (the paper's gust) into snapshot-0012.500s.csv";
        for width in [8, 20, 37, 200] {
            let rows = wrap(text, width);
            assert!(rows.iter().all(|r| r.chars().count() <= width), "{width}: {rows:?}");
            // The text comes back when the continuation indents are taken out.
            let joined: String = rows
                .iter()
                .enumerate()
                .map(|(i, r)| if i == 0 { r.clone() } else { format!(" {}", &r[2..]) })
                .collect();
            let squash = |s: &str| s.split_whitespace().collect::<Vec<_>>().join(" ");
            if width >= 30 {
                assert_eq!(squash(&joined), squash(text), "{width}: {rows:?}");
            }
            assert!(rows.iter().any(|r| r.contains("x1.2")) || width < 20, "{width}: {rows:?}");
        }
        assert_eq!(wrap("short", 20), vec!["short".to_string()]);
        assert_eq!(wrap("aaaa bbbb", 6), vec!["aaaa".to_string(), "  bbbb".to_string()]);
    }
}
