//! End to end: `hrigym train ppo` makes a run folder whose policy `eval-controllers` and `render`
//! use; a resumed run equals a straight one; mistakes are clear errors.

mod common;

use common::{fails, hrigym, ok, s};
use std::path::Path;
use std::process::Output;

/// `hrigym train ppo --task TASK --config CFG --out OUT`.
fn train(task: &str, cfg: &Path, out: &Path) -> Output {
    hrigym(&[
        "train",
        "ppo",
        "--task",
        task,
        "--config",
        s(cfg),
        "--out",
        s(out),
    ])
}

#[test]
fn train_ppo_makes_a_policy_that_the_commands_use() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(
        &cfg,
        "[run]\ncheckpoint_every = 1\neval_every = 0\n[learner]\nn_envs = 2\ntotal_steps = 800\neval_episodes = 1\nhidden = [16]\nn_steps = 200\n[learner.update]\nbatch_size = 100\nn_epochs = 2\n",
    )
    .unwrap();
    let run = tmp.path().join("ppo");
    let out = ok(&train("handover-r2h", &cfg, &run));
    assert!(out.contains("finished at iteration 2/2"), "{out}");
    // Where the wall time went: every part named, the shares adding up to the whole.
    let line = out
        .lines()
        .find_map(|l| l.strip_prefix("wall time of rollouts and updates: "))
        .unwrap_or_else(|| panic!("no time shares: {out}"));
    let shares: Vec<(String, f64)> = line
        .split(", ")
        .map(|p| {
            let (name, pct) = p.rsplit_once(' ').unwrap().0.rsplit_once(' ').unwrap();
            (name.to_string(), pct.parse::<f64>().unwrap())
        })
        .collect();
    let names: Vec<&str> = shares.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["envs", "policy", "teachers", "bookkeeping", "update"],
        "{line}"
    );
    let total: f64 = shares.iter().map(|(_, v)| v).sum();
    assert!((total - 100.0).abs() < 0.6, "{line}");
    assert!(shares[0].1 > 0.0 && shares[4].1 > 0.0, "{line}");
    // The training rate against the vector env's own: their ratio is the envs' share.
    let rates = out
        .lines()
        .find_map(|l| l.strip_prefix("env steps per second: "))
        .unwrap_or_else(|| panic!("no rates: {out}"));
    let nums: Vec<f64> = rates
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|w| w.parse().ok())
        .collect();
    assert!(nums[0] > 0.0 && nums[0] < nums[1], "{rates}");
    assert!(
        (nums[2] - shares[0].1).abs() < 0.11,
        "{rates} against {line}"
    );
    for f in [
        "config.toml",
        "metrics.jsonl",
        "checkpoint.safetensors",
        "tb",
    ] {
        assert!(run.join(f).exists(), "{f} missing");
    }
    // eval-controllers on a run's policy, seeds from 1000, with `extra` arguments.
    let eval_of = |policy: &Path, extra: &[&str]| {
        let mut a = vec![
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--policy",
            s(policy),
            "--seed",
            "1000",
        ];
        a.extend_from_slice(extra);
        ok(&hrigym(&a))
    };
    let eval = |extra: &[&str]| eval_of(&run, extra);
    // eval_every = 0: the one evaluation, after the last iteration, is the best, and its
    // folder scores as the run does.
    assert!(out.contains("best evaluation: iteration 2,"), "{out}");
    // The invocation's wall time, in seconds, for the iterations it trained.
    let wall = out
        .lines()
        .find_map(|l| l.strip_prefix("wall time: "))
        .and_then(|l| l.strip_suffix(" s for the 2 iterations of this invocation"))
        .unwrap_or_else(|| panic!("no wall time line: {out}"));
    assert!(wall.parse::<f64>().is_ok_and(|w| w >= 0.0), "{wall}");
    let score = |policy: &Path| -> serde_json::Value {
        let text = eval_of(policy, &["--episodes", "1", "--json"]);
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        v[0]["controller"] = serde_json::Value::Null;
        v
    };
    assert_eq!(score(&run.join("best")), score(&run));
    let table = eval(&["--episodes", "1"]);
    assert!(table.contains(&format!("| {} |", run.display())), "{table}");
    // --sample: the Gaussian's draws, seeded by the episode: the same seeds give the same
    // episodes, which differ from the mean's.
    let eval_json = |extra: &[&str]| -> serde_json::Value {
        let mut a = vec!["--episodes", "2", "--json"];
        a.extend_from_slice(extra);
        serde_json::from_str(&eval(&a)).unwrap()
    };
    let sampled = eval_json(&["--sample"]);
    assert_eq!(
        sampled[0]["controller"].as_str(),
        Some(format!("{} (sampled)", run.display()).as_str()),
        "{sampled}"
    );
    assert_eq!(sampled, eval_json(&["--sample"]));
    let mean = eval_json(&[]);
    assert_ne!(sampled[0]["jerk"], mean[0]["jerk"], "{sampled} {mean}");
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--controller",
            "reactive",
            "--sample",
            "--episodes",
            "1",
        ]),
        &["--sample", "--policy"],
    );
    // render of the run's policy on seed 1000 into `video`, with `extra` arguments.
    let render = |video: &Path, extra: &[&str]| {
        let mut a = vec![
            "render",
            "--task",
            "handover-r2h",
            "--policy",
            s(&run),
            "--seed",
            "1000",
            "--width",
            "160",
            "--height",
            "120",
            "--out",
            s(video),
        ];
        a.extend_from_slice(extra);
        ok(&hrigym(&a))
    };
    let video = tmp.path().join("ppo.mp4");
    render(&video, &["--overlay"]);
    assert!(video.is_file());
    // render --sample shows the episode eval-controllers --sample scores on that seed.
    let one: serde_json::Value =
        serde_json::from_str(&eval(&["--episodes", "1", "--json", "--sample"])).unwrap();
    let end = if one[0]["success_rate"].as_f64() == Some(1.0) {
        "success"
    } else {
        ["contact", "drop", "timeout", "diverged"]
            .into_iter()
            .zip([
                "failure: human contact",
                "failure: drop",
                "failure: timeout",
                "failure: diverged",
            ])
            .find(|(k, _)| one[0][*k].as_f64() == Some(1.0))
            .map(|(_, v)| v)
            .expect("one episode ends one way")
    };
    let sampled_video = tmp.path().join("sampled.mp4");
    let printed = render(&sampled_video, &["--sample"]);
    assert!(
        printed.contains("(sampled), seed 1000: ") && printed.contains(end),
        "{printed} {one}"
    );
    assert!(sampled_video.is_file());
    fails(
        &hrigym(&[
            "render",
            "--task",
            "handover-r2h",
            "--sample",
            "--out",
            s(&tmp.path().join("no.mp4")),
        ]),
        &["--sample", "--policy"],
    );

    // Resumed after one iteration: the same metrics.
    let half = tmp.path().join("half");
    ok(&hrigym(&[
        "train",
        "ppo",
        "--task",
        "handover-r2h",
        "--config",
        s(&cfg),
        "--out",
        s(&half),
        "--stop-after",
        "1",
    ]));
    ok(&hrigym(&["train", "ppo", "--resume", s(&half)]));
    assert_eq!(
        std::fs::read_to_string(run.join("metrics.jsonl")).unwrap(),
        std::fs::read_to_string(half.join("metrics.jsonl")).unwrap()
    );

    fails(
        &hrigym(&["train", "ppo", "--out", s(&tmp.path().join("x"))]),
        &["learner.task", "--task"],
    );
    fails(
        &hrigym(&[
            "train",
            "ppo",
            "--task",
            "handover-r2h",
            "--dataset",
            s(tmp.path()),
            "--out",
            s(&tmp.path().join("y")),
        ]),
        &["--dataset"],
    );
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "telemanip",
            "--policy",
            s(&run),
            "--episodes",
            "1",
        ]),
        &["trained on handover-r2h, not telemanip"],
    );
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "[learner.update]\nn_epochz = 3\n").unwrap();
    fails(
        &train("handover-r2h", &bad, &tmp.path().join("z")),
        &["n_epochz"],
    );
    let tele = tmp.path().join("tele.toml");
    std::fs::write(&tele, "[learner.task_overrides]\nreward = \"distance\"\n").unwrap();
    fails(
        &train("telemanip", &tele, &tmp.path().join("t")),
        &["learner.task_overrides", "unknown field `reward`"],
    );

    // An oracle diagnostic trains on the privileged observation and is scored by its own
    // evaluation episodes only: no command drives a robot with it.
    let oracle_cfg = tmp.path().join("oracle.toml");
    let tiny = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(
        &oracle_cfg,
        tiny.replace("[learner]\n", "[learner]\nprivileged = true\n")
            .replace("eval_every = 0", "eval_every = 1"),
    )
    .unwrap();
    let oracle = tmp.path().join("oracle");
    ok(&train("handover-r2h", &oracle_cfg, &oracle));
    let metrics = std::fs::read_to_string(oracle.join("metrics.jsonl")).unwrap();
    assert!(metrics.contains("eval/success_rate"), "{metrics}");
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--policy",
            s(&oracle),
            "--episodes",
            "1",
        ]),
        &["oracle diagnostic", "config.toml"],
    );
}
