//! `hrigym eval-predictors`: the baselines on a reach or walking dataset, one report.

use std::path::PathBuf;

use hrigym_agents::eval::data::{load_reach, load_walk};
use hrigym_agents::eval::report::write_report;
use hrigym_agents::eval::{EvalConfig, MethodReport, evaluate};
use hrigym_agents::predict::Predictor;
use hrigym_agents::predict::kalman::{KalmanConfig, KalmanFilter, KalmanModel};
use hrigym_agents::predict::linear::{LinearConfig, LinearExtrapolation};
use hrigym_agents::predict::particle::{ParticleConfig, ParticleFilter};

/// Arguments of `hrigym eval-predictors`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// Benchmark: reach-goal prediction (grasp/handover data) or walking destinations.
    #[arg(long, value_enum)]
    pub task: Task,
    /// Dataset folder made by `hrigym data generate`.
    #[arg(long)]
    pub dataset: PathBuf,
    /// Report folder (must not exist or be empty).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the particle filter.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Also print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Benchmarks.
#[derive(Debug, Clone, Copy, clap::ValueEnum, serde::Serialize)]
pub enum Task {
    /// Reach goals on the table (3-D wrist, metres).
    Reach,
    /// Walking destinations (2-D, metres).
    Walk,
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
}

impl EvalRun {
    /// Settings tuned to the scale of each benchmark.
    pub fn for_task(task: Task, seed: u64) -> Self {
        match task {
            Task::Walk => Self {
                eval: EvalConfig::default(),
                linear: LinearConfig {
                    window: 6,
                    horizon: 4.0,
                    goal_scale: 0.5,
                },
                kalman_cv: KalmanConfig {
                    model: KalmanModel::ConstantVelocity,
                    q: 0.05,
                    r: 0.04,
                    horizon: 4.0,
                    goal_scale: 0.5,
                    ..Default::default()
                },
                kalman_ca: KalmanConfig {
                    model: KalmanModel::ConstantAcceleration,
                    q: 2.0,
                    r: 0.04,
                    horizon: 4.0,
                    goal_scale: 0.5,
                    ..Default::default()
                },
                particle: ParticleConfig {
                    particles: 2000,
                    r: 0.05,
                    accel_noise: 1.5,
                    init_velocity_sd: 0.2,
                    init_acceleration_sd: 0.5,
                    horizon: 4.0,
                    seed,
                    ..Default::default()
                },
            },
            Task::Reach => Self {
                eval: EvalConfig {
                    rmse_horizon: 0.1,
                    ..Default::default()
                },
                linear: LinearConfig {
                    window: 4,
                    horizon: 0.5,
                    goal_scale: 0.04,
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
                    init_velocity_sd: 0.3,
                    init_acceleration_sd: 5.0,
                    horizon: 0.5,
                    seed,
                    ..Default::default()
                },
            },
        }
    }

    /// The baseline predictors for `dim`-dimensional data.
    pub fn predictors(&self, dim: usize) -> Vec<Box<dyn Predictor>> {
        vec![
            Box::new(LinearExtrapolation::new(dim, self.linear.clone())),
            Box::new(KalmanFilter::new(dim, self.kalman_cv.clone())),
            Box::new(KalmanFilter::new(dim, self.kalman_ca.clone())),
            Box::new(ParticleFilter::new(dim, self.particle.clone())),
        ]
    }
}

/// Runs the command.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let (trials, goals) = match args.task {
        Task::Walk => load_walk(&args.dataset)?,
        Task::Reach => load_reach(&args.dataset)?,
    };
    let dim = goals[0].len();
    let cfg = EvalRun::for_task(args.task, args.seed);
    let reports: Vec<MethodReport> = cfg
        .predictors(dim)
        .iter_mut()
        .map(|p| evaluate(p.as_mut(), &trials, &goals, &cfg.eval))
        .collect();
    let notes = format!(
        "Dataset `{}`: {} trials, {} goals (dimension {dim}); seed {}. Goal distributions: Gaussian scoring of the forecast stop point (linear, Kalman) or particles' stop points (particle filter).",
        args.dataset.display(),
        trials.len(),
        goals.len(),
        args.seed
    );
    let toml = toml::to_string_pretty(&cfg)?;
    write_report(
        &args.out,
        &format!("Predictor evaluation: {:?}", args.task),
        &reports,
        &toml,
        &notes,
    )?;
    if args.json {
        println!("{}", serde_json::to_string(&reports)?);
    } else {
        for r in &reports {
            let accs: Vec<String> =
                r.at.iter()
                    .map(|a| format!("{:.0}% {:.3}", 100.0 * a.fraction, a.accuracy))
                    .collect();
            println!(
                "{:<10} accuracy {}  latency {:.1} us",
                r.method,
                accs.join("  "),
                r.latency_us[0]
            );
        }
        println!("report: {}", args.out.join("report.md").display());
    }
    Ok(())
}
