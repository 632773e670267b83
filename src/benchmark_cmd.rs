//! `hrigym benchmark`: every registered method on fixed evaluation seeds, one leaderboard.
//!
//! Contract: for each suite the command makes its data at the chosen level from the suite's
//! fixed seed (reach, walk, grasp), or runs the task's episodes from a fixed first seed (handover);
//! runs the predictors of `eval-predictors`' line-up (learners trained here on the training
//! participants), the grasp study's supervised baseline, or the task's controllers; and writes `OUT/leaderboard.md` and
//! `OUT/leaderboard.json` with each method's headline metric and its 95 % cluster-bootstrap
//! interval (over evaluation participants for predictors, over episodes for controllers), ranked,
//! beside the source papers' numbers where they exist. Each suite's full report (plots, config)
//! is in `OUT/SUITE/`. Protocols: docs/benchmarks.md.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use hrigym_agents::eval::MethodReport;
use hrigym_agents::eval::bootstrap::{Interval, cluster_interval, statistic_interval};
use hrigym_agents::eval::data::{load_reach, load_walk};
use hrigym_agents::eval::presets::{Benchmark, PresetFile};
use hrigym_agents::eval::report::write_report;
use hrigym_agents::lineup::lineup;
use hrigym_agents::rl::policy::ActionMode;
use hrigym_sim::human::dataset::{DatasetConfig, DatasetKind, generate};
use hrigym_sim::human::level::Level;

use crate::compare::Comparison;
use crate::controllers_cmd::Named;
use crate::episode_video::Look;

/// Suites on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
pub enum Suite {
    /// Reach-goal prediction on grasp data.
    Reach,
    /// Walking-destination prediction.
    Walk,
    /// Object size from partial reaches ([infogail-thesis]'s datasets A and B).
    Grasp,
    /// Handover controllers (both directions).
    Handover,
    /// Telemanipulation intent lookahead: attention against LSTM against holding the last value.
    Telemanip,
    /// Every suite above.
    All,
}

/// Arguments of `hrigym benchmark`.
#[derive(Debug, clap::Args)]
pub struct BenchmarkArgs {
    /// Which suite to run.
    #[arg(long, value_enum, default_value_t = Suite::All)]
    pub suite: Suite,
    /// Level of the synthetic human (`easy` or `study`).
    #[arg(long, default_value = "study")]
    pub level: String,
    /// Output folder (must not exist or be empty).
    #[arg(long)]
    pub out: PathBuf,
    /// Participants of the reach and walk data (default: the dataset kind's 8 and 14); a small
    /// number makes a quick, wide-interval run.
    #[arg(long)]
    pub participants: Option<usize>,
    /// Movements per participant, goal and size (reach) or destination (walk).
    #[arg(long)]
    pub per_goal: Option<usize>,
    /// Episodes per controller of the handover suite.
    #[arg(long, default_value_t = 100)]
    pub episodes: usize,
    /// Operators and episodes per operator of the telemanip data (default 10 and 20).
    #[arg(long, num_args = 2, value_names = ["OPERATORS", "EPISODES"])]
    pub operators: Option<Vec<usize>>,
    /// The intent networks' training config of the telemanip suite.
    #[arg(long, default_value = "assets/configs/intent_benchmark.toml")]
    pub intent_config: PathBuf,
    /// Also render one comparison video per suite that runs task episodes (handover: each
    /// task's controllers on its first seed; telemanip: naive, oracle and the two trained
    /// networks), linked from the leaderboard.
    #[arg(long)]
    pub videos: bool,
    /// Bootstrap resamples of each interval.
    #[arg(long, default_value_t = 2000)]
    pub resamples: usize,
    /// A trained policy's run folder (ppo, trpo, bc, dagger; repeatable): the handover suite
    /// runs it on the episodes of the task it trained on, beside the controllers, named by the
    /// folder.
    #[arg(long = "policy")]
    pub policies: Vec<PathBuf>,
}

/// The fixed seed of a suite's evaluation data (no issue, preset or report tunes on these).
const REACH_SEED: u64 = 4301;
/// The walking suite's data seed.
const WALK_SEED: u64 = 4302;
/// The grasp suite's data seed.
const GRASP_SEED: u64 = 4303;
/// The telemanip suite's data seed.
const TELEMANIP_SEED: u64 = 4304;
/// The first episode seed of the handover suite.
const HANDOVER_SEED: u64 = 43_000;
/// The bootstrap's seed.
const BOOTSTRAP_SEED: u64 = 43;

/// One method's row of the leaderboard.
#[derive(Debug, Clone, serde::Serialize)]
struct Row {
    method: String,
    /// Headline metric at each reported point (accuracy at 50/70/90 % observed, or success).
    metrics: Vec<Interval>,
    /// What the method knows beyond the observation, where it knows more.
    privileged: Option<&'static str>,
    /// The source paper's value at the same points, where it reports one.
    paper: Option<String>,
}

/// One suite's table.
#[derive(Debug, Clone, serde::Serialize)]
struct Table {
    suite: String,
    protocol: String,
    columns: Vec<String>,
    rows: Vec<Row>,
    /// Extra Markdown after the table.
    notes: String,
    /// Whether a lower value of the first column ranks higher (errors).
    lower_is_better: bool,
}

fn privileged(method: &str) -> Option<&'static str> {
    match method {
        "particle-destinations" => Some("knows the destinations and the path shape"),
        "oracle" => Some("scripted; reads the true human state"),
        "reactive" => Some("scripted; reads the true human state"),
        _ => None,
    }
}

fn paper(suite: &str, method: &str) -> Option<String> {
    match (suite, method) {
        ("walk", "linear") => Some("12 / 28 / 40 % [target-pred]".into()),
        _ => None,
    }
}

/// Runs the command.
pub fn run(args: &BenchmarkArgs) -> anyhow::Result<()> {
    if let Some(why) = hrigym_sim::publish::unusable(&args.out) {
        anyhow::bail!("--out {}: {why}", args.out.display());
    }
    let level = Level::parse(&args.level)?;
    let suites: Vec<Suite> = match args.suite {
        Suite::All => vec![
            Suite::Reach,
            Suite::Walk,
            Suite::Grasp,
            Suite::Handover,
            Suite::Telemanip,
        ],
        s => vec![s],
    };
    if !args.policies.is_empty() && !suites.contains(&Suite::Handover) {
        anyhow::bail!("--policy runs in the handover suite: give --suite handover or all");
    }
    let runs = policy_tasks(&args.policies, &HANDOVER_TASKS)?;
    // The suites write into the output folder itself, so the runs they train name their data
    // where it stays; a failed benchmark removes the folder.
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let result = run_suites(args, level, &suites, &runs);
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&args.out);
    }
    result
}

/// `runs`: the `--policy` runs with their tasks ([`policy_tasks`]).
fn run_suites(
    args: &BenchmarkArgs,
    level: Level,
    suites: &[Suite],
    runs: &[(PathBuf, String)],
) -> anyhow::Result<()> {
    let dir = &args.out;
    let mut tables = Vec::new();
    for s in suites {
        let t = match s {
            Suite::Reach => predictors(args, level, Benchmark::Reach, dir)?,
            Suite::Walk => predictors(args, level, Benchmark::Walk, dir)?,
            Suite::Grasp => grasp(args, level, dir)?,
            Suite::Handover => handover(args, level, dir, runs)?,
            Suite::Telemanip => telemanip(args, level, dir)?,
            Suite::All => unreachable!("expanded above"),
        };
        print!("{}", markdown(&t));
        tables.push(t);
    }
    let md = format!(
        "# hrigym leaderboard (level {})\n\nCommand: `hrigym benchmark --suite {:?} --level {}`; protocols in docs/benchmarks.md. Intervals: 95 % cluster bootstrap ({} resamples, seed {BOOTSTRAP_SEED}). Methods marked privileged know more than a robot observes.\n\n{}",
        level.name(),
        args.suite,
        level.name(),
        args.resamples,
        tables.iter().map(markdown).collect::<Vec<_>>().join("\n")
    );
    // Each file whole or not at all: written beside, then renamed.
    for (name, text) in [
        ("leaderboard.md", md),
        ("leaderboard.json", serde_json::to_string_pretty(&tables)?),
    ] {
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, dir.join(name))?;
    }
    println!("leaderboard: {}", dir.join("leaderboard.md").display());
    Ok(())
}

fn markdown(t: &Table) -> String {
    let mut s = format!("## {}\n\n{}\n\n| rank | method |", t.suite, t.protocol);
    for c in &t.columns {
        let _ = write!(s, " {c} |");
    }
    s.push_str(" paper | knows more |\n|---|---|");
    s.push_str(&"---|".repeat(t.columns.len() + 2));
    s.push('\n');
    for (i, r) in t.rows.iter().enumerate() {
        let _ = write!(s, "| {} | {} |", i + 1, r.method);
        for m in &r.metrics {
            let _ = write!(
                s,
                " {} [{}, {}] |",
                show(m.value, t.lower_is_better),
                show(m.lo, t.lower_is_better),
                show(m.hi, t.lower_is_better)
            );
        }
        let _ = writeln!(
            s,
            " {} | {} |",
            r.paper.as_deref().unwrap_or(""),
            r.privileged
                .map_or(String::new(), |p| format!("privileged: {p}"))
        );
    }
    s.push_str(&t.notes);
    s
}

/// Ranks by the first column's value, best first (highest, or lowest where `lower_is_better`;
/// ties by name, so the order is stable).
fn rank(rows: &mut [Row], lower_is_better: bool) {
    rows.sort_by(|a, b| {
        let (x, y) = (a.metrics[0].value, b.metrics[0].value);
        let order = if lower_is_better {
            x.total_cmp(&y)
        } else {
            y.total_cmp(&x)
        };
        order.then_with(|| a.method.cmp(&b.method))
    });
}

/// A metric as the leaderboard prints it: errors (tables ranked lowest first) in scientific
/// notation with three significant digits, shares with two decimals.
fn show(v: f64, error: bool) -> String {
    if error {
        format!("{v:.2e}")
    } else {
        format!("{v:.2}")
    }
}

fn predictors(
    args: &BenchmarkArgs,
    level: Level,
    bench: Benchmark,
    dir: &Path,
) -> anyhow::Result<Table> {
    let (kind, seed, name) = match bench {
        Benchmark::Reach => (DatasetKind::Grasp, REACH_SEED, "reach"),
        Benchmark::Walk => (DatasetKind::Walk, WALK_SEED, "walk"),
    };
    let mut cfg = DatasetConfig::at_level(kind, level);
    cfg.seed = seed;
    if kind == DatasetKind::Walk {
        (cfg.participants, cfg.per_goal) = (14, 2);
    }
    if let Some(n) = args.participants {
        cfg.participants = n;
    }
    if let Some(k) = args.per_goal {
        cfg.per_goal = k;
    }
    let data = dir.join(name).join("data");
    generate(&cfg, &data)?;
    let split = match bench {
        Benchmark::Reach => load_reach(&data)?,
        Benchmark::Walk => load_walk(&data)?,
    };
    let presets = PresetFile::shipped_at(bench, level);
    presets.check_unseen(&data)?;
    let mut line = lineup(bench, &data, &split, 0, &[], &presets)?;
    let reports: Vec<MethodReport> = line.evaluate(&split);
    write_report(
        &dir.join(name).join("report"),
        &format!("Benchmark {name}, level {}", level.name()),
        &reports,
        &line.eval.rmse_horizons,
        &line.config_toml,
        &line.notes,
    )?;
    let cluster: Vec<usize> = split.eval.iter().map(|t| t.participant).collect();
    let mut rows: Vec<Row> = reports
        .iter()
        .map(|r| Row {
            method: r.method.clone(),
            metrics: r
                .correct
                .iter()
                .map(|c| cluster_interval(c, &cluster, args.resamples, 0.95, BOOTSTRAP_SEED))
                .collect(),
            privileged: privileged(&r.method),
            paper: paper(name, &r.method),
        })
        .collect();
    rank(&mut rows, false);
    let participants: std::collections::BTreeSet<usize> = cluster.iter().copied().collect();
    Ok(Table {
        suite: name.into(),
        protocol: format!(
            "Data: `data generate --kind {} --level {} --seed {seed}` ({} participants; the first half trains the learners and calibrates the goals, the {} evaluation participants are unseen); {} evaluation trials. Metric: accuracy of the predicted goal at 50 / 70 / 90 % of each trial observed. Report and plots: `{name}/report/`.",
            format!("{kind:?}").to_lowercase(),
            level.name(),
            cfg.participants,
            participants.len(),
            split.eval.len()
        ),
        columns: line
            .eval
            .fractions
            .iter()
            .map(|f| format!("accuracy @{:.0} %", 100.0 * f))
            .collect(),
        rows,
        notes: String::new(),
        lower_is_better: false,
    })
}

/// The grasp suite: the study's preprocessing of grasp data at the level, then the supervised
/// logistic baseline of `eval-infogail` on datasets A (three sizes) and B (two), macro F1 of the
/// size from each start of [infogail-thesis]'s evaluation, beside the thesis's InfoGAIL.
fn grasp(args: &BenchmarkArgs, level: Level, dir: &Path) -> anyhow::Result<Table> {
    use hrigym_agents::grasp_data::mdp::START_FRACTIONS;
    use hrigym_agents::infogail::baseline::{Baseline, BaselineConfig};
    use hrigym_agents::infogail::data::{DatasetId, FeatureSet, GraspSet};
    use hrigym_agents::infogail::eval::{PAPER_MACRO_F1, baseline_class, scores};
    let mut cfg = DatasetConfig::at_level(DatasetKind::Grasp, level);
    cfg.seed = GRASP_SEED;
    if let Some(n) = args.participants {
        cfg.participants = n;
    }
    if let Some(k) = args.per_goal {
        cfg.per_goal = k;
    }
    let raw = dir.join("grasp").join("data");
    generate(&cfg, &raw)?;
    let mdp = dir.join("grasp").join("mdp");
    hrigym_agents::grasp_data::preprocess_dir(
        &raw,
        &mdp,
        &hrigym_agents::grasp_data::PreprocessConfig::default(),
    )?;
    let mut rows = Vec::new();
    let mut tests = 0;
    for id in [DatasetId::A, DatasetId::B] {
        let train = GraspSet::load(&mdp, id, FeatureSet::All, "train")?;
        let test = GraspSet::load(&mdp, id, FeatureSet::All, "test")?;
        tests += test.experts.len();
        let base = Baseline::fit(&train, &BaselineConfig::default())
            .map_err(|e| anyhow::anyhow!("the baseline on {}: {e}", id.name()))?;
        let truth: Vec<usize> = test.experts.iter().map(|e| e.class).collect();
        let metrics = (0..START_FRACTIONS.len())
            .map(|j| {
                let pred: Vec<usize> = (0..test.experts.len())
                    .map(|i| baseline_class(&base, &test, i, j))
                    .collect();
                statistic_interval(
                    test.experts.len(),
                    args.resamples,
                    0.95,
                    BOOTSTRAP_SEED,
                    |ix| {
                        let t: Vec<usize> = ix.iter().map(|i| truth[*i]).collect();
                        let p: Vec<usize> = ix.iter().map(|i| pred[*i]).collect();
                        scores(&t, &p, test.classes).macro_f1
                    },
                )
            })
            .collect();
        let paper = PAPER_MACRO_F1
            .iter()
            .find(|x| x.0 == id && x.1 == FeatureSet::All)
            .map(|x| {
                format!(
                    "InfoGAIL {} [infogail-thesis]",
                    x.2.iter()
                        .map(|v| format!("{v:.2}"))
                        .collect::<Vec<_>>()
                        .join(" / ")
                )
            });
        rows.push(Row {
            method: format!("logistic, dataset {}", id.name()),
            metrics,
            privileged: None,
            paper,
        });
    }
    Ok(Table {
        suite: "grasp".into(),
        protocol: format!(
            "Data: `data generate --kind grasp --level {} --seed {GRASP_SEED}`, then `data preprocess` (the study's features, NaN handling and random split, seed 0); {tests} test trajectories over A and B. Metric: macro F1 of the object size from each start of the trajectory (0-80 %), the supervised logistic regression of `eval-infogail` (InfoGAIL runs are scored by `eval-infogail`). Intervals: bootstrap over test trajectories.",
            level.name()
        ),
        columns: START_FRACTIONS
            .iter()
            .map(|f| format!("macro F1 from {:.0} %", 100.0 * f))
            .collect(),
        rows,
        notes: String::new(),
        lower_is_better: false,
    })
}

/// The handover suite's tasks.
const HANDOVER_TASKS: [&str; 2] = ["handover-h2r", "handover-r2h"];

/// Each `--policy` run with the task it trained on, which must be one of `tasks`.
fn policy_tasks(runs: &[PathBuf], tasks: &[&str]) -> anyhow::Result<Vec<(PathBuf, String)>> {
    runs.iter()
        .map(|run| {
            let task = hrigym_agents::run::folder::run_task_name(run)
                .map_err(|e| anyhow::anyhow!("--policy: {e}"))?;
            match task {
                Some(t) if tasks.contains(&t.as_str()) => Ok((run.clone(), t)),
                Some(t) => anyhow::bail!(
                    "--policy {}: trained on {t}; the handover suite runs policies of {}",
                    run.display(),
                    tasks.join(" and ")
                ),
                None => anyhow::bail!(
                    "--policy {}: its config.toml names no learner.task",
                    run.display()
                ),
            }
        })
        .collect()
}

fn handover(
    args: &BenchmarkArgs,
    level: Level,
    dir: &Path,
    runs: &[(PathBuf, String)],
) -> anyhow::Result<Table> {
    let config = format!("level = \"{}\"\n", level.name());
    let mut rows = Vec::new();
    let tasks = [
        ("handover-h2r", vec!["oracle", "reactive", "kalman-ca"]),
        ("handover-r2h", vec!["oracle", "reactive"]),
    ];
    for (task, drivers) in &tasks {
        let mut named: Vec<Named> = drivers.iter().map(|d| Named::Name(d.to_string())).collect();
        named.extend(
            runs.iter()
                .filter(|(_, t)| t == task)
                .map(|(p, _)| Named::Run(p.clone(), ActionMode::Mean)),
        );
        for (name, ms) in crate::controllers_cmd::episode_metrics(
            task,
            &config,
            &named,
            args.episodes,
            HANDOVER_SEED,
        )? {
            let success: Vec<bool> = ms.iter().map(|m| m.success).collect();
            let cluster: Vec<usize> = (0..ms.len()).collect();
            rows.push(Row {
                method: format!("{task} {name}"),
                metrics: vec![cluster_interval(
                    &success,
                    &cluster,
                    args.resamples,
                    0.95,
                    BOOTSTRAP_SEED,
                )],
                privileged: privileged(&name),
                paper: None,
            });
        }
    }
    rank(&mut rows, false);
    std::fs::create_dir_all(dir.join("handover"))?;
    let mut notes = String::new();
    if args.videos {
        for (task, drivers) in &tasks {
            let named = drivers.iter().map(|d| Named::Name(d.to_string())).collect();
            let file = format!("handover/compare-{task}.mp4");
            let line = video(
                task,
                &config,
                named,
                None,
                "handover_close",
                HANDOVER_SEED,
                &dir.join(&file),
            )?;
            let _ = write!(
                notes,
                "\nVideo: [{task}, seed {HANDOVER_SEED}]({file}) ({line}).\n"
            );
        }
    }
    Ok(Table {
        suite: "handover".into(),
        protocol: format!(
            "Episodes seeded {HANDOVER_SEED}..{} per controller, the task's human at level {} (`level = \"{}\"` in the task config). Metric: success rate.",
            HANDOVER_SEED + args.episodes as u64 - 1,
            level.name(),
            level.name()
        ),
        columns: vec!["success".into()],
        rows,
        notes,
        lower_is_better: false,
    })
}

/// Renders `drivers` (tiles labelled `labels`, or by the drivers' own labels) on `task`
/// (settings TOML `config`) from `seed` side by side into `out` (320x240 tiles from `camera`,
/// overlays on, 30 fps); returns the tiles' outcomes in one line.
fn video(
    task: &str,
    config: &str,
    drivers: Vec<Named>,
    labels: Option<Vec<String>>,
    camera: &str,
    seed: u64,
    out: &Path,
) -> anyhow::Result<String> {
    let c = Comparison {
        task,
        config: hrigym_sim::env::TaskConfig::from_toml(task, config, "the benchmark's settings")?,
        drivers,
        labels,
        policy_run: None,
        seed,
        options: hrigym_sim::render::RenderOptions {
            width: 320,
            height: 240,
            camera: camera.into(),
            ..Default::default()
        },
        fps: 30,
        look: Look {
            overlay: true,
            hold: 30,
            ..Default::default()
        },
    };
    let ends = crate::compare::write_video(&c, Path::new(hrigym_sim::DEFAULT_SCENE), out)?;
    Ok(ends
        .iter()
        .map(|(l, e)| format!("{l}: {}", e.describe()))
        .collect::<Vec<_>>()
        .join("; "))
}

/// The telemanip suite: intent data of the level's operators, the attention and LSTM
/// predictors trained on the training operators (`--intent-config`), scored with the hold
/// baseline on the test operators' episodes: MSE per lookahead m with intervals by the bootstrap
/// over test episodes, and the LSTM / attention ratio with its interval.
fn telemanip(args: &BenchmarkArgs, level: Level, dir: &Path) -> anyhow::Result<Table> {
    use hrigym_agents::intent::data::{IntentDataConfig, Split, generate, load, windows};
    use hrigym_agents::intent::eval::{hold_mse, model_mse};
    use hrigym_agents::intent::learner::load_model;
    use hrigym_sim::human::level::Leveled;
    let mut cfg = IntentDataConfig::at_level(level);
    cfg.seed = TELEMANIP_SEED;
    if let Some(v) = &args.operators {
        (cfg.operators, cfg.episodes) = (v[0], v[1]);
    }
    cfg.validate()?;
    let root = dir.join("telemanip");
    let data = root.join("data");
    generate(&cfg, &data, &|_| {})?;
    let mut models = Vec::new();
    for kind in ["attention", "lstm"] {
        let run = root.join("runs").join(kind);
        let train = crate::train_cmd::TrainArgs {
            algo: "intent".into(),
            config: Some(args.intent_config.clone()),
            out: Some(run.clone()),
            seed: None,
            resume: None,
            force: false,
            dataset: None,
            data: Some(data.clone()),
            features: None,
            task: None,
            episodes: None,
            model: Some(kind.into()),
            lookahead: None,
            init: None,
            teacher: None,
            stop_after: None,
        };
        let stopped = crate::train_cmd::run(&train, std::sync::Arc::default())?;
        anyhow::ensure!(!stopped, "training {kind} was interrupted");
        models.push((kind, load_model(&run)?.0));
    }
    let ds = load(&data)?;
    let test = ds.split(Split::Test);
    let (r, m) = (cfg.window, cfg.lookahead);
    // Per test episode and predictor: the sum of squared errors per lookahead and the windows.
    let per_episode: Vec<(Vec<Vec<f64>>, usize)> = test
        .iter()
        .map(|ep| {
            let w = windows(&[*ep], r, m);
            let mut sums = vec![hold_mse(&w)];
            sums.extend(models.iter().map(|(_, model)| model_mse(model, &w)));
            let n = w.n;
            (
                sums.into_iter()
                    .map(|v| v.iter().map(|x| x * n as f64).collect())
                    .collect(),
                n,
            )
        })
        .filter(|(_, n)| *n > 0)
        .collect();
    let shown: Vec<usize> = [1, 5, 10, 20].into_iter().filter(|k| *k <= m).collect();
    let mse = |ix: &[usize], p: usize, k: usize| {
        let (s, n) = ix.iter().fold((0.0, 0usize), |(s, n), i| {
            (s + per_episode[*i].0[p][k - 1], n + per_episode[*i].1)
        });
        s / n.max(1) as f64
    };
    let names = ["hold (last received estimate)", "attention", "lstm"];
    let mut rows: Vec<Row> = names
        .iter()
        .enumerate()
        .map(|(p, name)| Row {
            method: (*name).into(),
            metrics: shown
                .iter()
                .map(|&k| {
                    statistic_interval(
                        per_episode.len(),
                        args.resamples,
                        0.95,
                        BOOTSTRAP_SEED,
                        |ix| mse(ix, p, k),
                    )
                })
                .collect(),
            privileged: None,
            paper: None,
        })
        .collect();
    rank(&mut rows, true);
    let mut notes =
        String::from("\nLSTM / attention MSE ratio [95 % interval] ([glove-telemanip]: 38-42x):");
    for &k in &shown {
        let iv = statistic_interval(
            per_episode.len(),
            args.resamples,
            0.95,
            BOOTSTRAP_SEED,
            |ix| mse(ix, 2, k) / mse(ix, 1, k),
        );
        let _ = write!(
            notes,
            " m = {k}: {:.2} [{:.2}, {:.2}];",
            iv.value, iv.lo, iv.hi
        );
    }
    notes.push('\n');
    if args.videos {
        let mut drivers = vec![Named::Name("naive".into()), Named::Name("oracle".into())];
        for kind in ["attention", "lstm"] {
            drivers.push(Named::Run(root.join("runs").join(kind), ActionMode::Mean));
        }
        // Tiles named by the network, not by the run folder's full path.
        let labels = ["naive", "oracle", "attention", "lstm"]
            .map(String::from)
            .to_vec();
        let config = format!("level = \"{}\"\n", level.name());
        let file = "telemanip/compare.mp4";
        let line = video(
            "telemanip",
            &config,
            drivers,
            Some(labels),
            "dial_view",
            TELEMANIP_SEED,
            &dir.join(file),
        )?;
        let _ = write!(
            notes,
            "\nVideo: [telemanip, seed {TELEMANIP_SEED}]({file}) ({line}).\n"
        );
    }
    Ok(Table {
        suite: "telemanip".into(),
        protocol: format!(
            "Data: `data generate --kind telemanip --level {} --seed {TELEMANIP_SEED}` ({} operators x {} episodes; by operator {} % train, {} % validate, the rest test); the networks trained by `train intent --config {}`. Metric: MSE (rad^2) of the intended angle m steps (20 ms each) ahead, on the {} test episodes' windows, lower is better (ranked by m = 1). Intervals: bootstrap over test episodes.",
            level.name(),
            cfg.operators,
            cfg.episodes,
            (100.0 * cfg.train_share).round(),
            (100.0 * cfg.validation_share).round(),
            args.intent_config.display(),
            per_episode.len()
        ),
        columns: shown.iter().map(|k| format!("MSE m = {k}")).collect(),
        rows,
        notes,
        lower_is_better: true,
    })
}
