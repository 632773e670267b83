//! End to end: `hrigym train medirl|smeirl` write complete run folders (metrics, reward and
//! value maps); a MEDIRL run stopped and resumed equals a straight run byte for byte, the
//! straight one on 2 rayon threads and the stopped and resumed one on 1;
//! `eval-predictors --checkpoint` scores saved runs (smeirl, medirl, medirl-gaze beside the
//! baselines); bad inputs are clear errors.

mod common;

use std::path::Path;

use common::{fails, generate, hrigym, ok, s};

fn train(algo: &str, args: &[&str]) -> std::process::Output {
    let mut v = vec!["train", algo];
    v.extend_from_slice(args);
    hrigym(&v)
}

/// [`train`] on `threads` rayon threads.
fn train_on(threads: usize, algo: &str, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_hrigym"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("RAYON_NUM_THREADS", threads.to_string())
        .arg("train")
        .arg(algo)
        .args(args)
        .output()
        .expect("the hrigym binary runs")
}

/// The methods `eval-predictors --task reach` reports with `runs` as checkpoints, with their
/// accuracy at 50 / 70 / 90 % observed.
fn scored(data: &Path, rep: &Path, runs: &[&Path]) -> Vec<(String, Vec<f64>)> {
    let mut args = vec![
        "eval-predictors",
        "--task",
        "reach",
        "--dataset",
        s(data),
        "--out",
        s(rep),
        "--json",
    ];
    for r in runs {
        args.extend(["--checkpoint", s(r)]);
    }
    let out = hrigym(&args);
    ok(&out);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    json.as_array()
        .unwrap()
        .iter()
        .map(|r| {
            let acc = r["at"]
                .as_array()
                .unwrap()
                .iter()
                .map(|a| a["accuracy"].as_f64().unwrap())
                .collect();
            (r["method"].as_str().unwrap().to_string(), acc)
        })
        .collect()
}

#[test]
fn irl_runs_resume_exactly_and_are_scored_from_their_checkpoints() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("grasp");
    generate("grasp", 6, 2, &data);
    let cfg = tmp.path().join("cfg.toml");
    std::fs::write(
        &cfg,
        "[run]\ncheckpoint_every = 3\neval_every = 4\n[learner]\niterations = 8\n",
    )
    .unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let common = ["--config", s(&cfg), "--dataset", s(&data), "--seed", "2"];
    let mut args = common.to_vec();
    args.extend(["--out", s(&a)]);
    let out = ok(&train_on(2, "medirl", &args));
    assert!(out.contains("iteration 8/8"), "{out}");
    let mut args = common.to_vec();
    args.extend(["--out", s(&b), "--stop-after", "5"]);
    ok(&train_on(1, "medirl", &args));
    ok(&train_on(1, "medirl", &["--resume", s(&b)]));
    for f in ["metrics.jsonl", "checkpoint.safetensors", "config.toml"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(a.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let nll = |i: usize| lines[i]["train/nll"].as_f64().unwrap();
    assert!(nll(7) < nll(0), "the NLL falls: {} -> {}", nll(0), nll(7));
    assert!(lines[3]["val/accuracy_50"].is_number() && lines[0]["train/svf_l1"].is_number());
    assert!(lines[0]["train/vi_sweeps"].as_f64().unwrap() >= 1.0);
    for f in [
        "reward_goal_0.png",
        "value_goal_2.png",
        "train_nll.png",
        "train_svf_l1.png",
    ] {
        assert!(a.join("plots").join(f).is_file(), "{f}");
    }
    // SMEIRL through the same machinery.
    let c = tmp.path().join("sm");
    let mut args = common.to_vec();
    args.extend(["--out", s(&c)]);
    ok(&train("smeirl", &args));
    let first: serde_json::Value = serde_json::from_str(
        std::fs::read_to_string(c.join("metrics.jsonl"))
            .unwrap()
            .lines()
            .next()
            .unwrap(),
    )
    .unwrap();
    assert!(first["train/w_distance"].is_number() && first["train/loss"].is_number());
    // Scored from the checkpoints: the three IRL methods appear beside the baselines.
    let rep = tmp.path().join("rep");
    let methods = scored(&data, &rep, &[&a, &c]);
    for m in ["kalman-ca", "smeirl", "medirl", "medirl-gaze"] {
        assert!(
            methods.iter().any(|(x, _)| x == m),
            "{m} missing from {methods:?}"
        );
    }
    // The loaded MEDIRL reward names the goal of most reaches by 90 % (chance: 1/3); every
    // accuracy is a share. (SMEIRL after 8 iterations is not asserted on: it needs more.)
    for (m, acc) in &methods {
        assert!(
            acc.len() == 3 && acc.iter().all(|a| (0.0..=1.0).contains(a)),
            "{m}: {acc:?}"
        );
    }
    for m in ["medirl", "medirl-gaze"] {
        let acc = &methods.iter().find(|(x, _)| x == m).unwrap().1;
        assert!(acc[2] > 0.6, "{m} loaded from its run: {acc:?}");
    }
    let md = std::fs::read_to_string(rep.join("report.md")).unwrap();
    assert!(
        md.contains("RMSE @0.1 s") && md.contains("RMSE @0.3 s"),
        "{md}"
    );
    assert!(
        md.contains(&format!(
            "The MEDIRL reward was loaded from run `{}`",
            a.display()
        )),
        "{md}"
    );
    // A variant run is scored beside the study's definition under its own name; two runs of
    // one variant are refused (their predictors would share a name).
    let corridor = tmp.path().join("corridor");
    let variant_cfg = tmp.path().join("corridor.toml");
    let shipped = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/configs/medirl_corridor.toml"),
    )
    .unwrap();
    std::fs::write(
        &variant_cfg,
        format!("{shipped}\n[run]\ncheckpoint_every = 3\n[learner]\niterations = 8\n"),
    )
    .unwrap();
    ok(&train(
        "medirl",
        &[
            "--config",
            s(&variant_cfg),
            "--dataset",
            s(&data),
            "--out",
            s(&corridor),
        ],
    ));
    let both = scored(&data, &tmp.path().join("rep_variants"), &[&a, &corridor]);
    for m in [
        "medirl",
        "medirl-gaze",
        "medirl-density-capped-mix",
        "medirl-density-capped-mix-gaze",
    ] {
        assert!(
            both.iter().any(|(x, _)| x == m),
            "{m} missing from {both:?}"
        );
    }
    let twice = hrigym(&[
        "eval-predictors",
        "--task",
        "reach",
        "--dataset",
        s(&data),
        "--out",
        s(&tmp.path().join("rep_twice")),
        "--checkpoint",
        s(&a),
        "--checkpoint",
        s(&b),
    ]);
    fails(&twice, &["two predictors are called medirl"]);
    // The run's goal inference drawn over a synthetic reach (and refused without its flags).
    let video = tmp.path().join("irl.mp4");
    let render = |extra: &[&str]| {
        let mut v = vec![
            "render",
            "--motion",
            "grasp",
            "--goal",
            "2",
            "--participant",
            "5",
            "--seconds",
            "0.5",
            "--fps",
            "10",
            "--width",
            "160",
            "--height",
            "120",
            "--out",
            s(&video),
        ];
        v.extend_from_slice(extra);
        hrigym(&v)
    };
    let out = ok(&render(&["--overlay", "--irl", s(&a), "--gaze"]));
    assert!(out.contains("5 frames") && video.is_file(), "{out}");
    fails(
        &render(&["--irl", s(&a)]),
        &["--irl draws over a grasp motion"],
    );
    fails(
        &render(&["--overlay"]),
        &["--overlay on a motion needs", "--irl RUN"],
    );
    fails(
        &render(&["--overlay", "--irl", s(&tmp.path().join("nope"))]),
        &["--irl", "is not a run folder"],
    );
    // A dataset written before gaze existed (no gaze/) still loads; medirl-gaze then drops out.
    std::fs::remove_dir_all(data.join("gaze")).unwrap();
    let methods = scored(&data, &tmp.path().join("rep_nogaze"), &[&a, &c]);
    assert!(
        methods.iter().any(|(m, _)| m == "medirl")
            && !methods.iter().any(|(m, _)| m == "medirl-gaze"),
        "{methods:?}"
    );
    // Bad inputs.
    fails(
        &train("medirl", &["--out", s(&tmp.path().join("x"))]),
        &["learner.dataset", "medirl needs a reach dataset"],
    );
    let walk = tmp.path().join("walk");
    generate("walk", 3, 1, &walk);
    fails(
        &train(
            "medirl",
            &["--dataset", s(&walk), "--out", s(&tmp.path().join("y"))],
        ),
        &["manifest.csv"],
    );
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "[learner.grid]\nresolution = 0.5\n").unwrap();
    fails(
        &train(
            "medirl",
            &[
                "--config",
                s(&bad),
                "--dataset",
                s(&data),
                "--out",
                s(&tmp.path().join("z")),
            ],
        ),
        &["grid.resolution", "puts goals"],
    );
    fails(
        &hrigym(&[
            "eval-predictors",
            "--task",
            "walk",
            "--dataset",
            s(&walk),
            "--out",
            s(&tmp.path().join("w")),
            "--checkpoint",
            s(&a),
        ]),
        &["a medirl run predicts reach, not walk"],
    );
}
