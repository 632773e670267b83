//! `hrigym train bc|dagger` and `train ppo --init` from the command line: a dagger run's student
//! drives `eval-controllers` and the benchmark's handover suite, `--teacher` picks the labelling
//! controller, and misplaced or contradicting settings are refused by name with nothing written.

mod common;

use common::{fails, hrigym, ok, s};

const TINY: &str = "[run]\ncheckpoint_every = 1\neval_every = 0\n[learner]\nn_envs = 2\niterations = 2\nepisodes = 2\nepochs = 1\nhidden = [16]\neval_episodes = 1\n";

#[test]
fn a_dagger_student_drives_eval_controllers_and_bad_settings_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(&cfg, TINY).unwrap();
    let run = tmp.path().join("dagger");
    ok(&hrigym(&[
        "train",
        "dagger",
        "--task",
        "handover-r2h",
        "--config",
        s(&cfg),
        "--out",
        s(&run),
    ]));
    for f in ["config.toml", "metrics.jsonl", "checkpoint.safetensors"] {
        assert!(run.join(f).is_file(), "{f}");
    }
    let saved = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(saved.contains("[learner.schedule]") && saved.contains("teacher = \"oracle\""));
    let json = ok(&hrigym(&[
        "eval-controllers",
        "--task",
        "handover-r2h",
        "--policy",
        s(&run),
        "--episodes",
        "1",
        "--seed",
        "1000",
        "--json",
    ]));
    let rows: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(rows[0]["episodes"], 1, "{json}");
    // The benchmark's handover suite runs it beside the controllers, scoring what
    // eval-controllers scores on the suite's level and seeds.
    let board = tmp.path().join("board");
    ok(&hrigym(&[
        "benchmark",
        "--suite",
        "handover",
        "--episodes",
        "1",
        "--resamples",
        "100",
        "--policy",
        s(&run),
        "--out",
        s(&board),
    ]));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(board.join("leaderboard.json")).unwrap())
            .unwrap();
    let method = format!("handover-r2h {}", run.display());
    let row = json[0]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["method"] == method.as_str())
        .unwrap_or_else(|| panic!("no row {method}: {json}"));
    let study = tmp.path().join("study.toml");
    std::fs::write(&study, "level = \"study\"\n").unwrap();
    let want = ok(&hrigym(&[
        "eval-controllers",
        "--task",
        "handover-r2h",
        "--config",
        s(&study),
        "--policy",
        s(&run),
        "--episodes",
        "1",
        "--seed",
        "43000",
        "--json",
    ]));
    let want: serde_json::Value = serde_json::from_str(&want).unwrap();
    assert_eq!(
        row["metrics"][0]["value"].as_f64(),
        want[0]["success_rate"].as_f64(),
        "{row} {want}"
    );
    fails(
        &hrigym(&[
            "benchmark",
            "--suite",
            "walk",
            "--policy",
            s(&run),
            "--out",
            s(&tmp.path().join("walk")),
        ]),
        &["--policy runs in the handover suite"],
    );
    assert!(!tmp.path().join("walk").exists());
    // --init belongs to ppo and trpo; a missing run, and a run of another task, are named.
    let other = tmp.path().join("o");
    fails(
        &hrigym(&[
            "train",
            "bc",
            "--task",
            "handover-r2h",
            "--init",
            s(&run),
            "--out",
            s(&other),
        ]),
        &["--init is a ppo and trpo setting; bc has none"],
    );
    fails(
        &hrigym(&[
            "train",
            "ppo",
            "--task",
            "handover-r2h",
            "--init",
            "no/such/run",
            "--out",
            s(&other),
        ]),
        &["no/such/run", "--init: cannot open the run"],
    );
    fails(
        &hrigym(&[
            "train",
            "ppo",
            "--task",
            "handover-h2r",
            "--init",
            s(&run),
            "--out",
            s(&other),
        ]),
        &["learner.init", "trained on handover-r2h, not handover-h2r"],
    );
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "[learner.schedule]\nbeta = 2.0\n").unwrap();
    fails(
        &hrigym(&[
            "train",
            "dagger",
            "--task",
            "handover-r2h",
            "--config",
            s(&bad),
            "--out",
            s(&other),
        ]),
        &["learner.schedule.beta", "expected in [0, 1]"],
    );
    // bc has no schedule to set.
    fails(
        &hrigym(&[
            "train",
            "bc",
            "--task",
            "handover-r2h",
            "--config",
            s(&bad),
            "--out",
            s(&other),
        ]),
        &["bad.toml", "line 2", "unknown field `beta`"],
    );
    // --teacher names the labelling controller: one the task lacks is named with the valid ones,
    // and it belongs to bc and dagger.
    fails(
        &hrigym(&[
            "train",
            "dagger",
            "--task",
            "handover-r2h",
            "--teacher",
            "oracle-lead",
            "--config",
            s(&cfg),
            "--out",
            s(&other),
        ]),
        &["learner.teacher", "oracle-lead", "oracle, reactive"],
    );
    fails(
        &hrigym(&[
            "train",
            "ppo",
            "--task",
            "telemanip",
            "--teacher",
            "oracle-lead",
            "--out",
            s(&other),
        ]),
        &["--teacher is a bc and dagger setting; ppo has none"],
    );
    assert!(!other.exists(), "a refused run leaves nothing");
}

#[test]
fn a_telemanip_student_learns_from_the_lead_teacher_given_by_flag() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("tiny.toml");
    // Enough epochs for the loss to move on two iterations of two episodes.
    std::fs::write(&cfg, TINY.replace("epochs = 1", "epochs = 30")).unwrap();
    let run = tmp.path().join("tele");
    ok(&hrigym(&[
        "train",
        "bc",
        "--task",
        "telemanip",
        "--teacher",
        "oracle-lead",
        "--config",
        s(&cfg),
        "--out",
        s(&run),
    ]));
    let saved = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(saved.contains("teacher = \"oracle-lead\""), "{saved}");
    let metrics = std::fs::read_to_string(run.join("metrics.jsonl")).unwrap();
    let row = |l: &str| serde_json::from_str::<serde_json::Value>(l).unwrap();
    let (first, now) = (
        row(metrics.lines().next().unwrap())["train/loss_first"]
            .as_f64()
            .unwrap(),
        row(metrics.lines().last().unwrap())["train/loss"]
            .as_f64()
            .unwrap(),
    );
    assert!(now < first, "the student's loss falls: {first} -> {now}");
}
