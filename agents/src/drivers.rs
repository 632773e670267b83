//! The one table that resolves a driver name for a task.
//!
//! Contract: [`driver_names`] lists what can drive a task: its scripted controllers from the sim
//! task registry (privileged, labelled so), then the observation-only policies of [`policies`]
//! that support it (the baselines of this folder, then each algorithm's, in
//! [`crate::algos::ALGOS`] order). [`make_driver`] builds one by name, or fails listing the valid
//! names. A policy sees only the observation of a non-privileged env (the env it is built for
//! must have `privileged = false`), so the command line, `render` and the tests pick up a new
//! policy without a match of their own. Policies that load what they learned from a run folder
//! (`bip`, `ebip`, `kalman-ca` on r2h) get it through [`make_driver_with`] (`--policy-run`) and
//! say so when it is missing; [`make_run_driver`] builds the policy a run folder itself names
//! (`--policy`), and [`make_run_driver_with`] a `ppo`/`trpo` run's policy acting with sampled
//! actions (`--sample`).

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::policy::Driver;
use hrigym_sim::registry::make_controller;
use hrigym_sim::registry::task_spec;

use crate::error::Error;
use crate::policies::entry::PolicyEntry;
use crate::rl::policy::ActionMode;

/// The baselines of this folder.
pub const BASELINES: &[PolicyEntry] = &[
    crate::policies::kalman_handover::KALMAN_CA,
    crate::policies::still::STILL,
];

/// Every observation-only policy: the baselines, then each algorithm's.
pub fn policies() -> impl Iterator<Item = &'static PolicyEntry> {
    BASELINES
        .iter()
        .chain(crate::algos::ALGOS.iter().flat_map(|a| a.policies.iter()))
}

/// A name that can drive a task.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DriverName {
    /// Name.
    pub name: &'static str,
    /// Reads ground truth.
    pub privileged: bool,
}

/// Everything that can drive `task`: scripted (privileged) controllers first.
pub fn driver_names(task: &str) -> Result<Vec<DriverName>, Error> {
    let spec = task_spec(task)?;
    let mut v: Vec<DriverName> = spec
        .controllers
        .iter()
        .map(|c| DriverName {
            name: c.name,
            privileged: true,
        })
        .collect();
    v.extend(
        policies()
            .filter(|p| p.tasks.contains(&task))
            .map(|p| DriverName {
                name: p.name,
                privileged: false,
            }),
    );
    Ok(v)
}

/// Observation-only policies need an env whose observation has no privileged segment.
fn observation_only(env: &Env, policy: &str) -> Result<(), Error> {
    if env.observation_layout().iter().any(|s| s.privileged) {
        return Err(Error::bad(
            "policy",
            format!(
                "'{policy}' sees only what a robot sees: build the env with privileged = false"
            ),
        ));
    }
    Ok(())
}

/// The policy trained in run folder `run`, for `env` (named after the folder); a run whose
/// algorithm produces a predictor, not a policy, is an error that says so.
pub fn make_run_driver(run: &Path, env: &Env) -> Result<Driver, Error> {
    make_run_driver_with(run, env, ActionMode::Mean)
}

/// As [`make_run_driver`], with the actions `mode` says; only a `ppo` or `trpo` run's Gaussian
/// policy can sample ([`ActionMode::Sample`]), any other run is an error that says so.
pub fn make_run_driver_with(run: &Path, env: &Env, mode: ActionMode) -> Result<Driver, Error> {
    let algo = crate::algos::run_algo(run)?;
    let load = algo.load_policy.ok_or_else(|| {
        Error::path(
            run,
            format!(
                "is a '{}' run, which trains a {:?}, not a policy (score predictors with eval-predictors --checkpoint)",
                algo.name, algo.product
            )
            .to_lowercase(),
        )
    })?;
    observation_only(env, &run.display().to_string())?;
    Ok(Driver::Observation(match mode {
        ActionMode::Mean => load(run, env)?,
        ActionMode::Sample => crate::rl::policy::load_sampled(run, env, algo.name)?,
    }))
}

/// The driver called `name` for `env`'s task; see the module docs.
pub fn make_driver(name: &str, env: &Env) -> Result<Driver, Error> {
    make_driver_with(name, env, None)
}

/// As [`make_driver`], with the run folder that policies which need one load from.
pub fn make_driver_with(name: &str, env: &Env, run: Option<&Path>) -> Result<Driver, Error> {
    let task = env.task().name();
    let spec = task_spec(task)?;
    if spec.has_controller(name) {
        return Ok(Driver::Privileged(make_controller(name, env.task())?));
    }
    if let Some(p) = policies().find(|p| p.name == name && p.tasks.contains(&task)) {
        observation_only(env, name)?;
        return Ok(Driver::Observation((p.build)(env, run)?));
    }
    if let Some(why) = crate::algos::renamed(name) {
        return Err(Error::bad("controller", why));
    }
    let names = driver_names(task)?;
    let list = |privileged: bool| -> Vec<&str> {
        names
            .iter()
            .filter(|d| d.privileged == privileged)
            .map(|d| d.name)
            .collect()
    };
    let mut valid = format!("{} (scripted, privileged)", list(true).join(", "));
    let policies = list(false);
    if !policies.is_empty() {
        valid.push_str(&format!("; observation-only: {}", policies.join(", ")));
    }
    Err(Error::bad(
        "controller",
        format!("unknown controller or policy '{name}' for {task}; valid: {valid}"),
    ))
}
