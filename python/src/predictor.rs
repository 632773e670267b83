//! The prediction methods of `eval-predictors`, for sequences of observations from Python.
//!
//! Contract: [`NativePredictor`] wraps one `hrigym_agents::predict::Predictor` with the
//! settings `eval-predictors` uses for a benchmark (`reach`: 3-D wrist positions in metres;
//! `walk`: 2-D positions): the extrapolating baselines by name (`linear`, `kalman-cv`,
//! `kalman-ca`, `particle`: [target-pred]'s kinematic filter; `particle-destinations`, walks
//! only: goal-directed, to the default layout's destinations or those of `dataset`), or `bip`
//! trained on the training participants of a dataset folder.
//! `observe(t, z)` takes one sample (time in seconds, strictly increasing, finite values of the
//! benchmark's dimension), `predict(goals)` returns `(endpoint, probabilities)` over the candidate
//! goals or `None` before a prediction can be made, `forecast(h)` the position `h` seconds after
//! the last sample or `None`. [`load_trials`] reads a dataset's trials split by participant as
//! `eval-predictors` splits them. Bad input raises `ValueError` naming what was wrong. The
//! learned predictors that need libtorch (phase-ann, medirl, smeirl) are scored by the command
//! line only.

use std::path::Path;
use std::sync::Mutex;

use hrigym_agents::bip::predictor::{BipPredictor, BipPredictorConfig};
use hrigym_agents::eval::data::{Split, load_reach, load_walk};
use hrigym_agents::eval::presets::{BASELINES, Baselines, Benchmark};
use hrigym_agents::predict::Predictor;
use hrigym_agents::trial::Trial;
use numpy::PyUntypedArrayMethods;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn benchmark(name: &str) -> PyResult<(Benchmark, usize)> {
    match Benchmark::parse(name) {
        Some(Benchmark::Reach) => Ok((Benchmark::Reach, 3)),
        Some(Benchmark::Walk) => Ok((Benchmark::Walk, 2)),
        None => Err(PyValueError::new_err(format!(
            "benchmark: unknown '{name}'; valid: reach, walk"
        ))),
    }
}

fn split(dataset: &str, bench: Benchmark) -> PyResult<Split> {
    let dir = Path::new(dataset);
    if !dir.is_dir() {
        return Err(PyFileNotFoundError::new_err(format!(
            "dataset: {dataset}: no such folder"
        )));
    }
    match bench {
        Benchmark::Reach => load_reach(dir),
        Benchmark::Walk => load_walk(dir),
    }
    .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// One prediction method; see the module docs.
#[pyclass(module = "hrigym._native")]
pub struct NativePredictor {
    inner: Mutex<Box<dyn Predictor + Send>>,
    dim: usize,
    name: String,
}

impl NativePredictor {
    fn inner(&self) -> PyResult<std::sync::MutexGuard<'_, Box<dyn Predictor + Send>>> {
        self.inner.lock().map_err(|_| {
            PyRuntimeError::new_err("the predictor is unusable: an earlier call panicked")
        })
    }
}

fn check_len(z: &[f64], dim: usize, what: &str) -> PyResult<()> {
    if z.len() != dim {
        return Err(PyValueError::new_err(format!(
            "{what}: expected {dim} values, got {}",
            z.len()
        )));
    }
    Ok(())
}

#[pymethods]
impl NativePredictor {
    /// `NativePredictor(name, benchmark, seed=0, dataset=None)`: a baseline by name, or
    /// `bip` trained on `dataset`'s training participants; `particle-destinations` (walks)
    /// takes `dataset`'s destinations (default: the default layout's).
    #[new]
    #[pyo3(signature = (name, benchmark, seed=0, dataset=None))]
    fn new(name: &str, benchmark: &str, seed: u64, dataset: Option<&str>) -> PyResult<Self> {
        if let Some(why) = hrigym_agents::algos::renamed(name) {
            return Err(PyValueError::new_err(why));
        }
        let (bench, dim) = self::benchmark(benchmark)?;
        let mut run = Baselines::for_task(bench, seed);
        let walk_particle = name == "particle-destinations" && bench == Benchmark::Walk;
        if name == "particle-destinations" && bench != Benchmark::Walk {
            return Err(PyValueError::new_err(
                "'particle-destinations' walks to a room's destinations: a walking method (on reaches use 'particle')",
            ));
        }
        if let (Some(data), true) = (dataset, walk_particle) {
            // The walking particle filter walks to the dataset's own destinations.
            run = run.with_goals(&split(data, bench)?.goals);
        }
        let inner: Box<dyn Predictor + Send> = if name == "bip" {
            let data = dataset.ok_or_else(|| {
                PyValueError::new_err(
                    "'bip' learns its primitive from a dataset: pass dataset=DIR (a `hrigym data generate` folder)",
                )
            })?;
            let s = split(data, bench)?;
            Box::new(
                BipPredictor::train(dim, &s.train, BipPredictorConfig::for_benchmark(bench))
                    .map_err(|e| PyValueError::new_err(format!("bip: {e}")))?,
            )
        } else {
            if dataset.is_some() && !walk_particle {
                return Err(PyValueError::new_err(format!(
                    "'{name}' learns nothing from a dataset here: pass dataset only for bip (its primitive) or, on walks, particle-destinations (its destinations)"
                )));
            }
            run.baseline(name, dim).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "predictor: unknown '{name}'; valid: {}, bip",
                    BASELINES.join(", ")
                ))
            })?
        };
        Ok(Self {
            inner: Mutex::new(inner),
            dim,
            name: name.to_string(),
        })
    }

    /// Method name.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// Values per observation.
    #[getter]
    fn dim(&self) -> usize {
        self.dim
    }

    /// Forgets the trajectory so far.
    fn reset(&self) -> PyResult<()> {
        self.inner()?.reset();
        Ok(())
    }

    /// Takes one sample at time `t` (s).
    fn observe(&self, t: f64, z: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let z = z
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("z: {e}")))?;
        check_len(z, self.dim, "z")?;
        self.inner()?
            .observe(t, z)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Takes a sequence: `times` (n,) and `points` (n, dim).
    fn observe_many(
        &self,
        times: PyReadonlyArray1<'_, f64>,
        points: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<()> {
        let t = times
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("times: {e}")))?;
        let shape = points.shape();
        if shape[0] != t.len() || shape[1] != self.dim {
            return Err(PyValueError::new_err(format!(
                "points: expected shape ({}, {}), got {shape:?}",
                t.len(),
                self.dim
            )));
        }
        let p = points.as_array();
        let mut inner = self.inner()?;
        for (i, ti) in t.iter().enumerate() {
            let z: Vec<f64> = p.row(i).to_vec();
            inner
                .observe(*ti, &z)
                .map_err(|e| PyValueError::new_err(format!("sample {i}: {e}")))?;
        }
        Ok(())
    }

    /// `(endpoint, probabilities)` over `goals` (k, dim), or `None` before a prediction.
    #[allow(clippy::type_complexity)]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        goals: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Option<(Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>)>> {
        let shape = goals.shape();
        if shape[1] != self.dim || shape[0] == 0 {
            return Err(PyValueError::new_err(format!(
                "goals: expected shape (k >= 1, {}), got {shape:?}",
                self.dim
            )));
        }
        let g = goals.as_array();
        let goals: Vec<Vec<f64>> = g.rows().into_iter().map(|r| r.to_vec()).collect();
        if goals.iter().flatten().any(|v| !v.is_finite()) {
            return Err(PyValueError::new_err("goals: expected finite values"));
        }
        Ok(self
            .inner()?
            .predict(&goals)
            .map(|p| (p.endpoint.into_pyarray(py), p.goals.into_pyarray(py))))
    }

    /// The position `h` seconds after the last sample, or `None`.
    fn forecast<'py>(
        &self,
        py: Python<'py>,
        h: f64,
    ) -> PyResult<Option<Bound<'py, PyArray1<f64>>>> {
        if !(h.is_finite() && h >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "h: {h}: expected a finite horizon >= 0 s"
            )));
        }
        Ok(self.inner()?.forecast(h).map(|f| f.into_pyarray(py)))
    }
}

fn trial_dict<'py>(py: Python<'py>, t: &Trial) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("id", &t.id)?;
    d.set_item("participant", t.participant)?;
    d.set_item("goal", t.goal)?;
    let times: Vec<f64> = t.samples.iter().map(|(t, _)| *t).collect();
    d.set_item("times", times.into_pyarray(py))?;
    let points: Vec<&[f64]> = t.samples.iter().map(|(_, p)| p.as_slice()).collect();
    d.set_item("points", crate::convert::rows(py, &points)?)?;
    Ok(d)
}

/// `load_trials(dataset, benchmark)`: `{"train": [...], "eval": [...], "goals": (k, dim)}`, each
/// trial a dict of id, participant, goal, times (n,) and points (n, dim); see the module docs.
#[pyfunction]
pub fn load_trials<'py>(
    py: Python<'py>,
    dataset: &str,
    benchmark: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let (bench, _) = self::benchmark(benchmark)?;
    let s = split(dataset, bench)?;
    let d = PyDict::new(py);
    for (key, trials) in [("train", &s.train), ("eval", &s.eval)] {
        let list = trials
            .iter()
            .map(|t| trial_dict(py, t))
            .collect::<PyResult<Vec<_>>>()?;
        d.set_item(key, list)?;
    }
    d.set_item("goals", crate::convert::rows(py, &s.goals)?)?;
    Ok(d)
}
