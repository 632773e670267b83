//! Imitation of a privileged teacher by an observation-only student: behaviour cloning (`bc`)
//! and DAgger (`dagger`), on a task's native vector env.
//!
//! Contract: a teacher is one of the task's scripted controllers (`oracle` by default), which
//! reads the world and the task's ground truth; the student is the Gaussian MLP policy of
//! [`crate::rl::actor_critic`] (its mean network, the layout of a `ppo` run, so `ppo --init`
//! starts from it), which sees only the observation of an env built with `privileged = false`.
//! Every iteration rolls out `episodes` whole episodes ([`collect`]); at every visited state the
//! teacher's action is recorded as the label ([`dataset`]), and the action executed is the
//! teacher's with probability `beta` and the student's otherwise (one draw per step). `bc` keeps
//! `beta = 1` (the teacher acts throughout: plain behaviour cloning on a dataset that grows by
//! `episodes` demonstrations an iteration); `dagger` runs the teacher alone in its first
//! iteration and `beta * decay^(i - 2)` from iteration `i >= 2` (the mixture of Ross, Gordon and
//! Bagnell 2011). After each collection the observation statistics take in the new rows and the
//! student trains `epochs` epochs of minibatch Adam on the mean squared error between its mean
//! action and the teacher's labels over the whole aggregated dataset ([`learner`]). The
//! dataset, the weights, the optimiser moments and the statistics are the checkpoint, so a
//! resume is exact; every draw (mixture coins, minibatch order) comes from generators seeded by
//! the run's seed, the iteration and each episode's seed.

#[cfg(feature = "torch")]
pub mod collect;
pub mod config;
pub mod dataset;
#[cfg(feature = "torch")]
pub mod learner;
pub mod policy;

/// Behaviour cloning's name in run folders.
pub const BC: &str = "bc";
/// DAgger's name in run folders.
pub const DAGGER: &str = "dagger";
