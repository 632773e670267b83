//! SMEIRL: sampling-based maximum-entropy IRL with a linear reward ([target-pred]'s first IRL method).
//!
//! Contract: the reward is r(s, G) = w . [f(s, G), 1] (the cell's features and a per-move
//! constant). The partition function of goal G is estimated by importance sampling from K
//! trajectories psi_k of a fixed proposal q ([`sample_paths`]: from a demonstration's start cell,
//! each move drawn with probability proportional to exp(-sharpness * (change of the distance to
//! the goal) / cell), stay excluded, until the goal or `max_length_factor` times the longest
//! demonstration; unfinished samples are dropped): Z_G ~ (1/K) sum_k exp(R(psi_k) - log q(psi_k)).
//! The objective (maximised) is L(w) = sum_G (1/M) sum_{i in G} [R(tau_i) - log Z_G] - l2 |w|^2,
//! computed with logsumexp; its gradient is the demonstrations' features minus the
//! importance-weighted (softmax over R - log q) sample features. [`SmeirlData`] holds the summed
//! features of every demonstration and sample; [`Smeirl::loss`] is -L as a tensor, so Adam and
//! autograd do the rest. For inference the learned reward goes through soft value iteration with
//! the configured discount (< 1: a linear reward may be positive, and gamma = 1 needs every reward
//! below -ln 27).

use rand::Rng;
use tch::{Kind, Tensor};

use super::IrlError;
use super::demos::Demos;
use super::features::N_FEATURES;
use super::grid::{ACTIONS, STAY};
use super::soft_vi::SoftViConfig;
use crate::nn::adam::AdamConfig;

/// Weights of the linear reward: the features and the per-move constant.
pub const N_WEIGHTS: usize = N_FEATURES + 1;

/// SMEIRL settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmeirlConfig {
    /// Sampled trajectories per goal (K).
    pub samples_per_goal: usize,
    /// How strongly the proposal moves toward the goal.
    pub proposal_sharpness: f64,
    /// A sample longer than this times the longest demonstration is dropped.
    pub max_length_factor: f64,
    /// L2 penalty on the weights.
    pub l2: f64,
    /// Optimiser.
    pub adam: AdamConfig,
    /// Soft value iteration for inference (gamma < 1).
    pub soft_vi: SoftViConfig,
}

impl Default for SmeirlConfig {
    fn default() -> Self {
        Self {
            samples_per_goal: 400,
            proposal_sharpness: 1.5,
            max_length_factor: 3.0,
            l2: 1e-3,
            adam: AdamConfig {
                lr: 0.05,
                ..Default::default()
            },
            soft_vi: SoftViConfig {
                gamma: 0.95,
                ..Default::default()
            },
        }
    }
}

/// Summed [f, 1] of a path's cells before the goal (the goal collects no reward).
pub fn path_features(demos: &Demos, g: usize, path: &[usize]) -> [f64; N_WEIGHTS] {
    let mut out = [0.0; N_WEIGHTS];
    for &s in path {
        if s == demos.goal_cells[g] {
            break;
        }
        let f = demos.features.of(g, s);
        (0..N_FEATURES).for_each(|k| out[k] += f[k]);
        out[N_FEATURES] += 1.0;
    }
    out
}

/// K proposal samples toward goal `g` with their log q; see the module docs.
pub fn sample_paths(
    demos: &Demos,
    g: usize,
    cfg: &SmeirlConfig,
    rng: &mut impl Rng,
) -> Vec<(Vec<usize>, f64)> {
    let grid = &demos.grid;
    let goal = demos.goal_cells[g];
    let target = grid.centre(goal);
    let dist = |s: usize| {
        let c = grid.centre(s);
        (0..3)
            .map(|k| (c[k] - target[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let longest = demos.paths[g].iter().map(Vec::len).max().unwrap_or(1);
    let max_len = ((longest as f64) * cfg.max_length_factor).ceil() as usize;
    let starts: Vec<usize> = demos.paths[g]
        .iter()
        .filter_map(|p| p.first().copied())
        .collect();
    let mut out = Vec::with_capacity(cfg.samples_per_goal);
    let mut tries = 0;
    while out.len() < cfg.samples_per_goal && tries < 20 * cfg.samples_per_goal.max(1) {
        tries += 1;
        let mut s = starts[rng.random_range(0..starts.len())];
        let mut path = vec![s];
        let mut logq = 0.0;
        while s != goal && path.len() <= max_len {
            let d0 = dist(s);
            let mut moves: Vec<(usize, f64)> = Vec::with_capacity(26);
            for a in 0..ACTIONS.len() {
                if a == STAY {
                    continue;
                }
                if let Some(to) = grid.next(s, a) {
                    moves.push((
                        to,
                        -cfg.proposal_sharpness * (dist(to) - d0) / grid.resolution(),
                    ));
                }
            }
            let m = moves.iter().map(|e| e.1).fold(f64::NEG_INFINITY, f64::max);
            let z: f64 = moves.iter().map(|e| (e.1 - m).exp()).sum();
            let mut u = rng.random::<f64>() * z;
            let mut pick = moves.len() - 1;
            for (i, e) in moves.iter().enumerate() {
                u -= (e.1 - m).exp();
                if u <= 0.0 {
                    pick = i;
                    break;
                }
            }
            logq += moves[pick].1 - m - z.ln();
            s = moves[pick].0;
            path.push(s);
        }
        if s == goal {
            out.push((path, logq));
        }
    }
    out
}

/// Summed features of the demonstrations and the samples, per goal, as tensors.
#[derive(Debug)]
pub struct SmeirlData {
    /// Per goal: demonstrations' features `[n_G, N_WEIGHTS]`.
    pub demos: Vec<Tensor>,
    /// Per goal: samples' features `[K_G, N_WEIGHTS]`.
    pub samples: Vec<Tensor>,
    /// Per goal: samples' log q `[K_G]`.
    pub log_q: Vec<Tensor>,
    /// Demonstrations in all.
    pub m: usize,
}

fn rows(v: &[[f64; N_WEIGHTS]]) -> Tensor {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    Tensor::from_slice(&flat).view([-1, N_WEIGHTS as i64])
}

impl SmeirlData {
    /// Features of `demos`' paths and of fresh proposal samples drawn from `rng`.
    pub fn new(demos: &Demos, cfg: &SmeirlConfig, rng: &mut impl Rng) -> Result<Self, IrlError> {
        let (mut d, mut s, mut q) = (Vec::new(), Vec::new(), Vec::new());
        for g in 0..demos.goals.len() {
            let f: Vec<[f64; N_WEIGHTS]> = demos.paths[g]
                .iter()
                .map(|p| path_features(demos, g, p))
                .collect();
            let samples = sample_paths(demos, g, cfg, rng);
            if samples.is_empty() {
                return Err(IrlError::bad(
                    "smeirl.proposal_sharpness",
                    format!(
                        "no proposal sample reached goal {g}; raise the sharpness or max_length_factor"
                    ),
                ));
            }
            let sf: Vec<[f64; N_WEIGHTS]> = samples
                .iter()
                .map(|(p, _)| path_features(demos, g, p))
                .collect();
            let lq: Vec<f64> = samples.iter().map(|e| e.1).collect();
            d.push(rows(&f));
            s.push(rows(&sf));
            q.push(Tensor::from_slice(&lq));
        }
        Ok(Self {
            demos: d,
            samples: s,
            log_q: q,
            m: demos.count(),
        })
    }
}

/// The linear reward's weights.
#[derive(Debug)]
pub struct Smeirl {
    /// `[N_WEIGHTS]`, double precision, requires grad.
    pub w: Tensor,
}

impl Smeirl {
    /// Zero weights.
    pub fn new() -> Self {
        Self {
            w: Tensor::zeros([N_WEIGHTS as i64], (Kind::Double, tch::Device::Cpu))
                .set_requires_grad(true),
        }
    }

    /// -L(w); see the module docs.
    pub fn loss(&self, data: &SmeirlData, l2: f64) -> Tensor {
        let mut total = Tensor::zeros([], (Kind::Double, tch::Device::Cpu));
        for ((d, s), q) in data.demos.iter().zip(&data.samples).zip(&data.log_q) {
            let rd = d.matmul(&self.w);
            let rs = s.matmul(&self.w) - q;
            let k = rs.size()[0] as f64;
            let log_z = rs.logsumexp([0], false) - k.ln();
            total += (rd - log_z).sum(Kind::Double);
        }
        -(total / data.m as f64) + (&self.w * &self.w).sum(Kind::Double) * l2
    }

    /// The weights as numbers.
    pub fn weights(&self) -> Result<Vec<f64>, IrlError> {
        Vec::<f64>::try_from(self.w.detach()).map_err(|e| IrlError::bad("smeirl.w", e.to_string()))
    }

    /// Rewards of every goal and cell.
    pub fn rewards(&self, demos: &Demos) -> Result<Vec<Vec<f64>>, IrlError> {
        let w = self.weights()?;
        Ok((0..demos.goals.len())
            .map(|g| {
                demos
                    .features
                    .goal_rows(g)
                    .iter()
                    .map(|f| (0..N_FEATURES).map(|k| w[k] * f[k]).sum::<f64>() + w[N_FEATURES])
                    .collect()
            })
            .collect())
    }
}

impl Default for Smeirl {
    fn default() -> Self {
        Self::new()
    }
}
