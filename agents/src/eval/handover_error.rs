//! The handover-point prediction error against time-to-contact, per policy.
//!
//! Contract: [`ErrorHook`] rides along an episode (it asks for the overlay) and records, after
//! every step, the distance between the policy's most probable predicted goal (what it draws)
//! and the task's true handover point (ground truth, read for scoring only), and the contact
//! time: the first step at which the receiver holds the cube (h2r the robot, r2h the human;
//! ground truth too). When a successful episode ends, [`ErrorHook::finish`] adds its samples
//! before the contact to an [`ErrorCurve`] binned by the time left until it (bins of
//! [`BIN_SECONDS`] up to [`MAX_SECONDS`]); failed episodes add nothing.
//! [`write_curves`] writes `prediction_error.csv` (method, bin start, mean error in cm,
//! samples) and `prediction_error.png` (one line per method, bins of at least
//! [`PLOT_MIN_SAMPLES`] samples) into a folder.

use std::path::Path;

use hrigym_sim::env::{Env, Step};
use hrigym_sim::math::dist3;
use hrigym_sim::overlay::Overlay;
use hrigym_sim::rollout::{EpisodeEnd, EpisodeHook};
use hrigym_sim::task::Privileged;
use plotters::prelude::*;

/// Width of a time-to-contact bin (s).
pub const BIN_SECONDS: f64 = 0.25;
/// Longest time-to-contact scored (s).
pub const MAX_SECONDS: f64 = 4.0;

/// Bins with fewer samples than this are in the CSV but not drawn (too few episodes last so long).
pub const PLOT_MIN_SAMPLES: usize = 30;

/// Mean error per time-to-contact bin.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorCurve {
    /// Method.
    pub method: String,
    /// Sum of errors (m) and sample count per bin.
    pub bins: Vec<(f64, usize)>,
}

impl ErrorCurve {
    /// An empty curve.
    pub fn new(method: &str) -> Self {
        Self {
            method: method.into(),
            bins: vec![(0.0, 0); (MAX_SECONDS / BIN_SECONDS).round() as usize],
        }
    }

    /// Adds another curve's samples.
    pub fn merge(&mut self, other: &Self) {
        for (a, b) in self.bins.iter_mut().zip(&other.bins) {
            a.0 += b.0;
            a.1 += b.1;
        }
    }

    /// Mean error (m) of every bin with samples: (bin start in s, error, samples).
    pub fn means(&self) -> Vec<(f64, f64, usize)> {
        self.bins
            .iter()
            .enumerate()
            .filter(|(_, b)| b.1 > 0)
            .map(|(i, b)| (i as f64 * BIN_SECONDS, b.0 / b.1 as f64, b.1))
            .collect()
    }
}

/// Records one episode's errors; see the module docs.
#[derive(Debug, Default)]
pub struct ErrorHook {
    samples: Vec<(f64, f64)>,
    contact: Option<f64>,
}

impl ErrorHook {
    fn record(&mut self, t: f64, overlay: &Overlay) {
        if let (Some(g), Some(truth)) = (overlay.best_goal(), overlay.truth_goal) {
            self.samples.push((t, dist3(g.pos, truth)));
        }
    }

    fn contact(&mut self, env: &Env, t: f64) {
        if self.contact.is_none()
            && let Privileged::Handover(v) = env.task().privileged(env.world())
        {
            let held = match env.task().name() {
                "handover-h2r" => v.robot_holds,
                _ => v.human_holds,
            };
            if held {
                self.contact = Some(t);
            }
        }
    }

    /// Adds the episode's samples to `curve` if it succeeded, and forgets them.
    pub fn finish(&mut self, end: &EpisodeEnd, curve: &mut ErrorCurve) {
        if let (true, Some(tc)) = (end.metrics.success, self.contact.take()) {
            for (t, e) in &self.samples {
                let left = tc - t;
                let k = (left / BIN_SECONDS).floor();
                if left >= 0.0 && (k as usize) < curve.bins.len() {
                    curve.bins[k as usize].0 += e;
                    curve.bins[k as usize].1 += 1;
                }
            }
        }
        self.samples.clear();
        self.contact = None;
    }
}

impl EpisodeHook for ErrorHook {
    fn wants_overlay(&self) -> bool {
        true
    }

    fn on_reset(
        &mut self,
        env: &mut Env,
        _obs: &[f64],
        overlay: &Overlay,
    ) -> hrigym_sim::SimResult<()> {
        self.samples.clear();
        self.contact = None;
        self.record(env.world().time(), overlay);
        Ok(())
    }

    fn on_step(
        &mut self,
        env: &mut Env,
        step: &Step,
        overlay: &Overlay,
    ) -> hrigym_sim::SimResult<()> {
        self.record(step.info.time, overlay);
        self.contact(env, step.info.time);
        Ok(())
    }
}

fn err(path: &Path, e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(format!("{}: {e}", path.display()))
}

/// Writes the curves with samples into `dir` (CSV and PNG); curves without any are left out.
pub fn write_curves(curves: &[ErrorCurve], dir: &Path) -> std::io::Result<()> {
    let curves: Vec<&ErrorCurve> = curves.iter().filter(|c| !c.means().is_empty()).collect();
    if curves.is_empty() {
        return Ok(());
    }
    let mut csv = String::from("method,time_to_contact_s,error_cm,samples\n");
    for c in &curves {
        for (t, e, n) in c.means() {
            csv.push_str(&format!("{},{t:.2},{:.3},{n}\n", c.method, 100.0 * e));
        }
    }
    std::fs::write(dir.join("prediction_error.csv"), csv)?;
    let path = dir.join("prediction_error.png");
    let hi = curves
        .iter()
        .flat_map(|c| c.means())
        .map(|m| 100.0 * m.1)
        .fold(1.0, f64::max);
    let root = BitMapBackend::new(&path, (720, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption("handover-point prediction error", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(MAX_SECONDS..0.0, 0.0..hi * 1.05)
        .map_err(|e| err(&path, e))?;
    chart
        .configure_mesh()
        .x_desc("time to contact (s)")
        .y_desc("error (cm)")
        .draw()
        .map_err(|e| err(&path, e))?;
    for (i, c) in curves.iter().enumerate() {
        let colour = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(
                c.means()
                    .into_iter()
                    .filter(|m| m.2 >= PLOT_MIN_SAMPLES)
                    .map(|(t, e, _)| (t + 0.5 * BIN_SECONDS, 100.0 * e)),
                colour.stroke_width(2),
            ))
            .map_err(|e| err(&path, e))?
            .label(c.method.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&path, e))?;
    root.present().map_err(|e| err(&path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_fall_in_their_time_to_contact_bins() {
        let mut c = ErrorCurve::new("m");
        let mut h = ErrorHook {
            samples: vec![(0.0, 0.10), (0.9, 0.04), (1.9, 0.01), (2.05, 0.0)],
            contact: Some(2.0),
        };
        let mut end = EpisodeEnd {
            seed: Some(0),
            metrics: Default::default(),
            steps: 1,
            episode_return: 0.0,
            terminated: true,
            truncated: false,
            diverged: None,
            time: 2.0,
        };
        // A failed episode adds nothing.
        h.finish(&end, &mut c);
        assert!(c.means().is_empty());
        h.samples = vec![(0.0, 0.10), (0.9, 0.04), (1.9, 0.01), (2.05, 0.0)];
        h.contact = Some(2.0);
        end.metrics.success = true;
        h.finish(&end, &mut c);
        // 2.0 s left -> bin 8, 1.1 s -> bin 4, 0.1 s -> bin 0; after contact: dropped.
        assert_eq!(
            c.means(),
            vec![(0.0, 0.01, 1), (1.0, 0.04, 1), (2.0, 0.10, 1)]
        );
    }
}
