//! The prediction baselines as `eval-predictors` runs them: settings tuned to the scale of each
//! benchmark (metres and seconds of a reach, of a walk).
//!
//! Contract: [`Benchmark`] names the two prediction benchmarks; [`EvalConfig::for_benchmark`]
//! is the harness's setting of each; [`Baselines::for_task`] gives the settings of the four
//! extrapolating baselines (saved in the report's `config.toml`) and [`Baselines::baseline`]
//! builds one by name (also without the `torch` feature: the Python extension's predictors are
//! these). The learned predictors' settings live with their algorithms.

use super::EvalConfig;
use crate::predict::kalman::{KalmanConfig, KalmanFilter, KalmanModel};
use crate::predict::linear::{LinearConfig, LinearExtrapolation};
use crate::predict::particle::{ParticleConfig, ParticleFilter};
use crate::predict::{GoalScoring, Predictor};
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

impl Baselines {
    /// Settings tuned to the scale of each benchmark.
    pub fn for_task(task: Benchmark, seed: u64) -> Self {
        match task {
            Benchmark::Walk => Self {
                linear: LinearConfig {
                    window: 6,
                    horizon: 4.0,
                    goal_scale: 0.5,
                    goal_scoring: GoalScoring::Path,
                },
                kalman_cv: KalmanConfig {
                    model: KalmanModel::ConstantVelocity,
                    q: 0.05,
                    r: 0.04,
                    horizon: 4.0,
                    goal_scale: 0.5,
                    goal_scoring: GoalScoring::Path,
                    ..Default::default()
                },
                kalman_ca: KalmanConfig {
                    model: KalmanModel::ConstantAcceleration,
                    q: 2.0,
                    r: 0.04,
                    horizon: 4.0,
                    goal_scale: 0.5,
                    goal_scoring: GoalScoring::Path,
                    ..Default::default()
                },
                // [target-pred]'s filter: kinematic (p, v, a), no destinations known, the
                // destination nearest its 10-step forecast; the detector's gross errors in the
                // likelihood. Chosen on tuning datasets (`reports/2026-12-23-walking-particle.md`).
                particle: ParticleConfig {
                    particles: 2000,
                    r: 0.1,
                    outlier_probability: 0.05,
                    outlier_sd: 0.5,
                    accel_noise: 1.0,
                    max_acceleration: 3.0,
                    init_velocity_sd: 0.2,
                    init_acceleration_sd: 0.5,
                    horizon: 4.0,
                    forecast_steps: 10,
                    seed,
                    ..Default::default()
                },
                // Goal-directed (social force) towards the default layout's destinations; a
                // dataset's own layout replaces them ([`Baselines::with_goals`]). The detector
                // model (outliers 5 %, 0.5 m) is the walking data's; the rest was chosen on
                // tuning datasets (`reports/2026-12-18-walking-predictors.md`).
                particle_destinations: Some(ParticleConfig {
                    particles: 2000,
                    r: 0.1,
                    outlier_probability: 0.05,
                    outlier_sd: 0.5,
                    destinations: WalkLayout::default()
                        .destinations
                        .iter()
                        .map(|g| g.to_vec())
                        .collect(),
                    relaxation_time: 0.3,
                    line_lookahead: 1.0,
                    accel_noise: 0.1,
                    max_acceleration: 3.0,
                    init_velocity_sd: 0.2,
                    init_acceleration_sd: 0.5,
                    horizon: 4.0,
                    goal_scoring: GoalScoring::Path,
                    seed,
                    ..Default::default()
                }),
            },
            Benchmark::Reach => Self {
                linear: LinearConfig {
                    window: 4,
                    horizon: 0.5,
                    goal_scale: 0.04,
                    goal_scoring: GoalScoring::Endpoint,
                },
                kalman_cv: KalmanConfig {
                    model: KalmanModel::ConstantVelocity,
                    q: 5.0,
                    r: 0.002,
                    horizon: 0.5,
                    goal_scale: 0.04,
                    ..Default::default()
                },
                kalman_ca: KalmanConfig {
                    model: KalmanModel::ConstantAcceleration,
                    q: 500.0,
                    r: 0.002,
                    init_acceleration_sd: 5.0,
                    horizon: 0.5,
                    goal_scale: 0.04,
                    ..Default::default()
                },
                particle: ParticleConfig {
                    particles: 2000,
                    r: 0.003,
                    accel_noise: 40.0,
                    max_acceleration: 40.0,
                    init_velocity_sd: 0.3,
                    init_acceleration_sd: 5.0,
                    horizon: 0.5,
                    seed,
                    ..Default::default()
                },
                particle_destinations: None,
            },
        }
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
