//! Drawing the dashboard from its state; nothing here changes the state. The layout, status
//! line and footer are here; the charts, the side panels and the overlays have files of their own.

mod chart;
mod overlays;
mod panels;
mod style;

use super::app::{App, Pace, SPEEDS};
use super::command::ProfileChoice;
use super::keys;
use crate::twin::alarms::ALARMS;
use chart::{draw_currents, draw_phases, draw_speed};
use overlays::{draw_help, draw_picker};
use panels::{draw_alarms, draw_faults, draw_health, draw_log, draw_mechanics, mechanics_lines};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};
use style::{DOES_STYLE, KEY_STYLE};

/// Rows of the alarm panel with every alarm one a row, borders included.
const ALARM_ROWS: u16 = ALARMS as u16 + 2;

/// Smallest terminal the layout fits.
pub const MIN_SIZE: (u16, u16) = (80, 24);

/// Draws the whole screen.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        let msg = format!(
            "Terminal too small: {}x{}, the dashboard needs {}x{}.\nEnlarge the window, or press q to \
             quit. No other key acts until the dashboard is shown.",
            area.width, area.height, MIN_SIZE.0, MIN_SIZE.1
        );
        frame.render_widget(Paragraph::new(msg).wrap(Wrap { trim: true }), area);
        return;
    }
    let [main, status, footer] =
        Layout::vertical([Constraint::Min(10), Constraint::Length(1), Constraint::Length(1)]).areas(area);
    let [left, right] =
        // The side panels need about 36 columns for their lines; at 80 that is 45 %, from about
        // 100 columns on the 36 % they get anyway.
        Layout::horizontal([Constraint::Min(40), Constraint::Length((area.width * 36 / 100).max(36))]).areas(main);
    // The Iq chart is the mission's centrepiece: at least a third of the left column at every
    // size (a jam's step of under 1 A must show). Under 30 rows the phase waveforms would get
    // two rows each, too few to read: the space goes to the currents and the speed instead.
    let roomy = area.height >= 30;
    let mech_lines = mechanics_lines(app, left.width);
    let mech_rows = (mech_lines.len() as u16).clamp(1, 4) + 2;
    let charts = left.height.saturating_sub(mech_rows);
    let iq_rows = (charts * 2 / 5).max(left.height.div_ceil(3));
    let (speed_rows, phase_rows) = if roomy {
        let speed = charts.saturating_sub(iq_rows) / 2;
        (speed, charts.saturating_sub(iq_rows + speed))
    } else {
        (charts.saturating_sub(iq_rows), 0)
    };
    let [currents, phases, speed, mech] = Layout::vertical([
        Constraint::Length(iq_rows),
        Constraint::Length(phase_rows),
        Constraint::Length(speed_rows),
        Constraint::Length(mech_rows),
    ])
    .areas(left);
    let faults = app.twin().fault_states();
    // Under 30 rows the panel lists only the alarms that are up, two a row, so that the event
    // log keeps lines to read.
    let up = crate::twin::alarms::AlarmKind::ALL.into_iter().filter(|&k| app.alarm(k)).count() as u16;
    let alarm_rows = if roomy { ALARM_ROWS } else { up.div_ceil(2).max(1) + 2 };
    // The faults take what the health panel (10 or 11), the alarms and 3 rows of log leave: the
    // health panel's strip is its last line and must not be squeezed out.
    // A unit model takes one more line of the health panel.
    let health_rows = 10 + u16::from(app.unit().is_some());
    let spare = right.height.saturating_sub(health_rows + alarm_rows + 3).max(3);
    // No fault in force: no panel, and its rows go to the event log.
    let fault_rows = if faults.is_empty() {
        0
    } else {
        ((faults.len().min(if roomy { 8 } else { 3 }) + 2) as u16).min(spare)
    };
    let [health, alarms, fault_area, log] = Layout::vertical([
        Constraint::Length(health_rows),
        Constraint::Length(alarm_rows),
        Constraint::Length(fault_rows),
        Constraint::Min(3),
    ])
    .areas(right);

    draw_currents(frame, app, currents);
    if roomy {
        draw_phases(frame, app, phases);
    }
    draw_speed(frame, app, speed);
    draw_mechanics(frame, mech_lines, mech);
    draw_health(frame, app, health);
    draw_alarms(frame, app, alarms, !roomy);
    if !faults.is_empty() {
        draw_faults(frame, &faults, fault_area);
    }
    draw_log(frame, app, log);
    // The status bar is the alarm banner while any alarm is up: red until acknowledged.
    let mut up = app.alarms_up().peekable();
    let bar = match up.peek() {
        None => Style::new().bg(Color::Blue).fg(Color::White),
        Some(_) if app.alarms_up().all(|(_, acked)| acked) => Style::new().bg(Color::Yellow).fg(Color::Black),
        Some(_) => Style::new().bg(Color::Red).fg(Color::White).add_modifier(Modifier::BOLD),
    };
    frame.render_widget(Paragraph::new(status_line(app, status.width)).style(bar), status);
    let mode = app.key_mode(false);
    frame.render_widget(Paragraph::new(footer_line(&keys::footer(mode), footer.width)), footer);
    if app.log_full() {
        frame.render_widget(ratatui::widgets::Clear, main);
        draw_log(frame, app, main);
    }
    if app.help() {
        draw_help(frame, area);
    }
    if let Some(p) = app.picker() {
        draw_picker(frame, area, p);
    }
}

fn status_line(app: &App, width: u16) -> String {
    let pace = match app.pace() {
        Pace::Times(i) => format!("x{}", SPEEDS[i]),
        Pace::Max => "max".to_string(),
    };
    let state = if app.paused() { "PAUSED" } else { "running" };
    // What the machine achieves, beside the demand whenever it falls short (and always at max),
    // at the run state's priority so that no width hides it.
    let achieved = app.stats.realtime_factor;
    let short = match app.pace() {
        _ if app.paused() || achieved <= 0.0 => false,
        Pace::Times(i) => achieved < 0.95 * SPEEDS[i],
        Pace::Max => true,
    };
    let run_state =
        if short { format!("{state} {pace} (achieved {achieved:.1}x)") } else { format!("{state} {pace}") };
    let dir = if app.extending() { "extend" } else { "retract" };
    let cont = if app.continuous() { ", continuous" } else { "" };
    let profile = match app.profile() {
        ProfileChoice::Scenario => app.scenario_name().to_string(),
        ProfileChoice::Paper(rpm) => format!("paper {rpm} rpm"),
    };
    let rec = app.recording.as_deref().unwrap_or("off");
    let alarms: Vec<&str> = app.alarms_up().map(|(k, _)| k.short_label()).collect();
    // The banner in full, or counted where the list does not fit.
    let banner = if alarms.is_empty() {
        vec![]
    } else if app.alarms_up().all(|(_, acked)| acked) {
        vec![format!(" alarm (ack): {}", alarms.join(", ")), format!(" {} alarm(s) acked", alarms.len())]
    } else {
        vec![
            format!(" ALARM: {} (x ack)", alarms.join(", ").to_uppercase()),
            format!(" {} ALARM(S) (x ack)", alarms.len()),
        ]
    };
    // (priority, alternatives, longest first) in display order: time, run state and speed
    // factor and the recording are always shown, then the alarm banner, the rest as the width
    // allows.
    let freeze = match app.frozen_at_s() {
        Some(t) => (1, vec![format!("PLOTS FROZEN @ {t:.3} s (z)"), "FROZEN".to_string()]),
        None if app.freeze_armed() => (4, vec!["freeze on alarm".to_string(), "frz".to_string()]),
        None => (7, vec![]),
    };
    let parts: [(u8, Vec<String>); 9] = [
        (1, banner),
        (0, vec![format!(" t {:9.3} s", app.sim_time_s())]),
        (
            4,
            vec![format!(
                "cycle {} {dir}{cont} {:6.2}/{:.0} s",
                app.cycle(),
                app.cycle_time_s(),
                app.cycle_end_s()
            )],
        ),
        (5, vec![profile]),
        (0, vec![run_state]),
        (6, if short { vec![] } else { vec![format!("achieved {achieved:.1}x")] }),
        (3, vec![format!("{:.0} fps", app.stats.fps)]),
        (0, vec![format!("rec {rec}")]),
        freeze,
    ];
    let mut keep: [Option<usize>; 9] = [None; 9];
    let mut used = 0;
    for level in 0..=6 {
        for (i, (p, alternatives)) in parts.iter().enumerate() {
            if *p != level {
                continue;
            }
            if let Some(a) = alternatives.iter().position(|t| used + t.chars().count() + 3 <= width as usize)
            {
                keep[i] = Some(a);
                used += alternatives[a].chars().count() + 3;
            }
        }
    }
    let shown: Vec<&str> =
        parts.iter().zip(keep).filter_map(|((_, alts), k)| k.map(|a| alts[a].as_str())).collect();
    shown.join(" | ")
}

/// The footer's key hints that fit in `width`: `? help` and `q quit` first, then the others in
/// their order, as many as fit; each key styled apart from its word.
fn footer_line(hints: &[(String, &str)], width: u16) -> Line<'static> {
    let essential = |w: &str| matches!(w, "help" | "quit");
    let len = |(k, w): &(String, &str)| k.chars().count() + w.chars().count() + 3;
    let mut used = hints.iter().filter(|h| essential(h.1)).map(len).sum::<usize>() + 1;
    let mut shown: Vec<&(String, &str)> = Vec::new();
    for h in hints.iter().filter(|h| !essential(h.1)) {
        if used + len(h) > width as usize {
            break;
        }
        used += len(h);
        shown.push(h);
    }
    shown.extend(hints.iter().filter(|h| essential(h.1)));
    let mut spans = vec![Span::raw(" ")];
    for (k, w) in shown {
        spans.push(Span::styled(k.clone(), KEY_STYLE));
        spans.push(Span::styled(format!(" {w}  "), DOES_STYLE));
    }
    Line::from(spans)
}

/// The screen in `buf` as plain text, one line per row, trailing blanks trimmed (snapshots).
pub fn buffer_text(buf: &ratatui::buffer::Buffer) -> String {
    let area = buf.area;
    let mut out = String::with_capacity(usize::from(area.width + 1) * usize::from(area.height));
    for y in area.top()..area.bottom() {
        let line: String =
            (area.left()..area.right()).filter_map(|x| buf.cell((x, y))).map(|c| c.symbol()).collect();
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

/// The screen in `buf` as an SVG picture: every cell's character in its colours, on a dark
/// terminal background (the README's picture is drawn by this from the test backend).
pub fn buffer_svg(buf: &ratatui::buffer::Buffer) -> String {
    use std::fmt::Write;
    const CELL_W: f64 = 8.4;
    const CELL_H: f64 = 17.0;
    let area = buf.area;
    let (w, h) = (f64::from(area.width) * CELL_W, f64::from(area.height) * CELL_H);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.1} {h:.1}\" \
         font-family=\"'DejaVu Sans Mono', Menlo, Consolas, monospace\" font-size=\"14\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"{}\"/>\n",
        svg_colour(Color::Black, true)
    );
    for y in area.top()..area.bottom() {
        let row = f64::from(y - area.top());
        let mut x = area.left();
        while x < area.right() {
            let Some(first) = buf.cell((x, y)) else { break };
            let style = (first.fg, first.bg, first.modifier.contains(Modifier::BOLD));
            let mut text = String::new();
            let start = x;
            while x < area.right() {
                let Some(c) = buf.cell((x, y)) else { break };
                if (c.fg, c.bg, c.modifier.contains(Modifier::BOLD)) != style {
                    break;
                }
                text.push_str(c.symbol());
                x += 1;
            }
            let (x0, len) = (f64::from(start - area.left()) * CELL_W, f64::from(x - start) * CELL_W);
            if style.1 != Color::Reset {
                let _ = writeln!(
                    out,
                    "<rect x=\"{x0:.1}\" y=\"{:.1}\" width=\"{len:.1}\" height=\"{CELL_H}\" fill=\"{}\"/>",
                    row * CELL_H,
                    svg_colour(style.1, true)
                );
            }
            if text.trim().is_empty() {
                continue;
            }
            let escaped = text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
            let _ = writeln!(
                out,
                "<text x=\"{x0:.1}\" y=\"{:.1}\" textLength=\"{len:.1}\" lengthAdjust=\"spacingAndGlyphs\" \
                 xml:space=\"preserve\" fill=\"{}\"{}>{escaped}</text>",
                row * CELL_H + 13.0,
                svg_colour(style.0, false),
                if style.2 { " font-weight=\"bold\"" } else { "" }
            );
        }
    }
    out.push_str("</svg>\n");
    out
}

/// A terminal colour as the usual dark theme draws it (`background`: where Reset is the
/// background rather than the text).
fn svg_colour(c: Color, background: bool) -> String {
    let hex = match c {
        Color::Reset if background => "#1e1e1e",
        Color::Reset => "#d4d4d4",
        Color::Black => "#1e1e1e",
        Color::Red => "#e74c3c",
        Color::Green => "#2ecc71",
        Color::Yellow => "#f1c40f",
        Color::Blue => "#3b8eea",
        Color::Magenta => "#d670d6",
        Color::Cyan => "#29b8db",
        Color::Gray => "#b0b0b0",
        Color::DarkGray => "#6b6b6b",
        Color::LightRed => "#f14c4c",
        Color::LightGreen => "#23d18b",
        Color::LightYellow => "#f5f543",
        Color::LightBlue => "#3b8eea",
        Color::LightMagenta => "#d670d6",
        Color::LightCyan => "#29b8db",
        Color::White => "#f0f0f0",
        Color::Indexed(214) => "#ffaf00",
        Color::Rgb(r, g, b) => return format!("#{r:02x}{g:02x}{b:02x}"),
        Color::Indexed(_) => "#d4d4d4",
    };
    hex.to_string()
}
