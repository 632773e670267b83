//! PNG maps of a learned IRL reward and its soft values.
//!
//! Contract: [`write_maps`] writes, for every goal G, `reward_goal_G.png` and `value_goal_G.png`
//! into a folder: the horizontal slice of the grid through G's cell, x across and y up, each cell
//! coloured from the slice's lowest value (dark blue) to its highest (yellow), the goal's cell
//! outlined in red and the demonstrations' cells toward G on that slice dotted in white. Each
//! file is written to a temporary name and renamed into place.

use std::path::Path;

use plotters::prelude::*;

use crate::error::Error;
use crate::irl::model::GoalModel;

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::path(path, format!("plotting failed: {e}"))
}

fn colour(u: f64) -> RGBColor {
    // A short blue-green-yellow ramp (viridis-like).
    let stops = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = u.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (x.floor() as usize).min(stops.len() - 2);
    let f = x - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    RGBColor(
        (a.0 + f * (b.0 - a.0)) as u8,
        (a.1 + f * (b.1 - a.1)) as u8,
        (a.2 + f * (b.2 - a.2)) as u8,
    )
}

fn slice_png(
    path: &Path,
    title: &str,
    model: &GoalModel,
    g: usize,
    values: &[f64],
) -> Result<(), Error> {
    let grid = &model.demos.grid;
    let [nx, ny, _] = grid.dims();
    let z = grid.coords(model.demos.goal_cells[g])[2];
    let cells: Vec<usize> = (0..ny)
        .flat_map(|y| (0..nx).map(move |x| (x, y)))
        .map(|(x, y)| grid.index([x, y, z]))
        .collect();
    let lo = cells
        .iter()
        .map(|&s| values[s])
        .fold(f64::INFINITY, f64::min);
    let hi = cells
        .iter()
        .map(|&s| values[s])
        .fold(f64::NEG_INFINITY, f64::max);
    let span = (hi - lo).max(1e-12);
    let tmp = hrigym_sim::partial::partial_path(path, ".png");
    {
        let root = BitMapBackend::new(&tmp, (760, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let o = grid.origin();
        let r = grid.resolution();
        let (x0, x1) = (o[0], o[0] + nx as f64 * r);
        let (y0, y1) = (o[1], o[1] + ny as f64 * r);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "{title} (z = {:.3} m; {lo:.3} .. {hi:.3})",
                    o[2] + (z as f64 + 0.5) * r
                ),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .disable_mesh()
            .draw()
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(cells.iter().map(|&s| {
                let c = grid.centre(s);
                let u = (values[s] - lo) / span;
                Rectangle::new(
                    [
                        (c[0] - r / 2.0, c[1] - r / 2.0),
                        (c[0] + r / 2.0, c[1] + r / 2.0),
                    ],
                    colour(u).filled(),
                )
            }))
            .map_err(|e| err(path, e))?;
        let mut on_slice: Vec<usize> = model.demos.paths[g]
            .iter()
            .flatten()
            .copied()
            .filter(|&s| grid.coords(s)[2] == z)
            .collect();
        on_slice.sort_unstable();
        on_slice.dedup();
        chart
            .draw_series(on_slice.iter().map(|&s| {
                let c = grid.centre(s);
                Circle::new((c[0], c[1]), 2, WHITE.filled())
            }))
            .map_err(|e| err(path, e))?;
        let c = grid.centre(model.demos.goal_cells[g]);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [
                    (c[0] - r / 2.0, c[1] - r / 2.0),
                    (c[0] + r / 2.0, c[1] + r / 2.0),
                ],
                RED.stroke_width(2),
            )))
            .map_err(|e| err(path, e))?;
        root.present().map_err(|e| err(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| err(path, e))
}

/// Writes the maps of `model` into folder `out`; see the module docs.
pub fn write_maps(model: &GoalModel, out: &Path) -> Result<(), Error> {
    std::fs::create_dir_all(out).map_err(|e| err(out, e))?;
    for g in 0..model.goals() {
        slice_png(
            &out.join(format!("reward_goal_{g}.png")),
            &format!("learned reward toward goal {g}"),
            model,
            g,
            &model.reward[g],
        )?;
        slice_png(
            &out.join(format!("value_goal_{g}.png")),
            &format!("soft value V toward goal {g}"),
            model,
            g,
            &model.value[g],
        )?;
    }
    Ok(())
}
