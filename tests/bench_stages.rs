//! End to end: `hrigym bench stages` reads MuJoCo's own stage timers (its timer callback
//! installed), per task under its oracle, and the numbers are consistent with each other: the
//! stages nest inside the step, collision inside position, and every constraint row count covers
//! the contacts' rows. `bench physics-levers` measures every lever on every task, and sleep and
//! filtering take contacts out of the step; `bench vec-sweep` measures and plots every point;
//! `bench ppo-update` times an update and its parts; `bench ppo-sweep` trains at every point.

mod common;
use common::{hrigym, ok};

#[test]
fn stage_timers_are_recorded_and_nest_for_every_task() {
    let out = ok(&hrigym(&["bench", "stages", "--repeats", "1", "--json"]));
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let tasks = v["tasks"].as_array().unwrap();
    let names: Vec<&str> = tasks.iter().map(|t| t["task"].as_str().unwrap()).collect();
    assert_eq!(names, ["handover-h2r", "handover-r2h", "telemanip"]);
    for t in tasks {
        let s = |k: &str| t["seconds_per_mj_step"][k].as_f64().unwrap();
        let step = s("step");
        assert!(step > 0.0 && step < 0.1, "{t}");
        // Stages within the step, and the position stage's parts within it.
        for k in ["forward", "position", "velocity", "constraint", "advance"] {
            assert!(s(k) >= 0.0 && s(k) <= step * 1.001, "{k}: {t}");
        }
        assert!(
            s("position") + s("velocity") + s("constraint") <= s("forward") * 1.01,
            "{t}"
        );
        assert!(s("pos_collision") <= s("position") * 1.001, "{t}");
        assert!(
            s("col_broad") + s("col_narrow") <= s("pos_collision") * 1.01,
            "{t}"
        );
        assert!(s("constraint") > 0.0 && s("pos_collision") > 0.0, "{t}");
        assert_eq!(t["share_of_step"]["step"].as_f64(), Some(1.0));
        // Every task holds something in the hand or on the table: contacts, and their rows.
        let contacts = t["contacts_per_env_step"].as_f64().unwrap();
        let rows = t["constraint_rows_per_env_step"].as_f64().unwrap();
        assert!(contacts > 1.0 && rows >= contacts, "{t}");
        assert!(
            t["solver_iterations_per_env_step"].as_f64().unwrap() >= 1.0,
            "{t}"
        );
        assert!(t["mj_steps"].as_f64().unwrap() > 100.0, "{t}");
    }
}

#[test]
fn physics_levers_cover_every_task_and_variant_and_take_contacts_out() {
    let out = ok(&hrigym(&[
        "bench",
        "physics-levers",
        "--steps",
        "1",
        "--repeats",
        "1",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let rows = v["rows"].as_array().unwrap();
    let get = |task: &str, variant: &str| {
        rows.iter()
            .find(|r| r["task"] == task && r["variant"] == variant)
            .unwrap_or_else(|| panic!("no row {task} / {variant}: {v}"))
    };
    for task in ["handover-h2r", "handover-r2h", "telemanip"] {
        let written = get(task, "as written (default)");
        assert_eq!(written["speedup"].as_f64(), Some(1.0));
        for variant in ["sleep", "sleep + filter (filtered)", "fast"] {
            let r = get(task, variant);
            assert!(
                r["contacts_per_env_step"].as_f64().unwrap()
                    < written["contacts_per_env_step"].as_f64().unwrap(),
                "{task} {variant}: {r}"
            );
        }
        for r in rows.iter().filter(|r| r["task"] == task) {
            assert!(r["physics_s_per_sim_s"].as_f64().unwrap() > 0.0, "{r}");
            assert_eq!(r["oracle_successes"].as_u64(), Some(1), "{r}");
        }
    }
    assert_eq!(rows.len(), 3 * 8);
}

/// `bench WHAT --steps STEPS --repeats 1 --json --plot PNG`'s JSON.
fn sweep(what: &str, steps: &str, png: &std::path::Path) -> serde_json::Value {
    let out = ok(&hrigym(&[
        "bench",
        what,
        "--steps",
        steps,
        "--repeats",
        "1",
        "--json",
        "--plot",
        png.to_str().unwrap(),
    ]));
    serde_json::from_str(out.trim()).unwrap()
}

#[test]
fn vec_sweep_measures_every_point_and_plots_them() {
    let tmp = tempfile::tempdir().unwrap();
    let png = tmp.path().join("sweep.png");
    let v = sweep("vec-sweep", "2", &png);
    let curves = v["curves"].as_array().unwrap();
    let keys: Vec<(String, u64)> = curves
        .iter()
        .map(|c| {
            (
                c["physics"].as_str().unwrap().to_string(),
                c["threads"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        keys,
        [
            ("default".to_string(), 1),
            ("default".to_string(), 2),
            ("fast".to_string(), 1),
            ("fast".to_string(), 2)
        ]
    );
    for c in curves {
        let rates = c["env_steps_per_s"].as_array().unwrap();
        assert_eq!(rates.len(), 6, "{c}");
        assert!(rates.iter().all(|r| r.as_f64().unwrap() > 0.0), "{c}");
    }
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // Only the PNG is left in the folder: its temporary file was renamed.
    assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);
}

#[test]
fn ppo_update_times_an_update_and_its_parts_on_the_tasks_sizes() {
    let out = ok(&hrigym(&[
        "bench",
        "ppo-update",
        "--steps",
        "128",
        "--repeats",
        "1",
        "--json",
    ]));
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["batch"], 128);
    // handover-r2h's observation and action, and 10 epochs of 2 minibatches of 64.
    assert!(
        v["obs"].as_u64().unwrap() > 10 && v["act"].as_u64().unwrap() >= 3,
        "{v}"
    );
    assert_eq!(v["minibatches"], 20);
    for k in [
        "update_ms_median",
        "forward_backward_ms_median",
        "clip_step_per_tensor_ms_median",
        "clip_step_flat_ms_median",
    ] {
        let t = v[k].as_f64().unwrap();
        assert!(t.is_finite() && t > 0.0, "{k}: {v}");
    }
}

#[test]
fn ppo_sweep_trains_at_every_point_and_plots_both_rates() {
    let tmp = tempfile::tempdir().unwrap();
    let png = tmp.path().join("ppo.png");
    let v = sweep("ppo-sweep", "1", &png);
    let curves = v["curves"].as_array().unwrap();
    assert_eq!(curves.len(), 2);
    for c in curves {
        let training = c["training_steps_per_s"].as_array().unwrap();
        let envs = c["env_steps_per_s"].as_array().unwrap();
        assert_eq!((training.len(), envs.len()), (6, 6), "{c}");
        for (t, e) in training.iter().zip(envs) {
            let (t, e) = (t.as_f64().unwrap(), e.as_f64().unwrap());
            // Training includes the envs' steps, so it is slower than they are alone.
            assert!(t > 0.0 && t < e, "{c}");
        }
    }
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
}
