//! `hrigym tables`: the README's tables of tasks, algorithms and policies, printed from the
//! registries (`hrigym_sim::registry::TASKS`, `hrigym_agents::algos::ALGOS`,
//! `hrigym_agents::drivers::policies`) so they cannot drift from the code; a test checks that
//! README.md carries this output verbatim.

use std::fmt::Write as _;

use hrigym_agents::algos::{ALGOS, FITTED, Product};
use hrigym_agents::drivers::{BASELINES, policies};
use hrigym_sim::registry::TASKS;

/// Arguments of `hrigym tables`.
#[derive(Debug, clap::Args)]
pub struct TablesArgs {}

/// The three tables as Markdown.
pub fn tables() -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| task | Gymnasium id | what it is | scripted controllers (privileged) | action modes |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    for t in TASKS {
        let _ = writeln!(
            s,
            "| [`{}`](docs/environments/{}.md) | `{}` | {} | {} | {} |",
            t.name,
            t.name,
            t.gym_id,
            t.summary,
            t.controllers
                .iter()
                .map(|c| format!("`{}`: {}", c.name, c.summary))
                .collect::<Vec<_>>()
                .join("; "),
            t.action_modes
                .iter()
                .map(|m| format!("`{m}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| algorithm (`hrigym train`; fbip: fitted by `eval-predictors`) | produces | what it learns |"
    );
    let _ = writeln!(s, "|---|---|---|");
    for a in ALGOS {
        let product = match a.product {
            Product::Policy => "policy",
            Product::Predictor => "predictor",
        };
        let _ = writeln!(
            s,
            "| [`{}`](docs/algorithms/{}.md) | {product} | {} |",
            a.name, a.name, a.summary
        );
    }
    for f in FITTED {
        let _ = writeln!(
            s,
            "| [`{}`](docs/algorithms/{}.md) | predictor | {} |",
            f.name, f.name, f.summary
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "| observation-only policy | tasks | from | what it does |"
    );
    let _ = writeln!(s, "|---|---|---|---|");
    for p in policies() {
        let from = if BASELINES.iter().any(|b| b.name == p.name) {
            "baseline".to_string()
        } else {
            let algo = ALGOS
                .iter()
                .find(|a| a.policies.iter().any(|q| q.name == p.name))
                .map_or("?", |a| a.name);
            format!("a `{algo}` run")
        };
        let _ = writeln!(
            s,
            "| `{}` | {} | {from} | {} |",
            p.name,
            p.tasks
                .iter()
                .map(|t| format!("`{t}`"))
                .collect::<Vec<_>>()
                .join(", "),
            p.summary
        );
    }
    s
}

/// Runs the command.
pub fn run(_args: &TablesArgs) -> anyhow::Result<()> {
    print!("{}", tables());
    Ok(())
}
