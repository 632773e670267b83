//! `hrigym eval-intent`: [glove-telemanip]'s Table 1 for intent runs (test MSE per lookahead beside the
//! paper's numbers, plus train and validation), both ways: shared runs (one network for every m)
//! and per-lookahead runs (the paper's protocol: one network of output width m per m, grouped by
//! network kind into one column each).

use std::path::PathBuf;

use anyhow::Context;
use hrigym_agents::intent::data::load;
use hrigym_agents::intent::eval::IntentReport;
use hrigym_agents::intent::learner::load_model;

/// Arguments of `hrigym eval-intent`.
#[derive(Debug, clap::Args)]
pub struct EvalIntentArgs {
    /// An intent run folder (repeatable: each becomes a column).
    #[arg(long = "run", required_unless_present = "per_m")]
    runs: Vec<PathBuf>,
    /// A per-lookahead intent run (`train intent --lookahead M`; repeatable): scored at its m-th
    /// output in the column of its network kind.
    #[arg(long = "per-m")]
    per_m: Vec<PathBuf>,
    /// Dataset to score on (default: the first run's).
    #[arg(long)]
    data: Option<PathBuf>,
    /// Print JSON instead of tables.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: &EvalIntentArgs) -> anyhow::Result<()> {
    let mut models = Vec::new();
    let mut data = args.data.clone();
    for dir in &args.runs {
        let (model, cfg) = load_model(dir).with_context(|| format!("loading {}", dir.display()))?;
        if data.is_none() {
            data = cfg.data.clone();
        }
        let name = dir.file_name().map_or_else(
            || dir.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        models.push((name, model));
    }
    let mut per_m = Vec::new();
    for dir in &args.per_m {
        let (model, cfg) = load_model(dir).with_context(|| format!("loading {}", dir.display()))?;
        if data.is_none() {
            data = cfg.data.clone();
        }
        per_m.push((format!("{} per m", cfg.model.kind.name()), model));
    }
    let data = data.context("the run names no dataset: pass --data DIR")?;
    let ds = load(&data)?;
    let refs: Vec<(String, &_)> = models.iter().map(|(n, m)| (n.clone(), m)).collect();
    let groups: Vec<(String, &_)> = per_m.iter().map(|(n, m)| (n.clone(), m)).collect();
    let report = IntentReport::score(&ds, &refs, &groups).map_err(|e| anyhow::anyhow!(e))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.markdown());
    }
    Ok(())
}
