//! The student a `bc` or `dagger` run trained, as an observation-only policy.
//!
//! Contract: the student is stored as a `ppo` run's policy is (`net.pi.*`, `obs_stats`, the
//! same `[learner]` fields), so [`crate::rl::policy::load`] runs it: the mean action on the
//! normalised observation, clipped to [-1, 1], on an env of the run's task with
//! `privileged = false` and the run's `closure` and `action_mode`.

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::policy::Policy;

use crate::error::Error;
use crate::policies::entry::{PolicyEntry, run_needed};

/// The policies of the imitation runs: a bc run's student.
pub const POLICIES_BC: &[PolicyEntry] = &[PolicyEntry {
    name: super::BC,
    tasks: &["handover-h2r", "handover-r2h", "telemanip"],
    summary: "the student MLP of a bc run (cloned from the privileged oracle's demonstrations), its action on the normalised observation",
    build: |env, run| from_run(env, run, super::BC),
}];

/// The policies of the imitation runs: a dagger run's student.
pub const POLICIES_DAGGER: &[PolicyEntry] = &[PolicyEntry {
    name: super::DAGGER,
    tasks: &["handover-h2r", "handover-r2h", "telemanip"],
    summary: "the student MLP of a dagger run (the privileged oracle labels the states the student visits), its action on the normalised observation",
    build: |env, run| from_run(env, run, super::DAGGER),
}];

/// The student of run `dir` of `algo` for `env`.
pub fn load(dir: &Path, env: &Env, algo: &str) -> Result<Box<dyn Policy>, Error> {
    crate::rl::policy::load(dir, env, algo)
}

fn from_run(env: &Env, run: Option<&Path>, algo: &str) -> Result<Box<dyn Policy>, Error> {
    let train = format!("{algo} --task {}", env.task().name());
    let run = run_needed(run, algo, "student", &train)?;
    load(run, env, algo)
}
