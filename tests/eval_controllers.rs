//! End-to-end: `hrigym eval-controllers` on every task. At default difficulty the handover
//! oracle succeeds in at least 80 % of episodes and the reactive controller is less successful or
//! slower; on telemanipulation the undelayed oracle tracks the intent with less error and less
//! lag than the naive controller. Bad names are errors that list the valid ones.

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
