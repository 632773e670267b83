//! `hrigym eval-predictors`: the baselines on a reach or walking dataset, one report.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::Context;
use hrigym_agents::eval::data::{load_reach, load_walk};
use hrigym_agents::eval::presets::{Benchmark, EvalRun};
use hrigym_agents::eval::report::write_report;
use hrigym_agents::eval::{MethodReport, evaluate};
use hrigym_agents::irl::model::GoalModel;
use hrigym_agents::learn::irl_runs::{IrlData, IrlLearner, irl_predictors, load_irl, model_of};
use hrigym_agents::learn::medirl::{MedirlLearner, MedirlRunConfig};
use hrigym_agents::learn::phase_ann::load_detector;
use hrigym_agents::learn::smeirl::{SmeirlLearner, SmeirlRunConfig};
use hrigym_agents::learn::{LearnError, run_algo};

/// What the reach report says about the IRL methods.
const IRL_NOTE: &str = " SMEIRL and MEDIRL (seed 000): a reward on a 3-D grid of the workspace learned from the training participants' reaches (all but the last training participant; that one validates), goal inference p(G | psi) proportional to p(psi | G) p(G) with p(psi | G) the path's probability under each goal's maximum-entropy policy, a uniform prior or, for medirl-gaze, the eye tracker's p(G | gaze so far); forecasts roll each goal's policy forward, timed by the demonstrations' speeds.";

/// IRL run `run` of learner `L`: its model and settings, checked against the evaluation's goals.
fn irl_run<L: IrlLearner>(
    run: &std::path::Path,
    goals: &[Vec<f64>],
) -> anyhow::Result<(Arc<GoalModel>, IrlData)> {
    let (model, cfg, _) = load_irl::<L>(run)?;
    let same = model.demos.goals.len() == goals.len()
        && model
            .demos
            .goals
            .iter()
            .zip(goals)
            .all(|(a, b)| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9));
    anyhow::ensure!(
        same,
        "--checkpoint {}: the run was trained on a dataset with other goals than --dataset's",
        run.display()
    );
    Ok((model, L::data(&cfg).clone()))
}

/// Trains `learner` (default settings) here until it converges or runs its iterations; notes
/// what ran in `note`; returns its model and settings.
fn trained_here<L: IrlLearner>(
    mut learner: L,
    label: &str,
    seed: u64,
    note: &mut String,
) -> Result<(Arc<GoalModel>, IrlData), LearnError> {
    let total = L::iterations(learner.config());
    let mut its = total;
    for it in 1..=total {
        learner.train_step(it)?;
        if learner.converged() {
            its = it;
            break;
        }
    }
    note.push_str(&format!(
        " {label} was trained here ({its} iterations of the default settings, seed {seed})."
    ));
    Ok((model_of(&learner)?, L::data(learner.config()).clone()))
}

/// What the walking report says about its shape against seed 000's.
const WALK_NOTE: &str = "\n\nSeed 000 found, at 50 / 70 / 90 % observed, PF 29 / 65 / 89 %, KF 25 / 43 / 83 % and linear extrapolation 12 / 28 / 40 % (its metric is accuracy among predictions made, `accuracy (made)` here), all rising, the particle filter leading. The default synthetic walkers go to nine destinations at headings 12 degrees apart and 2.4 to 6.6 m away (4 to 11 steps), starting and stopping over their first and last step, seen by a detector with jitter and gross errors (the dataset's `walk.detection_noise`, `walk.outlier_probability` and `walk.outlier_sd`; by default 4 cm, 5 % and 0.5 m). The linear and Kalman forecasts score each destination by its distance to the forecast path (the segment from the current position to the forecast stop); the particle filter is goal-directed (each particle walks to its own destination under a social force, following the straight line from where its walk started, the goal distribution is the particles' weight on each destination) and models the detector's gross errors. On the default walkers accuracy rises from 50 to 90 % for every method; the goal-directed filter leads by far at 50 %, when the heading is still ambiguous, because its evidence accumulates over the whole path; later, when the heading identifies most destinations, it leads by a few trials (on 14 default datasets, seeds 0 and 3-15: ahead of Kalman CV at 70 and at 90 % on 11, behind on 2).";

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
    let split = match args.task {
        Task::Walk => load_walk(&args.dataset)?,
        Task::Reach => load_reach(&args.dataset)?,
    };
    let (trials, goals) = (&split.eval, &split.goals);
    let dim = goals[0].len();
    let mut cfg = EvalRun::for_task(args.task.into(), args.seed).with_goals(goals);
    let (mut trained, mut medirl, mut smeirl) = (None, None, None);
    let mut loaded = Vec::new();
    for run in &args.checkpoint {
        let algo = run_algo(run).context("--checkpoint")?.name;
        loaded.push((run, algo));
        anyhow::ensure!(
            matches!(args.task, Task::Reach) || !matches!(algo, "medirl" | "smeirl"),
            "--checkpoint {}: MEDIRL and SMEIRL runs predict reaches, not walks",
            run.display()
        );
        match algo {
            "phase-ann" => {
                let (model, run_cfg) = load_detector(run).context("--checkpoint")?;
                anyhow::ensure!(
                    run_cfg.task == Benchmark::from(args.task) && model.dim() == dim,
                    "--checkpoint {}: the detector was trained for the {:?} benchmark ({}-D), not {:?} ({dim}-D)",
                    run.display(),
                    run_cfg.task,
                    model.dim(),
                    args.task
                );
                cfg.phase_ann = model.config().clone();
                trained = Some(model);
            }
            "medirl" => medirl = Some(irl_run::<MedirlLearner>(run, goals)?),
            "smeirl" => smeirl = Some(irl_run::<SmeirlLearner>(run, goals)?),
            other => anyhow::bail!(
                "--checkpoint {}: a {other} run has no predictor (expected phase-ann, medirl or smeirl)",
                run.display()
            ),
        }
    }
    let mut predictors = cfg.predictors(dim, &split.train, trained)?;
    let mut irl_note = String::new();
    if matches!(args.task, Task::Reach) {
        let smeirl = match smeirl {
            Some(m) => m,
            None => trained_here::<SmeirlLearner>(
                SmeirlLearner::from_split(&SmeirlRunConfig::default(), args.seed, &split)?,
                "SMEIRL",
                args.seed,
                &mut irl_note,
            )?,
        };
        let medirl = match medirl {
            Some(m) => m,
            None => trained_here::<MedirlLearner>(
                MedirlLearner::from_split(&MedirlRunConfig::default(), args.seed, &split)?,
                "MEDIRL",
                args.seed,
                &mut irl_note,
            )?,
        };
        predictors.extend(irl_predictors(
            "smeirl",
            smeirl.0,
            &smeirl.1,
            &split.train,
            false,
        )?);
        predictors.extend(irl_predictors(
            "medirl",
            medirl.0,
            &medirl.1,
            &split.train,
            true,
        )?);
    }
    let reports: Vec<MethodReport> = predictors
        .iter_mut()
        .map(|p| evaluate(p.as_mut(), trials, goals, &cfg.eval))
        .collect();
    let mut notes = format!(
        "Dataset `{}`: {} evaluation trials of the second half of the participants ({} training trials of the first half: goal calibration for reaches, the phase detector's training), {} goals (dimension {dim}); seed {}. Goal distributions: Gaussian scoring of the forecast stop point (linear, Kalman), the share of particles whose own stop point is nearest each goal (particle filter on reaches; on walks the goal-directed particles' weight on each destination), the nearest goal in the direction of movement once the homing phase is detected (phase ANN), or Gaussian scoring of the phase-1 position of a Bayesian interaction primitive learned from the training trials and conditioned by its EKF (fbip).",
        args.dataset.display(),
        trials.len(),
        split.train.len(),
        goals.len(),
        args.seed
    );
    if matches!(args.task, Task::Reach) {
        notes.push_str(IRL_NOTE);
    }
    for (run, algo) in &loaded {
        let what = match *algo {
            "medirl" => "MEDIRL reward",
            "smeirl" => "SMEIRL reward",
            _ => "phase detector",
        };
        notes.push_str(&format!(
            " The {what} was loaded from run `{}` instead of trained here.",
            run.display()
        ));
    }
    notes.push_str(&irl_note);
    if matches!(args.task, Task::Walk) {
        notes.push_str(WALK_NOTE);
    }
    let toml = toml::to_string_pretty(&cfg)?;
    write_report(
        &args.out,
        &format!("Predictor evaluation: {:?}", args.task),
        &reports,
        &cfg.eval.rmse_horizons,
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
