//! Reinforcement learning against the envs: the pieces `hrigym train ppo|trpo` are made of.
//!
//! Contract: [`normalize`] keeps the running observation and return statistics (SB3's
//! `VecNormalize`); [`actor_critic`] is the Gaussian MLP policy with a separate value network;
//! [`rollout`] steps the native vector env with next-step autoreset, bookkeeping that lets a
//! resume rebuild the envs exactly, and GAE; [`ppo`] (clipped surrogate) and [`trpo`] (natural
//! gradient in a KL trust region) are the two [`UpdateRule`]s on the same rollouts. Every
//! random draw (action noise, minibatch order) comes from a generator the learner seeds from
//! the run's seed and the iteration, so a run is reproducible bit for bit; libtorch's
//! generator only initialises the weights. [`mlp_policy`] evaluates a trained policy's mean
//! action without libtorch (the only part, with [`normalize`], [`frames`] and
//! [`action_filter`], a student's low-pass filter, built without the `torch` feature).

pub mod action_filter;
#[cfg(feature = "torch")]
pub mod actor_critic;
pub mod frames;
pub mod gae;
#[cfg(feature = "torch")]
pub mod learner;
pub mod mlp_policy;
pub mod normalize;
pub mod policy;
#[cfg(feature = "torch")]
pub mod ppo;
#[cfg(feature = "torch")]
pub mod rollout;
#[cfg(feature = "torch")]
pub mod trpo;
#[cfg(feature = "torch")]
pub mod trust_region;

#[cfg(feature = "torch")]
use rand_chacha::ChaCha8Rng;
#[cfg(feature = "torch")]
use tch::Tensor;

#[cfg(feature = "torch")]
use crate::error::Error;
#[cfg(feature = "torch")]
use crate::run::Metrics;
#[cfg(feature = "torch")]
use actor_critic::ActorCritic;
#[cfg(feature = "torch")]
use rollout::Batch;

/// PPO's name in run folders.
pub const PPO: &str = "ppo";
/// TRPO's name in run folders.
pub const TRPO: &str = "trpo";
/// What `ppo` is, in one line.
pub const PPO_SUMMARY: &str = "PPO (clipped surrogate, GAE, SB3's defaults) on a task's native vector env: a Gaussian MLP policy on the observation";
/// What `trpo` is, in one line.
pub const TRPO_SUMMARY: &str = "TRPO (natural gradient by conjugate gradients in a KL trust region, sb3-contrib's defaults) on the same rollouts as ppo";

/// What one update is asked to do besides its rule's own settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateContext {
    /// The share of the run done before this update (0 at the first), for schedules.
    pub progress: f64,
    /// Whether the policy learns; false during a critic warm-up, when only the value network
    /// moves (the policy's parameters receive no gradient and no step).
    pub train_actor: bool,
    /// Weight of the behaviour-cloning term `mean (mu(s) - a_teacher)^2` on the batch's teacher
    /// actions (0: none; above 0 only for a rule with [`UpdateRule::HAS_BC_TERM`]).
    pub bc_weight: f64,
}

impl Default for UpdateContext {
    fn default() -> Self {
        Self {
            progress: 0.0,
            train_actor: true,
            bc_weight: 0.0,
        }
    }
}

/// An on-policy update on one rollout's transitions; its optimiser state checkpoints.
#[cfg(feature = "torch")]
pub trait UpdateRule: Sized + std::fmt::Debug {
    /// Registry name (`ppo`).
    const ALGO: &'static str;
    /// One line on what it does (`hrigym train --help` lists it).
    const SUMMARY: &'static str;
    /// Whether the update adds [`UpdateContext::bc_weight`]'s term (a learner refuses a weight
    /// above 0 for a rule without it).
    const HAS_BC_TERM: bool;
    /// Settings (the `[learner.update]` section of a run's config).
    type Config: serde::Serialize
        + serde::de::DeserializeOwned
        + Default
        + Clone
        + std::fmt::Debug
        + PartialEq;

    /// Checks the settings; errors name the field (`learner.update.FIELD`).
    fn validate(cfg: &Self::Config) -> Result<(), Error>;
    /// Fresh optimiser state for `net`.
    fn new(cfg: &Self::Config, net: &ActorCritic) -> Self;
    /// Updates `net` from `batch` as `ctx` says. Returns the update's statistics
    /// (`train/...`).
    fn update(
        &mut self,
        cfg: &Self::Config,
        net: &ActorCritic,
        batch: &Batch,
        rng: &mut ChaCha8Rng,
        ctx: &UpdateContext,
    ) -> Metrics;
    /// The optimiser state as named tensors.
    fn tensors(&self) -> Vec<(String, Tensor)>;
    /// Restores what [`UpdateRule::tensors`] saved.
    fn restore(&mut self, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String>;
}
