//! The policy a `ppo` or `trpo` run trained, on the observation.
//!
//! Contract: [`load`] reads an on-policy run folder's config and checkpoint (not its envs) and
//! returns a policy for `env`, which must be the run's task with `privileged = false`, the
//! run's task settings where they change what an action means (`closure`, `action_mode`) and the run's
//! observation and action lengths. Each step it normalises the observation with the run's
//! frozen statistics and writes the Gaussian's mean, clipped to [-1, 1] (the deterministic
//! action, as SB3's `predict(deterministic=True)`) and multiplied by the run's
//! `action_scale` (none by default). A run trained with an asymmetric critic deploys the same
//! way: its policy network reads the observation alone, and of its statistics the policy keeps
//! the observation's part. [`load_sampled`] ([`ActionMode::Sample`]) instead draws
//! the action from the Gaussian, `mean + exp(log_std) * N(0, 1)` with the checkpoint's
//! `net.log_std`, before the same clip (SB3's `predict(deterministic=False)`): the policy as
//! its training rollouts ran it. A student trained on the newest few observations (`history`
//! above 1, bc and dagger) gets them by [`FrameStack`]'s rule, its frames forgotten at `reset`;
//! one trained behind an action filter (`action_filter` above 0, bc and dagger) acts through
//! the same [`ActionFilter`], after the clip, its previous action forgotten at `reset`. The draws come from a ChaCha8 generator seeded with each
//! episode's seed at `reset`, so an episode's actions depend on its seed alone. The network is
//! evaluated by [`MlpMean`] from the checkpoint's tensors, without libtorch, so the Python
//! extension's build loads the same runs.

use std::path::Path;

use hrigym_sim::env::{Env, TaskConfig};
use hrigym_sim::error::SimResult;
use hrigym_sim::policy::Policy;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::error::Error;
use crate::policies::entry::{PolicyBuilder, PolicyEntry, run_needed};
use crate::rl::action_filter::{ActionFilter, alpha_ok};
use crate::rl::frames::{Encoding, FrameStack};
use crate::rl::mlp_policy::MlpMean;
use crate::rl::normalize::RunningMeanStd;
use crate::run::folder::{checkpoint_path, read_run_raw};

/// Which action a trained Gaussian policy takes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum ActionMode {
    /// The Gaussian's mean (deterministic; the default, as SB3 evaluates).
    #[default]
    Mean,
    /// A draw from the Gaussian, seeded by the episode's seed (as the training rollouts act).
    Sample,
}

impl ActionMode {
    /// The mode a command's `--sample` flag names: [`ActionMode::Sample`] when set, else
    /// [`ActionMode::Mean`].
    pub fn sampled_if(sample: bool) -> Self {
        if sample { Self::Sample } else { Self::Mean }
    }
}

/// The Gaussian's standard deviations and the episode's generator, for [`ActionMode::Sample`].
#[derive(Debug)]
struct Sampler {
    std: Vec<f32>,
    rng: ChaCha8Rng,
}

impl Sampler {
    /// Turns the means `a` into one draw of the Gaussian, `a + std * N(0, 1)` element-wise.
    fn draw(&mut self, a: &mut [f32]) {
        for (a, std) in a.iter_mut().zip(&self.std) {
            let z: f32 = StandardNormal.sample(&mut self.rng);
            *a += std * z;
        }
    }
}

/// A trained on-policy network as a policy.
#[derive(Debug)]
pub struct RlPolicy {
    name: String,
    net: MlpMean,
    stats: RunningMeanStd,
    clip_obs: f64,
    scale: Vec<f64>,
    x: Vec<f32>,
    frames: FrameStack,
    filter: ActionFilter,
    sampler: Option<Sampler>,
}

impl Policy for RlPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.frames.clear();
        self.filter.reset();
        if let Some(s) = &mut self.sampler {
            s.rng = ChaCha8Rng::seed_from_u64(seed);
        }
    }

    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        self.x.clear();
        self.frames.push(obs);
        self.frames
            .input_into(&self.stats, self.clip_obs, &mut self.x);
        let mut a = self.net.mean(&self.x);
        if let Some(s) = &mut self.sampler {
            s.draw(&mut a);
        }
        crate::rl::mlp_policy::env_actions(&a, &self.scale, out);
        self.filter.apply(out);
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
    asymmetric_critic: bool,
    /// Observations per input (bc and dagger students; 1 for ppo and trpo runs).
    history: Option<usize>,
    /// How a bc or dagger student lays its frames out (stacked where absent).
    #[serde(default)]
    frames: Encoding,
    /// The weight of a bc or dagger student's action filter (0 where absent: none).
    #[serde(default)]
    action_filter: f64,
    #[serde(default)]
    action_scale: Vec<f64>,
    #[serde(default)]
    task_overrides: toml::Table,
}

/// Refuses an env whose task config differs from the run's (its task's default with the run's
/// `overrides`) on a field that changes what the policy's actions mean
/// ([`hrigym_sim::registry::TaskSettings::deployment_fields`]); `cfg` is the run's config file.
fn deployable(
    cfg: &Path,
    task: &str,
    overrides: &toml::Table,
    env: &TaskConfig,
) -> Result<(), Error> {
    let trained = TaskConfig::default_for(task)?
        .with_overrides(task, overrides, "learner.task_overrides")?
        .to_json();
    let here = env.to_json();
    for field in env.settings().deployment_fields() {
        let (t, h) = (trained.get(*field), here.get(*field));
        if t != h {
            let show =
                |v: Option<&serde_json::Value>| v.map_or("unset".to_string(), |v| v.to_string());
            return Err(Error::path(
                cfg,
                format!(
                    "trained with {field} = {} (the task's default and learner.task_overrides), \
                     the env's {field} is {}: give the env a task config with {field} = {} \
                     (eval-controllers and render: --config)",
                    show(t),
                    show(h),
                    show(t)
                ),
            ));
        }
    }
    Ok(())
}

/// The policy of run `dir` of algorithm `algo` (`ppo` or `trpo`) for `env`, acting with the
/// Gaussian's mean; see the module docs.
pub fn load(dir: &Path, env: &Env, algo: &str) -> Result<Box<dyn Policy>, Error> {
    load_with(dir, env, algo, ActionMode::Mean)
}

/// The policy of run `dir` of algorithm `algo` for `env`, acting with draws from its Gaussian
/// ([`ActionMode::Sample`]); only `ppo` and `trpo` have one, any other `algo` is an error that
/// names the run and says so.
pub fn load_sampled(dir: &Path, env: &Env, algo: &str) -> Result<Box<dyn Policy>, Error> {
    if ![crate::rl::PPO, crate::rl::TRPO].contains(&algo) {
        return Err(Error::path(
            dir,
            format!("sample: only ppo and trpo have a Gaussian policy to sample, not '{algo}'"),
        ));
    }
    load_with(dir, env, algo, ActionMode::Sample)
}

/// As [`load`], taking the actions `mode` says.
fn load_with(
    dir: &Path,
    env: &Env,
    algo: &str,
    mode: ActionMode,
) -> Result<Box<dyn Policy>, Error> {
    if env.observation_layout().iter().any(|s| s.privileged) {
        return Err(Error::bad(
            "policy",
            format!("'{algo}' sees the observation only: build the env with privileged = false"),
        ));
    }
    let task = env.task().name();
    let (file, ck) = read_run_raw::<Learner>(dir, algo)?;
    let cfg = dir.join("config.toml");
    if file.learner.task.as_deref() != Some(task) {
        return Err(Error::path(
            dir,
            format!(
                "trained on {}, not {task}",
                file.learner.task.as_deref().unwrap_or("no task")
            ),
        ));
    }
    if file.learner.privileged {
        return Err(Error::path(
            &cfg,
            "an oracle diagnostic (learner.privileged = true: its policy saw ground truth); \
             only its own evaluation episodes score it",
        ));
    }
    deployable(&cfg, task, &file.learner.task_overrides, env.task_config())?;
    let clip_obs = file
        .learner
        .clip_obs
        .ok_or_else(|| Error::path(&cfg, "[learner] has no clip_obs"))?;
    let path = checkpoint_path(dir);
    let (obs, act) = (env.observation_len(), env.action_len());
    let scale = &file.learner.action_scale;
    if !scale.is_empty() && scale.len() != act {
        return Err(Error::path(
            &cfg,
            format!(
                "[learner] action_scale has {} values, the env's action has {act}",
                scale.len()
            ),
        ));
    }
    let history = file.learner.history.unwrap_or(1);
    if !(1..=64).contains(&history) {
        return Err(Error::path(
            &cfg,
            format!("[learner] history = {history}: expected 1..=64"),
        ));
    }
    let alpha = file.learner.action_filter;
    if !alpha_ok(alpha) {
        return Err(Error::path(
            &cfg,
            format!("[learner] action_filter = {alpha}: expected a value in [0, 1)"),
        ));
    }
    let frames = FrameStack::with_encoding(history, file.learner.frames);
    let input = frames.input_len(obs);
    let net = MlpMean::from_checkpoint(&ck, &path, "net.pi", input, act)?;
    // An asymmetric critic's run normalised the observation and the privileged tail after it;
    // the policy reads the observation's part.
    let own = frames.stats_len(obs);
    let stored = match ck.state["obs_stats"]["mean"].as_array() {
        Some(m) if file.learner.asymmetric_critic && m.len() > own => m.len(),
        _ => own,
    };
    let mut stats = RunningMeanStd::new(stored);
    stats
        .from_json(&ck.state["obs_stats"])
        .map_err(|e| Error::path(&path, format!("obs_stats: {e}")))?;
    stats.mean.truncate(own);
    stats.var.truncate(own);
    let sampler = match mode {
        ActionMode::Mean => None,
        ActionMode::Sample => {
            let log_std = ck.f64s(&path, "net.log_std")?;
            if log_std.len() != act {
                return Err(Error::path(
                    &path,
                    format!(
                        "net.log_std has {} values, the env's action has {act}",
                        log_std.len()
                    ),
                ));
            }
            Some(Sampler {
                // Stored as f32: f64 -> f32 gives the value back exactly.
                std: log_std.iter().map(|v| (*v as f32).exp()).collect(),
                rng: ChaCha8Rng::seed_from_u64(0),
            })
        }
    };
    Ok(Box::new(RlPolicy {
        name: match mode {
            ActionMode::Mean => algo.to_string(),
            ActionMode::Sample => format!("{algo} (sampled)"),
        },
        net,
        stats,
        clip_obs,
        scale: file.learner.action_scale.clone(),
        x: Vec::with_capacity(input),
        frames,
        filter: ActionFilter::new(alpha),
        sampler,
    }))
}

/// The policies of the on-policy runs: a ppo run's and a trpo run's.
pub const POLICIES_PPO: &[PolicyEntry] = &[entry(
    crate::rl::PPO,
    "the Gaussian MLP policy of a ppo run, its mean action on the normalised observation",
    |env, run| from_run(env, run, crate::rl::PPO),
)];

/// See [`POLICIES_PPO`].
pub const POLICIES_TRPO: &[PolicyEntry] = &[entry(
    crate::rl::TRPO,
    "the Gaussian MLP policy of a trpo run, its mean action on the normalised observation",
    |env, run| from_run(env, run, crate::rl::TRPO),
)];

const fn entry(name: &'static str, summary: &'static str, build: PolicyBuilder) -> PolicyEntry {
    PolicyEntry {
        name,
        tasks: &["handover-h2r", "handover-r2h", "telemanip"],
        summary,
        build,
    }
}

/// The policy of the `algo` run `run` (which must be given).
fn from_run(env: &Env, run: Option<&Path>, algo: &str) -> Result<Box<dyn Policy>, Error> {
    let train = format!("{algo} --task {}", env.task().name());
    let run = run_needed(run, algo, "network", &train)?;
    load(run, env, algo)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draws(seed: u64, n: usize) -> Vec<[f32; 2]> {
        let mut s = Sampler {
            std: vec![0.5, 2.0],
            rng: ChaCha8Rng::seed_from_u64(seed),
        };
        (0..n)
            .map(|_| {
                let mut a = [0.1_f32, -0.3];
                s.draw(&mut a);
                a
            })
            .collect()
    }

    #[test]
    fn draws_have_the_gaussians_mean_and_spread_and_repeat_with_the_seed() {
        let n = 20_000;
        let d = draws(7, n);
        for (k, (mean, std)) in [(0.1_f64, 0.5_f64), (-0.3, 2.0)].into_iter().enumerate() {
            let m = d.iter().map(|a| f64::from(a[k])).sum::<f64>() / n as f64;
            let v = d.iter().map(|a| (f64::from(a[k]) - m).powi(2)).sum::<f64>() / n as f64;
            // Standard errors: std / sqrt(n) for the mean, about std / sqrt(2n) for the std.
            assert!(
                (m - mean).abs() < 4.0 * std / (n as f64).sqrt(),
                "element {k}: mean {m}"
            );
            assert!(
                (v.sqrt() - std).abs() < 4.0 * std / (2.0 * n as f64).sqrt(),
                "element {k}: std {}",
                v.sqrt()
            );
        }
        assert_eq!(d, draws(7, n));
        assert_ne!(d[..10], draws(8, 10)[..]);
    }
}
