//! hrigym-agents: predictors and learners trained with tch (libtorch) against hrigym-sim.
//!
//! Contract: libtorch runs single-threaded unless a caller asks otherwise ([`init_torch`]); on two
//! shared cores OpenMP oversubscription made small networks ~10x slower, so parallelism comes from
//! running environments in parallel instead.
//!
//! Features: `torch` (default) builds the learners and every network. Without it the crate keeps
//! what runs without libtorch (the filters and predictors, the interaction primitives, the
//! observation-only policies, with the PPO/TRPO and intent networks evaluated from their
//! checkpoints by [`rl::mlp_policy`] and [`intent::infer`]); the Python extension links that
//! build, so `pip install` needs no libtorch.

// The module docs link the learners; without `torch` those items are not built, and the links
// are expected to dangle there (the default build's docs check them).
#![cfg_attr(not(feature = "torch"), allow(rustdoc::broken_intra_doc_links))]

// Bottom: the error type, data and the generic machinery (no algorithm imported).
pub mod error;
pub mod grasp_data;
#[cfg(feature = "torch")]
pub mod nn;
pub mod run;
pub mod trial;

// Roles: interfaces, registries and the baselines.
pub mod eval;
pub mod policies;
pub mod predict;

// One folder per algorithm: its model, learner, policy or predictor, plots.
pub mod bip;
pub mod fbip;
pub mod imitation;
pub mod infogail;
pub mod intent;
pub mod irl;
pub mod phase_ann;
pub mod rl;

// Top: the one table of algorithms, and the registries that read it.
pub mod algos;
pub mod drivers;
#[cfg(feature = "torch")]
pub mod lineup;

#[cfg(feature = "torch")]
/// Sets libtorch's intra-op thread count (default 1) and returns the count in force.
pub fn init_torch(threads: Option<i32>) -> i32 {
    let n = threads.unwrap_or(1).max(1);
    tch::set_num_threads(n);
    tch::get_num_threads()
}
