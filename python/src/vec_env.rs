//! `NativeVecEnv`: a batch of environments stepped in Rust on a thread pool, with the GIL released
//! (calls serialised through one [`Shared`] lock; every call after `close()` raises).

use std::collections::HashMap;

use crate::convert::*;
use crate::drive::{attached, scripted};
use crate::policy;
use crate::shared::Shared;
use hrigym_sim::policy::Policy;
use hrigym_sim::task::controllers::Controller;
use hrigym_sim::vec_env::VecEnv;
use numpy::{PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use numpy::{PyReadwriteArray1, PyReadwriteArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What one batch's calls share.
struct Inner {
    vec: VecEnv,
    /// Per environment: scripted controllers by name, dropped when its episode restarts.
    controllers: Vec<HashMap<String, Box<dyn Controller>>>,
    /// Per environment: observation-only policies by key, reset when its episode restarts.
    policies: Vec<HashMap<String, Box<dyn Policy>>>,
}

impl Inner {
    /// Environment `i`'s episode restarted (seed `seed`): its controllers and policies start over.
    fn restarted(&mut self, i: usize, seed: u64) {
        self.controllers[i].clear();
        for p in self.policies[i].values_mut() {
            p.reset(seed);
        }
    }
}

/// A batch of environments stepped in Rust on a thread pool; calls from several Python threads
/// are serialised, and every call after `close()` raises.
#[pyclass(module = "hrigym._native")]
pub struct NativeVecEnv {
    inner: Shared<Inner>,
}

#[pymethods]
impl NativeVecEnv {
    /// `NativeVecEnv(task, config_json, scene, num_envs, threads)`.
    #[new]
    fn new(
        task: &str,
        config_json: &str,
        scene: &str,
        num_envs: usize,
        threads: usize,
    ) -> PyResult<Self> {
        let (task_cfg, env_cfg) = parse_config(task, config_json)?;
        let (model, handles, _) = load(scene, task_cfg.settings().physics(), None)?;
        let vec = VecEnv::new(model, handles, task, &task_cfg, &env_cfg, num_envs, threads)
            .map_err(to_py)?;
        Ok(Self {
            inner: Shared::new(Inner {
                controllers: (0..vec.len()).map(|_| HashMap::new()).collect(),
                policies: (0..vec.len()).map(|_| HashMap::new()).collect(),
                vec,
            }),
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self, py: Python<'_>) -> PyResult<usize> {
        self.inner.with(py, |i| Ok(i.vec.len()))
    }

    /// Observation length of each environment.
    #[getter]
    fn observation_len(&self, py: Python<'_>) -> PyResult<usize> {
        self.inner
            .with(py, |i| Ok(i.vec.envs()[0].observation_len()))
    }

    /// Action length of each environment.
    #[getter]
    fn action_len(&self, py: Python<'_>) -> PyResult<usize> {
        self.inner.with(py, |i| Ok(i.vec.envs()[0].action_len()))
    }

    /// Whether `close()` was called.
    #[getter]
    fn closed(&self, py: Python<'_>) -> PyResult<bool> {
        self.inner.is_closed(py)
    }

    /// Frees the environments; later calls raise. Closing twice is allowed.
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        self.inner.close(py)
    }

    /// Resets environment i with seeds[i].
    fn reset_each<'py>(
        &self,
        py: Python<'py>,
        seeds: Vec<u64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let obs = self.inner.with(py, |i| {
            let obs = i.vec.reset_each(&seeds).map_err(to_py)?;
            for (k, s) in seeds.iter().enumerate() {
                i.restarted(k, *s);
            }
            Ok(obs)
        })?;
        rows(py, &obs)
    }

    /// Attaches one copy of the observation-only policy `name` per environment under `key`
    /// (see `NativeEnv.add_policy`).
    #[pyo3(signature = (key, name, run=None, sample=false))]
    fn add_policy(
        &self,
        py: Python<'_>,
        key: &str,
        name: &str,
        run: Option<&str>,
        sample: bool,
    ) -> PyResult<()> {
        self.inner.with(py, |i| {
            let built = i
                .vec
                .envs()
                .iter()
                .map(|env| policy::build(name, env, run, sample))
                .collect::<PyResult<Vec<_>>>()?;
            for (map, p) in i.policies.iter_mut().zip(built) {
                map.insert(key.to_string(), p);
            }
            Ok(())
        })
    }

    /// Each environment's action of its policy attached under `key`, for observations `obs`
    /// (n, observation_len); shape (n, action_len).
    fn policy_actions<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        obs: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let shape = obs.shape().to_vec();
        let o = obs.as_array().to_owned();
        let acts = self.inner.with(py, move |i| {
            let (n, o_len, a_len) = (
                i.vec.len(),
                i.vec.envs()[0].observation_len(),
                i.vec.envs()[0].action_len(),
            );
            if shape != [n, o_len] {
                return Err(PyValueError::new_err(format!(
                    "observations: expected shape ({n}, {o_len}), got {shape:?}"
                )));
            }
            i.policies
                .iter_mut()
                .enumerate()
                .map(|(k, map)| {
                    let row: Vec<f64> = o.row(k).to_vec();
                    policy::act(attached(map, key)?.as_mut(), &row, o_len, a_len)
                        .map_err(|e| PyValueError::new_err(format!("env {k}: {e}")))
                })
                .collect::<PyResult<Vec<_>>>()
        })?;
        rows(py, &acts)
    }

    /// Each environment's action of the scripted controller `name`, shape (n, action_len)
    /// (privileged, see `NativeEnv.scripted_action`).
    fn scripted_actions<'py>(
        &self,
        py: Python<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let acts = self.inner.with(py, |i| {
            i.vec
                .envs()
                .iter()
                .zip(i.controllers.iter_mut())
                .map(|(env, cache)| scripted(cache, env, name))
                .collect::<PyResult<Vec<_>>>()
        })?;
        rows(py, &acts)
    }

    /// Resets all; environment i gets seed + i.
    fn reset<'py>(&self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let obs = self.inner.with(py, |i| {
            let obs = i.vec.reset(seed).map_err(to_py)?;
            for k in 0..obs.len() {
                i.restarted(k, seed.wrapping_add(k as u64));
            }
            Ok(obs)
        })?;
        rows(py, &obs)
    }

    /// Steps all, writing observations, rewards and flags into the caller's preallocated arrays
    /// (shapes (n, obs_len), (n,), (n,), (n,)); returns the infos.
    #[allow(clippy::too_many_arguments)]
    fn step_into<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        mut obs: PyReadwriteArray2<'py, f64>,
        mut rewards: PyReadwriteArray1<'py, f64>,
        mut terminated: PyReadwriteArray1<'py, bool>,
        mut truncated: PyReadwriteArray1<'py, bool>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let shape = actions.shape().to_vec();
        let a = actions
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("actions: {e}")))?
            .to_vec();
        let steps = self.inner.with(py, move |i| {
            let n = i.vec.len();
            if shape.len() != 2 || shape[0] != n {
                return Err(PyValueError::new_err(format!(
                    "actions: expected shape ({n}, action_len), got {shape:?}"
                )));
            }
            // A step of an env whose episode ended is its autoreset: it starts a new episode.
            let restarting: Vec<bool> = (0..n).map(|k| i.vec.needs_reset(k)).collect();
            let steps = i.vec.step(&a).map_err(to_py)?;
            for (k, _) in restarting.iter().enumerate().filter(|(_, r)| **r) {
                i.restarted(k, 0);
            }
            Ok(steps)
        })?;
        let n = steps.len();
        let obs_len = steps.first().map_or(0, |s| s.obs.len());
        let out = obs
            .as_slice_mut()
            .map_err(|e| PyValueError::new_err(format!("obs buffer: {e}")))?;
        if out.len() != n * obs_len {
            return Err(PyValueError::new_err(format!(
                "obs buffer holds {} values, expected {n} x {obs_len}",
                out.len()
            )));
        }
        let (r, t, tr) = (
            rewards
                .as_slice_mut()
                .map_err(|e| PyValueError::new_err(format!("rewards buffer: {e}")))?,
            terminated
                .as_slice_mut()
                .map_err(|e| PyValueError::new_err(format!("terminated buffer: {e}")))?,
            truncated
                .as_slice_mut()
                .map_err(|e| PyValueError::new_err(format!("truncated buffer: {e}")))?,
        );
        if r.len() != n || t.len() != n || tr.len() != n {
            return Err(PyValueError::new_err(format!(
                "reward and flag buffers must hold {n} values"
            )));
        }
        for (k, s) in steps.iter().enumerate() {
            out[k * obs_len..(k + 1) * obs_len].copy_from_slice(&s.obs);
            r[k] = s.reward;
            t[k] = s.terminated;
            tr[k] = s.truncated;
        }
        steps.iter().map(|s| info_dict(py, s)).collect()
    }
}
