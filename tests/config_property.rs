//! Random config values never panic and never leave a run folder behind (issue 44's property
//! test): for every learner, its resolved default config (from a `--stop-after 0` run) has 1 to
//! 3 of its `[run]` and `[learner]` leaves replaced by random values of random types (extremes,
//! NaN, infinities, strings, arrays, tables), and `train --stop-after 0` must either succeed or
//! fail with a message and no folder, within a time limit, with no panic or abort. The cases are
//! drawn from a seeded generator, so a failure repeats.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{generate, generate_telemanip, hrigym, ok, s};
use hrigym_sim::config_fuzz::{leaves, mutate};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Cases per learner (`HRIGYM_PROPERTY_CASES` for a longer search).
fn cases() -> usize {
    std::env::var("HRIGYM_PROPERTY_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(12)
}

/// Longest a `--stop-after 0` run may take (a hang is a failure).
const LIMIT: Duration = Duration::from_secs(120);

/// `hrigym train ALGO --config CFG --out OUT --stop-after 0`, killed after [`LIMIT`].
fn run_limited(algo: &str, cfg: &Path, out: &Path) -> (Option<i32>, String, Duration) {
    let t0 = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_hrigym"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "train",
            algo,
            "--config",
            s(cfg),
            "--out",
            s(out),
            "--stop-after",
            "0",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the hrigym binary runs");
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let mut err = String::new();
            use std::io::Read;
            child
                .stderr
                .take()
                .expect("piped")
                .read_to_string(&mut err)
                .ok();
            return (status.code(), err, t0.elapsed());
        }
        if t0.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return (None, "timed out".into(), t0.elapsed());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The data each learner trains on, made small.
fn inputs(dir: &Path) -> Vec<(&'static str, Vec<String>)> {
    let grasp = dir.join("grasp");
    generate("grasp", 4, 1, &grasp);
    let mdp = dir.join("mdp");
    ok(&hrigym(&[
        "data",
        "preprocess",
        s(&grasp),
        "--out",
        s(&mdp),
    ]));
    let tele = dir.join("tele");
    generate_telemanip(0, &tele);
    let g = s(&grasp).to_string();
    let v = |a: &[&str]| a.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    vec![
        ("phase-ann", v(&["--dataset", &g])),
        ("bip", v(&["--task", "handover-h2r", "--episodes", "3"])),
        ("intent", v(&["--data", s(&tele), "--model", "lstm"])),
        ("ppo", v(&["--task", "handover-r2h"])),
        ("trpo", v(&["--task", "handover-r2h"])),
        ("bc", v(&["--task", "handover-r2h"])),
        ("dagger", v(&["--task", "handover-h2r"])),
        (
            "infogail",
            v(&["--data", s(&mdp), "--dataset", "A", "--features", "all"]),
        ),
        ("smeirl", v(&["--dataset", &g])),
        ("medirl", v(&["--dataset", &g])),
    ]
}

/// The longest run of consecutive ASCII digits in `text`, outside the lines a TOML parse error
/// quotes from the file (`12 | hidden = ...`: the file's own text, which `toml` writes in full).
fn longest_digit_run(text: &str) -> usize {
    text.lines()
        .filter(|l| {
            !l.trim_start()
                .trim_start_matches(|c: char| c.is_ascii_digit())
                .starts_with(" |")
                && !l.trim_start().starts_with('|')
        })
        .flat_map(|l| l.split(|c: char| !c.is_ascii_digit()))
        .map(str::len)
        .max()
        .unwrap_or(0)
}

#[test]
fn random_config_values_never_panic_or_leave_a_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(44);
    let mut failures = Vec::new();
    let mut refused = 0;
    let mut accepted = 0;
    for (algo, args) in inputs(tmp.path()) {
        // The resolved default config of a run stopped before its first iteration.
        let base = tmp.path().join(format!("base-{algo}"));
        let mut a = vec!["train", algo, "--stop-after", "0", "--out", s(&base)];
        a.extend(args.iter().map(String::as_str));
        ok(&hrigym(&a));
        let text = std::fs::read_to_string(base.join("config.toml")).unwrap();
        let table: toml::Table = toml::from_str(&text).unwrap();
        let mut paths = Vec::new();
        for section in ["run", "learner"] {
            if let Some(t) = table.get(section).and_then(toml::Value::as_table) {
                paths.extend(leaves(t, &[section.to_string()]));
            }
        }
        assert!(paths.len() > 3, "{algo}: {} leaves", paths.len());
        for case in 0..cases() {
            let mut t = table.clone();
            let changed = mutate(&mut rng, &mut t, &paths, 3);
            let cfg: PathBuf = tmp.path().join(format!("{algo}-{case}.toml"));
            std::fs::write(&cfg, toml::to_string(&t).unwrap()).unwrap();
            let out = tmp.path().join(format!("run-{algo}-{case}"));
            let (code, err, took) = run_limited(algo, &cfg, &out);
            let what = format!("{algo} case {case} [{}]", changed.join(", "));
            match code {
                Some(0) => {
                    accepted += 1;
                    if !out.join("checkpoint.safetensors").is_file() {
                        failures.push(format!("{what}: rc 0 without a checkpoint"));
                    }
                }
                Some(1) | Some(2) => {
                    refused += 1;
                    if err.contains("panicked") || err.trim().is_empty() {
                        failures.push(format!("{what}: {}", err.trim()));
                    }
                    // Numbers are shown short (1e308, not 309 digits), but for the file's quoted text.
                    if longest_digit_run(&err) > 24 {
                        failures.push(format!("{what}: a number in full: {}", err.trim()));
                    }
                    if out.exists() {
                        failures.push(format!("{what}: refused but left {}", out.display()));
                    }
                }
                other => failures.push(format!(
                    "{what}: exit {other:?} after {:.0} s: {}",
                    took.as_secs_f64(),
                    err.lines().rev().take(3).collect::<Vec<_>>().join(" | ")
                )),
            }
            let _ = std::fs::remove_dir_all(&out);
        }
    }
    eprintln!(
        "{accepted} accepted, {refused} refused, {} failures",
        failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(refused > 0 && accepted > 0, "the cases test both sides");
}
