//! The prediction baselines as `eval-predictors` runs them: settings tuned to the scale of each
//! benchmark (metres and seconds of a reach, of a walk).
//!
//! Contract: [`Benchmark`] names the two prediction benchmarks; [`EvalConfig::for_benchmark`]
//! is the harness's setting of each; [`Baselines::for_task`] gives the settings of the
//! extrapolating baselines from the shipped preset files (`assets/presets/`, saved in the
//! report's `config.toml`); a [`PresetFile`] names the datasets it was tuned on, and
//! [`PresetFile::check_unseen`] refuses to evaluate on one of them. [`Baselines::baseline`]
//! builds one by name (also without the `torch` feature: the Python extension's predictors are
//! these). The learned predictors' settings live with their algorithms.

use std::path::Path;

use super::EvalConfig;
use crate::error::Error;
use crate::predict::Predictor;
use crate::predict::kalman::{KalmanConfig, KalmanFilter};
use crate::predict::linear::{LinearConfig, LinearExtrapolation};
use crate::predict::particle::{ParticleConfig, ParticleFilter};
use hrigym_sim::human::walk::WalkLayout;

/// The extrapolating baselines [`Baselines::baseline`] builds, in report order.
pub const BASELINES: &[&str] = &[
    "linear",
    "kalman-cv",
    "kalman-ca",
    "particle",
    "particle-destinations",
];

/// The prediction benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Benchmark {
    /// Reach goals on the table (3-D wrist, metres).
    Reach,
    /// Walking destinations (2-D, metres).
    Walk,
}

impl Benchmark {
    /// Its name (`reach`, `walk`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Reach => "reach",
            Self::Walk => "walk",
        }
    }

    /// By name (`reach`, `walk`).
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "reach" => Some(Self::Reach),
            "walk" => Some(Self::Walk),
            _ => None,
        }
    }
}

impl EvalConfig {
    /// The harness's settings on `task`: on reaches the forecast RMSE at 0.1 and 0.3 s (a reach
    /// lasts about a second), on walks at 1 s.
    pub fn for_benchmark(task: Benchmark) -> Self {
        match task {
            Benchmark::Walk => Self::default(),
            Benchmark::Reach => Self {
                rmse_horizons: vec![0.1, 0.3],
                ..Default::default()
            },
        }
    }
}

/// The baselines' settings of one evaluation (saved in config.toml beside the report).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Baselines {
    /// Linear extrapolation.
    pub linear: LinearConfig,
    /// Kalman, constant velocity.
    pub kalman_cv: KalmanConfig,
    /// Kalman, constant acceleration.
    pub kalman_ca: KalmanConfig,
    /// Particle filter ([target-pred]'s: kinematic, no destinations known).
    pub particle: ParticleConfig,
    /// Goal-directed particle filter that knows the destinations and follows the line from the
    /// walk's start to each (walks only; none on reaches).
    pub particle_destinations: Option<ParticleConfig>,
}

/// The datasets a preset file's settings were chosen on (its `[tuning]` table): a preset names
/// them so that no evaluation runs on data its settings were tuned on.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tuning {
    /// Dataset kind (`grasp` for reach presets, `walk`).
    pub kind: String,
    /// The datasets' seeds (`data generate --seed`).
    pub seeds: Vec<u64>,
    /// Participants of each dataset.
    pub participants: usize,
    /// Movements per participant and goal (and size).
    pub per_goal: usize,
    /// The command that prints the sweep.
    pub command: String,
    /// The report that holds the sweep's history.
    pub report: String,
    /// The level the tuning datasets were made at (default easy).
    #[serde(default)]
    pub level: hrigym_sim::human::level::Level,
}

/// A preset file (`assets/presets/BENCH.toml`): the baselines' settings and the datasets they
/// were chosen on.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PresetFile {
    /// Where the settings were tuned.
    pub tuning: Tuning,
    /// Linear extrapolation.
    pub linear: LinearConfig,
    /// Kalman, constant velocity.
    pub kalman_cv: KalmanConfig,
    /// Kalman, constant acceleration.
    pub kalman_ca: KalmanConfig,
    /// The kinematic particle filter.
    pub particle: ParticleConfig,
    /// The goal-directed particle filter (walks).
    #[serde(default)]
    pub particle_destinations: Option<ParticleConfig>,
}

/// The shipped presets of each benchmark.
const REACH_PRESETS: &str = include_str!("../../../assets/presets/reach.toml");
const WALK_PRESETS: &str = include_str!("../../../assets/presets/walk.toml");
const REACH_STUDY_PRESETS: &str = include_str!("../../../assets/presets/reach_study.toml");

impl PresetFile {
    /// The shipped presets of `task` (`assets/presets/`).
    pub fn shipped(task: Benchmark) -> Self {
        let text = match task {
            Benchmark::Reach => REACH_PRESETS,
            Benchmark::Walk => WALK_PRESETS,
        };
        // The shipped files are part of the build and parsed by a test
        // (`agents/tests/presets.rs`), so a failure here is a broken build, not bad input.
        Self::parse(text, &format!("assets/presets/{}.toml", task.name()))
            .expect("the shipped presets parse")
    }

    /// The shipped presets of `task` for data of `level`: the reach baselines have presets
    /// tuned on study-level data (`assets/presets/reach_study.toml`); the walking ones are the
    /// easy level's at both.
    pub fn shipped_at(task: Benchmark, level: hrigym_sim::human::level::Level) -> Self {
        match (task, level) {
            (Benchmark::Reach, hrigym_sim::human::level::Level::Study) => {
                Self::parse(REACH_STUDY_PRESETS, "assets/presets/reach_study.toml")
                    .expect("the shipped presets parse")
            }
            _ => Self::shipped(task),
        }
    }

    fn parse(text: &str, origin: &str) -> Result<Self, Error> {
        let table: toml::Table =
            toml::from_str(text).map_err(|e| Error::bad(origin, e.to_string()))?;
        if !table.contains_key("tuning") {
            return Err(Error::bad(
                origin,
                "names no tuning set: add a [tuning] table (kind, seeds, participants, per_goal, \
                 command, report) naming the datasets the settings were chosen on",
            ));
        }
        let file: Self = toml::from_str(text).map_err(|e| Error::bad(origin, e.to_string()))?;
        if file.tuning.seeds.is_empty() {
            return Err(Error::bad(
                format!("{origin}: tuning.seeds"),
                "is empty: name the seeds of the tuning datasets",
            ));
        }
        Ok(file)
    }

    /// Reads a preset file.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::path(path, format!("cannot read: {e}")))?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Refuses to evaluate on `dataset` (a folder `data generate` wrote, with its config.toml)
    /// when it is one of the tuning datasets: same kind and seed. A dataset without a
    /// config.toml (recorded data) cannot be one of them.
    pub fn check_unseen(&self, dataset: &Path) -> Result<(), Error> {
        let cfg = dataset.join("config.toml");
        let Ok(text) = std::fs::read_to_string(&cfg) else {
            return Ok(());
        };
        let t: toml::Table = toml::from_str(&text).map_err(|e| Error::path(&cfg, e.to_string()))?;
        let kind = t.get("kind").and_then(|v| v.as_str()).unwrap_or("grasp");
        let seed = t.get("seed").and_then(|v| v.as_integer());
        if let Some(seed) = seed
            && kind == self.tuning.kind
            && self.tuning.seeds.contains(&(seed as u64))
        {
            return Err(Error::path(
                dataset,
                format!(
                    "is a {kind} dataset of seed {seed}, one the baselines' presets were tuned on \
                     (tuning seeds {:?}): evaluate on a dataset of another seed",
                    self.tuning.seeds
                ),
            ));
        }
        Ok(())
    }

    /// The settings for an evaluation of seed `seed` (the particle filters' streams).
    pub fn baselines(&self, seed: u64) -> Baselines {
        let mut b = Baselines {
            linear: self.linear.clone(),
            kalman_cv: self.kalman_cv.clone(),
            kalman_ca: self.kalman_ca.clone(),
            particle: self.particle.clone(),
            particle_destinations: self.particle_destinations.clone(),
        };
        b.particle.seed = seed;
        if let Some(p) = &mut b.particle_destinations {
            p.seed = seed;
            if p.destinations.is_empty() {
                p.destinations = WalkLayout::default()
                    .destinations
                    .iter()
                    .map(|g| g.to_vec())
                    .collect();
            }
        }
        b
    }
}

impl Baselines {
    /// The shipped settings of each benchmark ([`PresetFile::shipped`]) for seed `seed`.
    pub fn for_task(task: Benchmark, seed: u64) -> Self {
        PresetFile::shipped(task).baselines(seed)
    }

    /// These settings for a dataset whose goals are `goals`: the goal-directed particle filter
    /// walks to them (a no-op for the kinematic filter of reaches).
    pub fn with_goals(mut self, goals: &[Vec<f64>]) -> Self {
        if let Some(p) = &mut self.particle_destinations {
            p.destinations = goals.to_vec();
        }
        self
    }

    /// The four baselines for `dim`-dimensional data, in report order.
    pub fn predictors(&self, dim: usize) -> Vec<Box<dyn Predictor>> {
        BASELINES
            .iter()
            .filter_map(|name| self.baseline(name, dim).map(|p| p as Box<dyn Predictor>))
            .collect()
    }

    /// The extrapolating baseline called `name` (one of [`BASELINES`]) for `dim`-dimensional
    /// data with these settings, or `None` for another name.
    pub fn baseline(&self, name: &str, dim: usize) -> Option<Box<dyn Predictor + Send>> {
        Some(match name {
            "linear" => Box::new(LinearExtrapolation::new(dim, self.linear.clone())),
            "kalman-cv" => Box::new(KalmanFilter::new(dim, self.kalman_cv.clone())),
            "kalman-ca" => Box::new(KalmanFilter::new(dim, self.kalman_ca.clone())),
            "particle" => Box::new(ParticleFilter::new(dim, self.particle.clone())),
            "particle-destinations" => Box::new(ParticleFilter::new(
                dim,
                self.particle_destinations.clone()?,
            )),
            _ => return None,
        })
    }
}
