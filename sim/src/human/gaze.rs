//! Gaze: fixations that reach the intended goal before the hand does.
//!
//! Contract: [`gaze_trajectory`] is a pure function of (participant-independent config, goals,
//! goal, timing, seed). The eyes fixate the hand's start, may glance at a distractor goal, then
//! saccade (40 ms) to the intended goal a lead time before the hand's onset and stay there, with
//! angular fixation noise. Used for the gaze prior p(G) of the target predictors (seed 000).

use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::math::{dist3, lerp3};

/// Gaze model settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GazeConfig {
    /// Eye position (m).
    pub eye: [f64; 3],
    /// Mean time by which the gaze's arrival at the goal leads the hand's onset (s).
    pub lead_mean: f64,
    /// Standard deviation of that lead (s).
    pub lead_sd: f64,
    /// Probability of a glance at another goal first.
    pub distractor_probability: f64,
    /// Fixation noise (degrees, standard deviation).
    pub fixation_noise_deg: f64,
    /// Saccade duration (s).
    pub saccade: f64,
    /// Sample rate (Hz).
    pub rate_hz: f64,
}

impl Default for GazeConfig {
    fn default() -> Self {
        Self {
            eye: [0.75, -0.05, 1.25],
            lead_mean: 0.3,
            lead_sd: 0.08,
            distractor_probability: 0.3,
            fixation_noise_deg: 1.0,
            saccade: 0.04,
            rate_hz: 60.0,
        }
    }
}

/// One gaze sample.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GazeSample {
    /// Time (s).
    pub t: f64,
    /// Point of regard (m).
    pub point: [f64; 3],
    /// The goal being fixated, if any (None at the start point and during saccades).
    pub target: Option<usize>,
}

/// Gaze from time 0 to `end` for a reach from `start` toward `goals[goal]` with onset `onset`.
pub fn gaze_trajectory(
    cfg: &GazeConfig,
    start: [f64; 3],
    goals: &[[f64; 3]],
    goal: usize,
    onset: f64,
    end: f64,
    rng: &mut impl Rng,
) -> Vec<GazeSample> {
    let std = Normal::new(0.0, 1.0).expect("finite");
    let arrive =
        (onset - (cfg.lead_mean + cfg.lead_sd * std.sample(rng)).max(0.05)).max(cfg.saccade);
    let mut plan: Vec<(f64, [f64; 3], Option<usize>)> = vec![(0.0, start, None)];
    if goals.len() > 1 && rng.random_bool(cfg.distractor_probability.clamp(0.0, 1.0)) {
        let mut other = rng.random_range(0..goals.len() - 1);
        if other >= goal {
            other += 1;
        }
        let glance = rng.random_range(0.12..0.25);
        plan.push((
            (arrive - glance - cfg.saccade).max(cfg.saccade),
            goals[other],
            Some(other),
        ));
    }
    plan.push((arrive - cfg.saccade, goals[goal], Some(goal)));
    let n = (end * cfg.rate_hz).floor() as usize;
    let noise = cfg.fixation_noise_deg.to_radians();
    (0..=n)
        .map(|i| {
            let t = i as f64 / cfg.rate_hz;
            let k = plan.iter().rposition(|p| p.0 <= t).unwrap_or(0);
            let (t0, target, id) = plan[k];
            let prev = if k > 0 { plan[k - 1].1 } else { target };
            let s = ((t - t0) / cfg.saccade).clamp(0.0, 1.0);
            let p = lerp3(prev, target, s);
            let r = dist3(cfg.eye, p) * noise;
            let point = [p[0] + r * std.sample(rng), p[1] + r * std.sample(rng), p[2]];
            GazeSample {
                t,
                point,
                target: if s >= 1.0 { id } else { None },
            }
        })
        .collect()
}
