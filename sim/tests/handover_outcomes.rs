//! Handover rewards and failures in closed form: the step reward is exp(-(d / 0.1)^2) for the
//! distance between the cube and where it must go; a robot that rams the human's hand fails
//! with human contact; a robot that opens its hand before the human holds the cube drops it.

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::math::dist3;
use hrigym_sim::task::handover::HandoverConfig;
use hrigym_sim::task::{Failure, segment_range};

fn env(task: &str) -> Env {
    let (m, h) = shared();
    let cfg: TaskConfig = HandoverConfig {
        privileged: true,
        ..Default::default()
    }
    .into();
    Env::new(m, h, task, cfg, EnvConfig::default()).unwrap()
}

fn part(e: &Env, obs: &[f64], name: &str) -> [f64; 3] {
    let r = segment_range(&e.observation_layout(), name).unwrap();
    [obs[r.start], obs[r.start + 1], obs[r.start + 2]]
}

#[test]
fn the_reward_is_the_gaussian_of_the_cube_to_target_distance() {
    let mut e = env("handover-r2h");
    e.reset(Some(5)).unwrap();
    let mut a = vec![0.0; 7];
    a[6] = 1.0;
    for _ in 0..5 {
        let s = e.step(&a).unwrap();
        // r2h: the cube must go to the human's grip; nobody but the robot holds it yet.
        let d = dist3(part(&e, &s.obs, "hold_point"), part(&e, &s.obs, "cube_pos"));
        let want = (-(d / 0.1).powi(2)).exp();
        assert!(
            (s.reward - want).abs() < 1e-12,
            "reward {} vs {want}",
            s.reward
        );
        assert!(s.reward > 0.0 && s.reward < 1.0);
    }
}

#[test]
fn ramming_the_human_fails_with_human_contact() {
    let mut e = env("handover-h2r");
    let mut obs = e.reset(Some(1)).unwrap();
    for _ in 0..400 {
        // Full speed at the human's grip, hand open: no slowing down near the human.
        let palm = part(&e, &obs, "palm_pos");
        let hold = part(&e, &obs, "hold_point");
        let mut a = vec![0.0; 7];
        for i in 0..3 {
            a[i] = ((hold[i] - palm[i]) / 0.02).clamp(-1.0, 1.0);
        }
        a[6] = -1.0;
        let s = e.step(&a).unwrap();
        if s.terminated || s.truncated {
            assert_eq!(s.info.failure, Some(Failure::HumanContact), "{:?}", s.info);
            assert!(s.terminated && !s.info.metrics.success);
            assert!(s.reward < -8.0, "the failure costs 10: {}", s.reward);
            assert!(s.info.metrics.min_human_distance < 0.03);
            return;
        }
        obs = s.obs;
    }
    panic!("the robot never touched the human");
}

#[test]
fn opening_the_hand_before_the_human_holds_drops_the_cube() {
    let mut e = env("handover-r2h");
    e.reset(Some(2)).unwrap();
    let mut a = vec![0.0; 7];
    a[6] = -1.0;
    for _ in 0..100 {
        let s = e.step(&a).unwrap();
        if s.terminated || s.truncated {
            assert_eq!(s.info.failure, Some(Failure::Drop), "{:?}", s.info);
            assert!(s.terminated);
            return;
        }
    }
    panic!("the cube never dropped");
}
