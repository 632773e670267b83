//! `NativeEnv`: one environment, usable and droppable on any Python thread (calls serialised, one
//! EGL context per rendering thread).

use std::cell::RefCell;
use std::collections::{BTreeSet, HashMap};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard};

use crate::convert::*;
use crate::drive::{attached, scripted};
use crate::policy;
use hrigym_sim::env::Env;
use hrigym_sim::policy::Policy;
use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::task::controllers::Controller;
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

thread_local! {
    /// This thread's renderers, by env id: an EGL context belongs to the thread that made it, so
    /// an env used from several Python threads renders through one renderer per thread.
    static RENDERERS: RefCell<HashMap<u64, Renderer>> = RefCell::new(HashMap::new());
}

/// Ids of dropped envs: each thread frees their renderers at its next render (or at its exit).
static DROPPED: Mutex<BTreeSet<u64>> = Mutex::new(BTreeSet::new());
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

/// One environment. It may be used and dropped on any Python thread (calls are serialised).
#[pyclass(module = "hrigym._native")]
pub struct NativeEnv {
    env: Mutex<Env>,
    id: u64,
    render_opts: Option<RenderOptions>,
    /// Scripted controllers by name, made on first use, dropped at every reset.
    controllers: Mutex<HashMap<String, Box<dyn Controller>>>,
    /// Observation-only policies by key (`add_policy`), reset at every reset.
    policies: Mutex<HashMap<String, Box<dyn Policy>>>,
}

impl NativeEnv {
    fn env(&self) -> PyResult<MutexGuard<'_, Env>> {
        self.env.lock().map_err(poisoned)
    }
}

impl Drop for NativeEnv {
    fn drop(&mut self) {
        let id = self.id;
        if let Ok(mut d) = DROPPED.lock() {
            d.insert(id);
        }
        let _ = RENDERERS.try_with(|m| {
            if let Ok(mut m) = m.try_borrow_mut() {
                m.remove(&id);
            }
        });
    }
}

#[pymethods]
impl NativeEnv {
    /// `NativeEnv(task, config_json, scene, render_size=None, camera="front")`.
    #[new]
    #[pyo3(signature = (task, config_json, scene, render_size=None, camera="front"))]
    fn new(
        task: &str,
        config_json: &str,
        scene: &str,
        render_size: Option<(u32, u32)>,
        camera: &str,
    ) -> PyResult<Self> {
        let (task_cfg, env_cfg) = parse_config(task, config_json)?;
        let (model, handles, render_opts) = load(scene, render_size.map(|(w, h)| (w, h, camera)))?;
        let env = Env::new(model, handles, task, task_cfg, env_cfg).map_err(to_py)?;
        Ok(Self {
            env: Mutex::new(env),
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            render_opts,
            controllers: Mutex::new(HashMap::new()),
            policies: Mutex::new(HashMap::new()),
        })
    }

    /// Observation length.
    #[getter]
    fn observation_len(&self) -> PyResult<usize> {
        Ok(self.env()?.observation_len())
    }

    /// Action length.
    #[getter]
    fn action_len(&self) -> PyResult<usize> {
        Ok(self.env()?.action_len())
    }

    /// Environment step (s).
    #[getter]
    fn dt(&self) -> PyResult<f64> {
        Ok(self.env()?.dt())
    }

    /// Starts an episode.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let env = self.env.get_mut().map_err(poisoned)?;
        let obs = py.detach(|| env.reset(seed)).map_err(to_py)?;
        self.controllers.get_mut().map_err(poisoned)?.clear();
        for p in self.policies.get_mut().map_err(poisoned)?.values_mut() {
            p.reset(seed.unwrap_or(0));
        }
        Ok(obs.into_pyarray(py))
    }

    /// Attaches the observation-only policy `name` (`fbip`, `ebip`, `kalman-ca`, `ppo`, `trpo`,
    /// `predictive-attention`, `predictive-lstm`, loaded from run folder `run` where it needs
    /// one) under `key`; it is reset with
    /// every episode. The env must be built with `privileged = False`. With `sample`, a ppo or
    /// trpo policy draws its actions from its Gaussian, seeded by each episode's reset seed.
    #[pyo3(signature = (key, name, run=None, sample=false))]
    fn add_policy(
        &mut self,
        key: &str,
        name: &str,
        run: Option<&str>,
        sample: bool,
    ) -> PyResult<()> {
        let env = self.env.get_mut().map_err(poisoned)?;
        let p = policy::build(name, env, run, sample)?;
        self.policies
            .get_mut()
            .map_err(poisoned)?
            .insert(key.to_string(), p);
        Ok(())
    }

    /// The action of the policy attached under `key` for observation `obs`.
    fn policy_action<'py>(
        &mut self,
        py: Python<'py>,
        key: &str,
        obs: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let o = obs
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("observation: {e}")))?;
        let env = self.env.get_mut().map_err(poisoned)?;
        let (n, a) = (env.observation_len(), env.action_len());
        let p = attached(self.policies.get_mut().map_err(poisoned)?, key)?;
        Ok(policy::act(p.as_mut(), o, n, a)?.into_pyarray(py))
    }

    /// The action the scripted controller `name` (`oracle`, `reactive`; telemanip: `naive`,
    /// `oracle`) takes in the current state. Privileged: it reads the world and the task's
    /// ground truth, not the observation.
    fn scripted_action<'py>(
        &mut self,
        py: Python<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let env = self.env.get_mut().map_err(poisoned)?;
        let cache = self.controllers.get_mut().map_err(poisoned)?;
        Ok(scripted(cache, env, name)?.into_pyarray(py))
    }

    /// One step: (obs, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<(
        Bound<'py, PyArray1<f64>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let a = action
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("action: {e}")))?
            .to_vec();
        let env = self.env.get_mut().map_err(poisoned)?;
        let s = py.detach(|| env.step(&a)).map_err(to_py)?;
        let info = info_dict(py, &s)?;
        Ok((
            s.obs.clone().into_pyarray(py),
            s.reward,
            s.terminated,
            s.truncated,
            info,
        ))
    }

    /// The observation's segments: (name, length, privileged) in order.
    #[getter]
    fn observation_layout(&self) -> PyResult<Vec<(String, usize, bool)>> {
        Ok(self
            .env()?
            .observation_layout()
            .iter()
            .map(|s| (s.name.to_string(), s.len, s.privileged))
            .collect())
    }

    /// An RGB frame (height, width, 3) of the current state; with `overlay` (a dict, see
    /// `overlay_from`), the task's true goal and the given predictions are drawn in.
    #[pyo3(signature = (overlay=None))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        overlay: Option<Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let opts = self
            .render_opts
            .clone()
            .ok_or_else(|| PyValueError::new_err("render() needs render_mode='rgb_array'"))?;
        let id = self.id;
        let env = self.env.get_mut().map_err(poisoned)?;
        let drawn = match &overlay {
            Some(d) => {
                let mut o = overlay_from(d)?;
                env.task().draw_truth(env.world(), &mut o);
                Some(o)
            }
            None => None,
        };
        let rgb = RENDERERS.with(|cell| -> PyResult<Vec<u8>> {
            let mut map = cell.borrow_mut();
            if let Ok(dropped) = DROPPED.lock() {
                map.retain(|k, _| !dropped.contains(k));
            }
            let r = match map.entry(id) {
                std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::hash_map::Entry::Vacant(v) => {
                    v.insert(Renderer::new(env.world().model(), &opts).map_err(to_py)?)
                }
            };
            let data = env.world_mut().data_mut();
            Ok(match &drawn {
                Some(o) => r.render_overlay(data, o),
                None => r.render(data),
            }
            .map_err(to_py)?
            .to_vec())
        })?;
        let arr = numpy::ndarray::Array3::from_shape_vec(
            (opts.height as usize, opts.width as usize, 3),
            rgb,
        )
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(arr.into_pyarray(py))
    }
}
