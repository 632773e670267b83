//! SMEIRL: sampling-based maximum-entropy IRL with a linear reward ([target-pred]'s first IRL method).
//!
//! Contract: the reward is r(s, G) = w . [f(s, G), 1] (the cell's features and a per-move
//! constant); a path's return is R(psi) = sum_t gamma^t r(s_t) over its cells before the goal,
//! gamma the discount inference uses (`soft_vi.gamma`), so training and inference see one MDP.
//! The partition function of each demonstration tau_i is estimated by importance sampling from K
//! trajectories psi_ik of a fixed proposal q drawn from tau_i's own start cell
//! ([`sample_paths`]: each move drawn with probability proportional to exp(-sharpness * (change
//! of the distance to the goal) / cell), stay excluded, until the goal or `max_length_factor`
//! times the longest demonstration; unfinished samples are dropped):
//! Z_i ~ (1/K_i) sum_k exp(R(psi_ik) - log q(psi_ik)), with tau_i itself among the psi_ik where
//! [`SmeirlConfig::demo_in_samples`] says so (which bounds the objective above). The objective
//! (maximised) is [target-pred]'s L(w) = (1/M) sum_i [R(tau_i) - log Z_i] - l2 |w|^2, computed with logsumexp;
//! its gradient is the demonstrations' discounted features minus the importance-weighted
//! (softmax over R - log q) sample features of each one's own samples. [`SmeirlData`] holds the
//! discounted feature sums of every demonstration and sample; [`Smeirl::loss`] is -L as a
//! tensor, so Adam and autograd do the rest. For inference the learned reward goes through soft
//! value iteration with the same discount (< 1: a linear reward may be positive, and gamma = 1
//! needs every reward below -ln 27).

use rand::Rng;
use tch::{Kind, Tensor};

use super::IrlError;
use super::demos::Demos;
use super::grid::{ACTIONS, STAY};
use super::soft_vi::SoftViConfig;
use crate::nn::adam::AdamConfig;

/// SMEIRL settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmeirlConfig {
    /// Sampled trajectories per demonstration, from its own start (K).
    pub samples_per_demo: usize,
    /// How strongly the proposal moves toward the goal.
    pub proposal_sharpness: f64,
    /// A sample longer than this times the longest demonstration is dropped.
    pub max_length_factor: f64,
    /// L2 penalty on the weights.
    pub l2: f64,
    /// Optimiser.
    pub adam: AdamConfig,
    /// Soft value iteration for inference (gamma < 1); its gamma also discounts the returns
    /// training compares.
    pub soft_vi: SoftViConfig,
    /// Count each demonstration among its own samples (with its probability under the
    /// proposal), as guided cost learning (Finn, Levine and Abbeel, 2016) does: the objective
    /// is then bounded above, so a proposal that never wanders like the demonstrations cannot
    /// drive the weights to infinity (`reports/2026-12-24-smeirl-study.md`; off by default).
    pub demo_in_samples: bool,
}

impl Default for SmeirlConfig {
    fn default() -> Self {
        Self {
            samples_per_demo: 50,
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
            demo_in_samples: false,
        }
    }
}

/// The proposal's moves from cell `s` toward goal `g`: each neighbour (stay excluded) with its
/// unnormalised log weight, the largest weight `m` and the normaliser `z` of exp(weight - m).
/// The one definition [`sample_paths`] draws from and [`proposal_log_q`] scores with.
fn proposal_moves(
    demos: &Demos,
    g: usize,
    s: usize,
    cfg: &SmeirlConfig,
) -> (Vec<(usize, f64)>, f64, f64) {
    let grid = &demos.grid;
    let target = grid.centre(demos.goal_cells[g]);
    let dist = |s: usize| {
        let c = grid.centre(s);
        (0..3)
            .map(|k| (c[k] - target[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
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
    (moves, m, z)
}

/// The proposal's log probability of `path` toward goal `g` ([`sample_paths`]' moves), or
/// `None` where a step is not a move the proposal makes (a stay or a jump).
pub fn proposal_log_q(demos: &Demos, g: usize, path: &[usize], cfg: &SmeirlConfig) -> Option<f64> {
    let goal = demos.goal_cells[g];
    let mut logq = 0.0;
    for w in path.windows(2) {
        let (s, to) = (w[0], w[1]);
        if s == goal {
            break;
        }
        let (moves, m, z) = proposal_moves(demos, g, s, cfg);
        let (_, weight) = moves.iter().find(|(cell, _)| *cell == to)?;
        logq += weight - m - z.ln();
    }
    Some(logq)
}

/// sum_t gamma^t [f(s_t), 1] over a path's cells before the goal (the goal collects no
/// reward), `width + 1` values.
pub fn path_features(demos: &Demos, g: usize, path: &[usize], gamma: f64) -> Vec<f64> {
    let width = demos.features.width();
    let mut out = vec![0.0; width + 1];
    let mut discount = 1.0;
    for &s in path {
        if s == demos.goal_cells[g] {
            break;
        }
        let f = demos.features.of(g, s);
        (0..width).for_each(|k| out[k] += discount * f[k]);
        out[width] += discount;
        discount *= gamma;
    }
    out
}

/// Up to `count` proposal samples from cell `start` toward goal `g`, with their log q; see the
/// module docs.
pub fn sample_paths(
    demos: &Demos,
    g: usize,
    start: usize,
    count: usize,
    cfg: &SmeirlConfig,
    rng: &mut impl Rng,
) -> Vec<(Vec<usize>, f64)> {
    let goal = demos.goal_cells[g];
    let longest = demos.paths[g].iter().map(Vec::len).max().unwrap_or(1);
    let max_len = ((longest as f64) * cfg.max_length_factor).ceil() as usize;
    let mut out = Vec::with_capacity(count);
    let mut tries = 0;
    while out.len() < count && tries < 20 * count.max(1) {
        tries += 1;
        let mut s = start;
        let mut path = vec![s];
        let mut logq = 0.0;
        while s != goal && path.len() <= max_len {
            let (moves, m, z) = proposal_moves(demos, g, s, cfg);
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

/// Discounted feature sums of the demonstrations and of each one's samples, as tensors.
#[derive(Debug)]
pub struct SmeirlData {
    /// Demonstrations' features `[M, W]` (W = features + 1).
    pub demos: Tensor,
    /// Samples' features `[M, K, W]` (rows past a demonstration's K_i samples are 0).
    pub samples: Tensor,
    /// Samples' -log q `[M, K]`, -inf past each demonstration's K_i samples.
    pub neg_log_q: Tensor,
    /// ln K_i per demonstration `[M]`.
    pub log_k: Tensor,
    /// Demonstrations in all.
    pub m: usize,
    /// Weights of the reward (features + 1).
    pub width: usize,
}

impl SmeirlData {
    /// Features of `demos`' paths and of fresh proposal samples from each one's start, drawn
    /// from `rng` (demonstrations in goal order, samples in draw order).
    pub fn new(demos: &Demos, cfg: &SmeirlConfig, rng: &mut impl Rng) -> Result<Self, IrlError> {
        let gamma = cfg.soft_vi.gamma;
        let w = demos.features.width() + 1;
        let k = cfg.samples_per_demo + usize::from(cfg.demo_in_samples);
        let m = demos.count();
        let (mut d, mut sf) = (Vec::with_capacity(m * w), vec![0.0; m * k * w]);
        let (mut nlq, mut lk) = (vec![f64::NEG_INFINITY; m * k], Vec::with_capacity(m));
        let mut i = 0;
        for g in 0..demos.goals.len() {
            for (j, path) in demos.paths[g].iter().enumerate() {
                d.extend(path_features(demos, g, path, gamma));
                let start = path.first().copied().ok_or_else(|| {
                    IrlError::bad("demonstrations", format!("goal {g}, path {j} is empty"))
                })?;
                let mut samples = sample_paths(demos, g, start, cfg.samples_per_demo, cfg, rng);
                if samples.is_empty() {
                    return Err(IrlError::bad(
                        "smeirl.proposal_sharpness",
                        format!(
                            "no proposal sample from the start of goal {g}'s demonstration {j} reached the goal; raise the sharpness or max_length_factor"
                        ),
                    ));
                }
                if cfg.demo_in_samples {
                    let lq = proposal_log_q(demos, g, path, cfg).ok_or_else(|| {
                        IrlError::bad(
                            "demonstrations",
                            format!("goal {g}, path {j} has a step that is not one grid move"),
                        )
                    })?;
                    samples.push((path.clone(), lq));
                }
                for (n, (p, lq)) in samples.iter().enumerate() {
                    let row = (i * k + n) * w;
                    sf[row..row + w].copy_from_slice(&path_features(demos, g, p, gamma));
                    nlq[i * k + n] = -lq;
                }
                lk.push((samples.len() as f64).ln());
                i += 1;
            }
        }
        let (mi, ki, wi) = (m as i64, k as i64, w as i64);
        Ok(Self {
            demos: Tensor::from_slice(&d).view([mi, wi]),
            samples: Tensor::from_slice(&sf).view([mi, ki, wi]),
            neg_log_q: Tensor::from_slice(&nlq).view([mi, ki]),
            log_k: Tensor::from_slice(&lk),
            m,
            width: w,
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
    /// Zero weights for `width` values (features + 1).
    pub fn new(width: usize) -> Self {
        Self {
            w: Tensor::zeros([width as i64], (Kind::Double, tch::Device::Cpu))
                .set_requires_grad(true),
        }
    }

    /// -L(w); see the module docs.
    pub fn loss(&self, data: &SmeirlData, l2: f64) -> Tensor {
        let rd = data.demos.matmul(&self.w);
        let rs = data.samples.matmul(&self.w) + &data.neg_log_q;
        let log_z = rs.logsumexp([1], false) - &data.log_k;
        let total = (rd - log_z).sum(Kind::Double);
        -(total / data.m as f64) + (&self.w * &self.w).sum(Kind::Double) * l2
    }

    /// The weights as numbers.
    pub fn weights(&self) -> Result<Vec<f64>, IrlError> {
        Vec::<f64>::try_from(self.w.detach()).map_err(|e| IrlError::bad("smeirl.w", e.to_string()))
    }

    /// Rewards of every goal and cell.
    pub fn rewards(&self, demos: &Demos) -> Result<Vec<Vec<f64>>, IrlError> {
        let w = self.weights()?;
        let width = demos.features.width();
        if w.len() != width + 1 {
            return Err(IrlError::bad(
                "smeirl.w",
                format!("{} weights for {width} features + 1", w.len()),
            ));
        }
        Ok((0..demos.goals.len())
            .map(|g| {
                demos
                    .features
                    .goal_rows(g)
                    .map(|f| (0..width).map(|k| w[k] * f[k]).sum::<f64>() + w[width])
                    .collect()
            })
            .collect())
    }
}
