//! Sizes and rates out of range are refused by name before anything is allocated or any run
//! folder is made: no panic inside libtorch, no stack overflow, no NaN training (issue 44's
//! items 1 and 2).

mod common;
use common::{fails, generate, generate_telemanip, hrigym, s};

/// `train ALGO` with config `text` (plus `extra` flags) must fail naming `field`, leave no run
/// folder and not panic.
fn refused(dir: &std::path::Path, algo: &str, extra: &[&str], text: &str, field: &str) {
    let cfg = dir.join(format!("{algo}-{}.toml", field.replace('.', "_")));
    std::fs::write(&cfg, text).unwrap();
    let out = dir.join(format!("run-{algo}-{}", field.replace('.', "_")));
    let mut args = vec!["train", algo, "--config", s(&cfg), "--out", s(&out)];
    args.extend_from_slice(extra);
    fails(&hrigym(&args), &[field]);
    assert!(!out.exists(), "{algo} {field}: a run folder was left");
}

#[test]
fn sizes_and_rates_out_of_range_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let grasp = tmp.path().join("grasp");
    generate("grasp", 2, 1, &grasp);
    let d = ["--dataset", s(&grasp)];
    for (text, field) in [
        ("[learner.model]\nhidden = 0\n", "learner.model.hidden"),
        (
            "[learner.model]\nhidden = 1000000000\n",
            "learner.model.hidden",
        ),
        ("[learner.model]\nlr = nan\n", "learner.model.lr"),
        ("[learner.model]\nlr = inf\n", "learner.model.lr"),
        ("[learner.model]\nlr = -1.0\n", "learner.model.lr"),
        (
            "[learner.model]\nhoming_fraction = 5.0\n",
            "learner.model.homing_fraction",
        ),
        ("[run]\ntorch_threads = 5000\n", "run.torch_threads"),
    ] {
        refused(tmp.path(), "phase-ann", &d, text, field);
    }
    let tele = tmp.path().join("tele");
    generate_telemanip(1, &tele);
    let t = ["--data", s(&tele), "--model", "lstm"];
    for (text, field) in [
        ("[learner.model.lstm]\nhidden = 100000000\n", "lstm.hidden"),
        ("[learner.adam]\nlr = nan\n", "learner.adam.lr"),
        ("[learner.adam]\nbeta1 = 2.0\n", "learner.adam.beta1"),
        ("[learner.adam]\neps = -1.0\n", "learner.adam.eps"),
    ] {
        refused(tmp.path(), "intent", &t, text, field);
    }
    let p = ["--task", "handover-r2h"];
    for (text, field) in [
        ("[learner]\nhidden = [1000000000]\n", "learner.hidden"),
        ("[learner]\nn_envs = 100000\n", "learner.n_envs"),
        (
            "[learner.update]\nlearning_rate = nan\n",
            "learner.update.learning_rate",
        ),
    ] {
        refused(tmp.path(), "ppo", &p, text, field);
    }
    refused(
        tmp.path(),
        "medirl",
        &d,
        "[learner.medirl]\nhidden = [0]\n",
        "learner.medirl.hidden",
    );
}

/// Item 7 and 11: work sizes without a bound are refused before any work, each naming what was
/// too big; seeds do not wrap; a benchmark with no steps is an error, not a NaN ratio.
#[test]
fn unbounded_work_and_wrapping_seeds_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("data");
    let o = s(&out);
    for (args, needles) in [
        (
            vec![
                "data",
                "generate",
                "--kind",
                "telemanip",
                "--operators",
                "1000000000",
                "--episodes",
                "1000000000",
                "--out",
                o,
            ],
            vec!["episodes", "more than 4000000 steps"],
        ),
        (
            vec![
                "data",
                "generate",
                "--kind",
                "telemanip",
                "--operators",
                "100000",
                "--episodes",
                "1000",
                "--out",
                o,
            ],
            vec!["more than 4000000 steps"],
        ),
        (
            vec!["render", "--seconds", "1e9", "--out", o],
            vec!["--seconds must be in (0, 600]"],
        ),
        (
            vec!["render", "--fps", "100000", "--out", o],
            vec!["--fps must be in 1..=240"],
        ),
        (
            vec![
                "render",
                "--motion",
                "grasp",
                "--participant",
                "1000000",
                "--out",
                o,
            ],
            vec!["--participant must be below 8"],
        ),
        (
            vec![
                "eval-controllers",
                "--task",
                "handover-h2r",
                "--episodes",
                "1000000000",
            ],
            vec!["--episodes must be in 1..=100000"],
        ),
        (
            vec![
                "eval-controllers",
                "--task",
                "handover-h2r",
                "--seed",
                "18446744073709551614",
                "--episodes",
                "3",
            ],
            vec!["seeds do not wrap"],
        ),
        (
            vec!["bench", "physics", "--steps", "0"],
            vec!["--steps must be in 1..=10000000"],
        ),
    ] {
        fails(&hrigym(&args), &needles);
        assert!(!out.exists(), "{args:?}: output left");
    }
}

/// Started in a working folder that has been deleted, every subcommand says so and exits 1
/// (libtorch's oneMKL would abort while the libraries load: `src/preflight.rs`).
#[test]
fn a_deleted_working_folder_is_named_not_an_abort_in_onemkl() {
    let tmp = tempfile::tempdir().unwrap();
    let gone = tmp.path().join("gone");
    std::fs::create_dir(&gone).unwrap();
    for args in [
        &["--version"][..],
        &["tables"],
        &["eval-controllers", "--task", "telemanip"],
    ] {
        let o = std::process::Command::new("sh")
            .args([
                "-c",
                "cd \"$1\" && rmdir \"$1\" && shift && exec \"$@\"",
                "sh",
            ])
            .arg(&gone)
            .arg(env!("CARGO_BIN_EXE_hrigym"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(
            err.contains("the working folder no longer exists"),
            "{args:?}: {err}"
        );
        assert!(!err.contains("oneMKL"), "{err}");
        std::fs::create_dir(&gone).unwrap();
    }
}
