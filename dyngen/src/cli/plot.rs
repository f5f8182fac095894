//! SVG charts of time series with plotters (its SVG backend needs no font files): one panel
//! per series, each with its own scale and unit, so a small joint's curve is never a flat
//! line beside a large one's and no legend covers the data.

use plotters::prelude::*;
use std::path::Path;

/// Most points drawn per series; longer series are thinned evenly (the CSV keeps all).
const MAX_POINTS: usize = 4000;

/// One panel's time series: its name (the panel's caption) and unit (its y axis).
pub struct Series<'a> {
    pub label: &'a str,
    pub unit: &'a str,
    pub points: &'a [(f64, f64)],
}

/// Panel size in pixels.
const PANEL: (u32, u32) = (480, 210);

/// Writes one chart titled `title` with a panel per series, in a grid of up to three columns.
pub fn chart(path: &Path, title: &str, series: &[Series<'_>]) -> Result<(), String> {
    let fail = |e: &dyn std::fmt::Display| format!("{}: error: cannot draw: {e}", path.display());
    let n = series.len().max(1);
    let columns = match n {
        1..=4 => 1,
        5..=12 => 2,
        _ => 3,
    };
    let rows = n.div_ceil(columns);
    let width = PANEL.0 * columns as u32 * if columns == 1 { 2 } else { 1 };
    let height = 50 + PANEL.1 * rows as u32;
    let root = SVGBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(&e))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| fail(&e))?;
    let (x0, x1) = time_range(series);
    for (k, (s, area)) in series
        .iter()
        .zip(root.split_evenly((rows, columns)))
        .enumerate()
    {
        let (y0, y1) = value_range(s.points);
        let mut chart = ChartBuilder::on(&area)
            .caption(s.label, ("sans-serif", 15))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(64)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| fail(&e))?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc(s.unit)
            .x_labels(6)
            .y_labels(5)
            .draw()
            .map_err(|e| fail(&e))?;
        let color = Palette99::pick(k).to_rgba();
        let stride = s.points.len().div_ceil(MAX_POINTS).max(1);
        let points = s.points.iter().step_by(stride).copied();
        chart
            .draw_series(LineSeries::new(points, color.stroke_width(2)))
            .map_err(|e| fail(&e))?;
    }
    root.present().map_err(|e| fail(&e))
}

/// The time axis every panel shares.
fn time_range(series: &[Series<'_>]) -> (f64, f64) {
    let times = series.iter().flat_map(|s| s.points.iter().map(|p| p.0));
    let (x0, x1) = times.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    match (x0 > x1, x1 <= x0) {
        (true, _) => (0.0, 1.0),
        (false, true) => (x0, x0 + 1.0),
        _ => (x0, x1),
    }
}

/// One panel's value axis: its data with a margin (a constant series gets a small band).
fn value_range(points: &[(f64, f64)]) -> (f64, f64) {
    let finite = points.iter().map(|p| p.1).filter(|y| y.is_finite());
    let (y0, y1) = finite.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
    if y0 > y1 {
        return (-1.0, 1.0);
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9 * y1.abs().max(y0.abs()).max(1.0));
    (y0 - pad, y1 + pad)
}
