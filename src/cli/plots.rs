//! SVG plots (plotters): the confusion matrix and the Figure 21-style scatter.

use crate::atomic::OutputSet;
use crate::health::classify::dataset::Row;
use crate::health::classify::protocol::{Protocol, ProtocolReport};
use crate::health::features::class::HealthClass;
use plotters::prelude::*;
use std::io::Write;
use std::path::Path;

type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// Colour of a class in every plot.
pub fn class_colour(c: HealthClass) -> RGBColor {
    match c {
        HealthClass::Healthy => RGBColor(46, 139, 87),
        HealthClass::Degrading => RGBColor(230, 145, 30),
        HealthClass::Faulty => RGBColor(200, 40, 40),
    }
}

/// Renders an SVG into a string with `draw`, then adds it to `out` as `path`.
pub fn svg(
    out: &mut OutputSet,
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<SVGBackend, plotters::coord::Shift>) -> PlotResult,
) -> PlotResult {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(root.clone())?;
        root.present()?;
    }
    out.write(path, |f| f.write_all(s.as_bytes()))?;
    Ok(())
}

/// The chart of `protocol`'s confusion matrix, in a `--plots` folder.
fn confusion_name(protocol: Protocol) -> &'static str {
    match protocol {
        Protocol::Paper => "confusion_paper.svg",
        Protocol::Improved => "confusion_improved.svg",
    }
}

/// Every file [`classification`] writes into `dir`: so that a target it would refuse is
/// refused before the (possibly long) cross-validation, not after it.
pub fn classification_files(dir: &Path) -> Vec<std::path::PathBuf> {
    let svgs = [confusion_name(Protocol::Paper), confusion_name(Protocol::Improved), "scatter.svg"];
    svgs.iter().flat_map(|n| [dir.join(n), dir.join(n).with_extension("csv")]).collect()
}

/// Writes the confusion matrix of each protocol (`confusion_paper.svg`,
/// `confusion_improved.svg`) and the Figure 21 scatter (`scatter.svg`), each with its CSV,
/// into `dir`, all renamed into place together once every one is written.
pub fn classification(dir: &Path, rows: &[Row], reports: &[&ProtocolReport]) -> PlotResult {
    let mut out = OutputSet::default();
    std::fs::create_dir_all(dir).map_err(|err| format!("cannot create {}: {err}", dir.display()))?;
    for r in reports {
        confusion(&mut out, &dir.join(confusion_name(r.protocol)), r)?;
    }
    scatter(&mut out, &dir.join("scatter.svg"), rows)?;
    Ok(out.commit()?)
}

/// The leave-one-out confusion matrix of a protocol as a 3x3 grid of counts and row
/// percentages (Figure 22), with recall per true class, precision per predicted class, and a
/// title that says the protocol, k, folds and seeds; its counts as CSV beside it.
pub fn confusion(out: &mut OutputSet, path: &Path, r: &ProtocolReport) -> PlotResult {
    let e = &r.assessment;
    out.write(&path.with_extension("csv"), |f| {
        writeln!(f, "true_class,predicted_class,count")?;
        for t in HealthClass::ALL {
            for p in HealthClass::ALL {
                writeln!(f, "{t},{p},{}", e.confusion[t.index()][p.index()])?;
            }
        }
        Ok(())
    })?;
    let (name, scaling) = match r.protocol {
        Protocol::Paper => ("Paper protocol", "raw Euclidean"),
        Protocol::Improved => ("Improved protocol", "speed-normalised discriminant"),
    };
    svg(out, path, (760, 660), |root| {
        // The feature list has a line of its own: the improved protocol's names do not
        // fit beside the title in the chart's width.
        let t1 = format!("{name}: k-NN, k = {}, {scaling}", e.k);
        let features = format!("features [{}]", r.protocol.feature_names().join(", "));
        let t2 = format!(
            "{}-fold CV over {} seeds: {:.1} +- {:.1} %; leave-one-out {:.1} % (the counts below)",
            e.folds,
            e.seeds,
            100.0 * e.accuracy,
            100.0 * e.accuracy_sd,
            100.0 * e.loo_accuracy
        );
        root.draw(&Text::new(t1, (20, 10), ("sans-serif", 17)))?;
        root.draw(&Text::new(features, (20, 32), ("sans-serif", 14)))?;
        root.draw(&Text::new(t2, (20, 52), ("sans-serif", 14)))?;
        let pct = e.confusion_pct();
        let (x0, y0, cell) = (180, 130, 140);
        root.draw(&Text::new("predicted class", (x0 + 3 * cell / 2 - 55, y0 - 50), ("sans-serif", 16)))?;
        let rotated = ("sans-serif", 16).into_font().transform(FontTransform::Rotate270);
        root.draw(&Text::new("true class", (25, y0 + 3 * cell / 2 + 35), rotated))?;
        root.draw(&Text::new("recall", (x0 + 3 * cell + 12, y0 - 25), ("sans-serif", 14)))?;
        root.draw(&Text::new("precision", (x0 - 110, y0 + 3 * cell + 14), ("sans-serif", 14)))?;
        for (i, tc) in HealthClass::ALL.iter().enumerate() {
            let yi = y0 + i as i32 * cell;
            root.draw(&Text::new(tc.to_string(), (60, yi + cell / 2 - 8), ("sans-serif", 15)))?;
            root.draw(&Text::new(
                format!("{:.1} %", 100.0 * e.recall[i]),
                (x0 + 3 * cell + 12, yi + cell / 2 - 8),
                ("sans-serif", 14),
            ))?;
            for (j, pc) in HealthClass::ALL.iter().enumerate() {
                let xj = x0 + j as i32 * cell;
                if i == 0 {
                    root.draw(&Text::new(pc.to_string(), (xj + 35, y0 - 25), ("sans-serif", 15)))?;
                    root.draw(&Text::new(
                        format!("{:.1} %", 100.0 * e.precision[j]),
                        (xj + 45, y0 + 3 * cell + 14),
                        ("sans-serif", 14),
                    ))?;
                }
                let shade = (255.0 - 2.0 * pct[i][j]).clamp(55.0, 255.0) as u8;
                let fill = if i == j { RGBColor(shade, 255, shade) } else { RGBColor(255, shade, shade) };
                root.draw(&Rectangle::new([(xj, yi), (xj + cell, yi + cell)], fill.filled()))?;
                root.draw(&Rectangle::new([(xj, yi), (xj + cell, yi + cell)], BLACK))?;
                let txt = format!("{} ({:.1}%)", e.confusion[i][j], pct[i][j]);
                root.draw(&Text::new(txt, (xj + 18, yi + cell / 2 - 8), ("sans-serif", 16)))?;
            }
        }
        Ok(())
    })
}

/// Offset in x (rpm) at which each class is drawn when the dataset holds only the paper's
/// three speeds, so that the classes stand side by side instead of on one line.
const CLASS_OFFSET_RPM: f64 = 80.0;

/// Peak steady Iq against demand speed by class (Figure 21) on a log current axis, filled
/// markers without and hollow ones with the x1.2 load, the legend outside the plot; with its
/// data as CSV beside it.
pub fn scatter(out: &mut OutputSet, path: &Path, rows: &[Row]) -> PlotResult {
    out.write(&path.with_extension("csv"), |f| {
        writeln!(f, "class,subtype,demand_rpm,peak_iq_steady_a,load_factor")?;
        for r in rows {
            let iq = r.peak_iq_steady_a.map(|v| v.to_string()).unwrap_or_default();
            let sub = serde_json::to_value(r.subtype).ok().and_then(|v| v.as_str().map(str::to_owned));
            writeln!(f, "{},{},{},{iq},{}", r.class, sub.unwrap_or_default(), r.demand_rpm, r.load_factor)?;
        }
        Ok(())
    })?;
    // Only finite, positive currents at finite speeds can stand on the axes; a hostile file may
    // hold others.
    let pts: Vec<(&Row, f64)> = rows
        .iter()
        .filter(|r| r.demand_rpm.is_finite() && r.demand_rpm.abs() < 1e6)
        .filter_map(|r| r.peak_iq_steady_a.filter(|i| i.is_finite() && *i > 0.0).map(|i| (r, i)))
        .collect();
    let discrete =
        rows.iter().all(|r| crate::health::classify::dataset::PAPER_SPEEDS_RPM.contains(&r.demand_rpm));
    let (ylo, yhi) =
        pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &(_, i)| (a.min(i), b.max(i)));
    let (ylo, yhi) = if ylo.is_finite() && ylo > 0.0 { (ylo / 1.25, yhi * 1.25) } else { (0.5, 100.0) };
    let xmax = pts.iter().map(|(r, _)| r.demand_rpm).fold(3000.0, f64::max) + 300.0;
    svg(out, path, (1000, 620), |root| {
        let (plot, legend) = root.split_horizontally(820);
        let caption = if discrete {
            format!(
                "Peak steady-state Iq by health state (classes drawn side by side: Healthy at -{0:.0}, Faulty at +{0:.0} rpm)",
                CLASS_OFFSET_RPM
            )
        } else {
            "Peak steady-state Iq by health state".to_string()
        };
        let mut chart = ChartBuilder::on(&plot)
            .caption(caption, ("sans-serif", 15))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0f64..xmax, ylo.log10()..yhi.log10())?;
        // The current axis is log10(A) drawn linearly, with ticks at 1-2-5 steps of each decade
        // (plotters' own log axis labels only some decades).
        let ticks: Vec<f64> = (-2..4)
            .flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)))
            .filter(|v| (ylo..=yhi).contains(v))
            .collect();
        chart
            .configure_mesh()
            .x_desc("demand speed (rpm)")
            .y_desc("peak Iq, largest 20 ms mean, 2 s to ramp-down (A, log scale)")
            .x_label_formatter(&|x| format!("{x:.0}"))
            .disable_y_mesh()
            .y_labels(0)
            .draw()?;
        for &t in &ticks {
            let y = t.log10();
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, y), (xmax, y)],
                RGBColor(220, 220, 220),
            )))?;
            // The label goes in the label area left of the axis, in pixels, not in the plot.
            let (px, py) = chart.backend_coord(&(0.0, y));
            let label = format!("{t}");
            let width = 7 * label.len() as i32;
            plot.draw(&Text::new(label, (px - 8 - width, py - 7), ("sans-serif", 13)))?;
        }
        for (n, c) in HealthClass::ALL.iter().enumerate() {
            let dx = if discrete { (n as f64 - 1.0) * CLASS_OFFSET_RPM } else { 0.0 };
            let col = class_colour(*c);
            let of_class = pts.iter().filter(|(r, _)| r.class == *c);
            chart.draw_series(of_class.clone().map(|&(r, i)| {
                let style = if r.load_factor > 1.0 { col.stroke_width(1) } else { col.filled() };
                Circle::new((r.demand_rpm + dx, i.log10()), 3, style)
            }))?;
        }
        // The legend has a panel of its own, so it covers no point.
        let mut y = 80;
        for c in HealthClass::ALL {
            let col = class_colour(c);
            let n = pts.iter().filter(|(r, _)| r.class == c).count();
            legend.draw(&Circle::new((20, y), 5, col.filled()))?;
            legend.draw(&Text::new(format!("{c} ({n})"), (35, y - 8), ("sans-serif", 15)))?;
            y += 28;
        }
        legend.draw(&Circle::new((20, y + 10), 5, BLACK.filled()))?;
        legend.draw(&Text::new("no external load", (35, y + 2), ("sans-serif", 14)))?;
        legend.draw(&Circle::new((20, y + 38), 5, BLACK.stroke_width(1)))?;
        legend.draw(&Text::new("x1.2 load (gust)", (35, y + 30), ("sans-serif", 14)))?;
        Ok(())
    })
}

/// A line (or point) plot of a figure's series, with its data as CSV (`series,x,y`) beside it.
pub fn figure(out: &mut OutputSet, dir: &Path, f: &crate::analysis::figures::Figure) -> PlotResult {
    let all = f.series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let pad = 0.05 * (y1 - y0).max(1e-9);
    let (y0, y1) = (y0.min(0.0) - pad, y1 + pad);
    let palette = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
    ];
    svg(out, &dir.join(format!("{}.svg", f.name)), (900, 560), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption(&f.title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart.configure_mesh().x_desc(f.x_label).y_desc(f.y_label).light_line_style(WHITE).draw()?;
        for (n, s) in f.series.iter().enumerate() {
            let col = palette[n % palette.len()];
            let drawn = if f.points_only {
                chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, col.filled())))?
            } else {
                chart.draw_series(LineSeries::new(s.points.iter().copied(), col.stroke_width(2)))?
            };
            drawn
                .label(&s.name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
        }
        chart.configure_series_labels().border_style(BLACK).background_style(WHITE).draw()?;
        Ok(())
    })?;
    out.write(&dir.join(format!("{}.csv", f.name)), |w| {
        writeln!(w, "series,x,y")?;
        for s in &f.series {
            for (x, y) in &s.points {
                writeln!(w, "{},{x},{y}", s.name)?;
            }
        }
        Ok(())
    })?;
    Ok(())
}
