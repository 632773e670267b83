//! End to end: `hrigym eval-predictors` on small generated datasets writes a complete report; on
//! reaches the constant-acceleration filters beat linear extrapolation late in the movement; bad
//! input is a clear error.

mod common;

use common::{generate, hrigym, ok};
#[test]
fn reach_and_walk_reports_are_complete_and_shaped_like_the_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let grasp = tmp.path().join("grasp");
    generate("grasp", 4, 3, &grasp);
    let rep = tmp.path().join("reach_report");
    let out = hrigym(&[
        "eval-predictors",
        "--task",
        "reach",
        "--dataset",
        grasp.to_str().unwrap(),
        "--out",
        rep.to_str().unwrap(),
        "--json",
    ]);
    ok(&out);
    for f in [
        "report.md",
        "metrics.csv",
        "curve.csv",
        "latency.csv",
        "confusion.csv",
        "config.toml",
    ] {
        assert!(rep.join(f).is_file(), "{f} missing");
    }
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let acc = |method: &str, k: usize| {
        json.as_array()
            .unwrap()
            .iter()
            .find(|r| r["method"] == method)
            .unwrap()["at"][k]["accuracy"]
            .as_f64()
            .unwrap()
    };
    for m in ["linear", "kalman-cv", "kalman-ca", "particle"] {
        assert!(
            acc(m, 2) >= acc(m, 0),
            "{m}: accuracy does not rise with the observed fraction"
        );
    }
    assert!(
        acc("kalman-ca", 1) > acc("linear", 1),
        "CA should beat linear extrapolation at 70 %"
    );
    // FBIP's primitive, learned from the training participants' reaches, names the goal of
    // most evaluation reaches by 90 % (three goals: chance is 1/3).
    assert!(acc("fbip", 2) > 0.6, "fbip at 90 %: {}", acc("fbip", 2));
    // MEDIRL and SMEIRL, trained here on the training participants, likewise.
    for m in ["smeirl", "medirl", "medirl-gaze"] {
        assert!(acc(m, 2) > 0.6, "{m} at 90 %: {}", acc(m, 2));
    }

    let walk = tmp.path().join("walk");
    generate("walk", 3, 1, &walk);
    let rep = tmp.path().join("walk_report");
    let out = hrigym(&[
        "eval-predictors",
        "--task",
        "walk",
        "--dataset",
        walk.to_str().unwrap(),
        "--out",
        rep.to_str().unwrap(),
        "--json",
    ]);
    ok(&out);
    // [target-pred]'s shape on walks: accuracy among predictions made rises from 50 to 90 %.
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for m in [
        "linear",
        "kalman-cv",
        "kalman-ca",
        "particle",
        "particle-destinations",
    ] {
        let r = json
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["method"] == m)
            .unwrap();
        let made = |k: usize| r["at"][k]["accuracy_made"].as_f64().unwrap();
        assert!(
            made(2) > made(0),
            "{m}: {} at 50 %, {} at 90 %",
            made(0),
            made(2)
        );
    }
    let md = std::fs::read_to_string(rep.join("report.md")).unwrap();
    assert!(
        md.contains("phase-ann") && md.contains("18 evaluation trials"),
        "{md}"
    );
}

#[test]
fn a_folder_that_is_not_a_dataset_is_reported() {
    let tmp = tempfile::tempdir().unwrap();
    let out = hrigym(&[
        "eval-predictors",
        "--task",
        "walk",
        "--dataset",
        tmp.path().to_str().unwrap(),
        "--out",
        tmp.path().join("r").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("manifest.csv") && !err.contains("panicked"),
        "{err}"
    );
}
