//! Every config the repository ships (`assets/configs/*.toml`, which the docs' commands and the
//! scripts name, and the experiment variants beside their reports in `reports/configs/*/`)
//! parses as the type its command reads, with unknown fields refused, and
//! survives a save and reload unchanged (run folders save the resolved config). A renamed field
//! therefore fails here, not only when a user runs a documented command. A file whose name matches
//! no rule below fails too, so a new config cannot go unchecked.

use hrigym_agents::imitation::config::{BcSchedule, DaggerSchedule, ImitationConfig};
use std::path::{Path, PathBuf};

use hrigym_agents::infogail::config::InfoGailConfig;
use hrigym_agents::intent::learner::IntentRunConfig;
use hrigym_agents::irl::medirl_run::MedirlRunConfig;
use hrigym_agents::irl::smeirl_run::SmeirlRunConfig;
use hrigym_agents::rl::learner::{PpoRunConfig, TrpoRunConfig};
use hrigym_agents::run::train::{RunFile, read_run_file};
use hrigym_sim::registry::TaskConfig;

fn tomls(dir: &Path) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect()
}

fn shipped() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut v = tomls(&root.join("assets/configs"));
    let reports = root.join("reports/configs");
    for e in std::fs::read_dir(&reports).unwrap_or_else(|e| panic!("{}: {e}", reports.display())) {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(tomls(&p));
        }
    }
    v.sort();
    v
}

/// Parses a run config as `hrigym train ALGO --config` does, then saves and reloads it.
fn run_file<C>(path: &Path, algo: &str) -> Result<RunFile<C>, String>
where
    C: serde::Serialize + serde::de::DeserializeOwned + Default + std::fmt::Debug,
{
    let (file, _) = read_run_file::<C>(path, algo).map_err(|e| e.to_string())?;
    let saved = toml::to_string(&file).map_err(|e| e.to_string())?;
    let back: RunFile<C> = toml::from_str(&saved).map_err(|e| format!("reload: {e}"))?;
    if format!("{back:?}") != format!("{file:?}") {
        return Err(format!("saved and reloaded differs:\n{saved}"));
    }
    Ok(file)
}

/// Parses a task config as `eval-controllers --task TASK --config` does, then saves and
/// reloads it.
fn task(path: &Path, name: &str) -> Result<(), String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let cfg = TaskConfig::from_toml(name, &text, &path.display().to_string())
        .map_err(|e| e.to_string())?;
    let back = TaskConfig::from_toml(name, &cfg.to_toml(), "saved").map_err(|e| e.to_string())?;
    if back != cfg {
        return Err("saved and reloaded differs".into());
    }
    Ok(())
}

/// The task a PPO/TRPO config names must be one of the three the learners train on.
fn rl_task(task: Option<&str>) -> Result<(), String> {
    match task {
        Some("handover-r2h" | "handover-h2r" | "telemanip") | None => Ok(()),
        Some(t) => Err(format!("names task '{t}'")),
    }
}

#[test]
fn every_shipped_config_parses_as_what_its_command_reads() {
    let files = shipped();
    assert!(
        files.len() >= 19,
        "only {} configs found in assets/configs and reports/configs",
        files.len()
    );
    let mut failures = Vec::new();
    for p in &files {
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        let r = if name.starts_with("ppo_") {
            run_file::<PpoRunConfig>(p, "ppo").and_then(|f| rl_task(f.learner.task.as_deref()))
        } else if name.starts_with("trpo_") {
            run_file::<TrpoRunConfig>(p, "trpo").and_then(|f| rl_task(f.learner.task.as_deref()))
        } else if name.starts_with("bc_") {
            run_file::<ImitationConfig<BcSchedule>>(p, "bc")
                .and_then(|f| rl_task(f.learner.task.as_deref()))
        } else if name.starts_with("dagger_") {
            run_file::<ImitationConfig<DaggerSchedule>>(p, "dagger")
                .and_then(|f| rl_task(f.learner.task.as_deref()))
        } else if name.starts_with("infogail_") {
            run_file::<InfoGailConfig>(p, "infogail").map(drop)
        } else if name.starts_with("intent_") {
            run_file::<IntentRunConfig>(p, "intent").map(drop)
        } else if name.starts_with("medirl_") {
            run_file::<MedirlRunConfig>(p, "medirl").map(drop)
        } else if name.starts_with("smeirl_") {
            run_file::<SmeirlRunConfig>(p, "smeirl").map(drop)
        } else if name.starts_with("handover_") {
            task(p, "handover-r2h").and_then(|_| task(p, "handover-h2r"))
        } else if name.starts_with("telemanip_") {
            task(p, "telemanip")
        } else {
            Err("no rule in this test says which command reads it; add one".into())
        };
        if let Err(e) = r {
            failures.push(format!("{}: {e}", p.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The check above can fail: a misspelt field in a copy of a shipped config is refused, and
/// the error names the field and the file.
#[test]
fn a_misspelt_field_in_a_shipped_config_is_refused_by_name() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/configs/ppo_r2h_latched.toml");
    let text = std::fs::read_to_string(&src).unwrap();
    assert!(text.contains("ent_coef"), "{}", src.display());
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("ppo_misspelt.toml");
    std::fs::write(&bad, text.replace("ent_coef", "ent_coeff")).unwrap();
    let e = run_file::<PpoRunConfig>(&bad, "ppo").unwrap_err();
    assert!(e.contains("ent_coeff"), "{e}");
    assert!(e.contains("ppo_misspelt.toml"), "{e}");

    let bad_task = dir.path().join("handover_misspelt.toml");
    std::fs::write(&bad_task, "closure = \"latchd\"\n").unwrap();
    let e = task(&bad_task, "handover-r2h").unwrap_err();
    assert!(e.contains("latchd"), "{e}");
}
