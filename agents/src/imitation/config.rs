//! The settings of a `bc` or `dagger` run (the `[learner]` section of its config).
//!
//! Contract: [`ImitationConfig`] is shared by both algorithms; its `schedule` is the part that
//! differs ([`BcSchedule`]: none, the teacher always acts; [`DaggerSchedule`]: the mixture
//! weight). Every field is documented and defaulted; [`ImitationConfig::validate`] names the
//! first field out of range. The fields a trained policy reads to deploy (`task`, `clip_obs`,
//! `task_overrides`, `history`) have the names and meaning of a `ppo` run's, so [`crate::rl::policy`] loads
//! the student and `ppo --init` starts from it.

use hrigym_sim::env::TaskConfig;

use crate::error::Error;
use crate::rl::frames::{Encoding, FrameStack};

/// How much the teacher acts in iteration `i` of a run.
pub trait Schedule:
    serde::Serialize + serde::de::DeserializeOwned + Default + Clone + std::fmt::Debug + PartialEq
{
    /// Registry name (`bc`, `dagger`).
    const ALGO: &'static str;
    /// The probability that the teacher's action is executed at a step of iteration
    /// `iteration` (1-based).
    fn beta(&self, iteration: usize) -> f64;
    /// Checks the settings; errors name the field (`learner.schedule.FIELD`).
    fn validate(&self) -> Result<(), Error>;
    /// Nothing to write in a saved config (no fields).
    fn is_empty(&self) -> bool;
}

/// Behaviour cloning: the teacher acts at every step of every iteration.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BcSchedule {}

impl Schedule for BcSchedule {
    const ALGO: &'static str = super::BC;
    fn beta(&self, _iteration: usize) -> f64 {
        1.0
    }
    fn validate(&self) -> Result<(), Error> {
        Ok(())
    }
    fn is_empty(&self) -> bool {
        true
    }
}

/// DAgger's mixture: the teacher alone in iteration 1, then `beta * decay^(i - 2)`.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DaggerSchedule {
    /// The teacher's share of the steps in iteration 2 (0: the student alone from then on, the
    /// variant Ross et al. found to work well).
    pub beta: f64,
    /// Factor on the teacher's share from one iteration to the next (Ross et al.'s `p`).
    pub decay: f64,
}

impl Default for DaggerSchedule {
    fn default() -> Self {
        Self {
            beta: 0.5,
            decay: 0.5,
        }
    }
}

impl Schedule for DaggerSchedule {
    const ALGO: &'static str = super::DAGGER;
    fn beta(&self, iteration: usize) -> f64 {
        if iteration <= 1 {
            1.0
        } else {
            self.beta * self.decay.powi(iteration as i32 - 2)
        }
    }
    fn validate(&self) -> Result<(), Error> {
        crate::error::check_fields(
            "learner.schedule.",
            &[
                ("beta", (0.0..=1.0).contains(&self.beta), "in [0, 1]"),
                ("decay", (0.0..=1.0).contains(&self.decay), "in [0, 1]"),
            ],
        )
    }
    fn is_empty(&self) -> bool {
        false
    }
}

/// Settings of an imitation run (each field documented and defaulted); see the module docs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields, bound = "S: Schedule")]
pub struct ImitationConfig<S> {
    /// Task (`--task`): handover-r2h, handover-h2r or telemanip.
    pub task: Option<String>,
    /// The privileged scripted controller that labels every state (one of the task's
    /// controllers: `oracle` on every task; `oracle-lead` on telemanip, which leads the servos).
    pub teacher: String,
    /// Environments stepped together.
    pub n_envs: usize,
    /// Threads stepping them (changes speed only, never a number).
    pub threads: usize,
    /// Collect-and-train iterations.
    pub iterations: usize,
    /// Whole episodes collected per iteration.
    pub episodes: usize,
    /// Training epochs over the aggregated dataset after each collection.
    pub epochs: usize,
    /// Rows per minibatch.
    pub batch_size: usize,
    /// Adam's learning rate.
    pub lr: f64,
    /// Hidden layer widths of the student (tanh), as a `ppo` run's `hidden`.
    pub hidden: Vec<usize>,
    /// Observations the student's input holds: the newest and the `history - 1` before it in
    /// the episode ([`crate::rl::frames`]; 1: the observation alone, a `ppo` run's input, which
    /// `ppo --init` needs).
    pub history: usize,
    /// How the `history` frames are laid out in the input ([`crate::rl::frames::Encoding`]):
    /// `stack` (each frame as it is) or `differences` (the newest frame and its differences
    /// from the older ones, with statistics of their own: the motion between frames is of
    /// order one in the input, not a small fraction of it); `ppo --init` needs a run of the same.
    pub frames: Encoding,
    /// Weight `w` of a temporal smoothness term (CAPS's, Mysore et al. 2021) added to the
    /// loss: `w * mean |mu(s_t) - mu(s_t-1)|^2` over each minibatch row and the row before it
    /// in its episode (0: none, the plain regression). It damps the frame-to-frame action
    /// noise a student passes on from noisy keypoints (its jerk).
    pub smoothness: f64,
    /// Weight `alpha` of a low-pass filter on the student's executed actions,
    /// `alpha * previous + (1 - alpha) * network` ([`crate::rl::action_filter`]), while it
    /// collects, in its evaluations and where it is deployed (0: none). It damps the
    /// step-to-step changes that make the palm jerky; the student learns behind it.
    pub action_filter: f64,
    /// Clip of normalised observations (as a `ppo` run's).
    pub clip_obs: f64,
    /// Fields of the task's settings that differ from its default (`[learner.task_overrides]`,
    /// checked by the task's settings type); the student's env needs the same `closure` and
    /// `action_mode` where it is deployed.
    pub task_overrides: toml::Table,
    /// Evaluation episodes of the student alone (deterministic).
    pub eval_episodes: usize,
    /// Seed of the first evaluation episode (not a training draw, not the docs' 1000-1099).
    pub eval_seed: u64,
    /// The teacher's share of the executed actions per iteration.
    #[serde(skip_serializing_if = "Schedule::is_empty")]
    pub schedule: S,
    /// Seed of the weights and every draw (set from the run's seed).
    pub seed: u64,
}

impl<S: Schedule> Default for ImitationConfig<S> {
    fn default() -> Self {
        Self {
            task: None,
            teacher: "oracle".into(),
            n_envs: 8,
            threads: 2,
            iterations: 8,
            episodes: 16,
            epochs: 20,
            batch_size: 256,
            lr: 1e-3,
            hidden: vec![256, 256],
            history: 1,
            frames: Encoding::Stack,
            smoothness: 0.0,
            action_filter: 0.0,
            clip_obs: 10.0,
            task_overrides: toml::Table::new(),
            eval_episodes: 20,
            eval_seed: 5000,
            schedule: S::default(),
            seed: 0,
        }
    }
}

impl<S: Schedule> ImitationConfig<S> {
    /// The task, or an error saying how to give one.
    pub fn task_name(&self) -> Result<&str, Error> {
        self.task.as_deref().ok_or_else(|| {
            Error::bad(
                "learner.task",
                "needs a task: pass --task handover-r2h|handover-h2r|telemanip or set learner.task",
            )
        })
    }

    /// The task config of the run's envs: the task's default with `privileged = false` (the
    /// student sees what a robot sees; the teacher reads the ground truth from the world) and
    /// `task_overrides` over it.
    pub fn env_task_config(&self) -> Result<TaskConfig, Error> {
        let task = self.task_name()?;
        if self.task_overrides.contains_key("privileged") {
            return Err(Error::bad(
                "learner.task_overrides.privileged",
                "the student sees the observation only; the teacher reads the ground truth itself",
            ));
        }
        let mut tcfg = TaskConfig::default_for(task)?;
        tcfg.settings_mut().set_privileged(false);
        Ok(tcfg.with_overrides(task, &self.task_overrides, "learner.task_overrides")?)
    }

    /// An empty frame stack of the student's input (its history and encoding).
    pub fn frame_stack(&self) -> FrameStack {
        FrameStack::with_encoding(self.history, self.frames)
    }

    /// Every field in its range, or an error naming the first that is not.
    pub fn validate(&self) -> Result<(), Error> {
        crate::error::check_fields(
            "learner.",
            &[
                ("n_envs", (1..=1024).contains(&self.n_envs), "in 1..=1024"),
                ("threads", (1..=256).contains(&self.threads), "in 1..=256"),
                (
                    "iterations",
                    (1..=10_000).contains(&self.iterations),
                    "in 1..=10000",
                ),
                (
                    "episodes",
                    (1..=100_000).contains(&self.episodes),
                    "in 1..=100000",
                ),
                ("epochs", self.epochs <= 10_000, "at most 10000"),
                (
                    "batch_size",
                    (1..=1_000_000).contains(&self.batch_size),
                    "in 1..=1000000",
                ),
                (
                    "lr",
                    crate::error::rate_ok(self.lr),
                    crate::error::RATE_RANGE,
                ),
                (
                    "hidden",
                    self.hidden.len() as i64 <= crate::error::MAX_DEPTH
                        && self
                            .hidden
                            .iter()
                            .all(|h| crate::error::width_ok(*h as i64)),
                    "at most 64 layers (none: a linear student), each width in 1..=4096",
                ),
                ("history", (1..=64).contains(&self.history), "in 1..=64"),
                (
                    "smoothness",
                    self.smoothness.is_finite() && self.smoothness >= 0.0,
                    "a finite number at least 0",
                ),
                (
                    "action_filter",
                    crate::rl::action_filter::alpha_ok(self.action_filter),
                    "in [0, 1) (0: no filter)",
                ),
                (
                    "clip_obs",
                    self.clip_obs.is_finite() && self.clip_obs > 0.0,
                    "a finite number above 0",
                ),
                (
                    "eval_episodes",
                    self.eval_episodes <= 100_000,
                    "at most 100000",
                ),
            ],
        )?;
        self.schedule.validate()
    }
}
