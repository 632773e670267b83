//! End to end: `hrigym data generate --kind telemanip`, `hrigym train intent`, `hrigym
//! eval-intent` (the paper's table beside ours) and the run's policy in `eval-controllers`;
//! mistakes are clear errors.

mod common;

use common::{fails, generate_telemanip, hrigym, ok, s};

#[test]
fn telemanip_data_trains_an_intent_run_that_drives_the_hand() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("tele");
    let out = generate_telemanip(4, &data);
    assert!(out.contains("wrote 6 episodes"), "{out}");
    for f in [
        "config.toml",
        "manifest.csv",
        "windows_train.npz",
        "episodes/episode_0005.csv",
    ] {
        assert!(data.join(f).is_file(), "{f} missing");
    }
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(&cfg, "[learner]\nepochs = 2\nstride = 4\n").unwrap();
    let run = tmp.path().join("lstm");
    let out = ok(&hrigym(&[
        "train",
        "intent",
        "--model",
        "lstm",
        "--data",
        s(&data),
        "--config",
        s(&cfg),
        "--out",
        s(&run),
    ]));
    assert!(out.contains("finished at iteration 2/2"), "{out}");
    let resolved = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(resolved.contains("kind = \"lstm\""), "{resolved}");

    let table = ok(&hrigym(&["eval-intent", "--run", s(&run)]));
    for needle in [
        "| m | hold | lstm | paper attention | paper LSTM |",
        "| 20 |",
        "Validation operators",
    ] {
        assert!(table.contains(needle), "'{needle}' not in {table}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&ok(&hrigym(&["eval-intent", "--run", s(&run), "--json"]))).unwrap();
    assert_eq!(json["predictors"][1]["test"].as_array().unwrap().len(), 20);
    // Every score is a finite MSE for each lookahead on each split, and the hold baseline (first)
    // loses more the further it must look: its error at m = 20 exceeds that at m = 1.
    let preds = json["predictors"].as_array().unwrap();
    assert_eq!(preds.len(), 2);
    assert_eq!(preds[0]["name"], "hold");
    for p in preds {
        for split in ["train", "validation", "test"] {
            let v: Vec<f64> = p[split]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect();
            assert!(
                v.len() == 20 && v.iter().all(|x| x.is_finite() && *x >= 0.0),
                "{p}"
            );
        }
    }
    let hold: Vec<f64> = preds[0]["test"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(hold[19] > hold[0], "hold: {hold:?}");
    let windows = json["windows"].as_array().unwrap();
    assert!(
        windows.iter().all(|w| w.as_u64().unwrap() > 0),
        "{windows:?}"
    );
    // The printed table is the JSON's numbers: each test row at m = 1, 5, 10, 20 holds hold's
    // and the network's test MSE at that m.
    let test_of = |p: usize, k: usize| preds[p]["test"][k - 1].as_f64().unwrap();
    for k in [1usize, 5, 10, 20] {
        let row = format!("| {k} | {:.3e} | {:.3e} |", test_of(0, k), test_of(1, k));
        assert!(table.contains(&row), "'{row}' not in {table}");
    }

    let out = ok(&hrigym(&[
        "eval-controllers",
        "--task",
        "telemanip",
        "--controller",
        "naive",
        "--controller",
        "predictive-lstm",
        "--policy-run",
        s(&run),
        "--policy",
        s(&run),
        "--episodes",
        "2",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let rows = v.as_array().expect("one summary per controller");
    assert_eq!(rows.len(), 3, "{out}");
    // The named policy and the run as a policy are the same driver: the same episodes.
    assert_eq!(rows[1]["telemanip"], rows[2]["telemanip"], "{out}");
    for r in rows {
        let mse = r["telemanip"]["angle_mse"].as_f64().unwrap();
        assert!(mse.is_finite() && mse > 0.0 && mse < 0.1, "{r}");
    }

    // Mistakes.
    fails(
        &hrigym(&[
            "train",
            "intent",
            "--model",
            "gru",
            "--data",
            s(&data),
            "--out",
            s(&tmp.path().join("x")),
        ]),
        &["--model", "'gru'", "attention or lstm"],
    );
    fails(
        &hrigym(&["train", "intent", "--out", s(&tmp.path().join("y"))]),
        &["learner.data", "--data"],
    );
    fails(
        &hrigym(&[
            "data",
            "generate",
            "--kind",
            "grasp",
            "--operators",
            "3",
            "--out",
            s(&tmp.path().join("z")),
        ]),
        &["--operators", "telemanip"],
    );
    fails(
        &hrigym(&["eval-intent", "--run", s(&data)]),
        &["not a run folder"],
    );
    fails(
        &hrigym(&[
            "eval-controllers",
            "--task",
            "telemanip",
            "--controller",
            "predictive-attention",
            "--policy-run",
            s(&run),
            "--episodes",
            "1",
        ]),
        &["trained the lstm network", "predictive-lstm"],
    );
}

#[test]
fn the_papers_protocol_trains_one_network_per_lookahead_scored_at_its_m() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("tele");
    generate_telemanip(4, &data);
    // The shipped protocol, shortened: fixed epochs, no early stop, the last epoch's weights.
    let shipped = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/configs/intent_paper.toml"),
    )
    .unwrap();
    assert!(shipped.contains("patience = 0") && shipped.contains("keep_best = false"));
    let cfg = tmp.path().join("paper.toml");
    std::fs::write(
        &cfg,
        shipped
            .replace("epochs = 200", "epochs = 2")
            .replace("batch = 16", "batch = 16\nstride = 4"),
    )
    .unwrap();
    let train = |m: &str, out: &std::path::Path| {
        hrigym(&[
            "train",
            "intent",
            "--model",
            "lstm",
            "--data",
            s(&data),
            "--config",
            s(&cfg),
            "--lookahead",
            m,
            "--out",
            s(out),
        ])
    };
    let (m1, m3) = (tmp.path().join("m1"), tmp.path().join("m3"));
    assert!(ok(&train("1", &m1)).contains("finished at iteration 2/2"));
    ok(&train("3", &m3));
    let resolved = std::fs::read_to_string(m3.join("config.toml")).unwrap();
    assert!(resolved.contains("lookahead = 3"), "{resolved}");
    let json: serde_json::Value = serde_json::from_str(&ok(&hrigym(&[
        "eval-intent",
        "--per-m",
        s(&m3),
        "--per-m",
        s(&m1),
        "--json",
    ])))
    .unwrap();
    let group = &json["per_lookahead"][0];
    assert_eq!(group["name"], "lstm per m");
    assert_eq!(group["m"], serde_json::json!([1, 3]));
    // Scored on the windows of the largest lookahead: the hold baseline has 3 values.
    assert_eq!(json["predictors"][0]["test"].as_array().unwrap().len(), 3);
    let test: Vec<f64> = group["test"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(test.iter().all(|v| v.is_finite() && *v > 0.0), "{test:?}");
    let table = ok(&hrigym(&[
        "eval-intent",
        "--per-m",
        s(&m1),
        "--per-m",
        s(&m3),
    ]));
    for needle in [
        "| m | hold | lstm per m | paper attention | paper LSTM |",
        "| 2 |",
    ] {
        assert!(table.contains(needle), "'{needle}' not in {table}");
    }
    // m = 2 has no network of its own: its cell says so.
    let row2 = table.lines().find(|l| l.starts_with("| 2 |")).unwrap();
    assert!(row2.contains(" - |"), "{row2}");
    // Two networks of one m in a group, and --lookahead on another learner, are refused.
    fails(
        &hrigym(&["eval-intent", "--per-m", s(&m1), "--per-m", s(&m1)]),
        &["two networks of lookahead 1"],
    );
    fails(
        &hrigym(&[
            "train",
            "medirl",
            "--lookahead",
            "3",
            "--out",
            s(&tmp.path().join("x")),
        ]),
        &["--lookahead is an intent setting"],
    );
}
