//! `hrigym eval-controllers`: controllers and policies over many seeded episodes, a
//! HandoverSim-style table per driver, broken down by cube and handover location.
//!
//! Names resolve through the registries (`hrigym_agents::drivers::make_driver`: the task's
//! scripted, privileged controllers and the observation-only policies), so a policy added in
//! `agents` appears here without a match of its own. `--json` prints the summaries only;
//! `--out DIR` also writes `report.md`, `summary.json` (summaries and breakdowns),
//! `episodes.jsonl` (each episode's controller, seed and metrics), the
//! `config.toml` used and, for policies that draw a predicted handover point, its error against
//! the time to contact (`prediction_error.csv` and `.png`, successful episodes;
//! `hrigym_agents::eval::handover_error`). `--sample` makes the `--policy` runs (ppo, trpo) act
//! with actions drawn from their Gaussian, seeded by each episode's seed, instead of its mean.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use hrigym_agents::drivers::{driver_names, make_driver_with, make_run_driver_with};
use hrigym_agents::eval::handover_error::{ErrorCurve, ErrorHook, write_curves};
use hrigym_agents::rl::policy::ActionMode;
use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::registry::task_spec;
use hrigym_sim::rollout::{NoHook, run_episode};
use hrigym_sim::scene::load_model_with;
use hrigym_sim::summary::{Breakdown, Summary, breakdown, summarise};
use hrigym_sim::task::EpisodeMetrics;
use rayon::prelude::*;

/// Most episodes per controller (about a day of episodes for the slowest policy here).
const MAX_EPISODES: usize = 100_000;

/// Arguments of `hrigym eval-controllers`.
#[derive(Debug, clap::Args)]
pub struct ControllersArgs {
    /// Task name (handover-h2r, handover-r2h, telemanip).
    #[arg(long)]
    pub task: String,
    /// Controller or policy to run (repeatable; default, without --policy: the task's scripted
    /// controllers).
    #[arg(long = "controller")]
    pub controllers: Vec<String>,
    /// A run folder whose trained policy runs too (repeatable; named by the folder).
    #[arg(long = "policy")]
    pub policies: Vec<PathBuf>,
    /// The --policy runs (ppo, trpo) act with actions drawn from their Gaussian, seeded by each
    /// episode's seed (as their training rollouts act), instead of its mean; labelled
    /// "(sampled)".
    #[arg(long)]
    pub sample: bool,
    /// The run folder that named policies which learn from one (bip, ebip) load it from.
    #[arg(long)]
    pub policy_run: Option<PathBuf>,
    /// Task config (TOML; the task's settings, unknown fields refused).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Episodes per controller.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Seed of the first episode (episode k uses seed + k).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Scene file.
    #[arg(long, default_value = hrigym_sim::DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write report.md, summary.json, episodes.jsonl and config.toml into this folder (must not exist or
    /// be empty).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The task config of `--config`, or the task's default.
pub fn task_config(task: &str, file: Option<&Path>) -> anyhow::Result<TaskConfig> {
    Ok(match file {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read --config {}", p.display()))?;
            TaskConfig::from_toml(task, &text, &p.display().to_string())?
        }
        None => TaskConfig::default_for(task)?,
    })
}

/// A controller or policy name, or a run folder.
#[derive(Debug, Clone)]
pub enum Named {
    /// A registered controller or policy.
    Name(String),
    /// The policy of a run folder, acting with its mean or sampled actions.
    Run(PathBuf, ActionMode),
}

impl Named {
    /// How reports name it.
    pub fn label(&self) -> String {
        match self {
            Self::Name(n) => n.clone(),
            Self::Run(p, ActionMode::Mean) => p.display().to_string(),
            Self::Run(p, ActionMode::Sample) => format!("{} (sampled)", p.display()),
        }
    }

    /// Its driver on `env` (`run`: the run folder of named policies that learn from one).
    pub fn driver(
        &self,
        env: &Env,
        run: Option<&Path>,
    ) -> anyhow::Result<hrigym_sim::policy::Driver> {
        Ok(match self {
            Self::Name(n) => make_driver_with(n, env, run)?,
            Self::Run(p, mode) => make_run_driver_with(p, env, *mode)?,
        })
    }
}

/// Runs `episodes` seeded episodes of driver `name`, one env and one driver per worker (a seeded
/// reset starts a fresh episode for both, so telemanip builds its retargeting table and a policy
/// its calibration once per worker).
fn run_driver(
    model: &Arc<hrigym_sim::mujoco_rs::prelude::MjModel>,
    handles: &Arc<SceneHandles>,
    task: &str,
    cfg: &TaskConfig,
    name: &Named,
    args: &ControllersArgs,
) -> anyhow::Result<(Vec<EpisodeMetrics>, ErrorCurve)> {
    (0..args.episodes as u64)
        .into_par_iter()
        .map_init(
            || -> Result<_, String> {
                let env = Env::new(
                    model.clone(),
                    handles.clone(),
                    task,
                    cfg.clone(),
                    EnvConfig::default(),
                )
                .map_err(|e| e.to_string())?;
                let driver = name
                    .driver(&env, args.policy_run.as_deref())
                    .map_err(|e| e.to_string())?;
                Ok((env, driver))
            },
            |worker, k| {
                let (env, driver) = worker.as_mut().map_err(|e| anyhow::anyhow!("{e}"))?;
                let mut curve = ErrorCurve::new(&name.label());
                let metrics = if args.out.is_some() {
                    let mut hook = ErrorHook::default();
                    let end = run_episode(env, driver, args.seed + k, &mut hook)?;
                    hook.finish(&end, &mut curve);
                    end.metrics
                } else {
                    run_episode(env, driver, args.seed + k, &mut NoHook)?.metrics
                };
                Ok((metrics, curve))
            },
        )
        .collect::<anyhow::Result<Vec<_>>>()
        .map(|v| {
            let mut curve = ErrorCurve::new(&name.label());
            for (_, c) in &v {
                curve.merge(c);
            }
            (v.into_iter().map(|(m, _)| m).collect(), curve)
        })
}

/// Runs the command.
pub fn run(args: &ControllersArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        (1..=MAX_EPISODES).contains(&args.episodes),
        "--episodes must be in 1..={MAX_EPISODES}, got {}",
        args.episodes
    );
    anyhow::ensure!(
        args.seed.checked_add(args.episodes as u64 - 1).is_some(),
        "--seed {} with --episodes {}: the last episode's seed would pass {} (seeds do not wrap)",
        args.seed,
        args.episodes,
        u64::MAX
    );
    if let Some(why) = args.out.as_deref().and_then(hrigym_sim::publish::unusable) {
        anyhow::bail!(
            "--out {}: {why}",
            args.out.as_ref().map_or("", |p| p.to_str().unwrap_or(""))
        );
    }
    anyhow::ensure!(
        !args.sample || !args.policies.is_empty(),
        "--sample draws the actions of --policy runs: name at least one --policy runs/NAME"
    );
    let mode = ActionMode::sampled_if(args.sample);
    let spec = task_spec(&args.task)?;
    let mut drivers: Vec<Named> = if args.controllers.is_empty() && args.policies.is_empty() {
        spec.controllers
            .iter()
            .map(|c| Named::Name(c.name.to_string()))
            .collect()
    } else {
        args.controllers.iter().cloned().map(Named::Name).collect()
    };
    drivers.extend(args.policies.iter().map(|p| Named::Run(p.clone(), mode)));
    let names: Vec<String> = drivers.iter().map(Named::label).collect();
    let cfg = task_config(&args.task, args.config.as_deref())?;
    let model = Arc::new(load_model_with(&args.scene, cfg.settings().physics())?);
    let handles = Arc::new(SceneHandles::resolve(&model).context("not an hrigym scene")?);
    // Resolve every name before running anything.
    let probe = Env::new(
        model.clone(),
        handles.clone(),
        &args.task,
        cfg.clone(),
        EnvConfig::default(),
    )?;
    for d in &drivers {
        d.driver(&probe, args.policy_run.as_deref())?;
    }
    let mut summaries = Vec::new();
    let mut breakdowns = Vec::new();
    let mut curves = Vec::new();
    let mut episodes = String::new();
    for d in &drivers {
        let (ms, curve) = run_driver(&model, &handles, &args.task, &cfg, d, args)?;
        for (k, m) in ms.iter().enumerate() {
            let record = serde_json::json!({
                "controller": d.label(),
                "seed": args.seed + k as u64,
                "metrics": m,
            });
            episodes.push_str(&record.to_string());
            episodes.push('\n');
        }
        curves.push(curve);
        summaries.push(summarise(&d.label(), &ms));
        breakdowns.push(breakdown(&d.label(), &ms));
    }
    let table = if summaries.iter().any(|s| s.telemanip.is_some()) {
        tele_table(&summaries)
    } else {
        handover_table(&summaries)
    };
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
        print!("{table}");
    }
    if let Some(out) = &args.out {
        let results = Results {
            summaries: &summaries,
            breakdowns: &breakdowns,
            curves: &curves,
            episodes: &episodes,
        };
        write_outputs(out, args, &cfg, &names, &results, &table)?;
        if !args.json {
            println!("report: {}", out.join("report.md").display());
        }
    }
    Ok(())
}

#[derive(serde::Serialize)]
struct SummaryFile<'a> {
    task: &'a str,
    episodes: usize,
    seeds: [u64; 2],
    summaries: &'a [Summary],
    breakdowns: &'a [Breakdown],
}

/// What the drivers' episodes gave, in driver order.
struct Results<'a> {
    summaries: &'a [Summary],
    breakdowns: &'a [Breakdown],
    curves: &'a [ErrorCurve],
    /// One JSON line per episode: controller, seed and its metrics.
    episodes: &'a str,
}

fn write_outputs(
    out: &Path,
    args: &ControllersArgs,
    cfg: &TaskConfig,
    names: &[String],
    results: &Results,
    table: &str,
) -> anyhow::Result<()> {
    let (summaries, breakdowns, curves) = (results.summaries, results.breakdowns, results.curves);
    let seeds = [args.seed, args.seed + args.episodes as u64 - 1];
    let privileged: Vec<String> = driver_names(&args.task)?
        .iter()
        .filter(|d| d.privileged && names.iter().any(|n| n == d.name))
        .map(|d| d.name.to_string())
        .collect();
    let mut md = format!(
        "# Controllers on {}\n\n{} episodes per controller, seeds {}..{}. Privileged (scripted, reads ground truth): {}.\n\n{table}\n",
        args.task,
        args.episodes,
        seeds[0],
        seeds[1],
        if privileged.is_empty() {
            "none".to_string()
        } else {
            privileged.join(", ")
        }
    );
    for b in breakdowns.iter().filter(|b| !b.by_cube.is_empty()) {
        for (title, groups) in [("cube", &b.by_cube), ("handover location", &b.by_goal)] {
            let _ = writeln!(
                md,
                "\n## {} by {title}\n\n| {title} | episodes | success | time (s) | contact | drop | timeout | diverged |\n|---|---|---|---|---|---|---|---|",
                b.controller
            );
            for (key, g) in groups.iter().map(|g| (g.key, &g.outcomes)) {
                let _ = writeln!(
                    md,
                    "| {} | {} | {:.1} % | {:.2} | {:.1} % | {:.1} % | {:.1} % | {:.1} % |",
                    key,
                    g.episodes,
                    100.0 * g.success_rate,
                    g.mean_execution_time,
                    100.0 * g.contact,
                    100.0 * g.drop,
                    100.0 * g.timeout,
                    100.0 * g.diverged
                );
            }
        }
    }
    let summary = serde_json::to_string_pretty(&SummaryFile {
        task: &args.task,
        episodes: args.episodes,
        seeds,
        summaries,
        breakdowns,
    })?;
    let config = format!(
        "# hrigym eval-controllers --task {} --episodes {} --seed {} ({})\n\n[env]\n{}\n[task]\n{}",
        args.task,
        args.episodes,
        args.seed,
        names.join(", "),
        toml::to_string_pretty(&EnvConfig::default())?,
        cfg.to_toml()
    );
    hrigym_sim::publish::publish_dir(
        out,
        |p, m| anyhow::anyhow!("{}: {m}", p.display()),
        |tmp| {
            for (name, text) in [
                ("report.md", md.as_str()),
                ("summary.json", summary.as_str()),
                ("episodes.jsonl", results.episodes),
                ("config.toml", config.as_str()),
            ] {
                std::fs::write(tmp.join(name), text)
                    .with_context(|| format!("cannot write {}", tmp.join(name).display()))?;
            }
            write_curves(curves, tmp)?;
            Ok(())
        },
    )
}

fn handover_table(summaries: &[Summary]) -> String {
    let mut t = String::from(
        "| controller | success | time (s) | contact | drop | timeout | diverged | min dist (m) | jerk (m^2/s^6) |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for s in summaries {
        let o = &s.outcomes;
        let _ = writeln!(
            t,
            "| {} | {:.1} % | {:.2} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.3} | {:.1} |",
            s.controller,
            100.0 * o.success_rate,
            o.mean_execution_time,
            100.0 * o.contact,
            100.0 * o.drop,
            100.0 * o.timeout,
            100.0 * o.diverged,
            s.min_human_distance,
            s.jerk
        );
    }
    t
}

fn tele_table(summaries: &[Summary]) -> String {
    let mut t = String::from(
        "| controller | success | angle MSE (rad^2) | RMSE (deg) | lag (ms) | drop | timeout | diverged | packet loss | delay (ms) | grip losses | jerk (m^2/s^6) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for s in summaries {
        let Some(x) = &s.telemanip else { continue };
        let _ = writeln!(
            t,
            "| {} | {:.1} % | {:.5} | {:.2} | {:.0} | {:.1} % | {:.1} % | {:.1} % | {:.1} % | {:.1} | {:.2} | {:.1} |",
            s.controller,
            100.0 * s.outcomes.success_rate,
            x.angle_mse,
            x.angle_rmse_deg,
            1000.0 * x.lag,
            100.0 * s.outcomes.drop,
            100.0 * s.outcomes.timeout,
            100.0 * s.outcomes.diverged,
            100.0 * x.packet_loss,
            1000.0 * x.mean_delay,
            x.grip_losses,
            s.jerk
        );
    }
    t
}

/// Every episode's metrics of each driver (a controller or policy name, or a run's policy) on
/// `task` with the settings of TOML `config`, episodes seeded `seed..` (what `hrigym benchmark`
/// scores), labelled as eval-controllers labels them.
pub fn episode_metrics(
    task: &str,
    config: &str,
    drivers: &[Named],
    episodes: usize,
    seed: u64,
) -> anyhow::Result<Vec<(String, Vec<EpisodeMetrics>)>> {
    let args = ControllersArgs {
        task: task.to_string(),
        controllers: Vec::new(),
        policies: Vec::new(),
        sample: false,
        policy_run: None,
        config: None,
        episodes,
        seed,
        scene: PathBuf::from(hrigym_sim::DEFAULT_SCENE),
        json: false,
        out: None,
    };
    let cfg = TaskConfig::from_toml(task, config, "the benchmark's settings")?;
    let model = Arc::new(load_model_with(&args.scene, cfg.settings().physics())?);
    let handles = Arc::new(SceneHandles::resolve(&model).context("not an hrigym scene")?);
    drivers
        .iter()
        .map(|d| {
            let (ms, _) = run_driver(&model, &handles, task, &cfg, d, &args)?;
            Ok((d.label(), ms))
        })
        .collect()
}
