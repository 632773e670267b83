//! Reinforcement learning against the envs: the pieces `hrigym train ppo` is made of.
//!
//! Contract: [`normalize`] keeps the running observation and return statistics (SB3's
//! `VecNormalize`); [`actor_critic`] is the Gaussian MLP policy with a separate value network;
//! [`rollout`] steps the native vector env with next-step autoreset, bookkeeping that lets a
//! resume rebuild the envs exactly, and GAE; [`ppo`] is the clipped-surrogate update. Every
//! random draw (action noise, minibatch order) comes from a generator the learner seeds from
//! the run's seed and the iteration, so a run is reproducible bit for bit; libtorch's
//! generator only initialises the weights.

pub mod actor_critic;
pub mod normalize;
pub mod ppo;
pub mod rollout;
