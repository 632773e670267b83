//! PNG plot of a Bayesian interaction primitive (a bip run's `plots/primitive.png`).
//!
//! Contract: [`primitive_plot`] draws one panel per DoF with every demonstration (grey), the
//! prior mean (blue) and mean +- 2 sd (light blue) against phase, written to a temporary file
//! renamed into place.

use std::path::Path;

use plotters::prelude::*;

use crate::bip::{Demo, Primitive};
use crate::error::Error;
use crate::run::plots::err;

/// Draws a primitive's learned distribution into `path`: one panel per DoF with every
/// demonstration (grey), the prior mean (blue) and mean +- 2 sd (light blue) against phase.
pub fn primitive_plot(prim: &Primitive, demos: &[(u64, Demo)], path: &Path) -> Result<(), Error> {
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
