//! `hrigym._native`: the Rust environments behind the Python package `hrigym`.
//!
//! Contract: [`NativeEnv`] and [`NativeVecEnv`] wrap `hrigym_sim::env::Env` and `VecEnv`; both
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

mod policy;
mod predictor;

use std::cell::RefCell;
use std::collections::{BTreeSet, HashMap};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use hrigym_sim::SimError;
use hrigym_sim::env::{Env, EnvConfig, Step, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::mujoco_rs::prelude::MjModel;
use hrigym_sim::overlay::{GoalMarker, Overlay};
use hrigym_sim::policy::Policy;
use hrigym_sim::registry::make_controller;
use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::scene::load_model;
use hrigym_sim::task::controllers::Controller;
use hrigym_sim::vec_env::VecEnv;
use numpy::{
    IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2,
    PyUntypedArrayMethods,
};
use numpy::{PyReadwriteArray1, PyReadwriteArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn to_py(e: SimError) -> PyErr {
    match e {
        SimError::BadInput { .. }
        | SimError::UnknownCamera { .. }
        | SimError::UnknownKeyframe { .. }
        | SimError::MissingName { .. } => PyValueError::new_err(e.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

fn parse_config(task: &str, json: &str) -> PyResult<(TaskConfig, EnvConfig)> {
    let mut v: serde_json::Value =
        serde_json::from_str(json).map_err(|e| PyValueError::new_err(format!("config: {e}")))?;
    let env_cfg = match v.as_object_mut().and_then(|o| o.remove("env")) {
        Some(e) => serde_json::from_value(e)
            .map_err(|e| PyValueError::new_err(format!("env config: {e}")))?,
        None => EnvConfig::default(),
    };
    let task = TaskConfig::from_json(task, v).map_err(to_py)?;
    Ok((task, env_cfg))
}

fn load(
    scene: &str,
    render: Option<(u32, u32, &str)>,
) -> PyResult<(Arc<MjModel>, Arc<SceneHandles>, Option<RenderOptions>)> {
    let mut model = load_model(scene).map_err(to_py)?;
    let opts = render.map(|(w, h, cam)| RenderOptions {
        width: w,
        height: h,
        camera: cam.to_string(),
        ..Default::default()
    });
    if let Some(o) = &opts {
        // A bad camera or size is reported now, not at the first render().
        o.validate(&model).map_err(to_py)?;
        o.apply_to_model(&mut model);
    }
    let model = Arc::new(model);
    let handles = Arc::new(SceneHandles::resolve(&model).map_err(to_py)?);
    Ok((model, handles, opts))
}

fn info_dict<'py>(py: Python<'py>, s: &Step) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let m = s.info.metrics;
    d.set_item("success", m.success)?;
    d.set_item(
        "failure",
        m.failure.map(|f| format!("{f:?}").to_lowercase()),
    )?;
    d.set_item("execution_time", m.execution_time)?;
    d.set_item("min_human_distance", m.min_human_distance)?;
    d.set_item("jerk", m.jerk)?;
    if let Some(c) = m.closest_handover {
        d.set_item("closest_handover", c)?;
    }
    if let Some(t) = m.telemanip {
        d.set_item("angle_mse", t.angle_mse)?;
        d.set_item("lag", t.lag)?;
        d.set_item("packet_loss", t.packet_loss)?;
        d.set_item("mean_delay", t.mean_delay)?;
        d.set_item("grip_losses", t.grip_losses)?;
    }
    d.set_item("diverged", s.info.diverged.clone())?;
    d.set_item("time", s.info.time)?;
    Ok(d)
}

thread_local! {
    /// This thread's renderers, by env id: an EGL context belongs to the thread that made it, so
    /// an env used from several Python threads renders through one renderer per thread.
    static RENDERERS: RefCell<HashMap<u64, Renderer>> = RefCell::new(HashMap::new());
}

/// Ids of dropped envs: each thread frees their renderers at its next render (or at its exit).
static DROPPED: Mutex<BTreeSet<u64>> = Mutex::new(BTreeSet::new());
static NEXT_ID: AtomicU64 = AtomicU64::new(0);

fn poisoned<T>(_: T) -> PyErr {
    PyRuntimeError::new_err("the environment is unusable: an earlier call panicked")
}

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

/// The policy attached under `key`, or an error listing the keys.
fn attached<'a>(
    map: &'a mut HashMap<String, Box<dyn Policy>>,
    key: &str,
) -> PyResult<&'a mut Box<dyn Policy>> {
    let keys = map.keys().cloned().collect::<Vec<_>>().join(", ");
    map.get_mut(key).ok_or_else(|| {
        PyValueError::new_err(format!(
            "no policy attached as '{key}' (attached: {}); call add_policy first",
            if keys.is_empty() { "none" } else { &keys }
        ))
    })
}

/// The action of scripted controller `name` (made into `cache` on first use) in `env`'s state.
fn scripted(
    cache: &mut HashMap<String, Box<dyn Controller>>,
    env: &Env,
    name: &str,
) -> PyResult<Vec<f64>> {
    if !cache.contains_key(name) {
        let c = make_controller(name, env.task()).map_err(to_py)?;
        cache.insert(name.to_string(), c);
    }
    let c = cache.get_mut(name).expect("inserted above");
    let mut out = vec![0.0; env.action_len()];
    let p = env.task().privileged(env.world());
    c.act(env.world(), &p, &mut out);
    Ok(out)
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

/// Equal-length rows as a 2-D array (0 columns when there are none).
fn rows<'py, R: AsRef<[f64]>>(py: Python<'py>, rows: &[R]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = rows.first().map_or(0, |r| r.as_ref().len());
    let flat: Vec<f64> = rows
        .iter()
        .flat_map(|r| r.as_ref().iter().copied())
        .collect();
    let arr = numpy::ndarray::Array2::from_shape_vec((rows.len(), n), flat)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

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

fn point(v: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 3]> {
    let p: Vec<f64> = v
        .extract()
        .map_err(|_| PyValueError::new_err(format!("overlay {what}: expected 3 numbers")))?;
    if p.len() != 3 || p.iter().any(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "overlay {what}: expected 3 finite numbers, got {p:?}"
        )));
    }
    Ok([p[0], p[1], p[2]])
}

/// An overlay from a dict with optional keys `goals` (list of (x, y, z, probability)), `path`
/// (list of (x, y, z)), `gaze` ((eye, fixation)) and `text`; unknown keys are refused.
fn overlay_from(d: &Bound<'_, PyDict>) -> PyResult<Overlay> {
    let mut o = Overlay::default();
    for (k, v) in d.iter() {
        let key: String = k.extract()?;
        match key.as_str() {
            "goals" => {
                for g in v.try_iter()? {
                    let g: Vec<f64> = g?.extract().map_err(|_| {
                        PyValueError::new_err("overlay goals: expected (x, y, z, probability)")
                    })?;
                    if g.len() != 4 || g.iter().any(|x| !x.is_finite()) {
                        return Err(PyValueError::new_err(format!(
                            "overlay goals: expected 4 finite numbers (x, y, z, probability), got {g:?}"
                        )));
                    }
                    o.goals.push(GoalMarker {
                        pos: [g[0], g[1], g[2]],
                        probability: g[3],
                    });
                }
            }
            "path" => {
                for p in v.try_iter()? {
                    o.path.push(point(&p?, "path")?);
                }
            }
            "gaze" => {
                let (eye, fix): (Bound<'_, PyAny>, Bound<'_, PyAny>) = v
                    .extract()
                    .map_err(|_| PyValueError::new_err("overlay gaze: expected (eye, fixation)"))?;
                o.gaze = Some((point(&eye, "gaze eye")?, point(&fix, "gaze fixation")?));
            }
            "text" => o.text = Some(v.extract()?),
            other => {
                return Err(PyValueError::new_err(format!(
                    "overlay: unknown key '{other}'; valid: goals, path, gaze, text"
                )));
            }
        }
    }
    Ok(o)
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
            .chain(["fbip"])
            .collect::<Vec<_>>(),
    )?;
    m.add("TASKS", hrigym_sim::registry::task_names())?;
    m.add_function(wrap_pyfunction!(task_specs, m)?)?;
    // The scene of the checkout this module was built from (a development install).
    m.add(
        "SOURCE_SCENE",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/scene.xml"),
    )?;
    Ok(())
}
