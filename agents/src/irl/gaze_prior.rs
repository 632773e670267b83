//! p(G | gaze so far): the gaze prior of goal inference ([target-pred]'s multimodal prediction).
//!
//! Contract (the model): the eyes are in one of k + 1 states, fixating goal G (k goals) or
//! something else (the hand's start, a saccade). Between two tracker samples dt apart the state is
//! kept with probability exp(-switch_rate dt), otherwise redrawn uniformly. A tracker sample
//! with direction d and confidence c has likelihood N_sphere(angle(d, d_G); sigma / sqrt(c)) in
//! state G, d_G and sigma calibrated on the training participants ([`GazeCalibration`]: the
//! mean direction of each goal's samples during the movement, and the angular spread around it),
//! and a flat `other_density` (per steradian) in the other state; a dropout carries no
//! evidence. [`GazePrior::observe`] is the exact forward filter of that hidden Markov model;
//! [`GazePrior::prior`] spreads the other state's mass evenly over the goals and mixes in a
//! `floor` of the uniform prior, so gaze never rules a goal out:
//! p(G) = (1 - floor) (b_G + b_other / k) + floor / k.

use super::IrlError;
use crate::trial::{GazeObs, Trial};

/// Gaze prior settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GazePriorConfig {
    /// Rate at which the fixated thing changes (1/s).
    pub switch_rate: f64,
    /// Density of a sample's direction when no goal is fixated (per steradian).
    pub other_density: f64,
    /// Share of the uniform prior mixed in.
    pub floor: f64,
    /// Smallest angular spread used (degrees).
    pub min_sigma_deg: f64,
}

impl Default for GazePriorConfig {
    fn default() -> Self {
        Self {
            switch_rate: 2.0,
            other_density: 2.0,
            floor: 0.05,
            min_sigma_deg: 0.5,
        }
    }
}

/// Each goal's gaze direction and the spread around it, from training trials.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GazeCalibration {
    /// Mean unit direction per goal.
    pub directions: Vec<[f64; 3]>,
    /// Angular spread (radians, per axis).
    pub sigma: f64,
}

fn angle(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let c: f64 = (0..3).map(|k| a[k] * b[k]).sum();
    c.clamp(-1.0, 1.0).acos()
}

impl GazeCalibration {
    /// Calibrates on `trials` (training participants): for each goal, the valid tracker samples
    /// from the movement's first sample on (the eyes are on the goal by then in most trials);
    /// sigma from the median angle to the mean (the median of a Rayleigh variable is
    /// sigma sqrt(2 ln 2)). Errors if a goal has no gaze.
    pub fn fit(trials: &[Trial], goals: usize) -> Result<Self, IrlError> {
        let mut sums = vec![[0.0f64; 3]; goals];
        let mut per_goal: Vec<Vec<[f64; 3]>> = vec![Vec::new(); goals];
        for t in trials {
            let Some(start) = t.samples.first().map(|s| s.0) else {
                continue;
            };
            for g in &t.gaze {
                if let (true, Some(d)) = (g.t >= start, g.direction) {
                    per_goal[t.goal.min(goals - 1)].push(d);
                    for k in 0..3 {
                        sums[t.goal.min(goals - 1)][k] += d[k];
                    }
                }
            }
        }
        if let Some(g) = per_goal.iter().position(Vec::is_empty) {
            return Err(IrlError::bad(
                "gaze",
                format!(
                    "goal {g} has no eye-tracker samples among the training trials (a dataset without gaze/?)"
                ),
            ));
        }
        let directions: Vec<[f64; 3]> = sums
            .iter()
            .map(|s| {
                let n = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt().max(1e-12);
                [s[0] / n, s[1] / n, s[2] / n]
            })
            .collect();
        let mut angles: Vec<f64> = per_goal
            .iter()
            .zip(&directions)
            .flat_map(|(ds, m)| ds.iter().map(move |d| angle(d, m)))
            .collect();
        angles.sort_by(f64::total_cmp);
        let median = angles[angles.len() / 2];
        Ok(Self {
            directions,
            sigma: median / (2.0 * 2f64.ln()).sqrt(),
        })
    }
}

/// The forward filter over what the eyes fixate.
#[derive(Debug, Clone, PartialEq)]
pub struct GazePrior {
    cal: GazeCalibration,
    cfg: GazePriorConfig,
    belief: Vec<f64>,
    last_t: Option<f64>,
}

impl GazePrior {
    /// A filter with no evidence yet (uniform over the k + 1 states).
    pub fn new(cal: GazeCalibration, cfg: GazePriorConfig) -> Self {
        let k = cal.directions.len();
        Self {
            belief: vec![1.0 / (k + 1) as f64; k + 1],
            cal,
            cfg,
            last_t: None,
        }
    }

    /// Forgets all evidence.
    pub fn reset(&mut self) {
        let n = self.belief.len();
        self.belief.iter_mut().for_each(|b| *b = 1.0 / n as f64);
        self.last_t = None;
    }

    /// Takes one tracker sample.
    pub fn observe(&mut self, g: &GazeObs) {
        let n = self.belief.len();
        if let Some(t0) = self.last_t {
            let keep = (-self.cfg.switch_rate.max(0.0) * (g.t - t0).max(0.0)).exp();
            self.belief
                .iter_mut()
                .for_each(|b| *b = keep * *b + (1.0 - keep) / n as f64);
        }
        self.last_t = Some(g.t);
        let Some(d) = g.direction else {
            return;
        };
        let sigma = self.cal.sigma.max(self.cfg.min_sigma_deg.to_radians())
            / g.confidence.clamp(0.05, 1.0).sqrt();
        let norm = 1.0 / (2.0 * std::f64::consts::PI * sigma * sigma);
        for (b, m) in self.belief.iter_mut().zip(&self.cal.directions) {
            let a = angle(&d, m);
            *b *= norm * (-a * a / (2.0 * sigma * sigma)).exp();
        }
        self.belief[n - 1] *= self.cfg.other_density;
        let s: f64 = self.belief.iter().sum();
        if s > 0.0 && s.is_finite() {
            self.belief.iter_mut().for_each(|b| *b /= s);
        } else {
            self.belief.iter_mut().for_each(|b| *b = 1.0 / n as f64);
        }
    }

    /// p(G | gaze so far); see the module docs.
    pub fn prior(&self) -> Vec<f64> {
        let k = self.cal.directions.len();
        let other = self.belief[k];
        let f = self.cfg.floor.clamp(0.0, 1.0);
        self.belief[..k]
            .iter()
            .map(|b| (1.0 - f) * (b + other / k as f64) + f / k as f64)
            .collect()
    }
}
