//! SVG plots (plotters): the confusion matrix and the Figure 21-style scatter.

use super::atomic::write_atomically;
use crate::analysis::crossval::Evaluation;
use crate::analysis::dataset::Row;
use crate::analysis::health::HealthClass;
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

/// Renders an SVG into a string with `draw`, then writes it atomically to `path`.
pub fn svg(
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
    write_atomically(path, |f| f.write_all(s.as_bytes()))?;
    Ok(())
}

/// Writes `confusion.svg` and `scatter.svg`, each with its CSV, into `dir`.
pub fn classification(dir: &Path, rows: &[Row], e: &Evaluation) -> PlotResult {
    std::fs::create_dir_all(dir).map_err(|err| format!("cannot create {}: {err}", dir.display()))?;
    confusion(&dir.join("confusion.svg"), e, "k-NN, paper protocol")?;
    scatter(&dir.join("scatter.svg"), rows)
}

/// The confusion matrix as a 3x3 grid of counts and row percentages (Figure 22), with its
/// counts as CSV beside it.
pub fn confusion(path: &Path, e: &Evaluation, title: &str) -> PlotResult {
    write_atomically(&path.with_extension("csv"), |f| {
        writeln!(f, "true_class,predicted_class,count")?;
        for t in HealthClass::ALL {
            for p in HealthClass::ALL {
                writeln!(f, "{t},{p},{}", e.confusion[t.index()][p.index()])?;
            }
        }
        Ok(())
    })?;
    svg(path, (620, 560), |root| {
        let title = format!("{title}: accuracy {:.1} %", 100.0 * e.accuracy);
        root.draw(&Text::new(title, (20, 15), ("sans-serif", 20)))?;
        let pct = e.confusion_pct();
        let (x0, y0, cell) = (170, 90, 140);
        for (i, tc) in HealthClass::ALL.iter().enumerate() {
            let label = format!("true {tc}");
            root.draw(&Text::new(label, (10, y0 + i as i32 * cell + cell / 2), ("sans-serif", 15)))?;
            for (j, pc) in HealthClass::ALL.iter().enumerate() {
                if i == 0 {
                    root.draw(&Text::new(
                        format!("pred. {pc}"),
                        (x0 + j as i32 * cell + 20, y0 - 25),
                        ("sans-serif", 15),
                    ))?;
                }
                let shade = (255.0 - 2.0 * pct[i][j]).clamp(55.0, 255.0) as u8;
                let fill = if i == j { RGBColor(shade, 255, shade) } else { RGBColor(255, shade, shade) };
                let (x, y) = (x0 + j as i32 * cell, y0 + i as i32 * cell);
                root.draw(&Rectangle::new([(x, y), (x + cell, y + cell)], fill.filled()))?;
                root.draw(&Rectangle::new([(x, y), (x + cell, y + cell)], BLACK))?;
                let txt = format!("{} ({:.1}%)", e.confusion[i][j], pct[i][j]);
                root.draw(&Text::new(txt, (x + 20, y + cell / 2 - 8), ("sans-serif", 16)))?;
            }
        }
        Ok(())
    })
}

/// Peak steady Iq against demand speed by class (Figure 21), classes offset in x to be seen,
/// with its data as CSV beside it.
pub fn scatter(path: &Path, rows: &[Row]) -> PlotResult {
    write_atomically(&path.with_extension("csv"), |f| {
        writeln!(f, "class,rpm,peak_iq_steady_a,load_factor")?;
        for r in rows {
            writeln!(f, "{},{},{},{}", r.class, r.rpm, r.peak_iq_steady_a, r.load_factor)?;
        }
        Ok(())
    })?;
    let ymax = rows.iter().map(|r| r.peak_iq_steady_a).fold(1.0, f64::max) * 1.05;
    svg(path, (900, 600), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption("Peak steady-state Iq by health state", ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(55)
            .build_cartesian_2d(0f64..3500f64, 0f64..ymax)?;
        chart.configure_mesh().x_desc("demand speed (rpm)").y_desc("peak Iq, 2 s to ramp-down (A)").draw()?;
        for (n, c) in HealthClass::ALL.iter().enumerate() {
            let dx = (n as f64 - 1.0) * 70.0;
            let col = class_colour(*c);
            chart
                .draw_series(
                    rows.iter()
                        .filter(|r| r.class == *c)
                        .map(|r| Circle::new((r.rpm + dx, r.peak_iq_steady_a), 3, col.filled())),
                )?
                .label(c.to_string())
                .legend(move |(x, y)| Circle::new((x, y), 4, col.filled()));
        }
        chart.configure_series_labels().border_style(BLACK).background_style(WHITE).draw()?;
        Ok(())
    })
}

/// A line (or point) plot of a figure's series, with its data as CSV (`series,x,y`) beside it.
pub fn figure(dir: &Path, f: &crate::analysis::figures::Figure) -> PlotResult {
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
    svg(&dir.join(format!("{}.svg", f.name)), (900, 560), |root| {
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
    write_atomically(&dir.join(format!("{}.csv", f.name)), |w| {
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
