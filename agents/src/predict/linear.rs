//! Linear extrapolation: a least-squares line through the last few samples, continued at its
//! velocity to the horizon (it never predicts a stop, which is why it does worst).

use super::{GoalScoring, PredictError, Prediction, Predictor, check_obs, score_goals};

/// Settings of [`LinearExtrapolation`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LinearConfig {
    /// Samples in the fit window.
    pub window: usize,
    /// Forecast horizon (s).
    pub horizon: f64,
    /// Goal scoring scale (m).
    pub goal_scale: f64,
    /// How the forecast scores goals.
    pub goal_scoring: GoalScoring,
}

impl Default for LinearConfig {
    fn default() -> Self {
        Self {
            window: 6,
            horizon: 3.0,
            goal_scale: 0.5,
            goal_scoring: GoalScoring::Endpoint,
        }
    }
}

/// Linear extrapolation of the recent path.
#[derive(Debug, Clone)]
pub struct LinearExtrapolation {
    cfg: LinearConfig,
    dim: usize,
    hist: Vec<(f64, Vec<f64>)>,
}

impl LinearExtrapolation {
    /// A predictor for `dim`-dimensional positions.
    pub fn new(dim: usize, cfg: LinearConfig) -> Self {
        Self {
            cfg,
            dim,
            hist: Vec::new(),
        }
    }

    /// Position and velocity of the least-squares line at the last sample time.
    fn line(&self) -> Option<(f64, Vec<f64>, Vec<f64>)> {
        let n = self.hist.len().min(self.cfg.window.max(2));
        if n < 2 {
            return None;
        }
        let pts = &self.hist[self.hist.len() - n..];
        let tl = pts[n - 1].0;
        let mt = pts.iter().map(|p| p.0 - tl).sum::<f64>() / n as f64;
        let stt: f64 = pts.iter().map(|p| (p.0 - tl - mt).powi(2)).sum();
        let mut pos = vec![0.0; self.dim];
        let mut vel = vec![0.0; self.dim];
        for d in 0..self.dim {
            let mz = pts.iter().map(|p| p.1[d]).sum::<f64>() / n as f64;
            let stz: f64 = pts.iter().map(|p| (p.0 - tl - mt) * (p.1[d] - mz)).sum();
            vel[d] = stz / stt;
            pos[d] = mz - vel[d] * mt;
        }
        Some((tl, pos, vel))
    }
}

impl Predictor for LinearExtrapolation {
    fn name(&self) -> &str {
        "linear"
    }

    fn reset(&mut self) {
        self.hist.clear();
    }

    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError> {
        check_obs(self.dim, self.hist.last().map(|h| h.0), t, z)?;
        self.hist.push((t, z.to_vec()));
        Ok(())
    }

    fn predict(&self, goals: &[Vec<f64>]) -> Option<Prediction> {
        let endpoint = self.forecast(self.cfg.horizon)?;
        let now = self.forecast(0.0)?;
        Some(Prediction {
            goals: score_goals(
                self.cfg.goal_scoring,
                &now,
                &endpoint,
                goals,
                self.cfg.goal_scale,
            ),
            endpoint,
        })
    }

    fn forecast(&self, h: f64) -> Option<Vec<f64>> {
        let (_, p, v) = self.line()?;
        Some(p.iter().zip(&v).map(|(p, v)| p + v * h).collect())
    }
}
