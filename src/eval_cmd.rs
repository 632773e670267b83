//! `hrigym eval-predictors`: the baselines and the learned predictors on a reach or walking
//! dataset, one report (the line-up is `hrigym_agents::lineup`).

use std::path::PathBuf;

use anyhow::Context;
use hrigym_agents::eval::MethodReport;
use hrigym_agents::eval::data::{load_reach, load_walk};
use hrigym_agents::eval::presets::Benchmark;
use hrigym_agents::eval::presets::PresetFile;
use hrigym_agents::eval::report::write_report;
use hrigym_agents::lineup::lineup;

/// Arguments of `hrigym eval-predictors`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// Benchmark: reach-goal prediction (grasp/handover data) or walking destinations.
    #[arg(long, value_enum)]
    pub task: Task,
    /// Score what this run folder saved instead of training it here: a phase detector
    /// (`hrigym train phase-ann`) or, on reaches, a MEDIRL or SMEIRL reward (`hrigym train
    /// medirl|smeirl`). Repeatable.
    #[arg(long)]
    pub checkpoint: Vec<PathBuf>,
    /// Dataset folder made by `hrigym data generate`.
    #[arg(long)]
    pub dataset: PathBuf,
    /// Report folder (must not exist or be empty).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of the particle filter.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The baselines' settings: a preset file naming its tuning datasets (default: the shipped
    /// `assets/presets/TASK.toml`); one tuned on --dataset is refused.
    #[arg(long)]
    pub presets: Option<PathBuf>,
    /// Also print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Benchmarks on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum, serde::Serialize)]
pub enum Task {
    /// Reach goals on the table (3-D wrist, metres).
    Reach,
    /// Walking destinations (2-D, metres).
    Walk,
}

impl From<Task> for Benchmark {
    fn from(t: Task) -> Self {
        match t {
            Task::Reach => Self::Reach,
            Task::Walk => Self::Walk,
        }
    }
}

/// Runs the command.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    if let Some(why) = hrigym_sim::publish::unusable(&args.out) {
        anyhow::bail!("--out {}: {why}", args.out.display());
    }
    let split = match args.task {
        Task::Walk => load_walk(&args.dataset)?,
        Task::Reach => load_reach(&args.dataset)?,
    };
    let presets = match &args.presets {
        Some(p) => PresetFile::load(p).context("--presets")?,
        None => PresetFile::shipped(args.task.into()),
    };
    presets.check_unseen(&args.dataset).context("--presets")?;
    let mut line = lineup(
        args.task.into(),
        &args.dataset,
        &split,
        args.seed,
        &args.checkpoint,
        &presets,
    )
    .context("--checkpoint")?;
    let reports: Vec<MethodReport> = line.evaluate(&split);
    write_report(
        &args.out,
        &format!("Predictor evaluation: {:?}", args.task),
        &reports,
        &line.eval.rmse_horizons,
        &line.config_toml,
        &line.notes,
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
