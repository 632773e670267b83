//! Policies and the one table that resolves a driver name for a task.
//!
//! Contract: [`driver_names`] lists what can drive a task: its scripted controllers from the sim
//! task registry (privileged, labelled so) and the observation-only policies of [`POLICIES`]
//! that support it. [`make_driver`] builds one by name, or fails listing the valid names. A
//! policy in [`POLICIES`] sees only the observation of a non-privileged env (the env it is
//! built for must have `privileged = false`), so the command line, `render` and the tests pick
//! up a new policy without a match of their own. Policies that load what they learned from a
//! run folder (`fbip`, `ebip`, `kalman-ca` on r2h) get it through [`make_driver_with`]
//! (`--policy-run`) and say so when it is missing; [`make_run_driver`] builds the policy a run
//! folder itself names (`--policy`), and [`make_run_driver_with`] a `ppo`/`trpo` run's policy
//! acting with sampled actions (`--sample`).

pub mod bip_handover;
pub mod kalman_handover;
pub mod kalman_r2h;
pub mod predictive_intent;
pub mod r2h_exit;
pub mod rl_policy;

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::policy::{Driver, Policy};
use hrigym_sim::registry::task_spec;
use hrigym_sim::task::controllers::make_controller;

use crate::learn::LearnError;

/// Builds a policy for an env, from a run folder where it needs one.
pub type PolicyBuilder = fn(&Env, Option<&Path>) -> Result<Box<dyn Policy>, LearnError>;

/// One observation-only policy.
#[derive(Debug, Clone, Copy)]
pub struct PolicyEntry {
    /// Name.
    pub name: &'static str,
    /// Tasks it drives.
    pub tasks: &'static [&'static str],
    /// One line on what it does.
    pub summary: &'static str,
    build: PolicyBuilder,
}

/// Every observation-only policy.
pub const POLICIES: &[PolicyEntry] = &[
    PolicyEntry {
        name: "kalman-ca",
        tasks: &["handover-h2r", "handover-r2h"],
        summary: "h2r: goes for the stop point of the observed cube's track; r2h: the wrist track's stop point mapped to a handover pose by a regression on an fbip run's demonstrations (constant-acceleration Kalman filter)",
        build: |env, run| match env.task().name() {
            "handover-r2h" => {
                let run = run.ok_or_else(|| {
                    LearnError::bad(
                        "policy",
                        "'kalman-ca' on handover-r2h fits its regression on an fbip run's demonstrations: pass --policy-run runs/NAME (made by `hrigym train fbip --task handover-r2h`)",
                    )
                })?;
                kalman_r2h::load(run, env)
            }
            _ => kalman_handover::build(env),
        },
    },
    PolicyEntry {
        name: "fbip",
        tasks: &["handover-h2r", "handover-r2h"],
        summary: "follows the robot path of a Bayesian interaction primitive conditioned by an EKF (an fbip run)",
        build: |env, run| bip_run(env, run, bip_handover::Variant::Ekf),
    },
    PolicyEntry {
        name: "ebip",
        tasks: &["handover-h2r", "handover-r2h"],
        summary: "as fbip, conditioned by the ensemble Kalman filter over the demonstrations (an fbip run)",
        build: |env, run| bip_run(env, run, bip_handover::Variant::Enkf),
    },
    PolicyEntry {
        name: "predictive-attention",
        tasks: &["telemanip"],
        summary: "commands the intent the attention predictor of an intent run forecasts at the packet's age + the servo lag (delay compensation)",
        build: |env, run| intent_run(env, run, crate::intent::config::ModelKind::Attention),
    },
    PolicyEntry {
        name: "predictive-lstm",
        tasks: &["telemanip"],
        summary: "as predictive-attention, with an intent run's LSTM predictor",
        build: |env, run| intent_run(env, run, crate::intent::config::ModelKind::Lstm),
    },
    PolicyEntry {
        name: "ppo",
        tasks: &["handover-h2r", "handover-r2h", "telemanip"],
        summary: "the Gaussian MLP policy of a ppo run, its mean action on the normalised observation",
        build: |env, run| rl_run(env, run, crate::rl::PPO),
    },
    PolicyEntry {
        name: "trpo",
        tasks: &["handover-h2r", "handover-r2h", "telemanip"],
        summary: "the Gaussian MLP policy of a trpo run, its mean action on the normalised observation",
        build: |env, run| rl_run(env, run, crate::rl::TRPO),
    },
];

fn rl_run(env: &Env, run: Option<&Path>, algo: &str) -> Result<Box<dyn Policy>, LearnError> {
    let run = run.ok_or_else(|| {
        LearnError::bad(
            "policy",
            format!(
                "'{algo}' loads its network from a run: pass --policy-run runs/NAME (made by `hrigym train {algo} --task {}`)",
                env.task().name()
            ),
        )
    })?;
    rl_policy::load(run, env, algo)
}

fn intent_run(
    env: &Env,
    run: Option<&Path>,
    kind: crate::intent::config::ModelKind,
) -> Result<Box<dyn Policy>, LearnError> {
    let run = run.ok_or_else(|| {
        LearnError::bad(
            "policy",
            format!(
                "'{}' loads its predictor from a run: pass --policy-run runs/NAME (made by `hrigym train intent --model {}`)",
                predictive_intent::policy_name(kind),
                kind.name()
            ),
        )
    })?;
    predictive_intent::load(run, env, Some(kind))
}

fn bip_run(
    env: &Env,
    run: Option<&Path>,
    variant: bip_handover::Variant,
) -> Result<Box<dyn Policy>, LearnError> {
    let run = run.ok_or_else(|| {
        LearnError::bad(
            "policy",
            format!(
                "'{}' loads its primitives from a run: pass --policy-run runs/NAME (made by `hrigym train fbip --task {}`)",
                variant.name(),
                env.task().name()
            ),
        )
    })?;
    if crate::learn::run_algo_name(run)? != crate::learn::fbip::ALGO {
        return Err(LearnError::path(run, "is not an fbip run"));
    }
    bip_handover::load(run, env, variant)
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
pub fn driver_names(task: &str) -> Result<Vec<DriverName>, LearnError> {
    let spec = task_spec(task)?;
    let mut v: Vec<DriverName> = spec
        .controllers
        .iter()
        .map(|&name| DriverName {
            name,
            privileged: true,
        })
        .collect();
    v.extend(
        POLICIES
            .iter()
            .filter(|p| p.tasks.contains(&task))
            .map(|p| DriverName {
                name: p.name,
                privileged: false,
            }),
    );
    Ok(v)
}

/// Observation-only policies need an env whose observation has no privileged segment.
fn observation_only(env: &Env, policy: &str) -> Result<(), LearnError> {
    if env.observation_layout().iter().any(|s| s.privileged) {
        return Err(LearnError::bad(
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
#[cfg(feature = "torch")]
pub fn make_run_driver(run: &Path, env: &Env) -> Result<Driver, LearnError> {
    make_run_driver_with(run, env, rl_policy::ActionMode::Mean)
}

/// As [`make_run_driver`], with the actions `mode` says; only a `ppo` or `trpo` run's Gaussian
/// policy can sample ([`rl_policy::ActionMode::Sample`]), any other run is an error that says so.
#[cfg(feature = "torch")]
pub fn make_run_driver_with(
    run: &Path,
    env: &Env,
    mode: rl_policy::ActionMode,
) -> Result<Driver, LearnError> {
    let algo = crate::learn::run_algo(run)?;
    let load = algo.load_policy.ok_or_else(|| {
        LearnError::path(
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
        rl_policy::ActionMode::Mean => load(run, env)?,
        rl_policy::ActionMode::Sample => rl_policy::load_sampled(run, env, algo.name)?,
    }))
}

/// The driver called `name` for `env`'s task; see the module docs.
pub fn make_driver(name: &str, env: &Env) -> Result<Driver, LearnError> {
    make_driver_with(name, env, None)
}

/// As [`make_driver`], with the run folder that policies which need one load from.
pub fn make_driver_with(name: &str, env: &Env, run: Option<&Path>) -> Result<Driver, LearnError> {
    let task = env.task().name();
    let spec = task_spec(task)?;
    if spec.controllers.contains(&name) {
        return Ok(Driver::Privileged(make_controller(name, env.task())?));
    }
    if let Some(p) = POLICIES
        .iter()
        .find(|p| p.name == name && p.tasks.contains(&task))
    {
        observation_only(env, name)?;
        return Ok(Driver::Observation((p.build)(env, run)?));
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
    Err(LearnError::bad(
        "controller",
        format!("unknown controller or policy '{name}' for {task}; valid: {valid}"),
    ))
}
