//! End to end: `hrigym benchmark` writes a ranked leaderboard whose numbers are the line-up's on
//! the suite's data, with intervals around them; `data generate --level` and `data calibrate`
//! work from the command line and refuse bad levels.

mod common;

use common::{fails, hrigym, ok, probe_video, s};

#[test]
fn the_walk_leaderboard_ranks_the_line_ups_accuracies_with_intervals() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("board");
    ok(&hrigym(&[
        "benchmark",
        "--suite",
        "walk",
        "--level",
        "study",
        "--participants",
        "4",
        "--per-goal",
        "1",
        "--resamples",
        "300",
        "--out",
        s(&out),
    ]));
    let md = std::fs::read_to_string(out.join("leaderboard.md")).unwrap();
    assert!(md.contains("## walk") && md.contains("privileged"), "{md}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("leaderboard.json")).unwrap())
            .unwrap();
    let rows = json[0]["rows"].as_array().unwrap();
    assert!(rows.len() >= 5, "{rows:?}");
    // The same line-up run by eval-predictors on the suite's data gives the same accuracies.
    let rep = tmp.path().join("rep");
    let direct: serde_json::Value = serde_json::from_str(&ok(&hrigym(&[
        "eval-predictors",
        "--task",
        "walk",
        "--dataset",
        s(&out.join("walk").join("data")),
        "--out",
        s(&rep),
        "--json",
    ])))
    .unwrap();
    let mut last = f64::INFINITY;
    for r in rows {
        let name = r["method"].as_str().unwrap();
        let m = direct
            .as_array()
            .unwrap()
            .iter()
            .find(|d| d["method"] == name)
            .unwrap_or_else(|| panic!("{name} not in eval-predictors"));
        for (iv, at) in r["metrics"]
            .as_array()
            .unwrap()
            .iter()
            .zip(m["at"].as_array().unwrap())
        {
            let (v, lo, hi) = (
                iv["value"].as_f64().unwrap(),
                iv["lo"].as_f64().unwrap(),
                iv["hi"].as_f64().unwrap(),
            );
            assert_eq!(v, at["accuracy"].as_f64().unwrap(), "{name}");
            assert!(
                lo <= v && v <= hi && (0.0..=1.0).contains(&lo) && hi <= 1.0,
                "{name}"
            );
        }
        let first = r["metrics"][0]["value"].as_f64().unwrap();
        assert!(first <= last, "ranked best first");
        last = first;
    }
    fails(
        &hrigym(&[
            "benchmark",
            "--level",
            "hard",
            "--out",
            s(&tmp.path().join("x")),
        ]),
        &["hard", "easy, study"],
    );
}

#[test]
fn data_generate_takes_a_level_and_calibrate_measures_it() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().join("g");
    ok(&hrigym(&[
        "data",
        "generate",
        "--kind",
        "grasp",
        "--level",
        "study",
        "--participants",
        "2",
        "--per-goal",
        "2",
        "--out",
        s(&d),
    ]));
    let cfg = std::fs::read_to_string(d.join("config.toml")).unwrap();
    assert!(cfg.contains("level = \"study\""), "{cfg}");
    assert!(d.join("truth").join("variation.csv").is_file());
    let table = ok(&hrigym(&["data", "calibrate", s(&d)]));
    assert!(table.contains("level study (84 trials)"), "{table}");
    assert!(table.contains("mid-reach goal switch"), "{table}");
    let file = tmp.path().join("c.toml");
    std::fs::write(&file, "level = \"easy\"\n").unwrap();
    fails(
        &hrigym(&[
            "data",
            "generate",
            "--config",
            s(&file),
            "--level",
            "study",
            "--out",
            s(&tmp.path().join("y")),
        ]),
        &["--level study contradicts level = easy"],
    );
    fails(
        &hrigym(&[
            "data",
            "generate",
            "--level",
            "medium",
            "--out",
            s(&tmp.path().join("z")),
        ]),
        &["medium", "easy, study"],
    );
    fails(
        &hrigym(&["data", "calibrate", s(&tmp.path().join("none"))]),
        &["none", "config.toml"],
    );
}

/// CRC-32 of every file under `dir` but `config.toml` (which lists the new fields), in path order.
fn digest(dir: &std::path::Path) -> u32 {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().unwrap() != "config.toml" {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut h = crc32fast::Hasher::new();
    for f in files {
        h.update(f.strip_prefix(dir).unwrap().to_string_lossy().as_bytes());
        h.update(&std::fs::read(&f).unwrap());
    }
    h.finalize()
}

#[test]
fn easy_telemanip_data_are_unchanged_and_the_study_operator_is_another() {
    let tmp = tempfile::tempdir().unwrap();
    let make = |name: &str, level: &str| {
        let d = tmp.path().join(name);
        ok(&hrigym(&[
            "data",
            "generate",
            "--kind",
            "telemanip",
            "--operators",
            "3",
            "--episodes",
            "2",
            "--seed",
            "5",
            "--level",
            level,
            "--out",
            s(&d),
        ]));
        d
    };
    let (easy, study) = (make("easy", "easy"), make("study", "study"));
    // The digest of the same dataset made by commit d219075, before the operator had a level.
    assert_eq!(digest(&easy), 2_876_760_770);
    assert_ne!(digest(&study), digest(&easy));
    let cfg = std::fs::read_to_string(study.join("config.toml")).unwrap();
    assert!(cfg.contains("reversal_probability = 0.15"), "{cfg}");
    let file = tmp.path().join("c.toml");
    std::fs::write(&file, "level = \"study\"\n[task]\nlevel = \"easy\"\n").unwrap();
    fails(
        &hrigym(&[
            "data",
            "generate",
            "--kind",
            "telemanip",
            "--config",
            s(&file),
            "--out",
            s(&tmp.path().join("x")),
        ]),
        &["task.level", "contradicts level = study"],
    );
}

#[test]
fn the_telemanip_leaderboard_scores_what_eval_intent_scores_with_intervals_and_a_ratio() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("brief.toml");
    std::fs::write(&cfg, "[learner]\nepochs = 1\nstride = 4\n").unwrap();
    let out = tmp.path().join("board");
    ok(&hrigym(&[
        "benchmark",
        "--suite",
        "telemanip",
        "--level",
        "study",
        "--operators",
        "5",
        "4",
        "--intent-config",
        s(&cfg),
        "--resamples",
        "200",
        "--videos",
        "--out",
        s(&out),
    ]));
    let md = std::fs::read_to_string(out.join("leaderboard.md")).unwrap();
    assert!(
        md.contains("LSTM / attention MSE ratio") && md.contains("m = 20"),
        "{md}"
    );
    // The comparison video: naive, oracle and the two networks in a 2x2 grid, each tile named.
    assert!(md.contains("](telemanip/compare.mp4)"), "{md}");
    for tile in ["naive: ", "oracle: ", "attention: ", "lstm: "] {
        assert!(md.contains(tile), "'{tile}' not in {md}");
    }
    assert_eq!(probe_video(&out.join("telemanip/compare.mp4")).2, "640x480");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("leaderboard.json")).unwrap())
            .unwrap();
    let rows = json[0]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    // A benchmark that fails leaves no folder.
    let failed = tmp.path().join("failed");
    fails(
        &hrigym(&[
            "benchmark",
            "--suite",
            "telemanip",
            "--operators",
            "5",
            "4",
            "--intent-config",
            s(&tmp.path().join("missing.toml")),
            "--out",
            s(&failed),
        ]),
        &["missing.toml"],
    );
    assert!(!failed.exists());
    // Ranked lowest error first, every interval around its value.
    let firsts: Vec<f64> = rows
        .iter()
        .map(|r| r["metrics"][0]["value"].as_f64().unwrap())
        .collect();
    assert!(firsts.windows(2).all(|w| w[0] <= w[1]), "{firsts:?}");
    for r in rows {
        for iv in r["metrics"].as_array().unwrap() {
            let (v, lo, hi) = (
                iv["value"].as_f64().unwrap(),
                iv["lo"].as_f64().unwrap(),
                iv["hi"].as_f64().unwrap(),
            );
            assert!(lo <= v && v <= hi && lo > 0.0, "{r}");
        }
    }
    // The per-episode pooling equals eval-intent's MSE over all test windows.
    let run = out.join("telemanip").join("runs").join("lstm");
    // (The runs name the data by the path it had while the benchmark wrote into its partial
    // folder, so the data is passed.)
    let data = out.join("telemanip").join("data");
    let ev: serde_json::Value = serde_json::from_str(&ok(&hrigym(&[
        "eval-intent",
        "--run",
        s(&run),
        "--data",
        s(&data),
        "--json",
    ])))
    .unwrap();
    for (name, idx) in [("hold (last received estimate)", 0), ("lstm", 1)] {
        let row = rows.iter().find(|r| r["method"] == name).unwrap();
        let test = ev["predictors"][idx]["test"].as_array().unwrap();
        for (col, m) in [(0, 1), (1, 5), (2, 10), (3, 20)] {
            let ours = row["metrics"][col]["value"].as_f64().unwrap();
            let theirs = test[m - 1].as_f64().unwrap();
            assert!(
                (ours - theirs).abs() <= 1e-9 * theirs.abs().max(1e-12),
                "{name} m {m}: {ours} {theirs}"
            );
        }
    }
}

#[test]
fn the_handover_leaderboard_links_a_comparison_video_whose_tiles_are_its_episodes() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("board");
    ok(&hrigym(&[
        "benchmark",
        "--suite",
        "handover",
        "--episodes",
        "1",
        "--resamples",
        "100",
        "--videos",
        "--out",
        s(&out),
    ]));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("leaderboard.json")).unwrap())
            .unwrap();
    let table = &json[0];
    let notes = table["notes"].as_str().unwrap();
    let md = std::fs::read_to_string(out.join("leaderboard.md")).unwrap();
    for (task, tiles) in [("handover-h2r", 3u32), ("handover-r2h", 2)] {
        let file = format!("handover/compare-{task}.mp4");
        assert!(
            md.contains(&format!("]({file})")),
            "no link to {file}: {md}"
        );
        let size = probe_video(&out.join(&file)).2;
        assert_eq!(size, format!("{}x240", 320 * tiles), "{file}");
        // With one episode a controller, each tile's outcome is its row's success (0 or 1).
        let line = notes
            .lines()
            .find(|l| l.contains(&file))
            .unwrap_or_else(|| panic!("{notes}"));
        for row in table["rows"].as_array().unwrap() {
            let method = row["method"].as_str().unwrap();
            let Some(driver) = method.strip_prefix(&format!("{task} ")) else {
                continue;
            };
            let success = row["metrics"][0]["value"].as_f64().unwrap() == 1.0;
            let tile = format!("{driver}: {}", if success { "success" } else { "failure" });
            assert!(line.contains(&tile), "'{tile}' not in {line}");
        }
    }
}
