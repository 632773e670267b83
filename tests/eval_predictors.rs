//! End to end: `hrigym eval-predictors` on small generated datasets writes a complete report; on
//! reaches the constant-acceleration filters beat linear extrapolation late in the movement; bad
//! input is a clear error.

mod common;

use common::{generate, hrigym, ok};

/// The rows of a report CSV (its fields hold no commas), header first.
fn rows(path: &std::path::Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The report's CSVs agree with its JSON: per method and observed share the confusion counts
/// cover every evaluation trial and their diagonal is the accuracy; the accuracy curve lies in
/// [0, 1], runs over rising shares and passes through the JSON's points; latency has one row of
/// finite, ordered figures per method.
fn check_csvs(rep: &std::path::Path, json: &serde_json::Value) {
    let methods = json.as_array().unwrap();
    let conf = rows(&rep.join("confusion.csv"));
    assert_eq!(
        conf[0],
        ["method", "fraction", "true_goal", "predicted", "count"]
    );
    let curve = rows(&rep.join("curve.csv"));
    assert_eq!(curve[0], ["method", "fraction", "accuracy"]);
    let lat = rows(&rep.join("latency.csv"));
    assert_eq!(lat[0], ["method", "mean_us", "p95_us", "max_us"]);
    assert_eq!(lat.len() - 1, methods.len(), "one latency row per method");
    for (m, l) in methods.iter().zip(&lat[1..]) {
        let name = m["method"].as_str().unwrap();
        assert_eq!(l[0], name, "latency rows in report order");
        let v: Vec<f64> = l[1..].iter().map(|x| x.parse().unwrap()).collect();
        assert!(
            v.iter().all(|x| x.is_finite() && *x >= 0.0) && v[2] >= v[0],
            "{name}: {l:?}"
        );
        for at in m["at"].as_array().unwrap() {
            let f = at["fraction"].as_f64().unwrap();
            let mine: Vec<&Vec<String>> = conf[1..]
                .iter()
                .filter(|r| r[0] == name && (r[1].parse::<f64>().unwrap() - f).abs() < 1e-9)
                .collect();
            let count = |r: &&Vec<String>| r[4].parse::<f64>().unwrap();
            let total: f64 = mine.iter().map(count).sum();
            let right: f64 = mine.iter().filter(|r| r[2] == r[3]).map(count).sum();
            assert!(total > 0.0, "{name} at {f}: no confusion rows");
            let acc = at["accuracy"].as_f64().unwrap();
            assert!(
                (right / total - acc).abs() < 1e-9,
                "{name} at {f}: {right}/{total} vs {acc}"
            );
            let on_curve = curve[1..]
                .iter()
                .find(|r| r[0] == name && (r[1].parse::<f64>().unwrap() - f).abs() < 1e-9)
                .unwrap_or_else(|| panic!("{name}: no curve point at {f}"));
            assert!((on_curve[2].parse::<f64>().unwrap() - acc).abs() < 1e-9);
        }
        let points: Vec<(f64, f64)> = curve[1..]
            .iter()
            .filter(|r| r[0] == name)
            .map(|r| (r[1].parse().unwrap(), r[2].parse().unwrap()))
            .collect();
        assert!(points.len() >= 10, "{name}: {} curve points", points.len());
        assert!(
            points.windows(2).all(|w| w[1].0 > w[0].0),
            "{name}: shares rise"
        );
        assert!(
            points.iter().all(|p| (0.0..=1.0).contains(&p.1)),
            "{name}: {points:?}"
        );
    }
}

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
    check_csvs(&rep, &json);
    // BIP's primitive, learned from the training participants' reaches, names the goal of
    // most evaluation reaches by 90 % (three goals: chance is 1/3).
    assert!(acc("bip", 2) > 0.6, "bip at 90 %: {}", acc("bip", 2));
    // FBIP's feature-based primitive and its variants, fitted here on the same half.
    for m in ["fbip", "fbip-goals", "fbip-distance"] {
        assert!(acc(m, 2) > 0.6, "{m} at 90 %: {}", acc(m, 2));
    }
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
