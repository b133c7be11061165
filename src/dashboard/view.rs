//! Drawing the dashboard from its state; nothing here changes the state.

use super::app::{App, CLASS_HISTORY, Pace, ProfileChoice, SPEEDS};
use super::history::{Point, Ring};
use super::keys::{FOOTER, HELP};
use crate::analysis::alarms::AlarmKind;
use crate::health::class::HealthClass;
use crate::health::monitor::{self, Detector};
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Clear, Dataset, GraphType, Paragraph, Wrap};

/// Rows of the alarm panel with one alarm a row, and two a row (under 30 terminal rows, so that
/// the event log keeps a few lines), borders included.
const ALARM_ROWS: (u16, u16) =
    (crate::analysis::alarms::ALARMS as u16 + 2, (crate::analysis::alarms::ALARMS as u16).div_ceil(2) + 2);

/// Smallest terminal the layout fits.
pub const MIN_SIZE: (u16, u16) = (80, 24);

fn class_colour(c: Option<HealthClass>) -> Color {
    match c {
        Some(HealthClass::Healthy) => Color::Green,
        Some(HealthClass::Degrading) => Color::Yellow,
        Some(HealthClass::Faulty) => Color::Red,
        None => Color::DarkGray,
    }
}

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
    // The faults take what the health panel (10), the alarms and 3 rows of log leave: the
    // health panel's strip is its last line and must not be squeezed out.
    let spare = right.height.saturating_sub(10 + alarm_rows + 3).max(3);
    let fault_rows = ((faults.len().clamp(1, if roomy { 8 } else { 3 }) + 2) as u16).min(spare);
    let [health, alarms, fault_area, log] = Layout::vertical([
        Constraint::Length(10),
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

/// The scenario picker: a window of the list around the selection, which is highlighted.
fn draw_picker(frame: &mut Frame, area: Rect, p: &super::picker::Picker) {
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

fn collect(r: &Ring<Point>) -> Vec<Point> {
    r.iter().copied().collect()
}

fn draw_currents(frame: &mut Frame, app: &App, area: Rect) {
    let iq = app.plots().iq.last().map_or(0.0, |p| p.1);
    let id = app.plots().id.last().map_or(0.0, |p| p.1);
    // A value that rounds to zero is shown as 0.000, not flickering between signs.
    let shown = |x: f64| if x.abs() < 5e-4 { 0.0 } else { x };
    let title = format!(" Iq {:7.3} A  Id {:6.3} A  (A vs s) ", shown(iq), shown(id));
    draw_chart(
        frame,
        app,
        area,
        &title,
        &[("iq", Color::Cyan, collect(&app.plots().iq)), ("id", Color::Blue, collect(&app.plots().id))],
    );
}

/// Axis bounds on a 1-2-5 grid that cover [lo, hi] in an even number of steps, so that the
/// three labels (ends and middle) all fall on round values.
pub fn nice_bounds(lo: f64, hi: f64) -> (f64, f64) {
    let span = (hi - lo).max(1e-9);
    let raw = span / 4.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let a = (lo / step).floor();
    let mut b = (hi / step).ceil();
    if b <= a {
        b = a + 1.0;
    }
    if (b - a) as i64 % 2 == 1 {
        b += 1.0;
    }
    (a * step, b * step)
}

fn draw_chart(frame: &mut Frame, app: &App, area: Rect, title: &str, series: &[(&str, Color, Vec<Point>)]) {
    let all = series.iter().flat_map(|s| s.2.iter());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, -1.0, 1.0);
    }
    let (y0, y1) = nice_bounds(y0.min(0.0).min(y1 - 0.5), y1.max(0.0).max(y0 + 0.5));
    let x1 = x1.max(x0 + 1e-3);
    let mut datasets: Vec<Dataset> = Vec::new();
    // The zero line first, so the signals draw over it.
    let zero = [(x0, 0.0), (x1, 0.0)];
    datasets.push(
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(Style::new().fg(Color::DarkGray))
            .data(&zero),
    );
    // Fault markers: a vertical line at each injection (red) and clearing (green) in view.
    let marks: Vec<([(f64, f64); 2], bool)> = app
        .markers()
        .filter(|(t, _)| *t >= x0 && *t <= x1)
        .map(|&(t, inj)| ([(t, y0), (t, y1)], inj))
        .collect();
    for (line, inj) in &marks {
        let c = if *inj { Color::Red } else { Color::Green };
        datasets.push(
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(c))
                .data(line),
        );
    }
    for (name, c, pts) in series {
        datasets.push(
            Dataset::default()
                .name(*name)
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(*c))
                .data(pts),
        );
    }
    // Three labels (ends and middle) where the axis has room, else only the ends; enough
    // decimals to tell the labels apart.
    let labels = |a: f64, b: f64, room: bool| {
        let digits = match b - a {
            d if d >= 20.0 => 0,
            d if d >= 2.0 => 1,
            d if d >= 0.2 => 2,
            _ => 3,
        };
        let m = 0.5 * (a + b);
        let mut v = vec![Span::raw(format!("{a:.digits$}"))];
        if room {
            v.push(Span::raw(format!("{m:.digits$}")));
        }
        v.push(Span::raw(format!("{b:.digits$}")));
        v
    };
    let rows = area.height.saturating_sub(3);
    let chart = Chart::new(datasets)
        .block(Block::bordered().title(title.to_string()))
        .legend_position(Some(ratatui::widgets::LegendPosition::TopLeft))
        .hidden_legend_constraints((Constraint::Percentage(50), Constraint::Percentage(60)))
        .x_axis(Axis::default().bounds([x0, x1]).labels(labels(x0, x1, area.width >= 40)))
        .y_axis(Axis::default().bounds([y0, y1]).labels(labels(y0, y1, rows >= 5)));
    frame.render_widget(chart, area);
}

fn speed_title(app: &App) -> String {
    let s = app.last();
    let rpm = 30.0 / std::f64::consts::PI;
    let err = (s.speed_ref_rad_s - s.speed_rad_s) * rpm;
    format!(
        " Speed {:.0} rpm, error {:+.0} rpm (rpm vs s) ",
        s.speed_rad_s * rpm,
        if err.abs() < 0.5 { 0.0 } else { err }
    )
}

fn draw_mechanics(frame: &mut Frame, app: &App, area: Rect) {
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
        app.plots().position.last().map_or(0.0, |p| p.1),
        s.friction_torque_nm,
        s.load_torque_nm,
    );
    frame.render_widget(
        Paragraph::new(text).wrap(Wrap { trim: true }).block(Block::bordered().title(" Mechanics ")),
        area,
    );
}

fn draw_health(frame: &mut Frame, app: &App, area: Rect) {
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

fn draw_alarms(frame: &mut Frame, app: &App, area: Rect, per_row: usize) {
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
fn active_faults(app: &App) -> Vec<(String, f64, Option<f64>)> {
    let t = app.twin().time_s();
    app.twin()
        .faults()
        .iter()
        .filter(|f| f.until_s.is_none_or(|u| u + f.ramp_s > t))
        .map(|f| (f.kind.short(), f.at_s, f.until_s))
        .collect()
}

fn draw_faults(frame: &mut Frame, faults: &[(String, f64, Option<f64>)], area: Rect) {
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

fn draw_log(frame: &mut Frame, app: &App, area: Rect) {
    let rows = area.height.saturating_sub(2) as usize;
    let back = app.log_scroll();
    let mut lines: Vec<Line> =
        app.events().rev().skip(back).take(rows).map(|e| Line::raw(e.trim_start().to_string())).collect();
    lines.reverse();
    let title =
        if back > 0 { format!(" Events ({back} newer below; End follows) ") } else { " Events ".to_string() };
    frame.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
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

fn draw_help(frame: &mut Frame, area: Rect) {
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
