//! PNG plots of an evaluation: accuracy against observed fraction per method, and update latency.
//!
//! Contract: [`accuracy_plot`] and [`latency_plot`] write a PNG each (plotters' bitmap backend,
//! text through fontconfig's sans-serif); errors name the file.

use std::path::Path;

use plotters::prelude::*;

use super::MethodReport;
use crate::grasp_data::DataError;

/// The line colours of every plot (matplotlib's first six).
pub const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn err(path: &Path, e: impl std::fmt::Display) -> DataError {
    DataError::path(path, format!("plotting failed: {e}"))
}

/// Accuracy on the sensitivity grid, one line per method.
pub fn accuracy_plot(path: &Path, title: &str, reports: &[MethodReport]) -> Result<(), DataError> {
    let root = BitMapBackend::new(path, (800, 500)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("observed fraction of the trajectory")
        .y_desc("accuracy")
        .draw()
        .map_err(|e| err(path, e))?;
    for (i, r) in reports.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        chart
            .draw_series(LineSeries::new(r.curve.iter().copied(), c.stroke_width(2)))
            .map_err(|e| err(path, e))?
            .label(r.method.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
        chart
            .draw_series(
                r.curve
                    .iter()
                    .map(|&(x, y)| Circle::new((x, y), 3, c.filled())),
            )
            .map_err(|e| err(path, e))?;
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// Mean and p95 update latency per method (microseconds, log scale).
pub fn latency_plot(path: &Path, reports: &[MethodReport]) -> Result<(), DataError> {
    let root = BitMapBackend::new(path, (800, 450)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let max = reports.iter().map(|r| r.latency_us[1]).fold(1.0, f64::max) * 3.0;
    let n = reports.len();
    let mut chart = ChartBuilder::on(&root)
        .caption("update latency (mean bar, p95 dot)", ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..n as f64, (0.05..max).log_scale())
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc("microseconds")
        .draw()
        .map_err(|e| err(path, e))?;
    for (i, r) in reports.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        let x = i as f64;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x + 0.2, 0.05), (x + 0.8, r.latency_us[0].max(0.06))],
                c.filled(),
            )))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(std::iter::once(Circle::new(
                (x + 0.5, r.latency_us[1].max(0.06)),
                5,
                BLACK.filled(),
            )))
            .map_err(|e| err(path, e))?;
        let label = Text::new(
            r.method.clone(),
            (x + 0.25, max / 2.0),
            ("sans-serif", 16).into_font().color(&BLACK),
        );
        chart
            .draw_series(std::iter::once(label))
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}
