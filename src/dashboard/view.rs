//! Drawing the dashboard from its state; nothing here changes the state. The layout, status
//! line and footer are here; the charts, the side panels and the overlays have files of their own.

mod chart;
mod overlays;
mod panels;

use super::app::{App, Pace, SPEEDS};
use super::command::ProfileChoice;
use super::keys::FOOTER;
use crate::twin::alarms::ALARMS;
use chart::{collect, draw_chart, draw_currents, speed_title};
use overlays::{draw_help, draw_picker};
use panels::{active_faults, draw_alarms, draw_faults, draw_health, draw_log, draw_mechanics};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout};
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::{Paragraph, Wrap};

/// Rows of the alarm panel with one alarm a row, and two a row (under 30 terminal rows, so that
/// the event log keeps a few lines), borders included.
const ALARM_ROWS: (u16, u16) = (ALARMS as u16 + 2, (ALARMS as u16).div_ceil(2) + 2);

/// Smallest terminal the layout fits.
pub const MIN_SIZE: (u16, u16) = (80, 24);

/// Draws the whole screen.
pub fn draw(frame: &mut Frame, app: &App) {
    let area = frame.area();
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        let msg = format!(
            "Terminal too small: {}x{}, the dashboard needs {}x{}.\nEnlarge the window, or press q to quit.",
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
    // Under 30 rows the phase waveforms would get two rows each, too few to read: the space
    // goes to the currents and the speed instead.
    let roomy = area.height >= 30;
    let (currents_rows, phase_rows) = if roomy {
        (Constraint::Length(7), Constraint::Percentage(50))
    } else {
        (Constraint::Percentage(50), Constraint::Length(0))
    };
    let [currents, phases, speed, mech] =
        // The mechanics line wraps onto a second row where the left column is narrow.
        Layout::vertical([currents_rows, phase_rows, Constraint::Percentage(50), Constraint::Length(if left.width < 100 { 4 } else { 3 })])
            .areas(left);
    let faults = active_faults(app);
    let alarm_rows = if roomy { ALARM_ROWS.0 } else { ALARM_ROWS.1 };
    // The faults take what the health panel (10 or 11), the alarms and 3 rows of log leave: the
    // health panel's strip is its last line and must not be squeezed out.
    // A unit model takes one more line of the health panel.
    let health_rows = 10 + u16::from(app.unit().is_some());
    let spare = right.height.saturating_sub(health_rows + alarm_rows + 3).max(3);
    let fault_rows = ((faults.len().clamp(1, if roomy { 8 } else { 3 }) + 2) as u16).min(spare);
    let [health, alarms, fault_area, log] = Layout::vertical([
        Constraint::Length(health_rows),
        Constraint::Length(alarm_rows),
        Constraint::Length(fault_rows),
        Constraint::Min(3),
    ])
    .areas(right);

    draw_currents(frame, app, currents);
    if roomy {
        draw_chart(
            frame,
            app,
            phases,
            " Phase currents (A vs s) ",
            &[
                ("ia", Color::Cyan, app.plots().phases.iter().map(|p| (p.0, p.1)).collect()),
                ("ib", Color::Magenta, app.plots().phases.iter().map(|p| (p.0, p.2)).collect()),
                ("ic", Color::Yellow, app.plots().phases.iter().map(|p| (p.0, p.3)).collect()),
            ],
        );
    }
    draw_chart(
        frame,
        app,
        speed,
        &speed_title(app),
        &[
            ("demand", Color::Gray, collect(&app.plots().speed_ref)),
            ("actual", Color::Green, collect(&app.plots().speed)),
        ],
    );
    draw_mechanics(frame, app, mech);
    draw_health(frame, app, health);
    draw_alarms(frame, app, alarms, if roomy { 1 } else { 2 });
    draw_faults(frame, &faults, fault_area);
    draw_log(frame, app, log);
    // The status bar is the alarm banner while any alarm is up: red until acknowledged.
    let mut up = app.alarms_up().peekable();
    let bar = match up.peek() {
        None => Style::new().bg(Color::Blue).fg(Color::White),
        Some(_) if app.alarms_up().all(|(_, acked)| acked) => Style::new().bg(Color::Yellow).fg(Color::Black),
        Some(_) => Style::new().bg(Color::Red).fg(Color::White).add_modifier(Modifier::BOLD),
    };
    frame.render_widget(Paragraph::new(status_line(app, status.width)).style(bar), status);
    frame
        .render_widget(Paragraph::new(fit(FOOTER, footer.width)).style(Style::new().fg(Color::Gray)), footer);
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
        (0, vec![format!("{state} {pace}")]),
        (6, vec![format!("achieved {:.1}x", app.stats.realtime_factor)]),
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
/// their order, as many as fit.
fn fit(footer: &str, width: u16) -> String {
    let hints: Vec<&str> = footer.split("  ").map(str::trim).filter(|h| !h.is_empty()).collect();
    let essential = |h: &str| h.starts_with('?') || h.starts_with("q ");
    let mut used = hints.iter().filter(|h| essential(h)).map(|h| h.chars().count() + 2).sum::<usize>() + 1;
    let mut out = Vec::new();
    for h in &hints {
        if essential(h) {
            continue;
        }
        if used + h.chars().count() + 2 > width as usize {
            break;
        }
        used += h.chars().count() + 2;
        out.push(*h);
    }
    out.extend(hints.iter().filter(|h| essential(h)));
    format!(" {}", out.join("  "))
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
