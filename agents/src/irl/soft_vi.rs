//! Maximum-entropy planning on the grid: soft value iteration, the stochastic policy, the
//! forward pass of expected state visitation, and path log-likelihoods, all in log space.
//!
//! Contract: for a goal cell (absorbing, value 0, no reward collected there) and a reward per
//! cell, [`soft_value_iteration`] iterates Q(s, a) = r(s) + gamma V(s'), V(s) = logsumexp_a Q(s, a)
//! over the available moves (Jacobi sweeps from V = 0) until max |dV| < tolerance, or fails
//! naming the residual. With gamma = 1 the values are finite only if every reward lies below
//! -ln 27 (each of the 27 moves then carries less than its share of probability mass), which is
//! checked. [`log_policy`] is log pi(a|s) = Q(s, a) - V(s) (-inf for moves off the grid; at the
//! goal, which the MDP never leaves, uniform over its moves, so a path that passes through a goal
//! cell is scored without a special case). [`expected_visits`] is the discounted forward pass:
//! D_0 = p0, D_{t+1}(s') = gamma sum_s D_t(s) pi(a|s) [s -> s'] over non-goal s (time outer,
//! states inner), E\[mu\] = sum_t D_t over non-goal cells, until the mass still moving falls
//! below a tolerance; from a single cell s it is dV(s)/dr. [`demo_visits`] is mu_D, the mean
//! visits of the demonstrations' paths (up to their first arrival at the goal). sum_t
//! log pi(a_t|s_t) of a path s_0..s_T that ends at the goal equals sum_{t<T} r(s_t) - V(s_0) -
//! (1 - gamma) sum_{0<t<T} V(s_t), so its gradient with respect to r is (visits of the path) -
//! E\[mu\] from gamma delta(s_0) + (1 - gamma) (visits of the path) ([`likelihood_start`]; with
//! gamma = 1 the start alone): that is the MaxEnt log-likelihood gradient MEDIRL uses (a test
//! checks it against finite differences at gamma 1 and 0.9).

use super::IrlError;
use super::grid::{ACTIONS, Grid};

/// Soft value iteration settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SoftViConfig {
    /// Discount (0 < gamma <= 1; 1 needs every reward below -ln 27).
    pub gamma: f64,
    /// Convergence: largest change of V in a sweep.
    pub tolerance: f64,
    /// Sweeps before giving up.
    pub max_sweeps: usize,
    /// The forward pass stops when the mass still moving falls below this.
    pub visit_tolerance: f64,
    /// Forward-pass steps before giving up.
    pub max_visit_steps: usize,
}

impl Default for SoftViConfig {
    fn default() -> Self {
        Self {
            gamma: 1.0,
            tolerance: 1e-6,
            max_sweeps: 5000,
            visit_tolerance: 1e-6,
            max_visit_steps: 20_000,
        }
    }
}

impl SoftViConfig {
    /// Every setting in its range, named under `prefix` (`learner.medirl.soft_vi.`): gamma is
    /// checked by each learner, which knows whether its reward may be positive.
    pub fn check(&self, prefix: &str) -> Result<(), crate::error::Error> {
        crate::error::check_fields(
            prefix,
            &[
                (
                    "tolerance",
                    self.tolerance.is_finite() && self.tolerance > 0.0,
                    "a positive number",
                ),
                (
                    "max_sweeps",
                    (1..=1_000_000).contains(&self.max_sweeps),
                    "in 1..=1000000",
                ),
                (
                    "visit_tolerance",
                    self.visit_tolerance.is_finite() && self.visit_tolerance > 0.0,
                    "a positive number",
                ),
                (
                    "max_visit_steps",
                    (1..=1_000_000).contains(&self.max_visit_steps),
                    "in 1..=1000000",
                ),
            ],
        )
    }
}

/// Converged soft values of one goal.
#[derive(Debug, Clone, PartialEq)]
pub struct SoftValues {
    /// V(s) per cell (0 at the goal).
    pub v: Vec<f64>,
    /// Sweeps taken.
    pub sweeps: usize,
    /// Largest change in the last sweep.
    pub residual: f64,
}

fn logsumexp(x: &[f64]) -> f64 {
    let m = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + x.iter().map(|v| (v - m).exp()).sum::<f64>().ln()
}

/// Checks a reward vector and settings.
fn check(grid: &Grid, goal: usize, reward: &[f64], cfg: &SoftViConfig) -> Result<(), IrlError> {
    if reward.len() != grid.len() {
        return Err(IrlError::bad(
            "reward",
            format!("{} values for {} cells", reward.len(), grid.len()),
        ));
    }
    if goal >= grid.len() {
        return Err(IrlError::bad(
            "goal",
            format!("cell {goal} of {}", grid.len()),
        ));
    }
    if let Some(s) = reward.iter().position(|r| !r.is_finite()) {
        return Err(IrlError::bad(
            "reward",
            format!("cell {s}: {} is not finite", reward[s]),
        ));
    }
    if !(cfg.gamma > 0.0 && cfg.gamma <= 1.0) {
        return Err(IrlError::bad(
            "soft_vi.gamma",
            format!("{}: expected 0 < gamma <= 1", cfg.gamma),
        ));
    }
    if cfg.gamma == 1.0 {
        let bound = -(ACTIONS.len() as f64).ln();
        if let Some(s) = (0..grid.len()).find(|&s| s != goal && reward[s] >= bound) {
            return Err(IrlError::bad(
                "reward",
                format!(
                    "cell {s}: {:.4} >= -ln 27 = {bound:.4}; with gamma = 1 soft values diverge",
                    reward[s]
                ),
            ));
        }
    }
    Ok(())
}

/// Soft value iteration toward `goal`; see the module docs.
pub fn soft_value_iteration(
    grid: &Grid,
    goal: usize,
    reward: &[f64],
    cfg: &SoftViConfig,
) -> Result<SoftValues, IrlError> {
    check(grid, goal, reward, cfg)?;
    let n = grid.len();
    let mut v = vec![0.0; n];
    let mut new = vec![0.0; n];
    let mut w = vec![0.0; n];
    let mut q = [0.0f64; 27];
    let mut last = f64::NAN;
    for sweep in 1..=cfg.max_sweeps {
        let mut residual = 0.0f64;
        // The reward is a function of the state alone, so
        // logsumexp_a (r(s) + gamma V(s'_a)) = r(s) + c + ln sum_a exp(gamma V(s'_a) - c):
        // one exp per cell and sweep instead of one per move (27x fewer), c the largest
        // gamma V. A cell whose neighbours all underflow falls back to the direct logsumexp.
        let c = v
            .iter()
            .fold(f64::NEG_INFINITY, |m, x| m.max(cfg.gamma * x));
        for (wi, vi) in w.iter_mut().zip(&v) {
            *wi = (cfg.gamma * vi - c).exp();
        }
        for s in 0..n {
            if s == goal {
                new[s] = 0.0;
                continue;
            }
            let mut sum = 0.0;
            for a in 0..27 {
                if let Some(to) = grid.next(s, a) {
                    sum += w[to];
                }
            }
            new[s] = if sum > f64::MIN_POSITIVE {
                reward[s] + c + sum.ln()
            } else {
                for (a, qa) in q.iter_mut().enumerate() {
                    *qa = match grid.next(s, a) {
                        Some(to) => reward[s] + cfg.gamma * v[to],
                        None => f64::NEG_INFINITY,
                    };
                }
                logsumexp(&q)
            };
            residual = residual.max((new[s] - v[s]).abs());
        }
        std::mem::swap(&mut v, &mut new);
        if !residual.is_finite() {
            return Err(IrlError::NotConverged {
                what: "soft value iteration".into(),
                steps: sweep,
                residual,
            });
        }
        if residual < cfg.tolerance {
            return Ok(SoftValues {
                v,
                sweeps: sweep,
                residual,
            });
        }
        last = residual;
    }
    Err(IrlError::NotConverged {
        what: "soft value iteration".into(),
        steps: cfg.max_sweeps,
        residual: last,
    })
}

/// log pi(a|s) for every cell; see the module docs.
pub fn log_policy(
    grid: &Grid,
    goal: usize,
    reward: &[f64],
    v: &[f64],
    gamma: f64,
) -> Vec<[f64; 27]> {
    (0..grid.len())
        .map(|s| {
            let mut row = [f64::NEG_INFINITY; 27];
            if s == goal {
                let k = (0..27).filter(|&a| grid.next(s, a).is_some()).count() as f64;
                for (a, r) in row.iter_mut().enumerate() {
                    if grid.next(s, a).is_some() {
                        *r = -k.ln();
                    }
                }
                return row;
            }
            for (a, r) in row.iter_mut().enumerate() {
                if let Some(to) = grid.next(s, a) {
                    *r = reward[s] + gamma * v[to] - v[s];
                }
            }
            row
        })
        .collect()
}

/// E\[mu\]: expected visits of every cell from start distribution `p0`; see the module docs.
pub fn expected_visits(
    grid: &Grid,
    goal: usize,
    log_pi: &[[f64; 27]],
    p0: &[f64],
    cfg: &SoftViConfig,
) -> Result<Vec<f64>, IrlError> {
    let n = grid.len();
    let pi: Vec<[f64; 27]> = log_pi.iter().map(|row| row.map(f64::exp)).collect();
    let mut d: Vec<f64> = p0.to_vec();
    d[goal] = 0.0;
    let mut visits = d.clone();
    let mut next = vec![0.0; n];
    for _ in 0..cfg.max_visit_steps {
        next.iter_mut().for_each(|x| *x = 0.0);
        for s in 0..n {
            if s == goal || d[s] == 0.0 {
                continue;
            }
            for (a, p) in pi[s].iter().enumerate() {
                if let Some(to) = grid.next(s, a) {
                    next[to] += d[s] * p;
                }
            }
        }
        next[goal] = 0.0;
        if cfg.gamma != 1.0 {
            next.iter_mut().for_each(|x| *x *= cfg.gamma);
        }
        std::mem::swap(&mut d, &mut next);
        let moving: f64 = d.iter().sum();
        for (v, x) in visits.iter_mut().zip(&d) {
            *v += x;
        }
        if moving < cfg.visit_tolerance {
            return Ok(visits);
        }
    }
    Err(IrlError::NotConverged {
        what: "the forward pass of expected visits".into(),
        steps: cfg.max_visit_steps,
        residual: d.iter().sum(),
    })
}

/// A demonstration's path cut at its first arrival at `goal`.
pub fn until_goal(path: &[usize], goal: usize) -> &[usize] {
    match path.iter().position(|&s| s == goal) {
        Some(i) => &path[..=i],
        None => path,
    }
}

/// mu_D: mean visits per cell of `paths` (each cut at its first arrival at `goal`; the goal
/// itself is not counted).
pub fn demo_visits(n: usize, goal: usize, paths: &[Vec<usize>]) -> Vec<f64> {
    let mut mu = vec![0.0; n];
    let w = 1.0 / paths.len().max(1) as f64;
    for p in paths {
        for &s in until_goal(p, goal) {
            if s != goal {
                mu[s] += w;
            }
        }
    }
    mu
}

/// The start distribution of `paths` (their first cells).
pub fn start_distribution(n: usize, paths: &[Vec<usize>]) -> Vec<f64> {
    let mut p0 = vec![0.0; n];
    let w = 1.0 / paths.len().max(1) as f64;
    for p in paths {
        if let Some(&s) = p.first() {
            p0[s] += w;
        }
    }
    p0
}

/// The start of the forward pass whose E\[mu\] makes mu_D - E\[mu\] the exact log-likelihood
/// gradient of `paths` (see the module docs): gamma p0 + (1 - gamma) `mu_d`, p0 their start
/// distribution and `mu_d` their [`demo_visits`]; p0 itself when gamma = 1.
pub fn likelihood_start(n: usize, paths: &[Vec<usize>], mu_d: &[f64], gamma: f64) -> Vec<f64> {
    let p0 = start_distribution(n, paths);
    if gamma == 1.0 {
        return p0;
    }
    p0.iter()
        .zip(mu_d)
        .map(|(p, m)| gamma * p + (1.0 - gamma) * m)
        .collect()
}

/// sum_t log pi(a_t|s_t) of a cell path (consecutive cells must be neighbours; a jump between
/// non-neighbours scores -inf).
pub fn path_log_likelihood(grid: &Grid, log_pi: &[[f64; 27]], path: &[usize]) -> f64 {
    path.windows(2)
        .map(|w| match grid.action_between(w[0], w[1]) {
            Some(a) => log_pi[w[0]][a],
            None => f64::NEG_INFINITY,
        })
        .sum()
}
