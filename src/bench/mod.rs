//! `hrigym bench`: speed against a baseline measured in the same invocation.
//!
//! `physics`: steps/s of the composed scene from Rust against MuJoCo's Python `mj_step` loop on the
//! same compiled model (written to an MJB file, so both load exactly the same model), after the
//! same keyframe reset. `render`: frames/s (a physics step, scene update and a 640x480 RGB read
//! back per frame) against MuJoCo's Python `Renderer`. Medians over repeats, and their ratio.
//! `bip`: the BIP filters' update latency (absolute, the budget is 0.5 ms per chunk).
//! `intent`: the intent predictors' inference latency and training time per epoch.
//! `trpo`: the time of one TRPO update, for `scripts/bench_trpo.py` against sb3-contrib.
//! `irl`: MEDIRL's soft value iteration and forward pass against the same algorithm in NumPy
//! (`scripts/bench_irl.py`), MEDIRL's training time and goal-inference latency.

mod bip;
mod env;
mod human;
mod intent;
mod irl;
mod levers;
mod physics;
mod ppo;
mod ppo_sweep;
mod predictors;
mod stages;
mod sweep;
mod trpo;

use std::path::PathBuf;

/// Arguments of `hrigym bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// What to measure.
    #[arg(value_enum)]
    pub what: BenchKind,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Scene file.
    #[arg(long, default_value = hrigym_sim::DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Steps (physics) or frames (render) per repeat; demonstration episodes (bip).
    #[arg(long)]
    pub steps: Option<usize>,
    /// Repeats; the median is reported.
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
    /// Python interpreter with mujoco==3.17.0 (default: the project's .venv).
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Also write the curves as a PNG here (vec-sweep, ppo-sweep).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Benchmarks.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
pub enum BenchKind {
    /// Physics steps per second, Rust against Python.
    Physics,
    /// Rendered frames per second at 640x480, Rust against Python.
    Render,
    /// Generating and preprocessing the study-sized grasp dataset (720 movements).
    Human,
    /// Prediction baselines: particle filter (3000 particles) per trajectory, update latency of all.
    Predictors,
    /// BIP filters: EKF and EnKF update latency per chunk of 8, whole-trajectory prediction.
    Bip,
    /// Intent predictors: single-window inference latency, training time per epoch.
    Intent,
    /// One TRPO update (batch 2000, 64-64 networks, CG 10), for scripts/bench_trpo.py.
    Trpo,
    /// One PPO update (a default rollout of handover-r2h's sizes) and where its time goes.
    #[value(name = "ppo-update")]
    PpoUpdate,
    /// PPO's training env-steps/s against its envs (1-32) and threads (1, 2), beside its vector
    /// env's own in the same runs; `--plot PATH` writes a PNG.
    #[value(name = "ppo-sweep")]
    PpoSweep,
    /// Share of an env step spent in its own physics steps; VecEnv throughput at 1 and 2 threads.
    Env,
    /// MEDIRL: soft value iteration + forward pass against NumPy, training time, inference latency.
    Irl,
    /// MuJoCo's stage timers per physics step, contacts, constraint rows and solver iterations,
    /// per task under its oracle (`--repeats` episodes each).
    Stages,
    /// The physics levers (sleep, collision filtering, a 4 ms step, the `fast` preset): physics
    /// time per simulated second under each, per task under its oracle (`--steps` episodes).
    #[value(name = "physics-levers")]
    PhysicsLevers,
    /// The native vector env's env-steps/s against its size (1-32), threads (1, 2) and physics
    /// preset (default, fast); `--plot PATH` writes a PNG.
    #[value(name = "vec-sweep")]
    VecSweep,
}

pub(crate) fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

pub(crate) fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Worker threads rayon uses here.
pub(crate) fn rayon_threads() -> usize {
    std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
}

/// Runs the command.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=1000).contains(&args.repeats),
        "--repeats must be in 1..=1000, got {}",
        args.repeats
    );
    if let Some(steps) = args.steps {
        anyhow::ensure!(
            (1..=10_000_000).contains(&steps),
            "--steps must be in 1..=10000000, got {steps}"
        );
    }
    match args.what {
        BenchKind::Human => human::bench_human(args),
        BenchKind::Predictors => predictors::bench_predictors(args),
        BenchKind::Env => env::bench_env(args),
        BenchKind::Stages => stages::bench_stages(args),
        BenchKind::PhysicsLevers => levers::bench_levers(args),
        BenchKind::VecSweep => sweep::bench_vec_sweep(args),
        BenchKind::Bip => bip::bench_bip(args),
        BenchKind::Intent => intent::bench_intent(args),
        BenchKind::Trpo => trpo::bench_trpo(args),
        BenchKind::PpoUpdate => ppo::bench_ppo_update(args),
        BenchKind::PpoSweep => ppo_sweep::bench_ppo_sweep(args),
        BenchKind::Irl => irl::bench_irl(args),
        BenchKind::Physics => physics::bench_against_python(args, false),
        BenchKind::Render => physics::bench_against_python(args, true),
    }
}
