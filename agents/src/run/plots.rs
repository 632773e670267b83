//! PNG curves of a run: one plot per metric of `metrics.jsonl`, against the iteration.
//!
//! Contract: [`metric_plots`] reads the run's metrics (null values, from non-finite numbers,
//! are skipped), and writes `<dir>/<metric>.png` (slashes in names become underscores) through
//! a temporary folder renamed into place, so a failed plot leaves the previous plots.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;

use crate::error::Error;

pub(crate) fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::path(path, format!("plotting failed: {e}"))
}

fn plot(path: &Path, name: &str, points: &[(f64, f64)]) -> Result<(), Error> {
    let root = BitMapBackend::new(path, (720, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let (x0, x1) = (
        points[0].0,
        points[points.len() - 1].0.max(points[0].0 + 1.0),
    );
    let lo = points.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let hi = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let pad = ((hi - lo) * 0.05).max(1e-9);
    let mut chart = ChartBuilder::on(&root)
        .caption(name, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, (lo - pad)..(hi + pad))
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc("iteration")
        .draw()
        .map_err(|e| err(path, e))?;
    chart
        .draw_series(LineSeries::new(
            points.iter().copied(),
            RGBColor(31, 119, 180).stroke_width(2),
        ))
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))
}

/// Writes one PNG per metric of `metrics` into folder `out`; see the module docs.
pub fn metric_plots(metrics: &Path, out: &Path) -> Result<(), Error> {
    let text = std::fs::read_to_string(metrics).map_err(|e| Error::path(metrics, e.to_string()))?;
    let mut series: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let v: serde_json::Value = serde_json::from_str(line)
            .map_err(|e| Error::path(metrics, format!("line {}: {e}", i + 1)))?;
        let Some(obj) = v.as_object() else { continue };
        let Some(it) = obj.get("iteration").and_then(|x| x.as_f64()) else {
            continue;
        };
        for (k, val) in obj {
            if let (true, Some(y)) = (k != "iteration", val.as_f64()) {
                series.entry(k.clone()).or_default().push((it, y));
            }
        }
    }
    let tmp = hrigym_sim::partial::partial_path(out, "");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).map_err(|e| Error::path(&tmp, e.to_string()))?;
    let result = series
        .iter()
        .filter(|(_, p)| !p.is_empty())
        .try_for_each(|(k, p)| plot(&tmp.join(format!("{}.png", k.replace('/', "_"))), k, p));
    if let Err(e) = result {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    let _ = std::fs::remove_dir_all(out);
    std::fs::rename(&tmp, out).map_err(|e| Error::path(out, e.to_string()))
}
