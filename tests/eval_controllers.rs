//! End-to-end: `hrigym eval-controllers` on every task. At default difficulty the handover
//! oracle succeeds in at least 80 % of episodes and the reactive controller is less successful or
//! slower; on telemanipulation the undelayed oracle tracks the intent with less error and less
//! lag than the naive controller. The same seeds give the same JSON on 1 and 2 rayon threads.
//! Bad names are errors that list the valid ones.

mod common;

use common::hrigym;

fn summaries(task: &str, episodes: &str) -> Vec<serde_json::Value> {
    let out = hrigym(&[
        "eval-controllers",
        "--task",
        task,
        "--episodes",
        episodes,
        "--seed",
        "0",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON summaries")
}

fn by_name<'a>(s: &'a [serde_json::Value], name: &str) -> &'a serde_json::Value {
    s.iter()
        .find(|v| v["controller"] == name)
        .unwrap_or_else(|| panic!("no {name} in {s:?}"))
}

#[test]
fn handover_oracle_succeeds_and_beats_reactive() {
    for task in ["handover-h2r", "handover-r2h"] {
        let s = summaries(task, "20");
        let (o, r) = (by_name(&s, "oracle"), by_name(&s, "reactive"));
        let rate = |v: &serde_json::Value| v["success_rate"].as_f64().unwrap();
        let time = |v: &serde_json::Value| v["mean_execution_time"].as_f64().unwrap_or(f64::NAN);
        assert!(rate(o) >= 0.8, "{task}: oracle success {}", rate(o));
        assert!(
            rate(r) < rate(o) || time(r) > time(o),
            "{task}: reactive {} in {} s vs oracle {} in {} s",
            rate(r),
            time(r),
            rate(o),
            time(o)
        );
        assert_eq!(o["episodes"], 20);
    }
}

#[test]
fn telemanip_oracle_tracks_with_less_error_and_lag_than_naive() {
    let s = summaries("telemanip", "8");
    let t = |name: &str, field: &str| by_name(&s, name)["telemanip"][field].as_f64().unwrap();
    assert!(t("oracle", "angle_mse") < t("naive", "angle_mse"));
    assert!(t("naive", "lag") > t("oracle", "lag"));
    assert!(t("naive", "packet_loss") > 0.0 && t("naive", "packet_loss") < 0.1);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |threads: &str| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_hrigym"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .env("RAYON_NUM_THREADS", threads)
            .args([
                "eval-controllers",
                "--task",
                "handover-r2h",
                "--episodes",
                "6",
                "--json",
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        o.stdout
    };
    let one = run("1");
    assert!(!one.is_empty());
    assert_eq!(one, run("2"), "episodes on 1 and 2 threads differ");
}

#[test]
fn unknown_task_or_controller_names_the_valid_ones() {
    let out = hrigym(&["eval-controllers", "--task", "juggling", "--episodes", "1"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("juggling") && err.contains("telemanip"),
        "{err}"
    );
    let out = hrigym(&[
        "render",
        "--task",
        "telemanip",
        "--controller",
        "reactive",
        "--out",
        "/tmp/hrigym-never-written.mp4",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("reactive") && err.contains("naive, oracle"),
        "{err}"
    );
}

#[test]
fn chosen_drivers_a_task_config_and_the_report_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("task.toml");
    std::fs::write(&cfg, "cubes = [2]\ngoal_jitter = 0.0\n").unwrap();
    let out = tmp.path().join("report");
    let o = hrigym(&[
        "eval-controllers",
        "--task",
        "handover-h2r",
        "--controller",
        "kalman-ca",
        "--controller",
        "oracle",
        "--config",
        cfg.to_str().unwrap(),
        "--episodes",
        "6",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: Vec<serde_json::Value> = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!(s[0]["controller"], "kalman-ca");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let cubes = file["breakdowns"][1]["by_cube"].as_array().unwrap();
    assert_eq!(cubes.len(), 1, "only the large cube was in play");
    assert_eq!(cubes[0]["key"], 2);
    assert_eq!(cubes[0]["episodes"], 6);
    let goals = file["breakdowns"][1]["by_goal"].as_array().unwrap();
    let n: u64 = goals.iter().map(|g| g["episodes"].as_u64().unwrap()).sum();
    assert_eq!(n, 6);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("Privileged (scripted, reads ground truth): oracle."),
        "{md}"
    );
    assert!(md.contains("## kalman-ca by cube"), "{md}");
    // One line per episode, in driver then seed order, agreeing with the summaries.
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(out.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 12);
    for (i, l) in lines.iter().enumerate() {
        assert_eq!(l["controller"], s[i / 6]["controller"]);
        assert_eq!(l["seed"], (i % 6) as u64);
        assert_eq!(l["metrics"]["cube"], 2);
    }
    let oracle_successes = lines[6..]
        .iter()
        .filter(|l| l["metrics"]["success"] == true)
        .count();
    let rate = s[1]["success_rate"].as_f64().unwrap();
    assert!((oracle_successes as f64 / 6.0 - rate).abs() < 1e-12);
    let toml = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(
        toml.contains("cubes = [2]") && toml.contains("frame_skip = 10"),
        "{toml}"
    );
    // The folder is not overwritten.
    let again = hrigym(&[
        "eval-controllers",
        "--task",
        "handover-h2r",
        "--episodes",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("not empty"));
    // ... and refused before any episode runs: 10^5 episodes would take hours.
    let early = hrigym(&[
        "eval-controllers",
        "--task",
        "handover-h2r",
        "--episodes",
        "100000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!early.status.success());
    assert!(String::from_utf8_lossy(&early.stderr).contains("--out"));
}

#[test]
fn observation_policies_refuse_privileged_envs_and_bad_configs_name_the_field() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("task.toml");
    std::fs::write(&cfg, "privileged = true\n").unwrap();
    let o = hrigym(&[
        "eval-controllers",
        "--task",
        "handover-h2r",
        "--controller",
        "kalman-ca",
        "--config",
        cfg.to_str().unwrap(),
        "--episodes",
        "1",
    ]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("privileged = false"), "{err}");
    std::fs::write(&cfg, "goal_jiter = 0.1\n").unwrap();
    let o = hrigym(&[
        "eval-controllers",
        "--task",
        "handover-h2r",
        "--config",
        cfg.to_str().unwrap(),
        "--episodes",
        "1",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("task.toml") && err.contains("goal_jiter"),
        "{err}"
    );
    let o = hrigym(&[
        "eval-controllers",
        "--task",
        "handover-h2r",
        "--controller",
        "psychic",
        "--episodes",
        "1",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("oracle, reactive (scripted, privileged); observation-only: kalman-ca"),
        "{err}"
    );
}
