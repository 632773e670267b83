//! [infogail-thesis]'s figures of an InfoGAIL run, as PNGs.
//!
//! Contract: [`training_figures`] writes into the run folder `fig_bc_loss.png` (Figure 5.1: BC
//! training and validation MSE per epoch, the mean over folds with a +-1 standard deviation
//! band of the training loss), `fig_d_q_losses.png` (Figure 5.3: discriminator, main posterior
//! and target posterior losses per episode) and `fig_reward_value_trpo.png` (Figures 5.5, 5.7,
//! 5.9: mean aggregated surrogate reward, value loss and TRPO surrogate loss per episode) from
//! the learner's state and `metrics.jsonl`; a figure without data is skipped. [`lines_png`] is
//! the shared line-plot writer (also used for generated against expert trajectories); every
//! PNG is written to a temporary name and renamed into place.

use std::path::Path;

use plotters::prelude::*;

use crate::error::Error;
use crate::infogail::bc::{FoldResult, chosen_fold};

/// One line of a plot: name, points, colour index.
pub type Series = (String, Vec<(f64, f64)>, usize);

use crate::eval::plots::COLORS as COLOURS;

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::path(path, format!("plotting failed: {e}"))
}

fn bounds(series: &[Series], band: &[(f64, f64, f64)]) -> (f64, f64, f64, f64) {
    let pts = series
        .iter()
        .flat_map(|s| s.1.iter().copied())
        .chain(band.iter().flat_map(|b| [(b.0, b.1), (b.0, b.2)]))
        .filter(|p| p.0.is_finite() && p.1.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = ((y1 - y0) * 0.05).max(1e-9);
    (x0, x1.max(x0 + 1e-9), y0 - pad, y1 + pad)
}

/// Draws panels of line series (one panel per entry, stacked) with an optional shaded band
/// `(x, low, high)` in the first panel, into `path` (atomically).
pub fn lines_png(
    path: &Path,
    panels: &[(String, String, Vec<Series>)],
    band: &[(f64, f64, f64)],
) -> Result<(), Error> {
    let tmp = path.with_extension("png.tmp.png");
    {
        let h = 360 * panels.len().max(1) as u32;
        let root = BitMapBackend::new(&tmp, (800, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (k, ((title, xlabel, series), area)) in panels.iter().zip(areas).enumerate() {
            let b = if k == 0 { band } else { &[] };
            let (x0, x1, y0, y1) = bounds(series, b);
            let mut chart = ChartBuilder::on(&area)
                .caption(title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(32)
                .y_label_area_size(60)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(path, e))?;
            // Tiny ranges (a surrogate loss near 1e-8) need more than two decimals.
            let tiny = (y1 - y0).abs() < 1e-2;
            let fmt = move |v: &f64| {
                if tiny {
                    format!("{v:.1e}")
                } else {
                    format!("{v:.2}")
                }
            };
            chart
                .configure_mesh()
                .x_desc(xlabel.as_str())
                .y_label_formatter(&fmt)
                .draw()
                .map_err(|e| err(path, e))?;
            if !b.is_empty() {
                let mut poly: Vec<(f64, f64)> = b.iter().map(|p| (p.0, p.2)).collect();
                poly.extend(b.iter().rev().map(|p| (p.0, p.1)));
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        poly,
                        COLOURS[0].mix(0.2).filled(),
                    )))
                    .map_err(|e| err(path, e))?;
            }
            for (name, pts, c) in series {
                let colour = COLOURS[c % COLOURS.len()];
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().copied().filter(|p| p.1.is_finite()),
                        colour.stroke_width(2),
                    ))
                    .map_err(|e| err(path, e))?
                    .label(name.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(path, e))?;
        }
        root.present().map_err(|e| err(path, e))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| err(path, e))
}

fn metric_series(dir: &Path, keys: &[&str]) -> Result<Vec<Vec<(f64, f64)>>, Error> {
    let file = dir.join("metrics.jsonl");
    let text = std::fs::read_to_string(&file).unwrap_or_default();
    let mut out = vec![Vec::new(); keys.len()];
    for (i, line) in text.lines().enumerate() {
        let v: serde_json::Value = serde_json::from_str(line)
            .map_err(|e| Error::path(&file, format!("line {}: {e}", i + 1)))?;
        let Some(it) = v.get("iteration").and_then(|x| x.as_f64()) else {
            continue;
        };
        for (k, key) in keys.iter().enumerate() {
            if let Some(y) = v.get(*key).and_then(|x| x.as_f64()) {
                out[k].push((it, y));
            }
        }
    }
    Ok(out)
}

/// Writes the run's figures; see the module docs.
pub fn training_figures(folds: &[FoldResult], dir: &Path) -> Result<(), Error> {
    if let Some(epochs) = folds.iter().map(|f| f.train.len()).min().filter(|e| *e > 0) {
        let mean = |pick: &dyn Fn(&FoldResult) -> &Vec<f64>, e: usize| {
            folds.iter().map(|f| pick(f)[e]).sum::<f64>() / folds.len() as f64
        };
        let tr: Vec<(f64, f64)> = (0..epochs)
            .map(|e| ((e + 1) as f64, mean(&|f| &f.train, e)))
            .collect();
        let va: Vec<(f64, f64)> = (0..epochs)
            .map(|e| ((e + 1) as f64, mean(&|f| &f.val, e)))
            .collect();
        let band: Vec<(f64, f64, f64)> = tr
            .iter()
            .enumerate()
            .map(|(e, (x, m))| {
                let var = folds.iter().map(|f| (f.train[e] - m).powi(2)).sum::<f64>()
                    / folds.len() as f64;
                (*x, m - var.sqrt(), m + var.sqrt())
            })
            .collect();
        lines_png(
            &dir.join("fig_bc_loss.png"),
            &[(
                format!(
                    "BC MSE over {} folds (chosen fold {})",
                    folds.len(),
                    chosen_fold(folds)
                ),
                "epoch".into(),
                vec![("training".into(), tr, 0), ("validation".into(), va, 1)],
            )],
            &band,
        )?;
    }
    let m = metric_series(
        dir,
        &[
            "train/d_loss",
            "train/q_loss",
            "val/q_target_loss",
            "train/surrogate_reward",
            "train/v_loss",
            "train/trpo_loss",
        ],
    )?;
    if !m[0].is_empty() {
        lines_png(
            &dir.join("fig_d_q_losses.png"),
            &[(
                "discriminator, main posterior and target posterior losses".into(),
                "iteration".into(),
                vec![
                    ("discriminator".into(), m[0].clone(), 0),
                    ("main posterior".into(), m[1].clone(), 1),
                    ("target posterior (held out)".into(), m[2].clone(), 2),
                ],
            )],
            &[],
        )?;
        lines_png(
            &dir.join("fig_reward_value_trpo.png"),
            &[
                (
                    "mean aggregated surrogate reward".into(),
                    "iteration".into(),
                    vec![("reward".into(), m[3].clone(), 0)],
                ),
                (
                    "value loss".into(),
                    "iteration".into(),
                    vec![("value".into(), m[4].clone(), 1)],
                ),
                (
                    "TRPO surrogate loss".into(),
                    "iteration".into(),
                    vec![("surrogate".into(), m[5].clone(), 2)],
                ),
            ],
            &[],
        )?;
    }
    Ok(())
}
