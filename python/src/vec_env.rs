//! `NativeVecEnv`: a batch of environments stepped in Rust on a thread pool, with the GIL released.

use std::collections::HashMap;
use std::sync::Mutex;

use crate::convert::*;
use crate::drive::{attached, scripted};
use crate::policy;
use hrigym_sim::policy::Policy;
use hrigym_sim::task::controllers::Controller;
use hrigym_sim::vec_env::VecEnv;
use numpy::{PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use numpy::{PyReadwriteArray1, PyReadwriteArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A batch of environments stepped in Rust on a thread pool.
#[pyclass(module = "hrigym._native")]
pub struct NativeVecEnv {
    vec: Mutex<VecEnv>,
    /// Per environment: scripted controllers by name, dropped when its episode restarts.
    controllers: Mutex<Vec<HashMap<String, Box<dyn Controller>>>>,
    /// Per environment: observation-only policies by key, reset when its episode restarts.
    policies: Mutex<Vec<HashMap<String, Box<dyn Policy>>>>,
}

impl NativeVecEnv {
    /// Environment `i`'s episode restarted (seed `seed`): its controllers and policies start over.
    fn restarted(&mut self, i: usize, seed: u64) -> PyResult<()> {
        self.controllers.get_mut().map_err(poisoned)?[i].clear();
        for p in self.policies.get_mut().map_err(poisoned)?[i].values_mut() {
            p.reset(seed);
        }
        Ok(())
    }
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
        let (model, handles, _) = load(scene, None)?;
        let vec = VecEnv::new(model, handles, task, &task_cfg, &env_cfg, num_envs, threads)
            .map_err(to_py)?;
        Ok(Self {
            controllers: Mutex::new((0..vec.len()).map(|_| HashMap::new()).collect()),
            policies: Mutex::new((0..vec.len()).map(|_| HashMap::new()).collect()),
            vec: Mutex::new(vec),
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> PyResult<usize> {
        Ok(self.vec.lock().map_err(poisoned)?.len())
    }

    /// Observation length of each environment.
    #[getter]
    fn observation_len(&self) -> PyResult<usize> {
        Ok(self.vec.lock().map_err(poisoned)?.envs()[0].observation_len())
    }

    /// Action length of each environment.
    #[getter]
    fn action_len(&self) -> PyResult<usize> {
        Ok(self.vec.lock().map_err(poisoned)?.envs()[0].action_len())
    }

    /// Resets environment i with seeds[i].
    fn reset_each<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<u64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let vec = self.vec.get_mut().map_err(poisoned)?;
        let obs = py.detach(|| vec.reset_each(&seeds)).map_err(to_py)?;
        for (i, s) in seeds.iter().enumerate() {
            self.restarted(i, *s)?;
        }
        rows(py, &obs)
    }

    /// Attaches one copy of the observation-only policy `name` per environment under `key`
    /// (see `NativeEnv.add_policy`).
    #[pyo3(signature = (key, name, run=None, sample=false))]
    fn add_policy(
        &mut self,
        key: &str,
        name: &str,
        run: Option<&str>,
        sample: bool,
    ) -> PyResult<()> {
        let vec = self.vec.get_mut().map_err(poisoned)?;
        let built = vec
            .envs()
            .iter()
            .map(|env| policy::build(name, env, run, sample))
            .collect::<PyResult<Vec<_>>>()?;
        for (map, p) in self
            .policies
            .get_mut()
            .map_err(poisoned)?
            .iter_mut()
            .zip(built)
        {
            map.insert(key.to_string(), p);
        }
        Ok(())
    }

    /// Each environment's action of its policy attached under `key`, for observations `obs`
    /// (n, observation_len); shape (n, action_len).
    fn policy_actions<'py>(
        &mut self,
        py: Python<'py>,
        key: &str,
        obs: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let vec = self.vec.get_mut().map_err(poisoned)?;
        let (n, o_len, a_len) = (
            vec.len(),
            vec.envs()[0].observation_len(),
            vec.envs()[0].action_len(),
        );
        let shape = obs.shape().to_vec();
        if shape != [n, o_len] {
            return Err(PyValueError::new_err(format!(
                "observations: expected shape ({n}, {o_len}), got {shape:?}"
            )));
        }
        let o = obs.as_array();
        let maps = self.policies.get_mut().map_err(poisoned)?;
        let acts = maps
            .iter_mut()
            .enumerate()
            .map(|(i, map)| {
                let row: Vec<f64> = o.row(i).to_vec();
                policy::act(attached(map, key)?.as_mut(), &row, o_len, a_len)
                    .map_err(|e| PyValueError::new_err(format!("env {i}: {e}")))
            })
            .collect::<PyResult<Vec<_>>>()?;
        rows(py, &acts)
    }

    /// Each environment's action of the scripted controller `name`, shape (n, action_len)
    /// (privileged, see `NativeEnv.scripted_action`).
    fn scripted_actions<'py>(
        &mut self,
        py: Python<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let vec = self.vec.get_mut().map_err(poisoned)?;
        let caches = self.controllers.get_mut().map_err(poisoned)?;
        let acts = vec
            .envs()
            .iter()
            .zip(caches.iter_mut())
            .map(|(env, cache)| scripted(cache, env, name))
            .collect::<PyResult<Vec<_>>>()?;
        rows(py, &acts)
    }

    /// Resets all; environment i gets seed + i.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let vec = self.vec.get_mut().map_err(poisoned)?;
        let obs = py.detach(|| vec.reset(seed)).map_err(to_py)?;
        for i in 0..obs.len() {
            self.restarted(i, seed.wrapping_add(i as u64))?;
        }
        rows(py, &obs)
    }

    /// Steps all, writing observations, rewards and flags into the caller's preallocated arrays
    /// (shapes (n, obs_len), (n,), (n,), (n,)); returns the infos.
    #[allow(clippy::too_many_arguments)]
    fn step_into<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, f64>,
        mut obs: PyReadwriteArray2<'py, f64>,
        mut rewards: PyReadwriteArray1<'py, f64>,
        mut terminated: PyReadwriteArray1<'py, bool>,
        mut truncated: PyReadwriteArray1<'py, bool>,
    ) -> PyResult<Vec<Bound<'py, PyDict>>> {
        let vec = self.vec.get_mut().map_err(poisoned)?;
        let n = vec.len();
        let shape = actions.shape().to_vec();
        if shape.len() != 2 || shape[0] != n {
            return Err(PyValueError::new_err(format!(
                "actions: expected shape ({n}, action_len), got {shape:?}"
            )));
        }
        let a = actions
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("actions: {e}")))?
            .to_vec();
        // A step of an env whose episode ended is its autoreset: it starts a new episode.
        let restarting: Vec<bool> = (0..n).map(|i| vec.needs_reset(i)).collect();
        let steps = py.detach(|| vec.step(&a)).map_err(to_py)?;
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
        for (i, s) in steps.iter().enumerate() {
            out[i * obs_len..(i + 1) * obs_len].copy_from_slice(&s.obs);
            r[i] = s.reward;
            t[i] = s.terminated;
            tr[i] = s.truncated;
        }
        for (i, _) in restarting.iter().enumerate().filter(|(_, r)| **r) {
            self.restarted(i, 0)?;
        }
        steps.iter().map(|s| info_dict(py, s)).collect()
    }
}
