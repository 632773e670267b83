//! The prediction baselines as `eval-predictors` runs them: settings tuned to the scale of each
//! benchmark (metres and seconds of a reach, of a walk).
//!
//! Contract: [`EvalRun::for_task`] gives every setting of one evaluation (saved as the report's
//! `config.toml`); [`EvalRun::predictors`] builds the baselines in report order;
//! [`EvalRun::baseline`] builds one of the four extrapolating ones by name (also without the
//! `torch` feature: the Python extension's predictors are these).

use super::EvalConfig;
#[cfg(feature = "torch")]
use crate::predict::fbip::FbipPredictor;
use crate::predict::fbip::FbipPredictorConfig;
use crate::predict::kalman::{KalmanConfig, KalmanFilter, KalmanModel};
use crate::predict::linear::{LinearConfig, LinearExtrapolation};
use crate::predict::particle::{ParticleConfig, ParticleFilter};
#[cfg(feature = "torch")]
use crate::predict::phase_ann::{PhaseAnn, PhaseAnnConfig, Progress};
use crate::predict::{GoalScoring, Predictor};
#[cfg(feature = "torch")]
use crate::{predict::PredictError, trial::Trial};
use hrigym_sim::human::walk::WalkLayout;

/// The extrapolating baselines [`EvalRun::baseline`] builds, in report order.
pub const BASELINES: &[&str] = &["linear", "kalman-cv", "kalman-ca", "particle"];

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
    #[cfg(feature = "torch")]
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
                // Goal-directed (social force) towards the default layout's destinations; a
                // dataset's own layout replaces them ([`EvalRun::with_goals`]). The detector
                // model (outliers 5 %, 0.5 m) is the walking data's; r, accel_noise and
                // relaxation_time were chosen on datasets of seeds 1 and 2, line_lookahead (and
                // those three rechecked with it) on seeds 1, 2 and 101-106.
                particle: ParticleConfig {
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
                },
                // A person detector's jitter at 7.5 Hz (4 cm, 0.4 m/s of speed noise on a
                // 0.6 m/s walk) and gross errors drown the consecutive-sample features and
                // arc-length labels of the seed's 60 Hz detector: features over samples 10
                // apart (1.3 s) and labels by displacement, chosen on seeds 1, 2, 101-104.
                #[cfg(feature = "torch")]
                phase_ann: PhaseAnnConfig {
                    seed: seed as i64,
                    homing_by: Progress::Displacement,
                    span: 10,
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
                #[cfg(feature = "torch")]
                phase_ann: PhaseAnnConfig {
                    seed: seed as i64,
                    ..Default::default()
                },
                fbip: FbipPredictorConfig::default(),
            },
        }
    }

    /// These settings for a dataset whose goals are `goals`: the goal-directed particle filter
    /// walks to them (a no-op for the kinematic filter of reaches).
    pub fn with_goals(mut self, goals: &[Vec<f64>]) -> Self {
        if !self.particle.destinations.is_empty() {
            self.particle.destinations = goals.to_vec();
        }
        self
    }

    #[cfg(feature = "torch")]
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
        let mut v: Vec<Box<dyn Predictor>> = BASELINES
            .iter()
            .filter_map(|name| self.baseline(name, dim).map(|p| p as Box<dyn Predictor>))
            .collect();
        v.extend([
            Box::new(phase) as Box<dyn Predictor>,
            Box::new(FbipPredictor::train(dim, train, self.fbip.clone())?),
        ]);
        Ok(v)
    }

    /// The extrapolating baseline called `name` (one of [`BASELINES`]) for `dim`-dimensional
    /// data with these settings, or `None` for another name.
    pub fn baseline(&self, name: &str, dim: usize) -> Option<Box<dyn Predictor + Send>> {
        Some(match name {
            "linear" => Box::new(LinearExtrapolation::new(dim, self.linear.clone())),
            "kalman-cv" => Box::new(KalmanFilter::new(dim, self.kalman_cv.clone())),
            "kalman-ca" => Box::new(KalmanFilter::new(dim, self.kalman_ca.clone())),
            "particle" => Box::new(ParticleFilter::new(dim, self.particle.clone())),
            _ => return None,
        })
    }
}
