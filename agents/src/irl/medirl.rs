//! MEDIRL (Wulfmeier et al. 2015): a reward network trained by the maximum-entropy gradient
//! mu_D - E\[mu\].
//!
//! Contract: [`RewardNet`] maps a cell's features to its reward r = g(f; w), g a tanh MLP with a
//! linear output ([`RewardForm::Free`], [target-pred]'s; soft value iteration then needs
//! gamma < 1), or r = -(ln 27 + cost_floor + softplus(g(f; w))) ([`RewardForm::Capped`], ours,
//! `-capped`: a cost above ln 27 on every cell, so gamma = 1 converges and goal inference
//! telescopes exactly, see [`super::soft_vi`]). One network serves every goal (its inputs are
//! that goal's features).
//! [`medirl_step`] is one iteration: rewards of every (goal, cell); per goal (in parallel) soft
//! value iteration to convergence, the policy exp(Q - V), the discounted forward pass E\[mu\]
//! from gamma p0 + (1 - gamma) mu_D (p0 the demonstrations' start cells, mu_D their visits;
//! [`super::soft_vi::likelihood_start`]); the gradient n_G (mu_D - E\[mu\]) / M is then exactly
//! that of the mean log-likelihood with respect to each reward at any gamma, pushed back
//! through the network as the output gradient (loss = -sum r * grad, so backward gives exactly
//! that gradient); weight decay through Adam's L2 term. It reports the mean negative
//! log-likelihood per demonstration before the step, |mu_D - E\[mu\]|_1 per demonstration and the
//! largest number of value-iteration sweeps.

use rayon::prelude::*;
use tch::{Kind, Tensor, nn};

use super::IrlError;
use super::demos::Demos;
use super::grid::Grid;
use super::soft_vi::{
    SoftViConfig, demo_visits, expected_visits, likelihood_start, log_policy, path_log_likelihood,
    soft_value_iteration,
};
use crate::nn::adam::{Adam, AdamConfig};
use crate::nn::mlp::Mlp;

/// The reward network's output; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RewardForm {
    /// r = g(f; w) ([target-pred]'s; needs gamma < 1).
    Free,
    /// r = -(ln 27 + cost_floor + softplus(g(f; w))) (ours, `-capped`; allows gamma = 1).
    Capped,
}

impl RewardForm {
    /// What a method's name gains with this form ("" for the study's).
    pub fn suffix(self) -> &'static str {
        match self {
            Self::Free => "",
            Self::Capped => "-capped",
        }
    }
}

/// MEDIRL settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MedirlConfig {
    /// Hidden layer widths of the reward network.
    pub hidden: Vec<i64>,
    /// The reward's form (free needs `soft_vi.gamma` < 1).
    pub reward: RewardForm,
    /// Cost added above ln 27 on every cell (capped form only).
    pub cost_floor: f64,
    /// Optimiser (weight decay = the L2 regulariser's gradient).
    pub adam: AdamConfig,
    /// Soft value iteration and forward pass.
    pub soft_vi: SoftViConfig,
}

impl Default for MedirlConfig {
    fn default() -> Self {
        Self {
            hidden: vec![32, 32],
            reward: RewardForm::Free,
            cost_floor: 0.01,
            adam: AdamConfig {
                lr: 0.01,
                weight_decay: 1e-4,
                ..Default::default()
            },
            // The reference implementations' discount (see ../shared/notes/algorithms.md).
            soft_vi: SoftViConfig {
                gamma: 0.9,
                ..Default::default()
            },
        }
    }
}

/// The reward network.
#[derive(Debug)]
pub struct RewardNet {
    vs: nn::VarStore,
    mlp: Mlp,
    form: RewardForm,
    floor: f64,
}

/// Every (goal, cell)'s features as one `[goals * cells, width]` tensor, goal-major.
pub fn feature_tensor(demos: &Demos) -> Tensor {
    let rows: Vec<f32> = (0..demos.goals.len())
        .flat_map(|g| {
            demos
                .features
                .goal_rows(g)
                .flatten()
                .map(|v| *v as f32)
                .collect::<Vec<_>>()
        })
        .collect();
    Tensor::from_slice(&rows).view([-1, demos.features.width() as i64])
}

impl RewardNet {
    /// A network of the configured shape on `inputs` features, initialised from libtorch's
    /// generator seeded with `seed`.
    pub fn new(cfg: &MedirlConfig, inputs: usize, seed: u64) -> Self {
        tch::manual_seed(seed as i64);
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let mut widths = vec![inputs as i64];
        widths.extend(&cfg.hidden);
        widths.push(1);
        let mlp = Mlp::new(&(vs.root() / "reward"), &widths);
        Self {
            vs,
            mlp,
            form: cfg.reward,
            floor: cfg.cost_floor,
        }
    }

    /// Rewards of feature rows `x` (`[rows, width]` -> `[rows]`).
    pub fn forward(&self, x: &Tensor) -> Tensor {
        let g = self.mlp.forward(x).squeeze_dim(-1);
        match self.form {
            RewardForm::Free => g,
            RewardForm::Capped => -(g.softplus() + (ACTIONS_LN + self.floor)),
        }
    }

    /// Rewards of every goal and cell of `demos`.
    pub fn rewards(&self, demos: &Demos) -> Result<Vec<Vec<f64>>, IrlError> {
        let r = tch::no_grad(|| self.forward(&feature_tensor(demos)));
        let flat: Vec<f64> = Vec::<f64>::try_from(r.to_kind(Kind::Double))
            .map_err(|e| IrlError::bad("reward network", e.to_string()))?;
        Ok(flat.chunks(demos.grid.len()).map(<[f64]>::to_vec).collect())
    }

    /// Trainable parameters, in a fixed order.
    pub fn parameters(&self) -> Vec<Tensor> {
        let mut v: Vec<(String, Tensor)> = self.vs.variables().into_iter().collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v.into_iter().map(|(_, t)| t).collect()
    }

    /// Named weights.
    pub fn weights(&self) -> Vec<(String, Tensor)> {
        let mut v: Vec<(String, Tensor)> = self
            .vs
            .variables()
            .into_iter()
            .map(|(n, t)| (n, t.detach().copy()))
            .collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    /// Copies in weights saved by [`RewardNet::weights`]; names what is missing or misshapen.
    pub fn load_weights(&mut self, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String> {
        for (name, mut var) in self.vs.variables() {
            let t = get(&name).ok_or_else(|| format!("no tensor '{name}'"))?;
            if t.size() != var.size() {
                return Err(format!(
                    "'{name}' has shape {:?}, expected {:?}",
                    t.size(),
                    var.size()
                ));
            }
            tch::no_grad(|| var.copy_(&t));
        }
        Ok(())
    }
}

/// ln 27, the number of moves' log.
const ACTIONS_LN: f64 = 3.295_836_866_004_329;

/// What one MEDIRL iteration measured.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    /// Mean negative log-likelihood per demonstration (before the step).
    pub nll: f64,
    /// |mu_D - E\[mu\]|_1 per demonstration.
    pub svf_l1: f64,
    /// Most value-iteration sweeps over the goals.
    pub sweeps: usize,
}

/// One goal's gradient of the summed log-likelihood of `paths` with respect to each cell's
/// reward (sum over paths of visits - E\[mu\] from [`likelihood_start`]), the summed negative
/// log-likelihood and the value-iteration sweeps.
pub fn goal_gradient(
    grid: &Grid,
    goal: usize,
    reward: &[f64],
    paths: &[Vec<usize>],
    vi: &SoftViConfig,
) -> Result<(Vec<f64>, f64, usize), IrlError> {
    let n = grid.len();
    let sol = soft_value_iteration(grid, goal, reward, vi)?;
    let lp = log_policy(grid, goal, reward, &sol.v, vi.gamma);
    let mu_d = demo_visits(n, goal, paths);
    let p0 = likelihood_start(n, paths, &mu_d, vi.gamma);
    let e_mu = expected_visits(grid, goal, &lp, &p0, vi)?;
    let k = paths.len() as f64;
    let grad: Vec<f64> = mu_d.iter().zip(&e_mu).map(|(a, b)| k * (a - b)).collect();
    let nll: f64 = paths
        .iter()
        .map(|p| -path_log_likelihood(grid, &lp, p))
        .sum();
    Ok((grad, nll, sol.sweeps))
}

/// The demonstrations of a maximum-entropy problem: a grid, each goal's cell and each goal's
/// demonstration paths ([`Demos`] is one).
#[derive(Debug, Clone, Copy)]
pub struct Problem<'a> {
    /// The grid.
    pub grid: &'a Grid,
    /// Each goal's cell.
    pub goal_cells: &'a [usize],
    /// Each goal's demonstration paths.
    pub paths: &'a [Vec<Vec<usize>>],
}

impl<'a> From<&'a Demos> for Problem<'a> {
    fn from(d: &'a Demos) -> Self {
        Self {
            grid: &d.grid,
            goal_cells: &d.goal_cells,
            paths: &d.paths,
        }
    }
}

/// One MEDIRL iteration; see the module docs. `inputs` are the features of every (goal, cell),
/// goal-major ([`feature_tensor`]).
pub fn medirl_step(
    net: &RewardNet,
    params: &[Tensor],
    opt: &mut Adam,
    problem: Problem<'_>,
    inputs: &Tensor,
    vi: &SoftViConfig,
) -> Result<StepReport, IrlError> {
    let r = net.forward(inputs);
    let flat: Vec<f64> = Vec::<f64>::try_from(r.detach().to_kind(Kind::Double))
        .map_err(|e| IrlError::bad("reward network", e.to_string()))?;
    let n = problem.grid.len();
    if flat.len() != n * problem.goal_cells.len() {
        return Err(IrlError::bad(
            "inputs",
            format!(
                "{} rows for {} goals x {n} cells",
                flat.len(),
                problem.goal_cells.len()
            ),
        ));
    }
    let per_goal: Vec<Result<_, IrlError>> = (0..problem.goal_cells.len())
        .into_par_iter()
        .map(|g| {
            goal_gradient(
                problem.grid,
                problem.goal_cells[g],
                &flat[g * n..(g + 1) * n],
                &problem.paths[g],
                vi,
            )
        })
        .collect();
    let m = problem.paths.iter().map(Vec::len).sum::<usize>().max(1) as f64;
    let mut grad = Vec::with_capacity(flat.len());
    let (mut nll, mut l1, mut sweeps) = (0.0, 0.0, 0);
    for res in per_goal {
        let (g, total, s) = res?;
        grad.extend(g.iter().map(|v| (v / m) as f32));
        l1 += g.iter().map(|v| v.abs()).sum::<f64>() / m;
        nll += total / m;
        sweeps = sweeps.max(s);
    }
    let grad = Tensor::from_slice(&grad);
    let loss = -(r * grad).sum(Kind::Float);
    opt.backward_step(params, &loss);
    Ok(StepReport {
        nll,
        svf_l1: l1,
        sweeps,
    })
}
