//! The charts: signed currents and speed against session time, with the operator's fault
//! markers, on axes with round labels.

use crate::dashboard::app::App;
use crate::dashboard::history::{Point, Ring};
use crate::units::rad_s_to_rpm;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType};

fn collect(r: &Ring<Point>) -> Vec<Point> {
    r.iter().copied().collect()
}

/// One plotted series: its title text (full and short), colour and points (none for a value
/// shown only in the title).
pub(super) struct Series {
    full: String,
    short: String,
    colour: Color,
    points: Vec<Point>,
}

impl Series {
    fn new(full: String, short: String, colour: Color, points: Vec<Point>) -> Self {
        Self { full, short, colour, points }
    }
}

/// A chart titled by its series; the first series is drawn on top.
fn draw_series(frame: &mut Frame, app: &App, area: Rect, what: &str, units: &str, series: &[Series]) {
    let legend: Vec<(String, String, Color)> =
        series.iter().map(|s| (s.full.clone(), s.short.clone(), s.colour)).collect();
    let title = legend_title(what, &legend, units, area.width);
    let drawn: Vec<(Color, Vec<Point>)> = series.iter().rev().map(|s| (s.colour, s.points.clone())).collect();
    draw_chart(frame, app, area, title, &drawn);
}

/// A chart's title that is also its legend: each series named in its own colour with its
/// newest value, then the units; a legend box would cover data. Where the title is wider than
/// the chart, the heading goes first, then the units, then each series takes its short text.
fn legend_title(what: &str, series: &[(String, String, Color)], units: &str, width: u16) -> Line<'static> {
    let build = |head: bool, unit: bool, short: bool| {
        let mut spans = vec![Span::raw(if head { format!(" {what} ") } else { " ".to_string() })];
        for (full, compact, colour) in series {
            spans.push(Span::styled(
                if short { compact.clone() } else { full.clone() },
                Style::new().fg(*colour),
            ));
            spans.push(Span::raw(" "));
        }
        if unit {
            spans.push(Span::raw(format!("({units}) ")));
        }
        Line::from(spans)
    };
    let room = usize::from(width.saturating_sub(2));
    [(true, true, false), (false, true, false), (false, false, false), (false, false, true)]
        .into_iter()
        .map(|(h, u, s)| build(h, u, s))
        .find(|l| l.width() <= room)
        .unwrap_or_else(|| build(false, false, true))
}

/// Iq with its demand iq* and Id, signed, with the fault markers: the chart a jam shows in.
pub(super) fn draw_currents(frame: &mut Frame, app: &App, area: Rect) {
    let p = app.plots();
    let last = |r: &Ring<Point>| r.last().map_or(0.0, |p| p.1);
    // A value that rounds to zero is shown as 0.000, not flickering between signs.
    let shown = |x: f64| if x.abs() < 5e-4 { 0.0 } else { x };
    let (iq, iq_ref, id) = (shown(last(&p.iq)), shown(last(&p.iq_ref)), shown(last(&p.id)));
    // Iq first, so that it draws over its demand where they coincide.
    let series = [
        Series::new(format!("Iq {iq:.3} A"), format!("Iq {iq:.2}"), IQ_COLOUR, collect(&p.iq)),
        Series::new(
            format!("iq* {iq_ref:.3} A"),
            format!("iq* {iq_ref:.2}"),
            IQ_REF_COLOUR,
            collect(&p.iq_ref),
        ),
        Series::new(format!("Id {id:.3} A"), format!("Id {id:.2}"), ID_COLOUR, collect(&p.id)),
    ];
    draw_series(frame, app, area, "Currents", "A vs s", &series);
}

/// Electrical periods the phase-current chart shows: enough to read the waveform, few enough
/// that its cycles are not braille noise.
const PHASE_PERIODS: f64 = 2.5;

/// The phase currents over the last [`PHASE_PERIODS`] electrical periods at the present speed
/// (the whole kept window at standstill).
pub(super) fn draw_phases(frame: &mut Frame, app: &App, area: Rect) {
    let p = app.plots();
    let pole_pairs = f64::from(app.twin().params().motor.pole_pairs);
    let w = app.last().speed_rad_s.abs() * pole_pairs;
    let end = p.phases.last().map_or(0.0, |x| x.0);
    let from = if w > 1.0 { end - PHASE_PERIODS * std::f64::consts::TAU / w } else { f64::NEG_INFINITY };
    let pick = |k: usize| -> Vec<Point> {
        p.phases.iter().filter(|x| x.0 >= from).map(|x| (x.0, [x.1, x.2, x.3][k])).collect()
    };
    let colours = [Color::Cyan, Color::Magenta, Color::Yellow];
    let series = ["ia", "ib", "ic"]
        .into_iter()
        .enumerate()
        .map(|(k, n)| Series::new(n.into(), n.into(), colours[k], pick(k)));
    let units = if w > 1.0 { "A vs s, last 2.5 electrical periods" } else { "A vs s" };
    draw_series(frame, app, area, "Phase currents", units, &series.collect::<Vec<_>>());
}

/// Colours of the current chart's series.
const IQ_COLOUR: Color = Color::Cyan;
const IQ_REF_COLOUR: Color = Color::Gray;
const ID_COLOUR: Color = Color::Blue;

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

fn draw_chart(
    frame: &mut Frame,
    app: &App,
    area: Rect,
    title: Line<'static>,
    series: &[(Color, Vec<Point>)],
) {
    let all = series.iter().flat_map(|s| s.1.iter());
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
    for (c, pts) in series {
        datasets.push(
            Dataset::default()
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
        .block(Block::bordered().title(title))
        .x_axis(Axis::default().bounds([x0, x1]).labels(labels(x0, x1, area.width >= 40)))
        .y_axis(Axis::default().bounds([y0, y1]).labels(labels(y0, y1, rows >= 5)));
    frame.render_widget(chart, area);
}

/// Actual speed over its demand, with the tracking error in the title.
pub(super) fn draw_speed(frame: &mut Frame, app: &App, area: Rect) {
    let s = app.last();
    let p = app.plots();
    // Under half an rpm either way prints as 0, never as "-0".
    let whole = |rpm: f64| if rpm.abs() < 0.5 { 0.0 } else { rpm };
    let (demand, actual) = (whole(rad_s_to_rpm(s.speed_ref_rad_s)), whole(rad_s_to_rpm(s.speed_rad_s)));
    let error = whole(rad_s_to_rpm(s.speed_ref_rad_s - s.speed_rad_s));
    let series = [
        Series::new(
            format!("actual {actual:.0} rpm"),
            format!("act {actual:.0}"),
            SPEED_COLOUR,
            collect(&p.speed),
        ),
        Series::new(
            format!("demand {demand:.0} rpm"),
            format!("dem {demand:.0}"),
            DEMAND_COLOUR,
            collect(&p.speed_ref),
        ),
        Series::new(format!("error {error:+.0} rpm"), format!("err {error:+.0}"), Color::Reset, Vec::new()),
    ];
    draw_series(frame, app, area, "Speed", "rpm vs s", &series);
}

/// Colours of the speed chart's series.
const DEMAND_COLOUR: Color = Color::Gray;
const SPEED_COLOUR: Color = Color::Green;
