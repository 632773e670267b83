//! `hrigym data`: generate synthetic datasets and run the grasp study's preprocessing.

use std::path::PathBuf;

use anyhow::Context;
use hrigym_sim::human::dataset::{DatasetConfig, DatasetKind, generate_with_progress};
use hrigym_sim::human::level::Level;

/// Arguments of `hrigym data`.
#[derive(Debug, clap::Args)]
pub struct DataArgs {
    #[command(subcommand)]
    command: DataCommand,
}

#[derive(Debug, clap::Subcommand)]
enum DataCommand {
    /// Generate a synthetic dataset (grasp and handover in the OpenPose CSV layout; walk paths).
    Generate(GenerateArgs),
    /// The grasp study's preprocessing: features, NaN handling, split, scaling, MDP arrays.
    Preprocess(PreprocessArgs),
    /// Measure a grasp or walk dataset's human-motion statistics beside the published values.
    Calibrate(CalibrateArgs),
}

#[derive(Debug, clap::Args)]
struct CalibrateArgs {
    /// Dataset folders made by `hrigym data generate` (one table each).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Print JSON instead of Markdown.
    #[arg(long)]
    json: bool,
}

/// Dataset kinds on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Kind {
    Grasp,
    Handover,
    Walk,
    /// Telemanipulation intent series (robot side), split by operator.
    Telemanip,
}

#[derive(Debug, clap::Args)]
struct GenerateArgs {
    /// Kind of data (default grasp; a --config file may set it instead, not both differently).
    #[arg(long, value_enum)]
    kind: Option<Kind>,
    /// Participants (default: 8, or 14 for walk).
    #[arg(long)]
    participants: Option<usize>,
    /// Movements per participant, goal and size (default 10: 8 x 3 goals x 3 sizes x 10 = 720;
    /// walk: 2 per destination).
    #[arg(long)]
    per_goal: Option<usize>,
    /// Operators (telemanip; default 10).
    #[arg(long)]
    operators: Option<usize>,
    /// Episodes per operator (telemanip; default 20).
    #[arg(long)]
    episodes: Option<usize>,
    /// Master seed (default 0).
    #[arg(long)]
    seed: Option<u64>,
    /// Difficulty level: `easy` (the original human) or `study` (variability and layouts as the
    /// published studies report them; docs/human-model.md). Default easy, or the file's level.
    #[arg(long)]
    level: Option<String>,
    /// A TOML file with a DatasetConfig (a flag that contradicts a field it sets is an error).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output folder (must not exist or be empty).
    #[arg(long)]
    out: PathBuf,
}

#[derive(Debug, clap::Args)]
struct PreprocessArgs {
    /// A grasp dataset folder (manifest.csv + movements/).
    dir: PathBuf,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Seed of the split and of the NaN fills.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Runs the command.
pub fn run(args: &DataArgs) -> anyhow::Result<()> {
    match &args.command {
        DataCommand::Generate(g) if matches!(g.kind, Some(Kind::Telemanip)) => telemanip(g),
        DataCommand::Generate(g) => {
            if g.operators.is_some() || g.episodes.is_some() {
                anyhow::bail!("--operators and --episodes are for --kind telemanip");
            }
            let (mut cfg, table) = match &g.config {
                Some(path) => {
                    let text = std::fs::read_to_string(path)
                        .with_context(|| format!("reading {}", path.display()))?;
                    let cfg = DatasetConfig::from_toml(&text, &path.display().to_string())?;
                    (cfg, toml::from_str::<toml::Table>(&text)?)
                }
                None => (DatasetConfig::default(), toml::Table::new()),
            };
            if let Some(name) = &g.level {
                let level = Level::parse(name)?;
                if table.contains_key("level") && level != cfg.level {
                    anyhow::bail!(
                        "--level {name} contradicts level = {} in the config file",
                        cfg.level.name()
                    );
                }
                if level != cfg.level {
                    // The level picks the defaults of every field the file leaves out.
                    let mut t = table.clone();
                    t.insert("level".into(), toml::Value::String(name.clone()));
                    cfg = DatasetConfig::from_toml(&toml::to_string(&t)?, "--level")?;
                }
            }
            // A flag may fill in what the file leaves out; contradicting it is an error.
            let check = |key: &str, flag: String, file_value: String| -> anyhow::Result<()> {
                if table.contains_key(key) && flag != file_value {
                    anyhow::bail!(
                        "--{} {flag} contradicts {key} = {file_value} in {}",
                        key.replace('_', "-"),
                        g.config
                            .as_ref()
                            .map_or(String::new(), |p| p.display().to_string())
                    );
                }
                Ok(())
            };
            if let Some(k) = g.kind {
                let kind = match k {
                    Kind::Grasp => DatasetKind::Grasp,
                    Kind::Handover => DatasetKind::Handover,
                    Kind::Walk => DatasetKind::Walk,
                    Kind::Telemanip => return telemanip(g),
                };
                check(
                    "kind",
                    format!("{kind:?}").to_lowercase(),
                    format!("{:?}", cfg.kind).to_lowercase(),
                )?;
                cfg.kind = kind;
            }
            if g.config.is_none() && cfg.kind == DatasetKind::Walk {
                cfg.participants = 14;
                cfg.per_goal = 2;
            }
            if let Some(n) = g.participants {
                check("participants", n.to_string(), cfg.participants.to_string())?;
                cfg.participants = n;
            }
            if let Some(k) = g.per_goal {
                check("per_goal", k.to_string(), cfg.per_goal.to_string())?;
                cfg.per_goal = k;
            }
            if let Some(seed) = g.seed {
                check("seed", seed.to_string(), cfg.seed.to_string())?;
                cfg.seed = seed;
            }
            let t0 = std::time::Instant::now();
            let total = hrigym_sim::human::dataset::estimate(&cfg)?.movements;
            let bar = indicatif::ProgressBar::new(total).with_style(
                indicatif::ProgressStyle::with_template(
                    "generating [{bar:40}] {pos}/{len} ({per_sec}, eta {eta})",
                )
                .expect("static template"),
            );
            let s = generate_with_progress(&cfg, &g.out, &|done| bar.set_position(done))?;
            bar.finish_and_clear();
            let (unit, samples) = match cfg.kind {
                DatasetKind::Walk => ("paths", "detections"),
                _ => ("movements", "frames"),
            };
            println!(
                "wrote {} {unit} ({} {samples}) to {} in {:.2} s",
                s.movements,
                s.frames,
                s.dir.display(),
                t0.elapsed().as_secs_f64()
            );
            Ok(())
        }
        DataCommand::Calibrate(c) => {
            let all = c
                .dirs
                .iter()
                .map(|d| {
                    hrigym_sim::human::calibration::calibrate(d)
                        .with_context(|| format!("calibrating {}", d.display()))
                })
                .collect::<anyhow::Result<Vec<_>>>()?;
            if c.json {
                println!("{}", serde_json::to_string_pretty(&all)?);
            } else {
                for (d, cal) in c.dirs.iter().zip(&all) {
                    println!("## {}\n\n{}", d.display(), cal.markdown());
                }
            }
            Ok(())
        }
        DataCommand::Preprocess(p) => {
            let cfg = hrigym_agents::grasp_data::PreprocessConfig {
                seed: p.seed,
                ..Default::default()
            };
            let t0 = std::time::Instant::now();
            let summary = hrigym_agents::grasp_data::preprocess_dir(&p.dir, &p.out, &cfg)?;
            println!(
                "preprocessed {} trajectories ({} dropped as all-NaN) into {} in {:.2} s",
                summary.kept,
                summary.dropped_all_nan,
                p.out.display(),
                t0.elapsed().as_secs_f64()
            );
            Ok(())
        }
    }
}

/// `data generate --kind telemanip`: the robot-side intent series of a pool of operators.
fn telemanip(g: &GenerateArgs) -> anyhow::Result<()> {
    use hrigym_agents::intent::data::{IntentDataConfig, generate};
    if g.participants.is_some() || g.per_goal.is_some() {
        anyhow::bail!(
            "--participants and --per-goal are not for telemanip: use --operators and --episodes"
        );
    }
    let (text, origin) = match &g.config {
        Some(path) => (
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?,
            path.display().to_string(),
        ),
        None => (String::new(), "--level".into()),
    };
    let mut table = toml::from_str::<toml::Table>(&text)
        .with_context(|| format!("parsing {origin} as a telemanip dataset config"))?;
    if let Some(name) = &g.level {
        let level = Level::parse(name)?;
        match table.get("level").and_then(|v| v.as_str()) {
            Some(l) if l != name => {
                anyhow::bail!("--level {name} contradicts level = {l} in the config file")
            }
            _ => {}
        }
        table.insert("level".into(), toml::Value::String(level.name().into()));
    }
    let parse = |t: &str| {
        hrigym_sim::human::level::leveled_from_toml::<IntentDataConfig>(t)
            .map_err(|e| anyhow::anyhow!("parsing {origin} as a telemanip dataset config: {e}"))
    };
    // The file's own text first, so its errors carry its line numbers.
    parse(&text)?;
    let mut cfg = parse(&toml::to_string(&table)?)?;
    for (key, flag, slot) in [
        ("operators", g.operators, &mut cfg.operators),
        ("episodes", g.episodes, &mut cfg.episodes),
    ] {
        if let Some(v) = flag {
            if table.contains_key(key) && *slot != v {
                anyhow::bail!("--{key} {v} contradicts {key} = {slot} in the config file");
            }
            *slot = v;
        }
    }
    if let Some(s) = g.seed {
        if table.contains_key("seed") && cfg.seed != s {
            anyhow::bail!(
                "--seed {s} contradicts seed = {} in the config file",
                cfg.seed
            );
        }
        cfg.seed = s;
    }
    cfg.validate()?;
    let t0 = std::time::Instant::now();
    let bar = indicatif::ProgressBar::new((cfg.operators * cfg.episodes) as u64).with_style(
        indicatif::ProgressStyle::with_template(
            "generating [{bar:40}] {pos}/{len} episodes (eta {eta})",
        )
        .expect("static template"),
    );
    let s = generate(&cfg, &g.out, &|done| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    println!(
        "wrote {} episodes ({} steps; windows: {} train, {} validation, {} test) to {} in {:.2} s",
        s.episodes,
        s.rows,
        s.windows[0],
        s.windows[1],
        s.windows[2],
        g.out.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(())
}
