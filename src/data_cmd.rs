//! `hrigym data`: generate synthetic datasets and run the grasp study's preprocessing.

use std::path::PathBuf;

use anyhow::Context;
use hrigym_sim::human::dataset::{DatasetConfig, DatasetKind, generate};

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
}

/// Dataset kinds on the command line.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Kind {
    Grasp,
    Handover,
    Walk,
}

#[derive(Debug, clap::Args)]
struct GenerateArgs {
    /// Kind of data.
    #[arg(long, value_enum, default_value = "grasp")]
    kind: Kind,
    /// Participants (default: 8, or 14 for walk).
    #[arg(long)]
    participants: Option<usize>,
    /// Movements per participant, goal and size (default 10: 8 x 3 goals x 3 sizes x 10 = 720;
    /// walk: 2 per destination).
    #[arg(long)]
    per_goal: Option<usize>,
    /// Master seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A TOML file with a full DatasetConfig (flags override it).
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
        DataCommand::Generate(g) => {
            let mut cfg = match &g.config {
                Some(path) => {
                    let text = std::fs::read_to_string(path)
                        .with_context(|| format!("reading {}", path.display()))?;
                    toml::from_str::<DatasetConfig>(&text)
                        .with_context(|| format!("parsing {}", path.display()))?
                }
                None => DatasetConfig::default(),
            };
            cfg.kind = match g.kind {
                Kind::Grasp => DatasetKind::Grasp,
                Kind::Handover => DatasetKind::Handover,
                Kind::Walk => DatasetKind::Walk,
            };
            if g.config.is_none() && matches!(g.kind, Kind::Walk) {
                cfg.participants = 14;
                cfg.per_goal = 2;
            }
            if let Some(n) = g.participants {
                cfg.participants = n;
            }
            if let Some(k) = g.per_goal {
                cfg.per_goal = k;
            }
            cfg.seed = g.seed;
            let t0 = std::time::Instant::now();
            let s = generate(&cfg, &g.out)?;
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
