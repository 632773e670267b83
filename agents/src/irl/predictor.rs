//! Goal inference and forecasting with a learned reward: the IRL methods as predictors.
//!
//! Contract: [`IrlPredictor`] keeps the cell path of the positions observed so far and, per goal,
//! its log-likelihood sum_t log pi_G(a_t|s_t) (updated incrementally, O(goals) per new cell).
//! [`Predictor::predict`] is p(G | psi) proportional to exp(scale * log p(psi | G)) p(G), with
//! p(G) uniform or, for a predictor built with a [`GazePrior`], p(G | gaze so far); the endpoint
//! is the posterior mean of the goals. [`Predictor::forecast`] rolls each goal's policy forward
//! from the current cell (moves only, renormalised without stay; mass at the goal stays there),
//! times each move by its length over the demonstrations' speed near the cell (scaled by the
//! ratio of the hand's speed to the demonstrations' speed at the current cell, clamped to
//! [0.5, 2], and floored at `min_speed`), and returns the expected position at the horizon of
//! the predicted goal's rollout ([`ForecastGoals::Predicted`], [target-pred]'s Algorithm 2: the
//! most probable goal, ties to the lower index) or the posterior mixture of every goal's
//! ([`ForecastGoals::Mixture`], ours, `-mix`), shifted by the hand's offset from its cell's
//! centre while the mass still moves.

use std::sync::Arc;

use super::gaze_prior::GazePrior;
use super::grid::STAY;
use super::model::GoalModel;
use crate::predict::{PredictError, Prediction, Predictor, check_obs, softmax};
use crate::trial::GazeObs;

/// Inference settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InferenceConfig {
    /// Multiplies the path log-likelihood before the prior is added (1: plain Bayes).
    pub likelihood_scale: f64,
    /// Floor of the speed that times a forecast move (m/s).
    pub min_speed: f64,
    /// Moves a forecast rolls out at most.
    pub max_forecast_moves: usize,
    /// Forecast mass below this in a cell is dropped.
    pub prune: f64,
    /// How the forecast rollout is timed.
    pub timing: ForecastTiming,
    /// Whose rollout the forecast is.
    pub forecast: ForecastGoals,
}

/// Which goals' policies a forecast rolls out; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForecastGoals {
    /// The predicted (most probable) goal's ([target-pred]'s).
    Predicted,
    /// Every goal's, mixed by p(G | psi) (ours, `-mix`).
    Mixture,
}

impl ForecastGoals {
    /// What a method's name gains with this choice ("" for the study's).
    pub fn suffix(self) -> &'static str {
        match self {
            Self::Predicted => "",
            Self::Mixture => "-mix",
        }
    }
}

/// How a forecast maps the policy's rollout to time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForecastTiming {
    /// Each move of the spreading distribution takes its expected length over the
    /// demonstrations' speed.
    Moves,
    /// The expected path (cell centres averaged over the distribution after each move) is
    /// walked at the demonstrations' speed near each of its points: a spreading distribution's
    /// sideways moves then cost no time.
    MeanPath,
}

impl Default for InferenceConfig {
    fn default() -> Self {
        Self {
            likelihood_scale: 1.0,
            min_speed: 0.05,
            max_forecast_moves: 100,
            prune: 1e-5,
            timing: ForecastTiming::MeanPath,
            forecast: ForecastGoals::Predicted,
        }
    }
}

/// An IRL goal predictor.
#[derive(Debug, Clone)]
pub struct IrlPredictor {
    name: String,
    model: Arc<GoalModel>,
    cfg: InferenceConfig,
    gaze: Option<GazePrior>,
    path: Vec<usize>,
    loglik: Vec<f64>,
    last: Option<(f64, Vec<f64>)>,
    speed: f64,
}

impl IrlPredictor {
    /// A predictor called `name` on `model`, with a gaze prior or a uniform one.
    pub fn new(
        name: &str,
        model: Arc<GoalModel>,
        cfg: InferenceConfig,
        gaze: Option<GazePrior>,
    ) -> Self {
        let k = model.goals();
        Self {
            name: name.to_string(),
            model,
            cfg,
            gaze,
            path: Vec::new(),
            loglik: vec![0.0; k],
            last: None,
            speed: 0.0,
        }
    }

    /// The cell path observed so far.
    pub fn path(&self) -> &[usize] {
        &self.path
    }

    /// p(G | psi) now (the prior alone before any observation).
    pub fn posterior(&self) -> Vec<f64> {
        let k = self.model.goals();
        let prior = match &self.gaze {
            Some(g) => g.prior(),
            None => vec![1.0 / k as f64; k],
        };
        let logits: Vec<f64> = (0..k)
            .map(|g| self.cfg.likelihood_scale * self.loglik[g] + prior[g].max(1e-300).ln())
            .collect();
        softmax(&logits)
    }

    /// Goal `g`'s policy rolled forward from the current cell (moves only): after each move the
    /// expected cell centre, the expected time of the move (length over the demonstrations'
    /// speed, scaled by `factor`) and the mass not yet at the goal; it stops once the path's
    /// time under the configured timing reaches `until` (later points would not be used).
    fn expected_path(&self, g: usize, factor: f64, until: f64) -> Vec<([f64; 3], f64, f64)> {
        let m = &self.model;
        let grid = &m.demos.grid;
        let goal = m.demos.goal_cells[g];
        let cur = *self.path.last().expect("observed");
        let mean = |d: &[(usize, f64)]| {
            let mut p = [0.0; 3];
            for &(s, w) in d {
                let c = grid.centre(s);
                (0..3).for_each(|k| p[k] += w * c[k]);
            }
            p
        };
        let mut d: Vec<(usize, f64)> = vec![(cur, 1.0)];
        let mut moving = if cur == goal { 0.0 } else { 1.0 };
        let mut out = vec![(grid.centre(cur), 0.0, moving)];
        let mut dense = vec![0.0f64; grid.len()];
        let mut t = 0.0;
        for _ in 0..self.cfg.max_forecast_moves {
            if moving < 1e-9 || t >= until {
                break;
            }
            let from = out[out.len() - 1].0;
            let mut dt = 0.0;
            for &(s, w) in &d {
                if s == goal {
                    dense[s] += w;
                    continue;
                }
                let lp = &m.log_pi[g][s];
                let stay = lp[STAY].exp();
                let v = (m.demos.features.speed(g, s) * factor).max(self.cfg.min_speed);
                for (a, la) in lp.iter().enumerate() {
                    if a == STAY {
                        continue;
                    }
                    if let Some(to) = grid.next(s, a) {
                        let p = la.exp() / (1.0 - stay).max(1e-12);
                        dense[to] += w * p;
                        dt += w * p * grid.step_length(a) / v;
                    }
                }
            }
            let mut next: Vec<(usize, f64)> = Vec::with_capacity(d.len() * 4);
            for (s, x) in dense.iter_mut().enumerate() {
                if *x > self.cfg.prune {
                    next.push((s, *x));
                }
                *x = 0.0;
            }
            let total: f64 = next.iter().map(|e| e.1).sum();
            next.iter_mut().for_each(|e| e.1 /= total.max(1e-300));
            let step = dt / moving;
            moving = next.iter().filter(|e| e.0 != goal).map(|e| e.1).sum();
            let to = mean(&next);
            t += match self.cfg.timing {
                ForecastTiming::Moves => step,
                ForecastTiming::MeanPath => self.mean_path_step(g, factor, &from, &to),
            };
            out.push((to, step, moving));
            d = next;
        }
        out
    }

    /// Time to walk the mean path from `a` to `b`: their distance over the demonstrations' speed
    /// near `a` toward goal `g`, scaled by `factor`, floored at `min_speed`.
    fn mean_path_step(&self, g: usize, factor: f64, a: &[f64; 3], b: &[f64; 3]) -> f64 {
        let m = &self.model;
        let len = (0..3).map(|k| (b[k] - a[k]).powi(2)).sum::<f64>().sqrt();
        let v =
            (m.demos.features.speed(g, m.demos.grid.cell_of(a)) * factor).max(self.cfg.min_speed);
        len / v
    }

    /// Expected position `h` s ahead under goal `g`'s policy, from the current cell.
    fn rollout(&self, g: usize, h: f64, here: &[f64]) -> [f64; 3] {
        let m = &self.model;
        let grid = &m.demos.grid;
        let cur = *self.path.last().expect("observed");
        let base = m.demos.features.speed(g, cur);
        let factor = if base > 1e-6 && self.speed > 0.0 {
            (self.speed / base).clamp(0.5, 2.0)
        } else {
            1.0
        };
        let c0 = grid.centre(cur);
        let offset = [0, 1, 2].map(|k| here[k] - c0[k]);
        let path = self.expected_path(g, factor, h);
        let (mut t, mut pos, mut moving) = (0.0, path[0].0, path[0].2);
        for w in path.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let step = match self.cfg.timing {
                ForecastTiming::Moves => b.1,
                ForecastTiming::MeanPath => self.mean_path_step(g, factor, &a.0, &b.0),
            };
            if t + step >= h {
                let u = ((h - t) / step.max(1e-12)).clamp(0.0, 1.0);
                pos = [0, 1, 2].map(|k| a.0[k] + u * (b.0[k] - a.0[k]));
                moving = a.2 + u * (b.2 - a.2);
                return [0, 1, 2].map(|k| pos[k] + moving * offset[k]);
            }
            t += step;
            pos = b.0;
            moving = b.2;
        }
        [0, 1, 2].map(|k| pos[k] + moving * offset[k])
    }
}

impl Predictor for IrlPredictor {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self) {
        self.path.clear();
        self.loglik.iter_mut().for_each(|l| *l = 0.0);
        self.last = None;
        self.speed = 0.0;
        if let Some(g) = &mut self.gaze {
            g.reset();
        }
    }

    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError> {
        check_obs(3, self.last.as_ref().map(|l| l.0), t, z)?;
        let grid = &self.model.demos.grid;
        let cell = grid.cell_of(z);
        let from = self.path.len();
        grid.extend_path(&mut self.path, cell);
        for i in from.max(1)..self.path.len() {
            let (s, to) = (self.path[i - 1], self.path[i]);
            let a = grid
                .action_between(s, to)
                .expect("extend_path moves to neighbours");
            for (g, l) in self.loglik.iter_mut().enumerate() {
                *l += self.model.log_pi[g][s][a];
            }
        }
        if let Some((t0, z0)) = &self.last {
            let d: f64 = z
                .iter()
                .zip(z0)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            let v = d / (t - t0);
            // A short exponential average: the speed over the last few samples.
            self.speed = if self.speed == 0.0 {
                v
            } else {
                0.5 * self.speed + 0.5 * v
            };
        }
        self.last = Some((t, z.to_vec()));
        Ok(())
    }

    fn observe_gaze(&mut self, gaze: &GazeObs) {
        if let Some(g) = &mut self.gaze {
            g.observe(gaze);
        }
    }

    fn predict(&self, goals: &[Vec<f64>]) -> Option<Prediction> {
        if self.path.is_empty() || goals.len() != self.model.goals() {
            return None;
        }
        let p = self.posterior();
        let mut endpoint = vec![0.0; 3];
        for (w, g) in p.iter().zip(&self.model.demos.goals) {
            (0..3).for_each(|k| endpoint[k] += w * g[k]);
        }
        Some(Prediction { endpoint, goals: p })
    }

    fn forecast(&self, h: f64) -> Option<Vec<f64>> {
        let (_, here) = self.last.as_ref()?;
        let p = self.posterior();
        if self.cfg.forecast == ForecastGoals::Predicted {
            let best = (0..p.len()).fold(0, |b, g| if p[g] > p[b] { g } else { b });
            return Some(self.rollout(best, h, here).to_vec());
        }
        let mut out = vec![0.0; 3];
        for (g, w) in p.iter().enumerate() {
            if *w < 1e-4 {
                continue;
            }
            let r = self.rollout(g, h, here);
            (0..3).for_each(|k| out[k] += w * r[k]);
        }
        let total: f64 = p.iter().filter(|w| **w >= 1e-4).sum();
        Some(out.into_iter().map(|v| v / total).collect())
    }
}
