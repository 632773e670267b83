//! The prediction baselines as `eval-predictors` runs them: settings tuned to the scale of each
//! benchmark (metres and seconds of a reach, of a walk).
//!
//! Contract: [`EvalRun::for_task`] gives every setting of one evaluation (saved as the report's
//! `config.toml`); [`EvalRun::predictors`] builds the five baselines in report order.

use super::EvalConfig;
use crate::predict::fbip::{FbipPredictor, FbipPredictorConfig};
use crate::predict::kalman::{KalmanConfig, KalmanFilter, KalmanModel};
use crate::predict::linear::{LinearConfig, LinearExtrapolation};
use crate::predict::particle::{ParticleConfig, ParticleFilter};
use crate::predict::phase_ann::{PhaseAnn, PhaseAnnConfig};
use crate::predict::{GoalScoring, PredictError, Predictor};
use crate::trial::Trial;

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
    /// By name (`reach`, `walk`).
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "reach" => Some(Self::Reach),
            "walk" => Some(Self::Walk),
            _ => None,
        }
    }
}

/// Every setting of one evaluation (saved as config.toml beside the report).
#[derive(Debug, Clone, serde::Serialize)]
pub struct EvalRun {
    /// Harness settings.
    pub eval: EvalConfig,
    /// Linear extrapolation.
    pub linear: LinearConfig,
    /// Kalman, constant velocity.
    pub kalman_cv: KalmanConfig,
    /// Kalman, constant acceleration.
    pub kalman_ca: KalmanConfig,
    /// Particle filter.
    pub particle: ParticleConfig,
    /// ANN phase detector.
    pub phase_ann: PhaseAnnConfig,
    /// FBIP (a primitive learned from the training trials, conditioned by its EKF).
    pub fbip: FbipPredictorConfig,
}

impl EvalRun {
    /// Settings tuned to the scale of each benchmark.
    pub fn for_task(task: Benchmark, seed: u64) -> Self {
        match task {
            Benchmark::Walk => Self {
                eval: EvalConfig::default(),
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
                particle: ParticleConfig {
                    particles: 2000,
                    r: 0.05,
                    accel_noise: 1.5,
                    max_acceleration: 2.0,
                    init_velocity_sd: 0.2,
                    init_acceleration_sd: 0.5,
                    horizon: 4.0,
                    goal_scoring: GoalScoring::Path,
                    seed,
                    ..Default::default()
                },
                phase_ann: PhaseAnnConfig {
                    seed: seed as i64,
                    ..Default::default()
                },
                fbip: FbipPredictorConfig {
                    onset_distance: 0.1,
                    goal_scale: 0.5,
                    ..Default::default()
                },
            },
            Benchmark::Reach => Self {
                eval: EvalConfig {
                    rmse_horizons: vec![0.1, 0.3],
                    ..Default::default()
                },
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
                phase_ann: PhaseAnnConfig {
                    seed: seed as i64,
                    ..Default::default()
                },
                fbip: FbipPredictorConfig::default(),
            },
        }
    }

    /// The baseline predictors for `dim`-dimensional data; the phase detector is `trained`
    /// (a saved model), or else trains on `train` with these settings.
    pub fn predictors(
        &self,
        dim: usize,
        train: &[Trial],
        trained: Option<PhaseAnn>,
    ) -> Result<Vec<Box<dyn Predictor>>, PredictError> {
        let phase = match trained {
            Some(p) => p,
            None => PhaseAnn::train(dim, train, self.phase_ann.clone())?,
        };
        Ok(vec![
            Box::new(LinearExtrapolation::new(dim, self.linear.clone())),
            Box::new(KalmanFilter::new(dim, self.kalman_cv.clone())),
            Box::new(KalmanFilter::new(dim, self.kalman_ca.clone())),
            Box::new(ParticleFilter::new(dim, self.particle.clone())),
            Box::new(phase),
            Box::new(FbipPredictor::train(dim, train, self.fbip.clone())?),
        ])
    }
}
