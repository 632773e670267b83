//! `hrigym._native`: the Rust environments behind the Python package `hrigym`.
//!
//! Contract: `NativeEnv` and `NativeVecEnv` wrap `hrigym_sim::env::Env` and `VecEnv`; both
//! may be used and dropped on any Python thread (a world owns its data; calls are serialised,
//! and each thread renders through its own EGL context);
//! observations and actions are float64 NumPy arrays; stepping releases the GIL; every Rust error
//! becomes a Python exception (`ValueError` for bad input: wrong shape, non-finite or out-of-range
//! actions, unknown task or config field, step before reset or after the end; `RuntimeError`
//! otherwise). The task config arrives as JSON (the Python side builds it from keyword arguments)
//! and is parsed with unknown fields refused. The observation-only policies of `hrigym-agents`
//! (`policy.rs`) attach to an env by key and are reset with its episodes; `predictor.rs` gives
//! the prediction methods and dataset trials. The extension links `hrigym-agents` without its
//! `torch` feature, so it needs no libtorch.
//!
//! The classes are `env::NativeEnv` and `vec_env::NativeVecEnv`; `convert` carries values and
//! errors across the boundary, `drive` the attached policies and controllers.

mod convert;
mod drive;
mod env;
mod policy;
mod predictor;
mod shared;
mod vec_env;

use hrigym_sim::env::EnvConfig;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use env::NativeEnv;
use vec_env::NativeVecEnv;

/// The task registry: one dict per task (name, gym_id, summary, controllers, action_modes,
/// observation_bound, max_episode_steps, frame_skip, time_limit, default_config as JSON).
#[pyfunction]
fn task_specs(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    let env = EnvConfig::default();
    hrigym_sim::registry::TASKS
        .iter()
        .map(|t| {
            let d = PyDict::new(py);
            d.set_item("name", t.name)?;
            d.set_item("gym_id", t.gym_id)?;
            d.set_item("summary", t.summary)?;
            d.set_item("controllers", t.controller_names())?;
            d.set_item("action_modes", t.action_modes.to_vec())?;
            d.set_item("observation_bound", t.observation_bound)?;
            d.set_item("max_episode_steps", env.max_episode_steps())?;
            d.set_item("frame_skip", env.frame_skip)?;
            d.set_item("time_limit", env.time_limit)?;
            let cfg = serde_json::to_string(&t.default_config())
                .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
            d.set_item("default_config", cfg)?;
            Ok(d)
        })
        .collect()
}

/// `policy_names(task)`: everything that can drive `task` as `(name, privileged)`, scripted
/// controllers first (the command line's `--controller` names).
#[pyfunction]
fn policy_names(task: &str) -> PyResult<Vec<(String, bool)>> {
    Ok(hrigym_agents::drivers::driver_names(task)
        .map_err(policy::learn_to_py)?
        .into_iter()
        .map(|d| (d.name.to_string(), d.privileged))
        .collect())
}

/// The extension module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NativeEnv>()?;
    m.add_class::<NativeVecEnv>()?;
    m.add_class::<predictor::NativePredictor>()?;
    m.add_function(wrap_pyfunction!(predictor::load_trials, m)?)?;
    m.add_function(wrap_pyfunction!(policy_names, m)?)?;
    m.add(
        "PREDICTORS",
        hrigym_agents::eval::presets::BASELINES
            .iter()
            .copied()
            .chain(["bip"])
            .collect::<Vec<_>>(),
    )?;
    m.add("TASKS", hrigym_sim::registry::task_names())?;
    m.add(
        "RENAMED",
        hrigym_agents::algos::RENAMED
            .iter()
            .map(|(old, _, _)| {
                let why = hrigym_agents::algos::renamed(old).unwrap_or_default();
                (old.to_string(), why)
            })
            .collect::<Vec<_>>(),
    )?;
    m.add_function(wrap_pyfunction!(task_specs, m)?)?;
    // The scene of the checkout this module was built from (a development install).
    m.add(
        "SOURCE_SCENE",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/scene.xml"),
    )?;
    Ok(())
}
