//! `hrigym eval-intent`: [glove-telemanip]'s Table 1 for intent runs (test MSE per lookahead beside the
//! paper's numbers, plus train and validation).

use std::path::PathBuf;

use anyhow::Context;
use hrigym_agents::intent::data::load;
use hrigym_agents::intent::eval::IntentReport;
use hrigym_agents::intent::learner::load_model;

/// Arguments of `hrigym eval-intent`.
#[derive(Debug, clap::Args)]
pub struct EvalIntentArgs {
    /// An intent run folder (repeatable: each becomes a column).
    #[arg(long = "run", required = true)]
    runs: Vec<PathBuf>,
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
    let data = data.context("the run names no dataset: pass --data DIR")?;
    let ds = load(&data)?;
    let refs: Vec<(String, &_)> = models.iter().map(|(n, m)| (n.clone(), m)).collect();
    let report = IntentReport::score(&ds, &refs).map_err(|e| anyhow::anyhow!(e))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.markdown());
    }
    Ok(())
}
