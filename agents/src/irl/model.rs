//! The per-goal maximum-entropy policies of a learned reward: what goal inference and the
//! forecast use.
//!
//! Contract: [`GoalModel::new`] runs soft value iteration for every goal (in parallel over goals;
//! each goal's arithmetic is independent of the thread count) on that goal's reward per cell and
//! keeps V_G and log pi_G. [`GoalModel::log_likelihood`] is sum_t log pi_G(a_t|s_t) of a cell path
//! (with gamma = 1 exactly [target-pred]'s sum r_G(s_i) + V_G(s_m) - V_G(s_1); see
//! [`super::soft_vi`]).

use rayon::prelude::*;

use super::IrlError;
use super::demos::Demos;
use super::soft_vi::{SoftViConfig, log_policy, path_log_likelihood, soft_value_iteration};

/// Policies and values of every goal.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalModel {
    /// Grid, goals, features.
    pub demos: Demos,
    /// Reward per goal and cell.
    pub reward: Vec<Vec<f64>>,
    /// V_G per goal and cell.
    pub value: Vec<Vec<f64>>,
    /// log pi_G(a|s) per goal and cell.
    pub log_pi: Vec<Vec<[f64; 27]>>,
    /// Sweeps soft value iteration took, per goal.
    pub sweeps: Vec<usize>,
    /// Discount the values were computed with.
    pub gamma: f64,
}

impl GoalModel {
    /// Solves every goal's MDP for `reward` (per goal, per cell).
    pub fn new(demos: Demos, reward: Vec<Vec<f64>>, vi: &SoftViConfig) -> Result<Self, IrlError> {
        if reward.len() != demos.goals.len() {
            return Err(IrlError::bad(
                "reward",
                format!(
                    "{} goals' rewards for {} goals",
                    reward.len(),
                    demos.goals.len()
                ),
            ));
        }
        let solved: Vec<Result<_, IrlError>> = (0..reward.len())
            .into_par_iter()
            .map(|g| {
                let cell = demos.goal_cells[g];
                let sol = soft_value_iteration(&demos.grid, cell, &reward[g], vi)?;
                let lp = log_policy(&demos.grid, cell, &reward[g], &sol.v, vi.gamma);
                Ok((sol, lp))
            })
            .collect();
        let (mut value, mut log_pi, mut sweeps) = (Vec::new(), Vec::new(), Vec::new());
        for s in solved {
            let (sol, lp) = s?;
            sweeps.push(sol.sweeps);
            value.push(sol.v);
            log_pi.push(lp);
        }
        Ok(Self {
            demos,
            reward,
            value,
            log_pi,
            sweeps,
            gamma: vi.gamma,
        })
    }

    /// Number of goals.
    pub fn goals(&self) -> usize {
        self.reward.len()
    }

    /// sum_t log pi_G(a_t|s_t) of `path` for goal `g`.
    pub fn log_likelihood(&self, g: usize, path: &[usize]) -> f64 {
        path_log_likelihood(&self.demos.grid, &self.log_pi[g], path)
    }
}
