//! The policy a `ppo` run trained, on the observation.
//!
//! Contract: [`load`] reads a ppo run folder's config and checkpoint (not its envs) and returns
//! a policy for `env`, which must be the run's task with `privileged = false` and the run's
//! observation and action lengths. Each step it normalises the observation with the run's
//! frozen statistics and writes the Gaussian's mean, clipped to [-1, 1] (the deterministic
//! action, as SB3's `predict(deterministic=True)`).

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::error::SimResult;
use hrigym_sim::policy::Policy;

use crate::learn::LearnError;
use crate::learn::ppo::{load_policy_parts, mean_action};
use crate::rl::actor_critic::ActorCritic;
use crate::rl::normalize::RunningMeanStd;

/// A trained PPO policy.
#[derive(Debug)]
pub struct PpoPolicy {
    net: ActorCritic,
    stats: RunningMeanStd,
    clip_obs: f64,
}

impl Policy for PpoPolicy {
    fn name(&self) -> &str {
        "ppo"
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        mean_action(&self.net, &self.stats, self.clip_obs, obs, out);
        Ok(())
    }
}

/// The policy of ppo run `dir` for `env`; see the module docs.
pub fn load(dir: &Path, env: &Env) -> Result<Box<dyn Policy>, LearnError> {
    if env.observation_layout().iter().any(|s| s.privileged) {
        return Err(LearnError::bad(
            "policy",
            "'ppo' sees the observation only: build the env with privileged = false",
        ));
    }
    let (cfg, net, stats) = load_policy_parts(
        dir,
        env.task().name(),
        env.observation_len(),
        env.action_len(),
    )?;
    Ok(Box::new(PpoPolicy {
        net,
        stats,
        clip_obs: cfg.clip_obs,
    }))
}
