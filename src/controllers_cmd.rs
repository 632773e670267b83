//! `hrigym eval-controllers`: scripted controllers over many seeded episodes, a HandoverSim-style
//! table per controller.

use std::sync::Arc;

use anyhow::Context;
use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::scene::load_model;
use hrigym_sim::task::controllers::{controller_names, make_controller};
use hrigym_sim::task::{EpisodeMetrics, Failure};
use rayon::prelude::*;

/// Arguments of `hrigym eval-controllers`.
#[derive(Debug, clap::Args)]
pub struct ControllersArgs {
    /// Task name (handover-h2r, handover-r2h, telemanip).
    #[arg(long)]
    pub task: String,
    /// Episodes per controller.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Seed of the first episode (episode k uses seed + k).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Scene file.
    #[arg(long, default_value = hrigym_sim::DEFAULT_SCENE)]
    pub scene: std::path::PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Aggregated metrics of one controller.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Summary {
    /// Controller name.
    pub controller: String,
    /// Episodes run.
    pub episodes: usize,
    /// Share of successes.
    pub success_rate: f64,
    /// Mean time to success over successes (s).
    pub mean_execution_time: f64,
    /// Share of human-contact failures.
    pub contact: f64,
    /// Share of drops.
    pub drop: f64,
    /// Share of timeouts.
    pub timeout: f64,
    /// Share of divergences.
    pub diverged: f64,
    /// Mean minimum human-robot distance (m).
    pub min_human_distance: f64,
    /// Mean palm (handover) or fingertip (telemanip) jerk (m^2/s^6).
    pub jerk: f64,
    /// Telemanipulation means over episodes (none for handover).
    pub telemanip: Option<TeleSummary>,
}

/// Telemanipulation means over episodes.
#[derive(Debug, Clone, serde::Serialize)]
pub struct TeleSummary {
    /// Mean angle MSE (rad^2).
    pub angle_mse: f64,
    /// Root of the mean angle MSE (degrees).
    pub angle_rmse_deg: f64,
    /// Mean lag (s).
    pub lag: f64,
    /// Mean share of packets lost.
    pub packet_loss: f64,
    /// Mean delay of the packets used (s).
    pub mean_delay: f64,
    /// Mean grip losses per episode.
    pub grip_losses: f64,
}

/// A default-config environment of `task` (one per worker: `Env::reset` with a seed starts a
/// fresh episode, so envs are reused across episodes and telemanip builds its retargeting table
/// once per worker instead of once per episode).
fn make_env(
    model: &Arc<hrigym_sim::mujoco_rs::prelude::MjModel>,
    handles: &Arc<SceneHandles>,
    task: &str,
) -> anyhow::Result<Env> {
    Ok(Env::new(
        model.clone(),
        handles.clone(),
        task,
        TaskConfig::default_for(task)?,
        EnvConfig::default(),
    )?)
}

/// Runs one episode in `env` with a named controller; returns its metrics.
pub fn run_episode(env: &mut Env, controller: &str, seed: u64) -> anyhow::Result<EpisodeMetrics> {
    let mut ctl = make_controller(controller, env.task())?;
    env.reset(Some(seed))?;
    let mut action = vec![0.0; env.action_len()];
    loop {
        let p = env.task().privileged(env.world());
        ctl.act(env.world(), &p, &mut action);
        let s = env.step(&action)?;
        if s.terminated || s.truncated {
            return Ok(s.info.metrics);
        }
    }
}

/// Aggregates episode metrics.
pub fn summarise(controller: &str, ms: &[EpisodeMetrics]) -> Summary {
    let n = ms.len().max(1) as f64;
    let share = |f: Failure| ms.iter().filter(|m| m.failure == Some(f)).count() as f64 / n;
    let times: Vec<f64> = ms.iter().filter_map(|m| m.execution_time).collect();
    Summary {
        controller: controller.to_string(),
        episodes: ms.len(),
        success_rate: ms.iter().filter(|m| m.success).count() as f64 / n,
        mean_execution_time: if times.is_empty() {
            f64::NAN
        } else {
            times.iter().sum::<f64>() / times.len() as f64
        },
        contact: share(Failure::HumanContact),
        drop: share(Failure::Drop),
        timeout: share(Failure::Timeout),
        diverged: share(Failure::Diverged),
        min_human_distance: ms.iter().map(|m| m.min_human_distance).sum::<f64>() / n,
        jerk: ms.iter().map(|m| m.jerk).sum::<f64>() / n,
        telemanip: tele_summary(ms),
    }
}

fn tele_summary(ms: &[EpisodeMetrics]) -> Option<TeleSummary> {
    let t: Vec<_> = ms.iter().filter_map(|m| m.telemanip).collect();
    if t.is_empty() {
        return None;
    }
    let n = t.len() as f64;
    let mean = |f: &dyn Fn(&hrigym_sim::task::TeleMetrics) -> f64| t.iter().map(f).sum::<f64>() / n;
    let angle_mse = mean(&|m| m.angle_mse);
    Some(TeleSummary {
        angle_mse,
        angle_rmse_deg: angle_mse.sqrt().to_degrees(),
        lag: mean(&|m| m.lag),
        packet_loss: mean(&|m| m.packet_loss),
        mean_delay: mean(&|m| m.mean_delay),
        grip_losses: mean(&|m| m.grip_losses as f64),
    })
}

/// Runs the command.
pub fn run(args: &ControllersArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.episodes > 0, "--episodes must be at least 1");
    let names = controller_names(&args.task);
    anyhow::ensure!(
        !names.is_empty(),
        "unknown task '{}'; valid: {}",
        args.task,
        hrigym_sim::env::TASKS.join(", ")
    );
    let model = Arc::new(load_model(&args.scene)?);
    let handles = Arc::new(SceneHandles::resolve(&model).context("not an hrigym scene")?);
    let mut summaries = Vec::new();
    for name in names {
        let ms: Vec<EpisodeMetrics> = (0..args.episodes as u64)
            .into_par_iter()
            .map_init(
                || make_env(&model, &handles, &args.task).map_err(|e| e.to_string()),
                |env, k| match env {
                    Ok(env) => run_episode(env, name, args.seed + k),
                    Err(e) => Err(anyhow::anyhow!("{e}")),
                },
            )
            .collect::<anyhow::Result<_>>()?;
        summaries.push(summarise(name, &ms));
    }
    if args.json {
        println!("{}", serde_json::to_string(&summaries)?);
    } else {
        println!(
            "{} ({} episodes each, seeds {}..{})",
            args.task,
            args.episodes,
            args.seed,
            args.seed + args.episodes as u64 - 1
        );
        if summaries.iter().any(|s| s.telemanip.is_some()) {
            print_tele_table(&summaries);
            return Ok(());
        }
        println!(
            "| controller | success | time (s) | contact | drop | timeout | diverged | min dist (m) | jerk (m^2/s^6) |"
        );
        println!("|---|---|---|---|---|---|---|---|---|");
        for s in &summaries {
            println!(
                "| {} | {:.1} % | {:.2} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.3} | {:.1} |",
                s.controller,
                100.0 * s.success_rate,
                s.mean_execution_time,
                100.0 * s.contact,
                100.0 * s.drop,
                100.0 * s.timeout,
                100.0 * s.diverged,
                s.min_human_distance,
                s.jerk
            );
        }
    }
    Ok(())
}

fn print_tele_table(summaries: &[Summary]) {
    println!(
        "| controller | success | angle MSE (rad^2) | RMSE (deg) | lag (ms) | drop | timeout | diverged | packet loss | delay (ms) | grip losses | jerk (m^2/s^6) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for s in summaries {
        let Some(t) = &s.telemanip else { continue };
        println!(
            "| {} | {:.1} % | {:.5} | {:.2} | {:.0} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.1} | {:.2} | {:.1} |",
            s.controller,
            100.0 * s.success_rate,
            t.angle_mse,
            t.angle_rmse_deg,
            1000.0 * t.lag,
            100.0 * s.drop,
            100.0 * s.timeout,
            100.0 * s.diverged,
            100.0 * t.packet_loss,
            1000.0 * t.mean_delay,
            t.grip_losses,
            s.jerk
        );
    }
}
