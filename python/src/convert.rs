//! Values and errors across the Python boundary: the task config from JSON, the scene, a step's
//! info dict, arrays, overlays; every Rust error as a Python exception.

use std::sync::Arc;

use hrigym_sim::SimError;
use hrigym_sim::check::short_numbers;
use hrigym_sim::env::{EnvConfig, Step, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::mujoco_rs::prelude::MjModel;
use hrigym_sim::overlay::{GoalMarker, Overlay};
use hrigym_sim::physics::Physics;
use hrigym_sim::render::RenderOptions;
use hrigym_sim::scene::load_model_with;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The Python exception of a library error: bad input is a `ValueError`, the rest a
/// `RuntimeError`; numbers in the message shown short ([`short_numbers`]).
pub(crate) fn to_py(e: SimError) -> PyErr {
    let msg = short_numbers(&e.to_string());
    match e {
        SimError::BadInput { .. }
        | SimError::UnknownCamera { .. }
        | SimError::UnknownKeyframe { .. }
        | SimError::MissingName { .. } => PyValueError::new_err(msg),
        _ => PyRuntimeError::new_err(msg),
    }
}

pub(crate) fn parse_config(task: &str, json: &str) -> PyResult<(TaskConfig, EnvConfig)> {
    let mut v: serde_json::Value = serde_json::from_str(json)
        .map_err(|e| PyValueError::new_err(short_numbers(&format!("config: {e}"))))?;
    let env_cfg = match v.as_object_mut().and_then(|o| o.remove("env")) {
        Some(e) => serde_path_to_error::deserialize(e)
            .map_err(|e| PyValueError::new_err(short_numbers(&format!("env config: {e}"))))?,
        None => EnvConfig::default(),
    };
    let task = TaskConfig::from_json(task, v).map_err(to_py)?;
    Ok((task, env_cfg))
}

pub(crate) fn load(
    scene: &str,
    physics: Physics,
    render: Option<(u32, u32, &str)>,
) -> PyResult<(Arc<MjModel>, Arc<SceneHandles>, Option<RenderOptions>)> {
    let mut model = load_model_with(scene, physics).map_err(to_py)?;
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

pub(crate) fn info_dict<'py>(py: Python<'py>, s: &Step) -> PyResult<Bound<'py, PyDict>> {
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

pub(crate) fn poisoned<T>(_: T) -> PyErr {
    PyRuntimeError::new_err("the environment is unusable: an earlier call panicked")
}

/// Equal-length rows as a 2-D array (0 columns when there are none).
pub(crate) fn rows<'py, R: AsRef<[f64]>>(
    py: Python<'py>,
    rows: &[R],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = rows.first().map_or(0, |r| r.as_ref().len());
    let flat: Vec<f64> = rows
        .iter()
        .flat_map(|r| r.as_ref().iter().copied())
        .collect();
    let arr = numpy::ndarray::Array2::from_shape_vec((rows.len(), n), flat)
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(arr.into_pyarray(py))
}

pub(crate) fn point(v: &Bound<'_, PyAny>, what: &str) -> PyResult<[f64; 3]> {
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
pub(crate) fn overlay_from(d: &Bound<'_, PyDict>) -> PyResult<Overlay> {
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
