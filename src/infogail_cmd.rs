//! `hrigym eval-infogail`: [infogail-thesis]'s evaluation (section 5.3) of InfoGAIL runs, beside the
//! paper's numbers and a supervised baseline; writes `report.md`, `scores.csv`,
//! `infogail_eval.json` and PNGs of generated against expert trajectories, and prints the
//! report.

use std::path::PathBuf;

use anyhow::Context;
use hrigym_agents::infogail::eval::{evaluate_on, test_split, write_report};
use hrigym_agents::infogail::learner::load;

/// Arguments of `hrigym eval-infogail`.
#[derive(Debug, clap::Args)]
pub struct EvalInfoGailArgs {
    /// An infogail run folder (repeatable: one per dataset x features combination).
    #[arg(long = "run", required = true)]
    runs: Vec<PathBuf>,
    /// Output folder of the report.
    #[arg(long)]
    out: PathBuf,
    /// Print the results as JSON instead of the report.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: &EvalInfoGailArgs) -> anyhow::Result<()> {
    let mut learners = Vec::new();
    let mut tests = Vec::new();
    let mut results = Vec::new();
    for dir in &args.runs {
        let l = load(dir).with_context(|| format!("loading {}", dir.display()))?;
        let data = l
            .config()
            .data
            .clone()
            .with_context(|| format!("{}: the run names no data folder", dir.display()))?;
        let test = test_split(&l, &data)?;
        let r = evaluate_on(&l, &test).with_context(|| format!("evaluating {}", dir.display()))?;
        let name = dir.file_name().map_or_else(
            || dir.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        results.push((name, r));
        learners.push(l);
        tests.push(test);
    }
    let refs: Vec<&_> = learners.iter().collect();
    let trefs: Vec<&_> = tests.iter().collect();
    write_report(&results, &refs, &trefs, &args.out)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&results)?);
    } else {
        print!("{}", std::fs::read_to_string(args.out.join("report.md"))?);
    }
    Ok(())
}
