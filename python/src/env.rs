//! `NativeEnv`: one environment, usable and droppable on any Python thread.
//!
//! Contract: calls are serialised through one [`Shared`] lock (waited for with the GIL
//! released); after `close()` every call raises `RuntimeError`. Rendering goes through one
//! [`RenderThread`] per env, made at the first `render()`: one EGL context per env whichever
//! threads call, freed when the env is closed or dropped.

use std::collections::HashMap;

use crate::convert::*;
use crate::drive::{attached, scripted};
use crate::policy;
use crate::shared::Shared;
use hrigym_sim::env::{Env, Step};
use hrigym_sim::policy::Policy;
use hrigym_sim::render::RenderOptions;
use hrigym_sim::render_thread::RenderThread;
use hrigym_sim::task::controllers::Controller;
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// What one env's calls share.
struct Inner {
    env: Env,
    /// Scripted controllers by name, made on first use, dropped at every reset.
    controllers: HashMap<String, Box<dyn Controller>>,
    /// Observation-only policies by key (`add_policy`), reset at every reset.
    policies: HashMap<String, Box<dyn Policy>>,
    /// The env's renderer, made at the first `render()`.
    renderer: Option<RenderThread>,
}

/// One environment. It may be used and dropped on any Python thread (calls are serialised).
#[pyclass(module = "hrigym._native")]
pub struct NativeEnv {
    inner: Shared<Inner>,
    render_opts: Option<RenderOptions>,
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
        let (model, handles, render_opts) = load(
            scene,
            task_cfg.settings().physics(),
            render_size.map(|(w, h)| (w, h, camera)),
        )?;
        let env = Env::new(model, handles, task, task_cfg, env_cfg).map_err(to_py)?;
        Ok(Self {
            inner: Shared::new(Inner {
                env,
                controllers: HashMap::new(),
                policies: HashMap::new(),
                renderer: None,
            }),
            render_opts,
        })
    }

    /// Observation length.
    #[getter]
    fn observation_len(&self, py: Python<'_>) -> PyResult<usize> {
        self.inner.with(py, |i| Ok(i.env.observation_len()))
    }

    /// Action length.
    #[getter]
    fn action_len(&self, py: Python<'_>) -> PyResult<usize> {
        self.inner.with(py, |i| Ok(i.env.action_len()))
    }

    /// Environment step (s).
    #[getter]
    fn dt(&self, py: Python<'_>) -> PyResult<f64> {
        self.inner.with(py, |i| Ok(i.env.dt()))
    }

    /// Whether `close()` was called.
    #[getter]
    fn closed(&self, py: Python<'_>) -> PyResult<bool> {
        self.inner.is_closed(py)
    }

    /// Frees the env (its MuJoCo data, policies and renderer); later calls raise. Closing twice
    /// is allowed.
    fn close(&self, py: Python<'_>) -> PyResult<()> {
        self.inner.close(py)
    }

    /// Starts an episode.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let obs = self.inner.with(py, |i| {
            let obs = i.env.reset(seed).map_err(to_py)?;
            i.controllers.clear();
            for p in i.policies.values_mut() {
                p.reset(seed.unwrap_or(0));
            }
            Ok(obs)
        })?;
        Ok(obs.into_pyarray(py))
    }

    /// Attaches the observation-only policy `name` (`bip`, `ebip`, `kalman-ca`, `ppo`, `trpo`,
    /// `predictive-attention`, `predictive-lstm`, loaded from run folder `run` where it needs
    /// one) under `key`; it is reset with
    /// every episode. The env must be built with `privileged = False`. With `sample`, a ppo or
    /// trpo policy draws its actions from its Gaussian, seeded by each episode's reset seed.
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
            let p = policy::build(name, &i.env, run, sample)?;
            i.policies.insert(key.to_string(), p);
            Ok(())
        })
    }

    /// The action of the policy attached under `key` for observation `obs`.
    fn policy_action<'py>(
        &self,
        py: Python<'py>,
        key: &str,
        obs: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let o = obs
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("observation: {e}")))?
            .to_vec();
        let a = self.inner.with(py, |i| {
            let (n, a) = (i.env.observation_len(), i.env.action_len());
            let p = attached(&mut i.policies, key)?;
            policy::act(p.as_mut(), &o, n, a)
        })?;
        Ok(a.into_pyarray(py))
    }

    /// The action the scripted controller `name` (`oracle`, `reactive`; telemanip: `naive`,
    /// `oracle`) takes in the current state. Privileged: it reads the world and the task's
    /// ground truth, not the observation.
    fn scripted_action<'py>(
        &self,
        py: Python<'py>,
        name: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let a = self
            .inner
            .with(py, |i| scripted(&mut i.controllers, &i.env, name))?;
        Ok(a.into_pyarray(py))
    }

    /// One step: (obs, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &self,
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
        let s: Step = self.inner.with(py, |i| i.env.step(&a).map_err(to_py))?;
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
    fn observation_layout(&self, py: Python<'_>) -> PyResult<Vec<(String, usize, bool)>> {
        self.inner.with(py, |i| {
            Ok(i.env
                .observation_layout()
                .iter()
                .map(|s| (s.name.to_string(), s.len, s.privileged))
                .collect())
        })
    }

    /// An RGB frame (height, width, 3) of the current state; with `overlay` (a dict, see
    /// `overlay_from`), the task's true goal and the given predictions are drawn in.
    #[pyo3(signature = (overlay=None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        overlay: Option<Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let opts = self
            .render_opts
            .clone()
            .ok_or_else(|| PyValueError::new_err("render() needs render_mode='rgb_array'"))?;
        let given = overlay.as_ref().map(overlay_from).transpose()?;
        let (h, w) = (opts.height as usize, opts.width as usize);
        let rgb = self.inner.with(py, move |i| {
            let drawn = given.map(|mut o| {
                i.env.task().draw_truth(i.env.world(), &mut o);
                o
            });
            if i.renderer.is_none() {
                let model = i.env.world().model().clone();
                i.renderer = Some(RenderThread::spawn(model, opts).map_err(to_py)?);
            }
            let r = i.renderer.as_ref().expect("made above");
            r.render(i.env.world().data(), drawn).map_err(to_py)
        })?;
        let arr = numpy::ndarray::Array3::from_shape_vec((h, w, 3), rgb)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(arr.into_pyarray(py))
    }
}
