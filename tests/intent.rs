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
