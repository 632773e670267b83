//! The policy a `ppo` or `trpo` run trained, on the observation.
//!
//! Contract: [`load`] reads an on-policy run folder's config and checkpoint (not its envs) and
//! returns a policy for `env`, which must be the run's task with `privileged = false`, the
//! run's hand closure (`learner.handover_closure` against the env's `closure`) and the run's
//! observation and action lengths. Each step it normalises the observation with the run's
//! frozen statistics and writes the Gaussian's mean, clipped to [-1, 1] (the deterministic
//! action, as SB3's `predict(deterministic=True)`) and multiplied by the run's
//! `action_scale` (none by default). The network is evaluated by
//! [`MlpMean`] from the checkpoint's tensors, without libtorch, so the Python extension's
//! build loads the same runs.

use std::path::Path;

use hrigym_sim::env::{Env, TaskConfig};
use hrigym_sim::error::SimResult;
use hrigym_sim::policy::Policy;
use hrigym_sim::task::handover::ClosureMode;

use crate::learn::LearnError;
use crate::learn::run_folder::{checkpoint_path, read_run_raw};
use crate::rl::mlp_policy::MlpMean;
use crate::rl::normalize::RunningMeanStd;

/// A trained on-policy network as a policy.
#[derive(Debug)]
pub struct RlPolicy {
    name: String,
    net: MlpMean,
    stats: RunningMeanStd,
    clip_obs: f64,
    scale: Vec<f64>,
    x: Vec<f32>,
}

impl Policy for RlPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        self.x.clear();
        self.stats.normalize_into(obs, self.clip_obs, &mut self.x);
        crate::rl::mlp_policy::env_actions(&self.net.mean(&self.x), &self.scale, out);
        Ok(())
    }
}

/// What a policy reads from an on-policy run's `[learner]` section (the saved config is
/// resolved, so both are present; other fields are the trainer's business).
#[derive(Debug, Default, serde::Deserialize)]
struct Learner {
    task: Option<String>,
    clip_obs: Option<f64>,
    #[serde(default)]
    privileged: bool,
    #[serde(default)]
    action_scale: Vec<f64>,
    #[serde(default)]
    handover_closure: ClosureMode,
}

/// The policy of run `dir` of algorithm `algo` (`ppo` or `trpo`) for `env`; see the module docs.
pub fn load(dir: &Path, env: &Env, algo: &str) -> Result<Box<dyn Policy>, LearnError> {
    if env.observation_layout().iter().any(|s| s.privileged) {
        return Err(LearnError::bad(
            "policy",
            format!("'{algo}' sees the observation only: build the env with privileged = false"),
        ));
    }
    let task = env.task().name();
    let (file, ck) = read_run_raw::<Learner>(dir, algo)?;
    let cfg = dir.join("config.toml");
    if file.learner.task.as_deref() != Some(task) {
        return Err(LearnError::path(
            dir,
            format!(
                "trained on {}, not {task}",
                file.learner.task.as_deref().unwrap_or("no task")
            ),
        ));
    }
    if file.learner.privileged {
        return Err(LearnError::path(
            &cfg,
            "an oracle diagnostic (learner.privileged = true: its policy saw ground truth); \
             only its own evaluation episodes score it",
        ));
    }
    let env_closure = match env.task_config() {
        TaskConfig::Handover(h) => h.closure,
        TaskConfig::Telemanip(_) => ClosureMode::default(),
    };
    if file.learner.handover_closure != env_closure {
        let name = |c: ClosureMode| match c {
            ClosureMode::Continuous => "continuous",
            ClosureMode::Latched => "latched",
        };
        return Err(LearnError::path(
            &cfg,
            format!(
                "trained with learner.handover_closure = \"{}\", the env's closure is \"{}\": \
                 give the env a task config with closure = \"{}\" (eval-controllers and render: \
                 --config)",
                name(file.learner.handover_closure),
                name(env_closure),
                name(file.learner.handover_closure)
            ),
        ));
    }
    let clip_obs = file
        .learner
        .clip_obs
        .ok_or_else(|| LearnError::path(&cfg, "[learner] has no clip_obs"))?;
    let path = checkpoint_path(dir);
    let (obs, act) = (env.observation_len(), env.action_len());
    let scale = &file.learner.action_scale;
    if !scale.is_empty() && scale.len() != act {
        return Err(LearnError::path(
            &cfg,
            format!(
                "[learner] action_scale has {} values, the env's action has {act}",
                scale.len()
            ),
        ));
    }
    let net = MlpMean::from_checkpoint(&ck, &path, "net.pi", obs, act)?;
    let mut stats = RunningMeanStd::new(obs);
    stats
        .from_json(&ck.state["obs_stats"])
        .map_err(|e| LearnError::path(&path, format!("obs_stats: {e}")))?;
    Ok(Box::new(RlPolicy {
        name: algo.to_string(),
        net,
        stats,
        clip_obs,
        scale: file.learner.action_scale.clone(),
        x: Vec::with_capacity(obs),
    }))
}
