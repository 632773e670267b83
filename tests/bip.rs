//! End to end: `hrigym train bip` collects oracle demonstrations into a run folder (primitive,
//! plots, demonstration list), a stopped and resumed run equals a straight one, and the `bip`
//! and `ebip` policies run from it in an env built with `privileged = false`; the mistakes a
//! user can make (no run, a run of the other task, a privileged env) are clear errors.

mod common;

use std::path::Path;

use common::{fails, hrigym, ok, s};

fn train(task: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut v = vec![
        "train",
        "bip",
        "--task",
        task,
        "--episodes",
        "8",
        "--out",
        s(out),
    ];
    v.extend_from_slice(extra);
    hrigym(&v)
}

#[test]
fn a_bip_run_drives_both_policies_without_ground_truth() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("r2h");
    ok(&train("handover-r2h", &run, &[]));
    for f in [
        "config.toml",
        "checkpoint.safetensors",
        "metrics.jsonl",
        "demonstrations.csv",
        "plots/primitive.png",
    ] {
        assert!(run.join(f).is_file(), "{f} missing");
    }
    let demos = std::fs::read_to_string(run.join("demonstrations.csv")).unwrap();
    assert!(demos.lines().count() >= 4, "{demos}");
    let metrics = std::fs::read_to_string(run.join("metrics.jsonl")).unwrap();
    let last: serde_json::Value = serde_json::from_str(metrics.lines().last().unwrap()).unwrap();
    let prior = last["val/handover_error_0"].as_f64().unwrap();
    let half = last["val/handover_error_50"].as_f64().unwrap();
    // Conditioning on half of the human's reach narrows the handover point: the error falls.
    assert!(
        prior.is_finite() && half.is_finite() && half > 0.0 && half < prior,
        "{last}"
    );

    // The named policies on the run, and the run as a policy (bip).
    let out = ok(&hrigym(&[
        "eval-controllers",
        "--task",
        "handover-r2h",
        "--controller",
        "bip",
        "--controller",
        "ebip",
        "--controller",
        "kalman-ca",
        "--policy-run",
        s(&run),
        "--policy",
        s(&run),
        "--episodes",
        "2",
        "--seed",
        "1000",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v.as_array().unwrap();
    assert_eq!(rows.len(), 4, "{out}");
    for r in rows {
        let rate = r["success_rate"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&rate), "{r}");
        assert_eq!(r["episodes"].as_u64(), Some(2));
    }
    // The run folder as a policy is the EKF variant: same episodes, same numbers.
    assert_eq!(rows[0]["success_rate"], rows[3]["success_rate"]);
    assert_eq!(rows[0]["jerk"], rows[3]["jerk"]);
    // With --out, the prediction error against time to contact is written for policies that
    // predict a handover point (when an episode succeeded).
    let out_dir = tmp.path().join("eval");
    ok(&hrigym(&[
        "eval-controllers",
        "--task",
        "handover-r2h",
        "--controller",
        "oracle",
        "--controller",
        "ebip",
        "--policy-run",
        s(&run),
        "--episodes",
        "3",
        "--seed",
        "1000",
        "--out",
        s(&out_dir),
    ]));
    let report = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(report.contains("| ebip |"), "{report}");
    let csv = std::fs::read_to_string(out_dir.join("prediction_error.csv"))
        .expect("ebip succeeded in one of the 3 episodes, so its prediction error is written");
    assert!(
        csv.starts_with("method,time_to_contact_s,error_cm,samples\n"),
        "{csv}"
    );
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            assert!(l.starts_with("ebip,"), "{csv}");
            l.split(',').skip(1).map(|x| x.parse().unwrap()).collect()
        })
        .collect();
    assert!(!rows.is_empty(), "{csv}");
    for r in &rows {
        assert!(
            r[0].is_finite() && r[1].is_finite() && r[1] >= 0.0 && r[2] >= 1.0,
            "{r:?}"
        );
    }
    assert!(out_dir.join("prediction_error.png").is_file());
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--controller",
            "kalman-ca",
        ]),
        &["--policy-run"],
    );

    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--controller",
            "bip",
        ]),
        &["--policy-run"],
    );
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-h2r",
            "--controller",
            "ebip",
            "--policy-run",
            s(&run),
        ]),
        &["learned primitives for handover-r2h"],
    );
    // Only a Gaussian policy (ppo, trpo) can act with sampled actions.
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--policy",
            s(&run),
            "--sample",
            "--episodes",
            "1",
        ]),
        &["sample", "only ppo and trpo", "'bip'"],
    );
    let cfg = tmp.path().join("privileged.toml");
    std::fs::write(&cfg, "privileged = true\n").unwrap();
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--controller",
            "bip",
            "--policy-run",
            s(&run),
            "--config",
            s(&cfg),
        ]),
        &["privileged = false"],
    );
}

#[test]
fn a_stopped_and_resumed_bip_run_equals_a_straight_run() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    ok(&train("handover-h2r", &a, &[]));
    ok(&train("handover-h2r", &b, &["--stop-after", "3"]));
    ok(&hrigym(&["train", "bip", "--resume", s(&b)]));
    for f in [
        "checkpoint.safetensors",
        "metrics.jsonl",
        "demonstrations.csv",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
    fails(
        &hrigym(&[
            "train",
            "bip",
            "--task",
            "telemanip",
            "--out",
            s(&tmp.path().join("t")),
        ]),
        &["bip learns handover-h2r or handover-r2h"],
    );
}

#[test]
fn the_old_name_fbip_is_refused_with_the_new_one() {
    let tmp = tempfile::tempdir().unwrap();
    let renamed = "'fbip' was renamed 'bip'";
    fails(
        &hrigym(&["train", "fbip", "--out", s(&tmp.path().join("x"))]),
        &[renamed],
    );
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--controller",
            "fbip",
            "--episodes",
            "1",
        ]),
        &[renamed, "ebip"],
    );
    // A run folder written under the old name says so too.
    let old = tmp.path().join("old");
    std::fs::create_dir_all(&old).unwrap();
    std::fs::write(
        old.join("config.toml"),
        "algo = \"fbip\"\n[run]\n[learner]\n",
    )
    .unwrap();
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "handover-r2h",
            "--policy",
            s(&old),
            "--episodes",
            "1",
        ]),
        &[renamed],
    );
}

/// The observation-only EKF policy does what it was built for: from 24 oracle demonstrations
/// it hands over far more often than the reactive controller, and touches the human less, on
/// 20 seeds outside the demonstrations (docs/algorithms/bip.md's headline with 100 seeds and
/// the default run).
#[test]
fn ebip_beats_the_reactive_controller_on_unseen_seeds() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("r2h");
    ok(&hrigym(&[
        "train",
        "bip",
        "--task",
        "handover-r2h",
        "--episodes",
        "24",
        "--out",
        s(&run),
    ]));
    let out = ok(&hrigym(&[
        "eval-controllers",
        "--task",
        "handover-r2h",
        "--controller",
        "reactive",
        "--controller",
        "ebip",
        "--policy-run",
        s(&run),
        "--episodes",
        "20",
        "--seed",
        "1000",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let (reactive, ebip) = (&v[0], &v[1]);
    assert_eq!(ebip["controller"], "ebip");
    let rate = |r: &serde_json::Value, k: &str| r[k].as_f64().unwrap();
    assert!(
        rate(ebip, "success_rate") >= rate(reactive, "success_rate") + 0.25,
        "{out}"
    );
    assert!(rate(ebip, "contact") < rate(reactive, "contact"), "{out}");
}
