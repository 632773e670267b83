//! `hrigym eval-predictors`: the baselines on a reach or walking dataset, one report.

use std::path::PathBuf;

use hrigym_agents::eval::data::{load_reach, load_walk};
use hrigym_agents::eval::report::write_report;
use hrigym_agents::eval::{EvalConfig, MethodReport, Trial, evaluate};
use hrigym_agents::predict::Predictor;
use hrigym_agents::predict::kalman::{KalmanConfig, KalmanFilter, KalmanModel};
use hrigym_agents::predict::linear::{LinearConfig, LinearExtrapolation};
use hrigym_agents::predict::particle::{ParticleConfig, ParticleFilter};
use hrigym_agents::predict::phase_ann::{PhaseAnn, PhaseAnnConfig};

/// What the walking report says about its shape against seed 000's.
const WALK_NOTE: &str = "\n\nSeed 000 found, at 50 / 70 / 90 % observed, PF 29 / 65 / 89 %, KF 25 / 43 / 83 % and linear extrapolation 12 / 28 / 40 %, all rising. On the synthetic walkers the destinations lie in three directions at three distances (4.4, 5.4, 6.3 m), so the heading is known early and the open question is where the walker stops. The walkers cruise at constant speed and only slow down in their last 1.2 s (about the last 10 % of the path), so a method can only locate the stop from the deceleration: the constant-velocity methods (linear, Kalman CV) keep predicting the farthest destination on the ray and stay near chance among distances (about 1/3) or fall as the fraction grows, while the acceleration-aware methods (Kalman CA, particle filter) gain at 90 % when the deceleration starts. The real walkers of the seed slowed down over a longer approach, which is why their filters reached 83-89 %.";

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
    /// ANN phase detector.
    pub phase_ann: PhaseAnnConfig,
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
                    max_acceleration: 2.0,
                    init_velocity_sd: 0.2,
                    init_acceleration_sd: 0.5,
                    horizon: 4.0,
                    seed,
                    ..Default::default()
                },
                phase_ann: PhaseAnnConfig {
                    seed: seed as i64,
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
            },
        }
    }

    /// The baseline predictors for `dim`-dimensional data; the phase detector trains on `train`.
    pub fn predictors(
        &self,
        dim: usize,
        train: &[Trial],
    ) -> anyhow::Result<Vec<Box<dyn Predictor>>> {
        Ok(vec![
            Box::new(LinearExtrapolation::new(dim, self.linear.clone())),
            Box::new(KalmanFilter::new(dim, self.kalman_cv.clone())),
            Box::new(KalmanFilter::new(dim, self.kalman_ca.clone())),
            Box::new(ParticleFilter::new(dim, self.particle.clone())),
            Box::new(PhaseAnn::train(dim, train, self.phase_ann.clone())?),
        ])
    }
}

/// Runs the command.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let split = match args.task {
        Task::Walk => load_walk(&args.dataset)?,
        Task::Reach => load_reach(&args.dataset)?,
    };
    let (trials, goals) = (&split.eval, &split.goals);
    let dim = goals[0].len();
    let cfg = EvalRun::for_task(args.task, args.seed);
    let reports: Vec<MethodReport> = cfg
        .predictors(dim, &split.train)?
        .iter_mut()
        .map(|p| evaluate(p.as_mut(), trials, goals, &cfg.eval))
        .collect();
    let mut notes = format!(
        "Dataset `{}`: {} evaluation trials of the second half of the participants ({} training trials of the first half: goal calibration for reaches, the phase detector's training), {} goals (dimension {dim}); seed {}. Goal distributions: Gaussian scoring of the forecast stop point (linear, Kalman), the share of particles whose own stop point is nearest each goal (particle filter), or the nearest goal in the direction of movement once the homing phase is detected (phase ANN).",
        args.dataset.display(),
        trials.len(),
        split.train.len(),
        goals.len(),
        args.seed
    );
    if matches!(args.task, Task::Walk) {
        notes.push_str(WALK_NOTE);
    }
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
