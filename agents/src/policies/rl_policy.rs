//! The policy a `ppo` or `trpo` run trained, on the observation.
//!
//! Contract: [`load`] reads an on-policy run folder's config and checkpoint (not its envs) and
//! returns a policy for `env`, which must be the run's task with `privileged = false` and the
//! run's observation and action lengths. Each step it normalises the observation with the run's
//! frozen statistics and writes the Gaussian's mean, clipped to [-1, 1] (the deterministic
//! action, as SB3's `predict(deterministic=True)`).

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::error::SimResult;
use hrigym_sim::policy::Policy;

use crate::learn::LearnError;
use crate::learn::on_policy::{PolicyParts, load_policy_parts, mean_action};
use crate::rl::UpdateRule;

/// A trained on-policy network as a policy.
#[derive(Debug)]
pub struct RlPolicy {
    name: &'static str,
    parts: PolicyParts,
}

impl Policy for RlPolicy {
    fn name(&self) -> &str {
        self.name
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        let p = &self.parts;
        mean_action(&p.net, &p.stats, p.clip_obs, obs, out);
        Ok(())
    }
}

/// The policy of run `dir` (trained by rule `U`) for `env`; see the module docs.
pub fn load<U: UpdateRule>(dir: &Path, env: &Env) -> Result<Box<dyn Policy>, LearnError> {
    if env.observation_layout().iter().any(|s| s.privileged) {
        return Err(LearnError::bad(
            "policy",
            format!(
                "'{}' sees the observation only: build the env with privileged = false",
                U::ALGO
            ),
        ));
    }
    let parts = load_policy_parts::<U>(
        dir,
        env.task().name(),
        env.observation_len(),
        env.action_len(),
    )?;
    Ok(Box::new(RlPolicy {
        name: U::ALGO,
        parts,
    }))
}
