//! The observation-only policies the Rust side knows, for the envs of this extension.
//!
//! Contract: [`build`] makes the policy called `name` for `env` through
//! `hrigym_agents::drivers::make_driver_with` (the table the command line uses), loading from
//! run folder `run` where the policy needs one (`bip`, `ebip`, `kalman-ca` on r2h, `ppo`,
//! `trpo`, `predictive-attention`, `predictive-lstm`); a scripted (privileged) controller's name is refused here (the Python side drives
//! those through `scripted_action`). With `sample`, a `ppo` or `trpo` run's policy draws its
//! actions from its Gaussian, seeded by each episode's reset seed
//! (`hrigym_agents::rl::policy::load_sampled`); any other name is refused. [`act`] checks one observation (its length, finite values)
//! and returns the policy's action. The envs keep their policies and reset them whenever the
//! episode restarts (reset, or a vector env's autoreset), so a filter never carries one
//! episode's state into the next.

use std::path::Path;

use hrigym_agents::drivers::make_driver_with;
use hrigym_agents::error::Error;
use hrigym_agents::rl::policy::load_sampled;
use hrigym_sim::env::Env;
use hrigym_sim::policy::{Driver, Policy};
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// A learner's error as the Python exception a user expects: a missing file or folder is
/// `FileNotFoundError`, a bad name, run or setting `ValueError`, anything else `RuntimeError`.
pub fn learn_to_py(e: Error) -> PyErr {
    match &e {
        Error::Path { path, .. } if !path.exists() => PyFileNotFoundError::new_err(e.to_string()),
        Error::Path { .. } | Error::Bad { .. } | Error::Data(_) => {
            PyValueError::new_err(e.to_string())
        }
        Error::Predict(_) => PyValueError::new_err(e.to_string()),
        // The simulation, and libtorch where a workspace build unifies the `torch` feature in.
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// The observation-only policy `name` for `env`, from run folder `run` where it needs one,
/// sampling its actions where `sample` (ppo and trpo only).
pub fn build(name: &str, env: &Env, run: Option<&str>, sample: bool) -> PyResult<Box<dyn Policy>> {
    if let Some(r) = run
        && !Path::new(r).exists()
    {
        return Err(PyFileNotFoundError::new_err(format!(
            "run: {r}: no such folder"
        )));
    }
    if sample {
        let run = run.ok_or_else(|| {
            PyValueError::new_err(
                "sample=True samples the Gaussian policy of a ppo or trpo run: pass run=",
            )
        })?;
        let mut p = load_sampled(Path::new(run), env, name).map_err(learn_to_py)?;
        p.reset(0);
        return Ok(p);
    }
    match make_driver_with(name, env, run.map(Path::new)).map_err(learn_to_py)? {
        Driver::Observation(mut p) => {
            p.reset(0);
            Ok(p)
        }
        Driver::Privileged(_) => Err(PyValueError::new_err(format!(
            "'{name}' is a scripted (privileged) controller: use scripted_action"
        ))),
    }
}

/// The action of `policy` for observation `obs` (checked: `obs_len` finite values).
pub fn act(
    policy: &mut dyn Policy,
    obs: &[f64],
    obs_len: usize,
    action_len: usize,
) -> PyResult<Vec<f64>> {
    if obs.len() != obs_len {
        return Err(PyValueError::new_err(format!(
            "observation: expected {obs_len} values, got {}",
            obs.len()
        )));
    }
    if let Some(i) = obs.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "observation[{i}] is {}: expected finite values",
            obs[i]
        )));
    }
    let mut out = vec![0.0; action_len];
    policy
        .act(obs, &mut out)
        .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", policy.name())))?;
    Ok(out)
}
