//! The side panels: mechanics, health (verdict, monitor, k-NN, identification, class strip),
//! alarms, faults in force and the event log.

use crate::dashboard::app::App;
use crate::dashboard::live::CLASS_HISTORY;
use crate::health::class::HealthClass;
use crate::health::monitor::{self, Detector};
use crate::health::unit_monitor::UnitMonitor;
use crate::twin::alarms::AlarmKind;
use crate::units::MM_PER_M;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph, Wrap};

pub(super) fn draw_mechanics(frame: &mut Frame, app: &App, area: Rect) {
    let s = app.last();
    let c = app.twin().condition();
    // What faults change first, so that a narrow screen keeps it.
    let text = format!(
        "eta {:.0} %  jam {:.2}/{:.2}  angles {:.1}/{:.1} deg  nut {:.1} mm  friction {:.2} N m  load {:.2} N m",
        c.efficiency * 100.0,
        c.jam_nut,
        c.jam_screw,
        c.contact_angle_nut_rad.to_degrees(),
        c.contact_angle_screw_rad.to_degrees(),
        app.plots().position.last().map_or(0.0, |p| p.1 * MM_PER_M),
        s.friction_torque_nm,
        s.load_torque_nm,
    );
    frame.render_widget(
        Paragraph::new(text).wrap(Wrap { trim: true }).block(Block::bordered().title(" Mechanics ")),
        area,
    );
}

pub(super) fn draw_health(frame: &mut Frame, app: &App, area: Rect) {
    let h = app.health();
    let m = app.monitor();
    let v = app.verdict();
    let worst = v.classes.worst();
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
            Style::new().fg(Color::Black).bg(class_colour(worst)).add_modifier(Modifier::BOLD),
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
    lines.push(Line::raw(format!(" resid {resid}  z {z} / {:.0}", monitor::Z_EXCESS)));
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
    let eta = h.efficiency_est_pct.map_or_else(|| "-".to_string(), |e| format!("{e:.0} %"));
    let narrow = area.width < 46;
    let friction = match (h.friction, h.friction_reason, h.efficiency_reason) {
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
    let cell =
        |c: Option<HealthClass>| Span::styled(c.map_or("·", |_| "█"), Style::new().fg(class_colour(c)));
    let history: Vec<Option<HealthClass>> = app.class_history().copied().collect();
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

pub(super) fn draw_alarms(frame: &mut Frame, app: &App, area: Rect, per_row: usize) {
    let width = (area.width.saturating_sub(2) as usize / per_row).max(1);
    let cell = |k: AlarmKind| {
        let label = if k.label().len() + 3 > width { k.short_label() } else { k.label() };
        if app.alarm(k) {
            let text = format!(" ■ {}", label.to_uppercase());
            Span::styled(format!("{text:<width$}"), Style::new().fg(Color::Red).add_modifier(Modifier::BOLD))
        } else {
            let text = format!(" · {label}");
            Span::styled(format!("{text:<width$}"), Style::new().fg(Color::DarkGray))
        }
    };
    let lines: Vec<Line> = AlarmKind::ALL
        .chunks(per_row)
        .map(|row| Line::from(row.iter().map(|&k| cell(k)).collect::<Vec<_>>()))
        .collect();
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(" Alarms ")), area);
}

/// The faults in force or scheduled, in cycle time: (what, from s, until s).
pub(super) fn active_faults(app: &App) -> Vec<(String, f64, Option<f64>)> {
    let t = app.twin().time_s();
    app.twin()
        .faults()
        .iter()
        .filter(|f| f.until_s.is_none_or(|u| u + f.ramp_s > t))
        .map(|f| (f.kind.short(), f.at_s, f.until_s))
        .collect()
}

pub(super) fn draw_faults(frame: &mut Frame, faults: &[(String, f64, Option<f64>)], area: Rect) {
    let rows = area.height.saturating_sub(2) as usize;
    let mut lines: Vec<Line> = faults
        .iter()
        .rev()
        .take(rows)
        .map(|(what, from, until)| {
            let span = match until {
                Some(u) => format!("{from:.1}-{u:.1} s"),
                None => format!("from {from:.1} s"),
            };
            Line::raw(format!(" {what}  {span}"))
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

pub(super) fn draw_log(frame: &mut Frame, app: &App, area: Rect) {
    let rows = area.height.saturating_sub(2) as usize;
    let back = app.log_scroll();
    let mut lines: Vec<Line> =
        app.events().rev().skip(back).take(rows).map(|e| Line::raw(e.trim_start().to_string())).collect();
    lines.reverse();
    let title =
        if back > 0 { format!(" Events ({back} newer below; End follows) ") } else { " Events ".to_string() };
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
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
            (word, Color::Yellow)
        }
        (Some(v), None) => (v.classes.label(), class_colour(v.classes.worst())),
        (None, None) => ("not judged yet".to_string(), Color::DarkGray),
    };
    Line::from(vec![Span::raw(" unit "), Span::styled(word, Style::new().fg(colour)), Span::raw(z)])
}

fn class_colour(c: Option<HealthClass>) -> Color {
    match c {
        Some(HealthClass::Healthy) => Color::Green,
        Some(HealthClass::Degrading) => Color::Yellow,
        Some(HealthClass::Faulty) => Color::Red,
        None => Color::DarkGray,
    }
}
