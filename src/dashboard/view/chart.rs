//! The charts: signed currents and speed against session time, with the operator's fault
//! markers, on axes with round labels.

use crate::dashboard::app::App;
use crate::dashboard::history::{Point, Ring};
use crate::units::rad_s_to_rpm;
use ratatui::Frame;
use ratatui::layout::{Constraint, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::Span;
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType};

pub(super) fn collect(r: &Ring<Point>) -> Vec<Point> {
    r.iter().copied().collect()
}

pub(super) fn draw_currents(frame: &mut Frame, app: &App, area: Rect) {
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

pub(super) fn draw_chart(
    frame: &mut Frame,
    app: &App,
    area: Rect,
    title: &str,
    series: &[(&str, Color, Vec<Point>)],
) {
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

pub(super) fn speed_title(app: &App) -> String {
    let s = app.last();
    let err = rad_s_to_rpm(s.speed_ref_rad_s - s.speed_rad_s);
    format!(
        " Speed {:.0} rpm, error {:+.0} rpm (rpm vs s) ",
        rad_s_to_rpm(s.speed_rad_s),
        if err.abs() < 0.5 { 0.0 } else { err }
    )
}
