//! `hrigym train <algo>`: trains a learner through a run folder (see
//! `hrigym_agents::run::train`): resolved config, metrics.jsonl, TensorBoard events, atomic
//! checkpoints, plots; `--resume` continues exactly; Ctrl-C writes a checkpoint and stops.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use hrigym_agents::algos::train_algo;
use hrigym_agents::run::CliInputs;
use hrigym_agents::run::train::TrainOptions;

/// Arguments of `hrigym train`.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {
    /// Algorithm (the table `hrigym_agents::algos::ALGOS`).
    #[arg(value_parser = algo_names())]
    pub algo: String,
    /// Config file: `[run]` (seed, checkpoint_every, eval_every, torch_threads) and `[learner]`.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run folder (default runs/ALGO-seedSEED; must not exist or be empty unless --force).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seed (conflicts with a different run.seed in the config file).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Continue the run in this folder from its checkpoint.
    #[arg(long, conflicts_with = "out")]
    pub resume: Option<PathBuf>,
    /// Replace a non-empty --out folder.
    #[arg(long)]
    pub force: bool,
    /// Dataset folder (learners that train on data; `--data` is the same), except for
    /// infogail, where it names the study's dataset (A: S/M/L, B: S/L) and `--data` the folder.
    #[arg(long)]
    pub dataset: Option<String>,
    /// Dataset folder (the same as `--dataset DIR` for the other learners).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// Feature set (infogail: all or aperture).
    #[arg(long)]
    pub features: Option<String>,
    /// Task or benchmark (phase-ann: reach or walk; bip: handover-h2r or handover-r2h; ppo: handover-r2h, handover-h2r or telemanip).
    #[arg(long)]
    pub task: Option<String>,
    /// Demonstration episodes (learners that collect episodes: bip; infogail: InfoGAIL episodes after BC).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Network (intent: attention or lstm).
    #[arg(long)]
    pub model: Option<String>,
    /// Output width m (intent: `learner.model.lookahead`; with
    /// `--config assets/configs/intent_paper.toml`, one network of [glove-telemanip]'s protocol).
    #[arg(long)]
    pub lookahead: Option<usize>,
    /// Run folder whose policy network starts this run (ppo, trpo: `learner.init`; a bc,
    /// dagger, ppo or trpo run of the same task and hidden widths).
    #[arg(long)]
    pub init: Option<PathBuf>,
    /// The privileged controller that labels every state (bc, dagger: `learner.teacher`; one of
    /// the task's controllers, default oracle).
    #[arg(long)]
    pub teacher: Option<String>,
    /// Stop after this many iterations (checkpoint written), to be resumed later.
    #[arg(long)]
    pub stop_after: Option<usize>,
}

/// The algorithms' names for `--help`, and the renamed ones hidden, so that an old name reaches
/// [`hrigym_agents::algos::algo`], which refuses it naming the new one.
fn algo_names() -> clap::builder::PossibleValuesParser {
    let shown = hrigym_agents::algos::names()
        .into_iter()
        .map(clap::builder::PossibleValue::new);
    let hidden = hrigym_agents::algos::RENAMED
        .iter()
        .map(|(old, _, _)| clap::builder::PossibleValue::new(*old).hide(true));
    clap::builder::PossibleValuesParser::new(shown.chain(hidden).collect::<Vec<_>>())
}

/// Runs the command; `interrupt` is set by Ctrl-C. Returns whether it was interrupted.
pub fn run(args: &TrainArgs, interrupt: Arc<AtomicBool>) -> anyhow::Result<bool> {
    let names_dataset = hrigym_agents::algos::algo(&args.algo)?.dataset_is_name;
    let (folder, variant) = if names_dataset {
        (args.data.clone(), args.dataset.clone())
    } else {
        match (&args.data, &args.dataset) {
            (Some(d), Some(s)) if d != &PathBuf::from(s) => anyhow::bail!(
                "--data {} and --dataset {s} name different folders; give one",
                d.display()
            ),
            (d, s) => (d.clone().or_else(|| s.as_ref().map(PathBuf::from)), None),
        }
    };
    if args.features.is_some() && !names_dataset {
        anyhow::bail!("--features is an infogail setting; {} has none", args.algo);
    }
    if args.lookahead.is_some() && args.algo != "intent" {
        anyhow::bail!("--lookahead is an intent setting; {} has none", args.algo);
    }
    if args.init.is_some() && !["ppo", "trpo"].contains(&args.algo.as_str()) {
        anyhow::bail!("--init is a ppo and trpo setting; {} has none", args.algo);
    }
    if args.teacher.is_some() && !["bc", "dagger"].contains(&args.algo.as_str()) {
        anyhow::bail!(
            "--teacher is a bc and dagger setting; {} has none",
            args.algo
        );
    }
    let opts = TrainOptions {
        config: args.config.clone(),
        out: args.out.clone(),
        resume: args.resume.clone(),
        seed: args.seed,
        force: args.force,
        cli: CliInputs {
            dataset: folder,
            task: args.task.clone(),
            episodes: args.episodes,
            model: args.model.clone(),
            variant,
            features: args.features.clone(),
            lookahead: args.lookahead,
            init: args.init.clone(),
            teacher: args.teacher.clone(),
        },
        stop_after: args.stop_after,
        progress: true,
        interrupt: Some(interrupt),
    };
    let out = train_algo(&args.algo, &opts)
        .map_err(|e| anyhow::anyhow!("{e}").context(format!("train {}", args.algo)))?;
    let last: Vec<String> = out
        .last
        .iter()
        .map(|(k, v)| format!("{k} {v:.4}"))
        .collect();
    let state = if out.interrupted {
        "interrupted"
    } else if out.converged && out.iteration < out.total {
        "converged (early stop)"
    } else if out.finished() {
        "finished"
    } else {
        "stopped"
    };
    println!(
        "{state} at iteration {}/{}: {}\nrun: {}",
        out.iteration,
        out.total,
        last.join(", "),
        out.dir.display()
    );
    if let Some(b) = &out.best {
        let v: Vec<String> = b
            .select_by
            .iter()
            .zip(&b.values)
            .map(|(k, v)| format!("{k} {v:.4}"))
            .collect();
        println!(
            "best evaluation: iteration {}, {} (policy: {})",
            b.iteration,
            v.join(", "),
            hrigym_agents::run::best::best_dir(&out.dir).display()
        );
    }
    let shares: Vec<String> = out
        .perf
        .iter()
        .filter_map(|(k, v)| {
            k.strip_prefix("perf/share_")
                .map(|name| format!("{name} {:.1} %", 100.0 * v))
        })
        .collect();
    if !shares.is_empty() {
        println!("wall time of rollouts and updates: {}", shares.join(", "));
    }
    println!(
        "wall time: {:.0} s for the {} iterations of this invocation",
        out.wall_s, out.trained
    );
    let rate = |key: &str| out.perf.iter().find(|(k, _)| k == key).map(|(_, v)| *v);
    if let (Some(training), Some(envs)) = (rate("perf/rate_training"), rate("perf/rate_envs")) {
        println!(
            "env steps per second: {training:.0} training, {envs:.0} the vector env's own steps ({:.1} %)",
            100.0 * training / envs
        );
    }
    if !out.finished() {
        println!(
            "continue with: hrigym train {} --resume {}",
            args.algo,
            out.dir.display()
        );
    }
    Ok(out.interrupted)
}
