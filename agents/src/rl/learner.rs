//! `hrigym train ppo|trpo`: an on-policy learner on a task's native vector env, as a run.
//!
//! Contract: the learner builds `n_envs` non-privileged envs of `task` (the registry's default
//! task config with `privileged = false`: the policy sees what a robot sees; `privileged = true`
//! is an oracle diagnostic whose policy no robot loads; the learner's `gamma` as the task's
//! discount; the fields of `[learner.task_overrides]` over the task's defaults)
//! on `threads` threads, and one iteration is one rollout of `n_steps` vector steps
//! ([`crate::rl::rollout`]) followed by one update of its [`UpdateRule`] (PPO or TRPO, the
//! `[learner.update]` section). Action noise is drawn from the run's seed and stream
//! `2 * iteration`, the minibatch order from stream `2 * iteration + 1`, so no generator state
//! needs saving; the state is the weights, the optimiser moments, the normalisers, the env
//! bookkeeping (each env's episode seed and actions so far, replayed on resume) and the last
//! 100 episodes, so a resume is exact. Training episodes take seeds drawn from the run's seed
//! ([`crate::rl::rollout::episode_seed`]); evaluation runs `eval_episodes` episodes with the
//! deterministic (mean) action on seeds `eval_seed..` (default 5000..: neither the training
//! draws nor the docs' evaluation seeds 1000-1099). Metrics: `rollout/*` over the last 100
//! training episodes (return, length, success rate, failure shares), the rule's `train/*`,
//! `train/explained_variance` and `train/std`, `time/env_steps`, and at evaluations `eval/*`.
//! The env-steps rate goes to TensorBoard as `perf/env_steps_per_s`, and where the wall time of
//! rollouts and updates goes as `perf/share_*` (the vector env's steps, the networks, the
//! teachers, the rollout's bookkeeping, the update; the envs' share is the training rate over
//! the vector env's own rate in the same run). The thread count does not
//! change any number: each env depends only on its seed and actions, and libtorch runs on one
//! thread. The policy's input is the newest `history` observations of the episode
//! ([`crate::rl::frames`]; with an asymmetric critic the robot's part of each, then the newest
//! ground truth), so a `bc` or `dagger` student of the same `history` and `frames` starts a run
//! (`init`).
//! For the first `critic_warmup_steps` env steps only the value network learns (a fresh
//! critic's advantages would otherwise erode an `init` policy); with `bc.weight` above 0 (PPO
//! only) a privileged teacher labels every rollout state and the update adds
//! `w * mean (mu(s) - a_teacher)^2`, `w` falling linearly from `bc.weight` to 0 over
//! `bc.decay_steps` env steps (`train/bc_loss`, `train/bc_weight`).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::scene::load_model_with;
use hrigym_sim::summary::median;
use hrigym_sim::task::Failure;
use hrigym_sim::vec_env::VecEnv;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use crate::error::Error;
use crate::rl::actor_critic::ActorCritic;
use crate::rl::frames::FrameStack;
use crate::rl::normalize::{RewardScaler, RunningMeanStd};
use crate::rl::ppo::Ppo;
use crate::rl::rollout::{Batch, Collector, EnvBook, EpisodeStat};
use crate::rl::trpo::Trpo;
use crate::rl::{UpdateContext, UpdateRule};
use crate::run::{CliInputs, Learner, Metrics};

/// Settings of an on-policy run (each field documented and defaulted); `update` is the rule's.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OnPolicyConfig<C> {
    /// Task (`--task`): handover-r2h, handover-h2r or telemanip.
    pub task: Option<String>,
    /// Environments stepped together.
    pub n_envs: usize,
    /// Threads stepping them (changes speed only, never a number).
    pub threads: usize,
    /// Env steps of the whole run (rounded up to whole rollouts).
    pub total_steps: usize,
    /// Vector steps per rollout, each stepping every env (SB3's n_steps 2048 on one env is 256
    /// on 8).
    pub n_steps: usize,
    /// Discount (SB3: 0.99).
    pub gamma: f64,
    /// GAE lambda (SB3: 0.95).
    pub gae_lambda: f64,
    /// Hidden layer widths of the policy and of the value network (SB3: 64, 64).
    pub hidden: Vec<usize>,
    /// Initial log standard deviation of the actions (SB3: 0).
    pub log_std_init: f64,
    /// Update the observation statistics from the rollouts (SB3's `VecNormalize`); false keeps
    /// them as they start, which normalises nothing for a fresh run and keeps an `init`
    /// student's own for a fine-tuning run (moving them would change what its frozen policy
    /// does, since the policy reads normalised inputs).
    pub norm_obs: bool,
    /// Scale rewards by the running std of the discounted return.
    pub norm_reward: bool,
    /// Clip of normalised observations (SB3's VecNormalize: 10).
    pub clip_obs: f64,
    /// Clip of scaled rewards (SB3's VecNormalize: 10).
    pub clip_reward: f64,
    /// Fields of the task's settings that differ from its default (`[learner.task_overrides]`,
    /// checked by the task's own settings type), e.g. on the handover tasks `reward = "shaped"`
    /// or `closure = "latched"` (one release or grasp per episode). A trained policy needs an
    /// env whose task config agrees on the fields that change what its actions mean
    /// (`closure`, `action_mode`).
    pub task_overrides: toml::Table,
    /// Scale of each action element after the clip to [-1, 1] (empty: 1 for every element):
    /// the env receives `clip(a) * scale`, so a scale below 1 caps what the policy can command,
    /// e.g. `[0.25, 0.25, 0.25, 0.25, 0.25, 0.25, 1.0]` on the handover tasks' `ee_delta` keeps
    /// the palm under a quarter of the mode's largest step. The trained policy applies it too.
    pub action_scale: Vec<f64>,
    /// Step-to-step correlation of each action element's noise in the rollouts, one value per
    /// element in 0 to below 1 (empty: SB3's independent draws). Above 0 an element's noise is
    /// an AR(1) process with standard normal steps (`Collector::noise_correlation`), correlated
    /// over about `1 / (1 - rho)` steps: "colored" exploration noise (Hollenstein et al., 2022),
    /// which a low-pass plant such as the hand's servos follows where it averages independent
    /// draws away. E.g. `[0, 0, 0, 0, 0, 0, 0.95]` on the handover tasks' `ee_delta`: the
    /// closure's noise held for about 20 steps (0.4 s), the palm's independent.
    pub noise_correlation: Vec<f64>,
    /// Oracle diagnostic, labelled so: the policy also sees the task's ground truth (the
    /// privileged observation segments: hold point, handover point, phase), to separate what
    /// perception limits from what control and exploration limit. Such a run's policy drives no
    /// robot: `eval-controllers` and the Python policies refuse it.
    pub privileged: bool,
    /// Asymmetric actor-critic: the value network also sees the task's ground truth (the
    /// privileged segments), the policy only the observation a robot has (Pinto et al.
    /// 2018, asymmetric actor-critic). The critic exists in training only, so the trained policy deploys on a
    /// robot's observation; this is not `privileged` (which feeds the ground truth to the policy).
    pub asymmetric_critic: bool,
    /// A run folder (`bc`, `dagger`, `ppo` or `trpo`, the same task and `hidden`) whose policy
    /// network and observation statistics start this run (`--init`); its value network,
    /// log std and optimiser do not carry over (the value network starts fresh, the log std at
    /// `log_std_init`). With `asymmetric_critic` the privileged inputs' statistics start at
    /// mean 0, variance 1.
    pub init: Option<std::path::PathBuf>,
    /// Observations the policy's input holds: the newest and the `history - 1` before it in
    /// its episode ([`crate::rl::frames`]; 1: the observation alone, SB3's policy). Must equal
    /// an `init` student's.
    pub history: usize,
    /// How the `history` frames are laid out in the input ([`crate::rl::frames::Encoding`]:
    /// `stack` or `differences`, the newest frame and its motion with statistics of their own).
    /// Must equal an `init` student's.
    pub frames: crate::rl::frames::Encoding,
    /// Env steps at the start of the run in which the policy is frozen and only the value
    /// network learns (0: none): a critic warm-up before an `init` policy is fine-tuned.
    pub critic_warmup_steps: usize,
    /// The behaviour-cloning regulariser toward a privileged teacher (`[learner.bc]`, PPO only).
    pub bc: BcRegulariser,
    /// Evaluation episodes (deterministic actions).
    pub eval_episodes: usize,
    /// Seed of the first evaluation episode.
    pub eval_seed: u64,
    /// The update rule's settings (PPO's or TRPO's).
    pub update: C,
    /// Seed of the weights and every draw (set from the run's seed).
    pub seed: u64,
}

impl<C: Default> Default for OnPolicyConfig<C> {
    fn default() -> Self {
        Self {
            task: None,
            n_envs: 8,
            threads: 2,
            total_steps: 2_000_000,
            n_steps: 256,
            gamma: 0.99,
            gae_lambda: 0.95,
            hidden: vec![64, 64],
            log_std_init: 0.0,
            norm_obs: true,
            norm_reward: true,
            clip_obs: 10.0,
            clip_reward: 10.0,
            task_overrides: toml::Table::new(),
            action_scale: Vec::new(),
            noise_correlation: Vec::new(),
            privileged: false,
            asymmetric_critic: false,
            init: None,
            history: 1,
            frames: crate::rl::frames::Encoding::Stack,
            critic_warmup_steps: 0,
            bc: BcRegulariser::default(),
            eval_episodes: 20,
            eval_seed: 5000,
            update: C::default(),
            seed: 0,
        }
    }
}

/// A behaviour-cloning term toward a privileged teacher in an on-policy update: the squared
/// distance of the policy's mean to the teacher's action on the rollout's own states (DAgger's
/// labels), so a fine-tuned student stays near its teacher while the critic is still poor. Not
/// DAPG (Rajeswaran et al. 2018), whose term differs: see docs/algorithms/dagger.md.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BcRegulariser {
    /// The term's weight at the start of the run (0: no term, no teacher).
    pub weight: f64,
    /// Env steps over which the weight falls linearly to 0 (0: it stays at `weight`).
    pub decay_steps: usize,
    /// The privileged controller that labels every visited state (one of the task's
    /// controllers; `hrigym list`).
    pub teacher: String,
}

impl Default for BcRegulariser {
    fn default() -> Self {
        Self {
            weight: 0.0,
            decay_steps: 0,
            teacher: "oracle".into(),
        }
    }
}

impl BcRegulariser {
    /// The weight after `env_steps` env steps.
    pub fn weight_at(&self, env_steps: usize) -> f64 {
        if self.decay_steps == 0 {
            return self.weight;
        }
        self.weight * (1.0 - env_steps as f64 / self.decay_steps as f64).max(0.0)
    }
}

impl<C> OnPolicyConfig<C> {
    /// The task, or an error saying how to give one.
    pub fn task_name(&self) -> Result<&str, Error> {
        self.task.as_deref().ok_or_else(|| {
            Error::bad(
                "learner.task",
                "needs a task: pass --task handover-r2h|handover-h2r|telemanip or set learner.task",
            )
        })
    }

    /// The task config of the run's envs, training and evaluation alike: the task's default
    /// ([`task_config`]) with this config's `privileged`, `gamma` as the task's discount
    /// ([`hrigym_sim::registry::TaskSettings::set_discount`]) and `task_overrides` over it.
    pub fn env_task_config(&self) -> Result<TaskConfig, Error> {
        let task = self.task_name()?;
        if self.task_overrides.contains_key("privileged") {
            return Err(Error::bad(
                "learner.task_overrides.privileged",
                "set learner.privileged instead (an oracle diagnostic is labelled so)",
            ));
        }
        if self.privileged && self.asymmetric_critic {
            return Err(Error::bad(
                "learner.asymmetric_critic",
                "with learner.privileged the policy sees the ground truth already; set one of them",
            ));
        }
        let mut tcfg = task_config(task)?;
        tcfg.settings_mut().set_discount(self.gamma);
        tcfg.settings_mut()
            .set_privileged(self.privileged || self.asymmetric_critic);
        Ok(tcfg.with_overrides(task, &self.task_overrides, "learner.task_overrides")?)
    }

    /// Env steps of one rollout.
    pub fn rollout_steps(&self) -> usize {
        self.n_envs * self.n_steps
    }

    fn validate(&self) -> Result<(), Error> {
        let checks: [(&str, bool, &str); 11] = [
            (
                "learner.history",
                (1..=64).contains(&self.history),
                "in 1..=64",
            ),
            (
                "learner.bc.weight",
                self.bc.weight >= 0.0 && self.bc.weight.is_finite(),
                "a finite number, at least 0",
            ),
            (
                "learner.noise_correlation",
                self.noise_correlation
                    .iter()
                    .all(|r| (0.0..1.0).contains(r)),
                "values in 0..1 (0 included, 1 not)",
            ),
            (
                "learner.action_scale",
                self.action_scale.iter().all(|s| *s > 0.0 && *s <= 1.0),
                "values in (0, 1]",
            ),
            // Each env holds a world (tens of MB of MuJoCo data): thousands would exhaust memory
            // before they failed.
            (
                "learner.n_envs",
                (1..=1024).contains(&self.n_envs),
                "in 1..=1024",
            ),
            (
                "learner.threads",
                (1..=256).contains(&self.threads),
                "in 1..=256",
            ),
            (
                "learner.n_steps",
                (1..=100_000).contains(&self.n_steps),
                "in 1..=100000",
            ),
            (
                "learner.hidden",
                !self.hidden.is_empty()
                    && self.hidden.len() as i64 <= crate::error::MAX_DEPTH
                    && self
                        .hidden
                        .iter()
                        .all(|h| crate::error::width_ok(*h as i64)),
                "1 to 64 layers, each width in 1..=4096",
            ),
            (
                "learner.eval_episodes",
                self.eval_episodes <= 100_000,
                "at most 100000",
            ),
            (
                "learner.gamma",
                (0.0..=1.0).contains(&self.gamma) && (0.0..=1.0).contains(&self.gae_lambda),
                "gamma and gae_lambda in 0..1",
            ),
            (
                "learner.clip_obs",
                self.clip_obs > 0.0 && self.clip_reward > 0.0,
                "clip_obs and clip_reward above 0",
            ),
        ];
        crate::error::check_fields("", &checks)
    }
}

/// The default config of `task` with `privileged = false`.
pub fn task_config(task: &str) -> Result<TaskConfig, Error> {
    let mut cfg = TaskConfig::default_for(task)?;
    cfg.settings_mut().set_privileged(false);
    Ok(cfg)
}

/// An on-policy learner with update rule `U`.
#[derive(Debug)]
pub struct OnPolicyLearner<U: UpdateRule> {
    cfg: OnPolicyConfig<U::Config>,
    net: ActorCritic,
    rule: U,
    obs_stats: RunningMeanStd,
    rewards: RewardScaler,
    collector: Collector,
    eval_env: Env,
    env_steps: usize,
    /// The policy's input rule (an empty stack the envs copy).
    frames: FrameStack,
    /// Wall time of the updates (GAE, the batch and the rule's update) in this process (s).
    update_s: f64,
}

/// `hrigym train ppo`.
pub type PpoLearner = OnPolicyLearner<Ppo>;
/// `hrigym train trpo`.
pub type TrpoLearner = OnPolicyLearner<Trpo>;
/// A PPO run's settings.
pub type PpoRunConfig = OnPolicyConfig<crate::rl::ppo::PpoConfig>;
/// A TRPO run's settings.
pub type TrpoRunConfig = OnPolicyConfig<crate::rl::trpo::TrpoConfig>;

/// Loads the network's weights from `get("net.NAME")`.
pub fn load_net(net: &ActorCritic, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String> {
    for (n, mut t) in net.named() {
        let src = get(&format!("net.{n}")).ok_or_else(|| format!("no net.{n}"))?;
        if src.size() != t.size() {
            return Err(format!(
                "net.{n} has shape {:?}, expected {:?} (another task or network size?)",
                src.size(),
                t.size()
            ));
        }
        tch::no_grad(|| t.copy_(&src));
    }
    Ok(())
}

/// Writes the deterministic action of raw observation `obs` into `out` (clipped to [-1, 1],
/// then multiplied by `scale`, see [`OnPolicyConfig::action_scale`]).
pub fn mean_action(
    net: &ActorCritic,
    stats: &RunningMeanStd,
    clip_obs: f64,
    scale: &[f64],
    obs: &[f64],
    out: &mut [f64],
) {
    let mut x = Vec::with_capacity(obs.len());
    stats.normalize_into(obs, clip_obs, &mut x);
    crate::rl::mlp_policy::env_actions(&net.act_mean(&x), scale, out);
}

fn share(eps: &[&EpisodeStat], f: impl Fn(&EpisodeStat) -> bool) -> f64 {
    if eps.is_empty() {
        return 0.0;
    }
    eps.iter().filter(|e| f(e)).count() as f64 / eps.len() as f64
}

/// The running episode metrics under `prefix` (`rollout/success_rate`, `.../contact`, ...).
pub fn episode_metrics(prefix: &str, eps: &[&EpisodeStat]) -> Metrics {
    let n = eps.len().max(1) as f64;
    let fail = |f: Failure| move |e: &EpisodeStat| e.failure == Some(f);
    let mut m = vec![
        (format!("{prefix}/episodes"), eps.len() as f64),
        (
            format!("{prefix}/return"),
            eps.iter().map(|e| e.ret).sum::<f64>() / n,
        ),
        (
            format!("{prefix}/length"),
            eps.iter().map(|e| e.len as f64).sum::<f64>() / n,
        ),
        (format!("{prefix}/success_rate"), share(eps, |e| e.success)),
        (
            format!("{prefix}/contact"),
            share(eps, fail(Failure::HumanContact)),
        ),
        (format!("{prefix}/drop"), share(eps, fail(Failure::Drop))),
        (
            format!("{prefix}/timeout"),
            share(eps, fail(Failure::Timeout)),
        ),
    ];
    // Handover tasks: the median closest approach of the cube to the receiver's grip (cm).
    if let Some(c) = median(eps.iter().filter_map(|e| e.closest_handover).collect()) {
        m.push((format!("{prefix}/closest_handover_cm"), 100.0 * c));
    }
    m
}

/// The `eval/*` metrics of `episodes` episodes of `env` on seeds `seed..` driven by `net`'s
/// deterministic action on the input a copy of `frames` builds ([`crate::rl::frames`]; one
/// frame: the observation alone, [`mean_action`]), clipped, scaled by `scale` and passed
/// through an [`crate::rl::action_filter::ActionFilter`] of weight `filter` (0: none): the
/// episode metrics of the rollouts' running ones and `eval/time`, the mean execution time of
/// the successes (0 without one).
#[allow(clippy::too_many_arguments)]
pub fn evaluate_mean_policy(
    env: &mut Env,
    net: &ActorCritic,
    stats: &RunningMeanStd,
    clip_obs: f64,
    (scale, filter): (&[f64], f64),
    frames: &FrameStack,
    seed: u64,
    episodes: usize,
) -> Result<Metrics, Error> {
    let a = env.action_len();
    let mut act = vec![0.0; a];
    let mut filter = crate::rl::action_filter::ActionFilter::new(filter);
    let mut eps = Vec::new();
    let mut times = Vec::new();
    let mut frames = frames.clone();
    let mut x = Vec::new();
    for k in 0..episodes as u64 {
        let mut obs = env.reset(Some(seed + k))?;
        frames.clear();
        filter.reset();
        let (mut ret, mut len) = (0.0, 0usize);
        loop {
            frames.push(&obs);
            x.clear();
            frames.input_into(stats, clip_obs, &mut x);
            crate::rl::mlp_policy::env_actions(&net.act_mean(&x), scale, &mut act);
            filter.apply(&mut act);
            let s = env.step(&act)?;
            ret += s.reward;
            len += 1;
            if s.terminated || s.truncated {
                let m = s.info.metrics;
                if let Some(t) = m.execution_time.filter(|_| m.success) {
                    times.push(t);
                }
                eps.push(EpisodeStat {
                    ret,
                    len,
                    success: m.success,
                    failure: m.failure.or(s.info.failure),
                    closest_handover: m.closest_handover,
                });
                break;
            }
            obs = s.obs;
        }
    }
    let refs: Vec<&EpisodeStat> = eps.iter().collect();
    let mut m = episode_metrics("eval", &refs);
    m.retain(|(k, _)| k != "eval/episodes");
    let t = if times.is_empty() {
        0.0
    } else {
        times.iter().sum::<f64>() / times.len() as f64
    };
    m.push(("eval/time".into(), t));
    Ok(m)
}

/// The observation's length without its privileged tail, or an error where a privileged
/// segment is not at the end (the policy reads a prefix of the inputs).
fn actor_len(env: &Env) -> Result<usize, Error> {
    let layout = env.observation_layout();
    let seen: usize = layout
        .iter()
        .take_while(|s| !s.privileged)
        .map(|s| s.len)
        .sum();
    let tail_seen = layout
        .iter()
        .skip_while(|s| !s.privileged)
        .find(|s| !s.privileged);
    if let Some(s) = tail_seen {
        return Err(Error::bad(
            "learner.asymmetric_critic",
            format!(
                "the observed segment {} follows a privileged one (the policy reads a prefix)",
                s.name
            ),
        ));
    }
    Ok(seen)
}

/// What `--init RUN` carries over: the policy network `net.pi.*` and the statistics of the
/// policy's part of the input (the prefix of this run's) from run `dir` (a `bc`, `dagger`, `ppo`
/// or `trpo` run of `task` whose input holds `history` observations laid out as `frames`).
fn init_from(
    dir: &Path,
    task: &str,
    net: &ActorCritic,
    stats: &mut RunningMeanStd,
    (actor_obs, history, frames): (usize, usize, crate::rl::frames::Encoding),
    act: usize,
) -> Result<(), Error> {
    #[derive(Default, serde::Deserialize)]
    struct Part {
        task: Option<String>,
        #[serde(default)]
        privileged: bool,
        history: Option<usize>,
        #[serde(default)]
        frames: crate::rl::frames::Encoding,
        #[serde(default)]
        action_filter: f64,
    }
    let algo = crate::run::folder::run_algo_name(dir)?;
    let known = [
        crate::imitation::BC,
        crate::imitation::DAGGER,
        crate::rl::PPO,
        crate::rl::TRPO,
    ];
    if !known.contains(&algo.as_str()) {
        return Err(Error::path(
            dir,
            format!(
                "learner.init: a '{algo}' run has no policy network to start from (bc, dagger, ppo or trpo)"
            ),
        ));
    }
    let (file, ck) = crate::run::folder::read_run::<Part>(dir, &algo)?;
    if file.learner.task.as_deref() != Some(task) {
        return Err(Error::path(
            dir,
            format!(
                "learner.init: trained on {}, not {task}",
                file.learner.task.as_deref().unwrap_or("no task")
            ),
        ));
    }
    if file.learner.privileged {
        return Err(Error::path(
            dir,
            "learner.init: an oracle diagnostic (its policy saw ground truth)",
        ));
    }
    if file.learner.action_filter != 0.0 {
        return Err(Error::path(
            dir,
            format!(
                "learner.init: its student acts behind an action filter (learner.action_filter = {}), \
                 which ppo and trpo do not have: start from a student trained with action_filter = 0",
                file.learner.action_filter
            ),
        ));
    }
    if file.learner.frames != frames {
        return Err(Error::path(
            dir,
            format!(
                "learner.init: its policy reads its frames as {0} (learner.frames = \"{0}\"), this run's as {1}: set learner.frames = \"{0}\"",
                file.learner.frames.name(),
                frames.name()
            ),
        ));
    }
    let h = file.learner.history.unwrap_or(1);
    if h != history {
        return Err(Error::path(
            dir,
            format!(
                "learner.init: its policy reads the newest {h} observations (history = {h}), this run's {history}: set learner.history = {h}"
            ),
        ));
    }
    let path = crate::run::train::checkpoint_path(dir);
    for (n, mut t) in net.named() {
        if !n.starts_with("pi.") {
            continue;
        }
        let src = ck
            .tensor(&format!("net.{n}"))
            .ok_or_else(|| Error::path(&path, format!("learner.init: no net.{n}")))?;
        if src.size() != t.size() {
            return Err(Error::path(
                &path,
                format!(
                    "learner.init: net.{n} has shape {:?}, this run's is {:?} (the same hidden widths, task and action length are needed; {act} actions here)",
                    src.size(),
                    t.size()
                ),
            ));
        }
        tch::no_grad(|| t.copy_(&src));
    }
    // The student's statistics normalise the policy's part of this run's input, its prefix.
    let own = FrameStack::with_encoding(history, frames).stats_len(actor_obs);
    let mut init = RunningMeanStd::new(own);
    init.from_json(&ck.state["obs_stats"])
        .map_err(|e| Error::path(&path, format!("learner.init: obs_stats: {e}")))?;
    stats.mean[..own].copy_from_slice(&init.mean);
    stats.var[..own].copy_from_slice(&init.var);
    stats.count = init.count;
    Ok(())
}

/// A fresh network for `obs` inputs and `act` outputs, weights from `seed`.
pub fn new_net<C>(cfg: &OnPolicyConfig<C>, obs: usize, act: usize, seed: u64) -> ActorCritic {
    tch::manual_seed(seed as i64);
    ActorCritic::new(obs, act, &cfg.hidden, cfg.log_std_init)
}

/// What a policy needs from an on-policy run: its task, clip and the network with the
/// observation statistics it expects.
#[derive(Debug)]
pub struct PolicyParts {
    /// The run's task.
    pub task: Option<String>,
    /// Clip of normalised observations.
    pub clip_obs: f64,
    /// The network.
    pub net: ActorCritic,
    /// The observation statistics.
    pub stats: RunningMeanStd,
    /// Scale of the clipped actions ([`OnPolicyConfig::action_scale`]).
    pub action_scale: Vec<f64>,
}

/// Reads the on-policy run (rule `U`) in `dir` without building its envs, for a policy on
/// `task` (the run's task, or an error).
pub fn load_policy_parts<U: UpdateRule>(
    dir: &Path,
    task: &str,
    obs: usize,
    act: usize,
) -> Result<PolicyParts, Error> {
    let (file, ck) = crate::run::train::read_run::<OnPolicyConfig<U::Config>>(dir, U::ALGO)?;
    let cfg = file.learner;
    if cfg.task.as_deref() != Some(task) {
        return Err(Error::path(
            dir,
            format!(
                "trained on {}, not {task}",
                cfg.task.as_deref().unwrap_or("no task")
            ),
        ));
    }
    if cfg.history != 1 || cfg.asymmetric_critic {
        return Err(Error::path(
            dir,
            "its network reads several observations or has a privileged critic: load its policy with hrigym_agents::rl::policy::load",
        ));
    }
    let path = crate::run::train::checkpoint_path(dir);
    let net = new_net(&cfg, obs, act, file.run.seed);
    load_net(&net, &|n| ck.tensor(n)).map_err(|e| Error::path(&path, e))?;
    let mut stats = RunningMeanStd::new(obs);
    stats
        .from_json(&ck.state["obs_stats"])
        .map_err(|e| Error::path(&path, format!("obs_stats: {e}")))?;
    Ok(PolicyParts {
        task: cfg.task,
        clip_obs: cfg.clip_obs,
        action_scale: cfg.action_scale,
        net,
        stats,
    })
}

impl<U: UpdateRule> Learner for OnPolicyLearner<U> {
    const ALGO: &'static str = U::ALGO;
    const KEY_METRIC: &'static str = "rollout/success_rate";
    const SELECT_BY: &'static [&'static str] = &["eval/success_rate", "eval/return"];
    type Config = OnPolicyConfig<U::Config>;

    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), Error> {
        if let Some(t) = &cli.task {
            match &cfg.task {
                Some(f) if f != t => {
                    return Err(Error::bad(
                        "--task",
                        format!("{t} contradicts learner.task = {f} in the config file"),
                    ));
                }
                _ => cfg.task = Some(t.clone()),
            }
        }
        if let Some(init) = &cli.init {
            let abs = std::fs::canonicalize(init)
                .map_err(|e| Error::path(init, format!("--init: cannot open the run: {e}")))?;
            match &cfg.init {
                Some(f) if std::fs::canonicalize(f).ok().as_ref() != Some(&abs) => {
                    return Err(Error::bad(
                        "--init",
                        format!(
                            "{} contradicts learner.init = {} in the config file",
                            init.display(),
                            f.display()
                        ),
                    ));
                }
                _ => cfg.init = Some(abs),
            }
        }
        if cli.dataset.is_some() || cli.episodes.is_some() || cli.model.is_some() {
            return Err(Error::bad(
                U::ALGO,
                "collects its own experience: --dataset, --episodes and --model do not apply",
            ));
        }
        Ok(())
    }

    fn resolve(cfg: &mut Self::Config, seed: u64, _given: &toml::Table) {
        cfg.seed = seed;
    }

    fn iterations(cfg: &Self::Config) -> usize {
        cfg.total_steps.div_ceil(cfg.rollout_steps().max(1))
    }

    fn steps_per_iteration(cfg: &Self::Config) -> Option<usize> {
        Some(cfg.rollout_steps())
    }

    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        U::validate(&cfg.update)?;
        let task = cfg.task_name()?;
        let tcfg = cfg.env_task_config()?;
        let model = Arc::new(load_model_with(
            Path::new(hrigym_sim::DEFAULT_SCENE),
            tcfg.settings().physics(),
        )?);
        let handles = Arc::new(SceneHandles::resolve(&model)?);
        let vec = VecEnv::new(
            model.clone(),
            handles.clone(),
            task,
            &tcfg,
            &EnvConfig::default(),
            cfg.n_envs,
            cfg.threads,
        )?;
        let eval_env = Env::new(model, handles, task, tcfg, EnvConfig::default())?;
        let (obs, act) = (eval_env.observation_len(), eval_env.action_len());
        for (field, len) in [
            ("learner.noise_correlation", cfg.noise_correlation.len()),
            ("learner.action_scale", cfg.action_scale.len()),
        ] {
            if len != 0 && len != act {
                return Err(Error::bad(
                    field,
                    format!("expected {act} values (the action length of {task}), got {len}"),
                ));
            }
        }
        let (actor_obs, frames) = if cfg.asymmetric_critic {
            let seen = actor_len(&eval_env)?;
            (
                seen,
                FrameStack::with_tail_encoding(cfg.history, seen, cfg.frames),
            )
        } else {
            (obs, FrameStack::with_encoding(cfg.history, cfg.frames))
        };
        if cfg.bc.weight > 0.0 && !U::HAS_BC_TERM {
            return Err(Error::bad(
                "learner.bc.weight",
                format!(
                    "only ppo has a behaviour-cloning term, not {}: set it to 0",
                    U::ALGO
                ),
            ));
        }
        tch::manual_seed(seed as i64);
        let net = ActorCritic::asymmetric(
            frames.input_len(obs),
            cfg.history * actor_obs,
            act,
            &cfg.hidden,
            cfg.log_std_init,
        );
        let mut obs_stats = RunningMeanStd::new(frames.stats_len(obs));
        if let Some(init) = &cfg.init {
            init_from(
                init,
                task,
                &net,
                &mut obs_stats,
                (actor_obs, cfg.history, cfg.frames),
                act,
            )?;
        }
        let mut collector = Collector::new(vec, seed, cfg.clip_obs, &frames)?;
        collector.action_scale = cfg.action_scale.clone();
        collector.noise_correlation = cfg.noise_correlation.iter().map(|r| *r as f32).collect();
        if cfg.bc.weight > 0.0 {
            collector.teachers = crate::imitation::collect::teachers_for(
                &collector.vec,
                task,
                &cfg.bc.teacher,
                "learner.bc.teacher",
            )?;
        }
        Ok(Self {
            frames,
            collector,
            obs_stats,
            rewards: RewardScaler::new(cfg.n_envs, cfg.gamma, cfg.clip_reward),
            rule: U::new(&cfg.update, &net),
            cfg: cfg.clone(),
            net,
            eval_env,
            env_steps: 0,
            update_s: 0.0,
        })
    }

    fn train_step(&mut self, iteration: usize) -> Result<Metrics, Error> {
        let total = Self::iterations(&self.cfg) as f64;
        let mut rng = ChaCha8Rng::seed_from_u64(self.cfg.seed);
        rng.set_stream(2 * iteration as u64);
        let rewards = self.cfg.norm_reward.then_some(&mut self.rewards);
        let bc_weight = self.cfg.bc.weight_at(self.env_steps);
        if bc_weight == 0.0 {
            // The weight never rises again: the teachers' labels would go unused.
            self.collector.teachers.clear();
        }
        let rollout = self.collector.collect(
            &self.net,
            &mut self.obs_stats,
            self.cfg.norm_obs,
            rewards,
            self.cfg.n_steps,
            &mut rng,
        )?;
        self.env_steps += rollout.env_steps;
        let update_start = Instant::now();
        let batch =
            Batch::from_rollout(&rollout, self.cfg.gamma as f32, self.cfg.gae_lambda as f32);
        let mut rng = ChaCha8Rng::seed_from_u64(self.cfg.seed);
        rng.set_stream(2 * iteration as u64 + 1);
        let ctx = UpdateContext {
            progress: (iteration as f64 - 1.0) / total,
            train_actor: self.env_steps > self.cfg.critic_warmup_steps,
            bc_weight,
        };
        let stats = self
            .rule
            .update(&self.cfg.update, &self.net, &batch, &mut rng, &ctx);
        self.update_s += update_start.elapsed().as_secs_f64();
        let recent: Vec<&EpisodeStat> = self.collector.recent.iter().collect();
        let mut m = episode_metrics("rollout", &recent);
        m.extend(stats);
        let std = tch::no_grad(|| self.net.log_std().exp().mean(Kind::Float).double_value(&[]));
        m.extend([
            (
                "train/explained_variance".into(),
                batch.explained_variance(),
            ),
            ("train/std".into(), std),
            (
                "train/actor_trained".into(),
                f64::from(u8::from(ctx.train_actor)),
            ),
            ("time/env_steps".into(), self.env_steps as f64),
        ]);
        Ok(m)
    }
    fn perf(&self) -> Metrics {
        let t = self.collector.times;
        let whole = t.total_s + self.update_s;
        if whole <= 0.0 {
            return Vec::new();
        }
        let bookkeeping = (t.total_s - t.policy_s - t.envs_s - t.teachers_s).max(0.0);
        vec![
            ("perf/share_envs".into(), t.envs_s / whole),
            ("perf/share_policy".into(), t.policy_s / whole),
            ("perf/share_teachers".into(), t.teachers_s / whole),
            ("perf/share_bookkeeping".into(), bookkeeping / whole),
            ("perf/share_update".into(), self.update_s / whole),
            ("perf/rate_training".into(), t.env_steps as f64 / whole),
            (
                "perf/rate_envs".into(),
                t.env_steps as f64 / t.envs_s.max(1e-12),
            ),
        ]
    }

    fn evaluate(&mut self) -> Result<Metrics, Error> {
        evaluate_mean_policy(
            &mut self.eval_env,
            &self.net,
            &self.obs_stats,
            self.cfg.clip_obs,
            (&self.cfg.action_scale, 0.0),
            &self.frames,
            self.cfg.eval_seed,
            self.cfg.eval_episodes,
        )
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        let mut t: Vec<(String, Tensor)> = self
            .net
            .named()
            .into_iter()
            .map(|(n, w)| (format!("net.{n}"), w))
            .collect();
        t.extend(self.rule.tensors());
        t
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "obs_stats": self.obs_stats.to_json(),
            "rewards": self.rewards.to_json(),
            "env_steps": self.env_steps,
            "envs": self.collector.books,
            "recent": self.collector.recent,
        })
    }

    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), Error> {
        let ck = |e: String| Error::bad("checkpoint", e);
        load_net(&self.net, tensor).map_err(ck)?;
        self.rule.restore(tensor).map_err(ck)?;
        self.obs_stats
            .from_json(&state["obs_stats"])
            .map_err(|e| ck(format!("obs_stats: {e}")))?;
        self.rewards
            .from_json(&state["rewards"])
            .map_err(|e| ck(format!("rewards: {e}")))?;
        self.env_steps = state["env_steps"].as_u64().unwrap_or(0) as usize;
        let books: Vec<EnvBook> =
            serde_json::from_value(state["envs"].clone()).map_err(|e| ck(format!("envs: {e}")))?;
        self.collector.recent = serde_json::from_value(state["recent"].clone())
            .map_err(|e| ck(format!("recent: {e}")))?;
        self.collector.restore(books)
    }
}
