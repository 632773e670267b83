//! PNG curves of a run: one plot per metric of `metrics.jsonl`, against the iteration.
//!
//! Contract: [`metric_plots`] reads the run's metrics (null values, from non-finite numbers,
//! are skipped), and writes `<dir>/<metric>.png` (slashes in names become underscores) through
//! a temporary folder renamed into place, so a failed plot leaves the previous plots.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;

use super::LearnError;

fn err(path: &Path, e: impl std::fmt::Display) -> LearnError {
    LearnError::path(path, format!("plotting failed: {e}"))
}

fn plot(path: &Path, name: &str, points: &[(f64, f64)]) -> Result<(), LearnError> {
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
pub fn metric_plots(metrics: &Path, out: &Path) -> Result<(), LearnError> {
    let text =
        std::fs::read_to_string(metrics).map_err(|e| LearnError::path(metrics, e.to_string()))?;
    let mut series: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let v: serde_json::Value = serde_json::from_str(line)
            .map_err(|e| LearnError::path(metrics, format!("line {}: {e}", i + 1)))?;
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
    std::fs::create_dir_all(&tmp).map_err(|e| LearnError::path(&tmp, e.to_string()))?;
    let result = series
        .iter()
        .filter(|(_, p)| !p.is_empty())
        .try_for_each(|(k, p)| plot(&tmp.join(format!("{}.png", k.replace('/', "_"))), k, p));
    if let Err(e) = result {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    let _ = std::fs::remove_dir_all(out);
    std::fs::rename(&tmp, out).map_err(|e| LearnError::path(out, e.to_string()))
}

/// Draws a primitive's learned distribution into `path`: one panel per DoF with every
/// demonstration (grey), the prior mean (blue) and mean +- 2 sd (light blue) against phase.
pub fn primitive_plot(
    prim: &crate::bip::Primitive,
    demos: &[(u64, crate::bip::Demo)],
    path: &Path,
) -> Result<(), LearnError> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| err(path, e))?;
    }
    let nd = prim.dofs.len();
    let cols = 4;
    let rows = nd.div_ceil(cols);
    let tmp = hrigym_sim::partial::partial_path(path, ".png");
    {
        let root = BitMapBackend::new(&tmp, (1200, 260 * rows as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let panels = root.split_evenly((rows, cols));
        let nb = prim.bases();
        let mut b = vec![0.0; nb];
        for (d, panel) in panels.iter().enumerate().take(nd) {
            let curve: Vec<(f64, f64, f64)> = (0..=50)
                .map(|i| {
                    let p = i as f64 / 50.0;
                    prim.basis.eval(p, &mut b);
                    let m: f64 = (0..nb).map(|k| b[k] * prim.mean[d * nb + k]).sum();
                    let mut var = 0.0;
                    for i in 0..nb {
                        for j in 0..nb {
                            var += b[i] * b[j] * prim.cov[(d * nb + i, d * nb + j)];
                        }
                    }
                    (p, m, var.max(0.0).sqrt())
                })
                .collect();
            let mut lo = curve
                .iter()
                .map(|c| c.1 - 2.0 * c.2)
                .fold(f64::INFINITY, f64::min);
            let mut hi = curve
                .iter()
                .map(|c| c.1 + 2.0 * c.2)
                .fold(f64::NEG_INFINITY, f64::max);
            for (_, demo) in demos {
                for r in &demo.values {
                    lo = lo.min(r[d]);
                    hi = hi.max(r[d]);
                }
            }
            let pad = ((hi - lo) * 0.05).max(1e-6);
            let mut chart = ChartBuilder::on(panel)
                .caption(&prim.dofs[d], ("sans-serif", 16))
                .margin(6)
                .x_label_area_size(25)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))
                .map_err(|e| err(path, e))?;
            chart
                .configure_mesh()
                .x_desc("phase")
                .draw()
                .map_err(|e| err(path, e))?;
            for (_, demo) in demos {
                chart
                    .draw_series(LineSeries::new(
                        (0..demo.times.len()).map(|i| (demo.phase(i), demo.values[i][d])),
                        RGBColor(180, 180, 180).stroke_width(1),
                    ))
                    .map_err(|e| err(path, e))?;
            }
            for s in [-2.0, 2.0] {
                chart
                    .draw_series(LineSeries::new(
                        curve.iter().map(|c| (c.0, c.1 + s * c.2)),
                        RGBColor(140, 190, 230).stroke_width(2),
                    ))
                    .map_err(|e| err(path, e))?;
            }
            chart
                .draw_series(LineSeries::new(
                    curve.iter().map(|c| (c.0, c.1)),
                    RGBColor(31, 119, 180).stroke_width(2),
                ))
                .map_err(|e| err(path, e))?;
        }
        root.present().map_err(|e| err(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| err(path, e))
}
