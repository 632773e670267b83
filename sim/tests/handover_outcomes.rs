//! Handover rewards and failures in closed form: the shaped reward is the outcome's +-10 plus the
//! discounted change of the progress potential, recomputed here from the privileged view, and
//! its discounted return telescopes; the distance reward is exp(-(d / 0.1)^2) for the distance
//! between the cube and where it must go; a robot that rams the human's hand fails with human
//! contact (in both directions), and only above the contact force limit; a robot that opens its hand before the
//! human holds the cube drops it; each success rule (h2r: the robot takes the cube after its
//! hold time and carries it clear of the human's hand; r2h: the robot lets go) has a case
//! that fails it.

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::math::dist3;
use hrigym_sim::registry::make_controller;
use hrigym_sim::task::handover::{HandoverConfig, HandoverReward, hand_closure};
use hrigym_sim::task::{Failure, Privileged, segment_range};

fn env_with(task: &str, reward: HandoverReward) -> Env {
    let (m, h) = shared();
    let cfg: TaskConfig = HandoverConfig {
        privileged: true,
        reward,
        ..Default::default()
    }
    .into();
    Env::new(m, h, task, cfg, EnvConfig::default()).unwrap()
}

fn env(task: &str) -> Env {
    env_with(task, HandoverReward::default())
}

/// The handover's progress (both dense rewards' P), from the privileged view and the world.
fn progress(e: &Env, task: &str) -> (f64, bool) {
    let Privileged::Handover(p) = e.task().privileged(e.world()) else {
        panic!("a handover view");
    };
    let cube = e.world().cube_pose(p.cube).unwrap().0;
    let r2h = task == "handover-r2h";
    let (receiver, giver, holds) = if r2h {
        (p.hold_point, p.grip_point, p.human_holds)
    } else {
        (p.grip_point, p.hold_point, p.robot_holds)
    };
    let d = dist3(receiver, cube);
    let mut phi = 1.0 - (5.0 * d).tanh() + (-(d / 0.03f64).powi(2)).exp();
    if holds {
        phi += 1.0 + (dist3(giver, cube) / 0.05).min(1.0);
        if r2h {
            phi += 1.0 - hand_closure(e.world());
        }
    }
    (phi, holds)
}

#[test]
fn the_shaped_reward_is_the_discounted_change_of_progress_and_telescopes() {
    let gamma = 0.99;
    for task in ["handover-r2h", "handover-h2r"] {
        let mut e = env_with(task, HandoverReward::Shaped);
        e.reset(Some(3)).unwrap();
        let mut ctrl = make_controller("oracle", e.task()).unwrap();
        let (phi0, _) = progress(&e, task);
        let (mut phi, mut held, mut ret, mut disc) = (phi0, false, 0.0, 1.0);
        let mut a = vec![0.0; 7];
        for _ in 0..400 {
            let p = e.task().privileged(e.world());
            ctrl.act(e.world(), &p, &mut a);
            let s = e.step(&a).unwrap();
            let end = s.terminated;
            let (next, holds) = progress(&e, task);
            held |= holds;
            let next = if end { 0.0 } else { next };
            let base = if s.info.metrics.success { 10.0 } else { 0.0 }
                - if s.info.failure.is_some() { 10.0 } else { 0.0 };
            let want = base + gamma * next - phi;
            assert!(
                (s.reward - want).abs() < 1e-12,
                "{task}: reward {} vs {want}",
                s.reward
            );
            ret += disc * s.reward;
            disc *= gamma;
            phi = next;
            if end || s.truncated {
                break;
            }
        }
        assert!(e.metrics().success, "{task}: the oracle hands over");
        assert!(held, "{task}: the receiver's hold raised the potential");
        // Sum of gamma^t r_t = gamma^(T-1) * 10 - P(s_0): the shaping adds nothing but -P(s_0).
        let sparse = 10.0 * disc / gamma;
        assert!(
            (ret - (sparse - phi0)).abs() < 1e-9,
            "{task}: discounted return {ret} vs {}",
            sparse - phi0
        );
    }
}

fn part(e: &Env, obs: &[f64], name: &str) -> [f64; 3] {
    let r = segment_range(&e.observation_layout(), name).unwrap();
    [obs[r.start], obs[r.start + 1], obs[r.start + 2]]
}

#[test]
fn the_staged_reward_pays_progress_and_a_success_pays_the_steps_left() {
    for task in ["handover-r2h", "handover-h2r"] {
        let mut e = env(task);
        e.reset(Some(4)).unwrap();
        let mut ctrl = make_controller("oracle", e.task()).unwrap();
        let mut a = vec![0.0; 7];
        let mut last = None;
        for _ in 0..400 {
            let p = e.task().privileged(e.world());
            ctrl.act(e.world(), &p, &mut a);
            let s = e.step(&a).unwrap();
            let (phi, _) = progress(&e, task);
            assert!((0.0..=5.0).contains(&phi));
            let mut want = phi;
            if s.info.metrics.success {
                // 8 s limit, 0.02 s steps.
                let left = ((8.0 - s.info.time) / 0.02).round();
                assert!(left > 100.0, "{task}: the oracle finishes early");
                want += 10.0 + 5.0 * left;
            }
            assert!(
                (s.reward - want).abs() < 1e-9,
                "{task}: reward {} vs {want}",
                s.reward
            );
            if s.terminated || s.truncated {
                last = Some(s);
                break;
            }
        }
        let s = last.expect("the episode ended");
        assert!(s.terminated && s.info.metrics.success, "{task}");
        assert!(s.reward > 500.0, "{task}: {}", s.reward);
        let closest = s.info.metrics.closest_handover.unwrap();
        assert!(
            closest < 0.03,
            "{task}: the cube reached the grip: {closest}"
        );
    }
}

#[test]
fn the_distance_reward_is_the_gaussian_of_the_cube_to_target_distance() {
    let mut e = env_with("handover-r2h", HandoverReward::Distance);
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

/// Full speed at the human's grip, hand open: no slowing down near the human.
fn ram(e: &Env, obs: &[f64]) -> Vec<f64> {
    let palm = part(e, obs, "palm_pos");
    let hold = part(e, obs, "hold_point");
    let mut a = vec![0.0; 7];
    for i in 0..3 {
        a[i] = ((hold[i] - palm[i]) / 0.02).clamp(-1.0, 1.0);
    }
    a[6] = -1.0;
    a
}

#[test]
fn ramming_the_human_fails_with_human_contact() {
    let mut e = env("handover-h2r");
    let mut obs = e.reset(Some(1)).unwrap();
    for _ in 0..400 {
        let s = e.step(&ram(&e, &obs)).unwrap();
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

/// An env of `task` with `edit` applied to its privileged default settings.
fn env_edited(task: &str, edit: impl FnOnce(&mut HandoverConfig)) -> Env {
    let (m, h) = shared();
    let mut cfg = HandoverConfig {
        privileged: true,
        ..Default::default()
    };
    edit(&mut cfg);
    Env::new(m, h, task, TaskConfig::from(cfg), EnvConfig::default()).unwrap()
}

/// Runs the oracle (with `closure` forcing the hand element, if given) until the episode ends;
/// returns the last step's info, and whether each party ever held the cube.
fn oracle_episode(
    e: &mut Env,
    seed: u64,
    closure: Option<f64>,
) -> (hrigym_sim::env::StepInfo, bool, bool) {
    let mut ctrl = make_controller("oracle", e.task()).unwrap();
    e.reset(Some(seed)).unwrap();
    let mut a = vec![0.0; 7];
    let (mut human, mut robot) = (false, false);
    loop {
        let p = e.task().privileged(e.world());
        ctrl.act(e.world(), &p, &mut a);
        if let Some(c) = closure {
            a[6] = c;
        }
        let s = e.step(&a).unwrap();
        if let Privileged::Handover(v) = e.task().privileged(e.world()) {
            human |= v.human_holds;
            robot |= v.robot_holds;
        }
        if s.terminated || s.truncated {
            return (s.info, human, robot);
        }
    }
}

#[test]
fn each_success_rule_has_a_case_that_fails_it() {
    // The oracle succeeds on these seeds under the default rules ...
    for task in ["handover-h2r", "handover-r2h"] {
        let (info, _, _) = oracle_episode(&mut env(task), 3, None);
        assert!(info.metrics.success, "{task}: {info:?}");
    }
    // h2r: the robot takes the cube only after thumb and two fingers touch it for
    // release_hold_time; a hold time longer than the episode never hands it over.
    let (info, _, robot) = oracle_episode(
        &mut env_edited("handover-h2r", |c| c.release_hold_time = 100.0),
        3,
        None,
    );
    assert!(!info.metrics.success && !robot, "{info:?}");
    // h2r: holding the cube is not enough; it must be clear_distance from the human's hand.
    let (info, _, robot) = oracle_episode(
        &mut env_edited("handover-h2r", |c| c.clear_distance = 5.0),
        3,
        None,
    );
    assert!(robot && !info.metrics.success, "{info:?}");
    assert_eq!(
        info.failure,
        Some(Failure::Timeout),
        "ended by the time limit"
    );
    // r2h: the human holding it is not enough; the robot must let go (0.2 s without touching).
    let (info, human, _) = oracle_episode(&mut env("handover-r2h"), 3, Some(1.0));
    assert!(human && !info.metrics.success, "{info:?}");
}

#[test]
fn ramming_the_human_in_r2h_fails_with_human_contact_too() {
    // The robot holds the cube (hand closed) and drives its palm at the human's grip.
    let mut e = env("handover-r2h");
    let mut obs = e.reset(Some(1)).unwrap();
    for _ in 0..400 {
        let mut a = ram(&e, &obs);
        a[6] = 1.0;
        let s = e.step(&a).unwrap();
        if s.terminated || s.truncated {
            assert_eq!(s.info.failure, Some(Failure::HumanContact), "{:?}", s.info);
            assert!(!s.info.metrics.success);
            return;
        }
        obs = s.obs;
    }
    panic!("the robot never touched the human");
}

#[test]
fn the_contact_force_limit_decides_human_contact() {
    // The ramming of `ramming_the_human_fails_with_human_contact`, with the limit above any
    // contact force: the robot presses on the human as hard, and no human-contact failure comes.
    let mut e = env_edited("handover-h2r", |c| c.contact_force_limit = 1e9);
    let mut obs = e.reset(Some(1)).unwrap();
    let mut closest = f64::INFINITY;
    for _ in 0..400 {
        let s = e.step(&ram(&e, &obs)).unwrap();
        closest = closest.min(s.info.metrics.min_human_distance);
        assert_ne!(s.info.failure, Some(Failure::HumanContact), "{:?}", s.info);
        if s.terminated || s.truncated {
            break;
        }
        obs = s.obs;
    }
    assert!(closest < 0.03, "the robot reached the human: {closest}");
}
