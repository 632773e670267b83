//! The task registry is the one table of tasks: every entry builds, its Gymnasium id and episode
//! length agree with the env, its layout sums to the observation length with privileged
//! segments only when asked, and unknown names list the valid ones.

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::registry::{SCENE_TIMESTEP, TASKS, task_names, task_spec};
use hrigym_sim::task::handover::HandoverConfig;
use hrigym_sim::task::segment_range;
use hrigym_sim::task::telemanip::TelemanipConfig;

#[test]
fn every_task_builds_and_its_layout_matches_its_observation() {
    let (m, h) = shared();
    assert_eq!(
        m.opt().timestep,
        SCENE_TIMESTEP,
        "assets/scene.xml's timestep"
    );
    assert_eq!(task_names(), ["handover-h2r", "handover-r2h", "telemanip"]);
    for spec in TASKS {
        assert!(spec.gym_id.starts_with("hrigym/") && spec.gym_id.ends_with("-v0"));
        assert_eq!(
            hrigym_sim::env::EnvConfig::default().max_episode_steps(),
            400,
            "8 s at 50 Hz"
        );
        let mut e = Env::new(
            m.clone(),
            h.clone(),
            spec.name,
            spec.default_config(),
            EnvConfig::default(),
        )
        .unwrap();
        let obs = e.reset(Some(0)).unwrap();
        let layout = e.observation_layout();
        assert_eq!(layout.iter().map(|s| s.len).sum::<usize>(), obs.len());
        assert!(layout.iter().all(|s| !s.privileged), "{}", spec.name);
        let t = segment_range(&layout, "time").unwrap();
        assert_eq!(obs[t.start], 0.0, "{}: time starts at 0", spec.name);
        let mode = serde_json::to_value(e.task().action_mode()).unwrap();
        let name = match &mode {
            serde_json::Value::String(s) => s.clone(),
            other => other.as_object().unwrap().keys().next().unwrap().clone(),
        };
        assert_eq!(
            spec.action_modes[0], name,
            "the default action mode is listed first"
        );
        let privileged: TaskConfig = match spec.default_config() {
            TaskConfig::Handover(c) => HandoverConfig {
                privileged: true,
                ..c
            }
            .into(),
            TaskConfig::Telemanip(c) => TelemanipConfig {
                privileged: true,
                ..c
            }
            .into(),
        };
        let p = Env::new(
            m.clone(),
            h.clone(),
            spec.name,
            privileged,
            EnvConfig::default(),
        )
        .unwrap();
        let pl = p.observation_layout();
        assert!(pl.iter().any(|s| s.privileged));
        assert_eq!(pl.iter().filter(|s| !s.privileged).count(), layout.len());
        assert_eq!(pl.iter().map(|s| s.len).sum::<usize>(), p.observation_len());
    }
}

#[test]
fn unknown_tasks_and_mismatched_configs_are_errors() {
    let e = task_spec("handover").unwrap_err().to_string();
    assert!(e.contains("handover-h2r, handover-r2h, telemanip"), "{e}");
    let (m, h) = shared();
    let e = Env::new(
        m,
        h,
        "telemanip",
        HandoverConfig::default(),
        EnvConfig::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("telemanip config"), "{e}");
}
