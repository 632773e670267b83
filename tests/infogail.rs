//! `hrigym train infogail` and `hrigym eval-infogail` end to end on a small generated study:
//! the CLI's `--dataset A|B`, `--features` and `--data` reach the run's config, the evaluation
//! writes the paper's tables beside ours, and bad flags are named.

mod common;

use common::{fails, generate, hrigym, ok, s};

#[test]
fn infogail_trains_from_the_cli_and_eval_infogail_reports_the_seed_tables() {
    let tmp = tempfile::tempdir().unwrap();
    let raw = tmp.path().join("raw");
    generate("grasp", 3, 2, &raw);
    let mdp = tmp.path().join("mdp");
    ok(&hrigym(&["data", "preprocess", s(&raw), "--out", s(&mdp)]));
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(
        &cfg,
        "[learner]\nepisodes = 3\npairs_per_episode = 200\ncode_sample = 40\nbc_folds = 2\nbc_epochs = 2\n",
    )
    .unwrap();
    let run = tmp.path().join("run");
    let args = |dataset: &str, features: &str, out: &std::path::Path| {
        hrigym(&[
            "train",
            "infogail",
            "--data",
            s(&mdp),
            "--dataset",
            dataset,
            "--features",
            features,
            "--config",
            s(&cfg),
            "--out",
            s(out),
        ])
    };
    let out = ok(&args("A", "aperture", &run));
    assert!(out.contains("finished at iteration 5/5"), "{out}");
    let saved = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(
        saved.contains("dataset = \"A\"") && saved.contains("features = \"aperture\""),
        "{saved}"
    );
    let report = tmp.path().join("report");
    let text = ok(&hrigym(&[
        "eval-infogail",
        "--run",
        s(&run),
        "--out",
        s(&report),
    ]));
    assert!(text.contains("## Dataset A, features aperture"), "{text}");
    // The paper's macro F1 for A / aperture at 40 % (table 5.5) stands beside ours.
    assert!(
        text.contains("| 40 % |") && text.contains("| 0.63 |"),
        "{text}"
    );
    for f in [
        "report.md",
        "scores.csv",
        "infogail_eval.json",
        "generated_A_aperture_medium.png",
    ] {
        assert!(report.join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(report.join("scores.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 2 * 5 * 3,
        "2 methods x 5 starts x 3 classes"
    );
    // An aperture-only run has no wrist path to play; an all-features run plays in the scene.
    fails(
        &hrigym(&[
            "render",
            "--infogail",
            s(&run),
            "--code",
            "M",
            "--out",
            s(&tmp.path().join("a.mp4")),
        ]),
        &["aperture alone"],
    );
    let run_b = tmp.path().join("run_b");
    ok(&args("B", "all", &run_b));
    let mp4 = tmp.path().join("reach.mp4");
    let text = ok(&hrigym(&[
        "render",
        "--infogail",
        s(&run_b),
        "--code",
        "L",
        "--start",
        "0.4",
        "--camera",
        "sensor",
        "--seconds",
        "0.3",
        "--width",
        "160",
        "--height",
        "120",
        "--out",
        s(&mp4),
    ]));
    assert!(
        text.contains("code Large, start 40 %") && mp4.is_file(),
        "{text}"
    );
    fails(
        &hrigym(&[
            "render",
            "--infogail",
            s(&run_b),
            "--code",
            "M",
            "--out",
            s(&tmp.path().join("m.mp4")),
        ]),
        &["--code M", "S, L"],
    );
    fails(
        &hrigym(&[
            "render",
            "--infogail",
            s(&run_b),
            "--start",
            "0.5",
            "--out",
            s(&tmp.path().join("half.mp4")),
        ]),
        &["--start", "0, 0.2, 0.4, 0.6 or 0.8"],
    );
    // Bad flags.
    fails(
        &args("C", "all", &tmp.path().join("c")),
        &["--dataset", "'C'", "A or B"],
    );
    fails(
        &args("B", "wrist", &tmp.path().join("w")),
        &["--features", "all or aperture"],
    );
    fails(
        &hrigym(&[
            "train",
            "phase-ann",
            "--features",
            "all",
            "--dataset",
            s(&raw),
        ]),
        &["--features is an infogail setting"],
    );
    fails(
        &hrigym(&["eval-infogail", "--run", s(&mdp), "--out", s(&report)]),
        &["not a run folder"],
    );
}
