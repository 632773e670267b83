//! The handover's latched hand closure (`closure = "latched"`) in the simulated env: the hand
//! keeps its starting state through closure actions that would move it in the continuous mode,
//! flips once when the closure element passes the threshold, and ignores later closure actions;
//! a refused action never flips it; the setting needs `ee_delta`.

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::task::Failure;
use hrigym_sim::task::action::ActionMode;
use hrigym_sim::task::handover::{ClosureMode, HandoverConfig, hand_closure};

fn env(task: &str, closure: ClosureMode) -> Env {
    let (m, h) = shared();
    let cfg: TaskConfig = HandoverConfig {
        closure,
        ..Default::default()
    }
    .into();
    Env::new(m, h, task, cfg, EnvConfig::default()).unwrap()
}

/// Steps `n` times with the palm still and closure element `c`; the last step's failure, if
/// the episode ended.
fn hold_still(e: &mut Env, c: f64, n: usize) -> Option<Failure> {
    let mut a = vec![0.0; 7];
    a[6] = c;
    for _ in 0..n {
        let s = e.step(&a).unwrap();
        if s.terminated || s.truncated {
            return Some(s.info.failure.expect("a failure, the palm never moved"));
        }
    }
    None
}

#[test]
fn a_latched_r2h_hand_stays_closed_until_the_threshold_then_opens_for_good() {
    // Continuous: -0.5 commands closure 0.25, below the 0.35 at which the grasp lets go.
    let mut e = env("handover-r2h", ClosureMode::Continuous);
    e.reset(Some(2)).unwrap();
    assert_eq!(hold_still(&mut e, -0.5, 100), Some(Failure::Drop));

    let mut e = env("handover-r2h", ClosureMode::Latched);
    e.reset(Some(2)).unwrap();
    assert_eq!(hold_still(&mut e, -0.5, 30), None);
    let c = hand_closure(e.world());
    assert!(c > 0.5, "the latched hand stays closed on the cube: {c}");
    // One step past the threshold, then "close" on every step: the hand opens anyway.
    assert_eq!(hold_still(&mut e, -0.51, 1), None);
    assert_eq!(hold_still(&mut e, 1.0, 100), Some(Failure::Drop));
    let c = hand_closure(e.world());
    assert!(c < 0.35, "the flipped latch opened the hand: {c}");

    // A new episode starts closed again.
    e.reset(Some(2)).unwrap();
    assert_eq!(hold_still(&mut e, -0.5, 30), None);
}

#[test]
fn a_latched_h2r_hand_stays_open_until_the_threshold_then_closes_for_good() {
    let mut e = env("handover-h2r", ClosureMode::Latched);
    e.reset(Some(4)).unwrap();
    hold_still(&mut e, 0.5, 30);
    let open = hand_closure(e.world());
    assert!(open < 0.15, "the latched hand stays open: {open}");
    hold_still(&mut e, 0.51, 1);
    hold_still(&mut e, -1.0, 60);
    let closed = hand_closure(e.world());
    assert!(closed > 0.85, "the flipped latch closed the hand: {closed}");

    // Continuous: +0.5 commands closure 0.75.
    let mut e = env("handover-h2r", ClosureMode::Continuous);
    e.reset(Some(4)).unwrap();
    hold_still(&mut e, 0.5, 60);
    let c = hand_closure(e.world());
    assert!(c > 0.5, "the continuous hand follows the action: {c}");
}

#[test]
fn a_refused_action_does_not_flip_the_latch() {
    let mut e = env("handover-r2h", ClosureMode::Latched);
    e.reset(Some(2)).unwrap();
    let bad = [f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0];
    let err = e.step(&bad).unwrap_err().to_string();
    assert!(err.contains("element 0"), "{err}");
    let too_far = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.5];
    let err = e.step(&too_far).unwrap_err().to_string();
    assert!(err.contains("element 6"), "{err}");
    assert_eq!(hold_still(&mut e, 0.0, 30), None);
    let c = hand_closure(e.world());
    assert!(c > 0.5, "still closed after the refused actions: {c}");
}

#[test]
fn a_latch_needs_the_ee_delta_action_mode() {
    let (m, h) = shared();
    let cfg: TaskConfig = HandoverConfig {
        closure: ClosureMode::Latched,
        action_mode: ActionMode::JointTargets,
        ..Default::default()
    }
    .into();
    let err = Env::new(m, h, "handover-r2h", cfg, EnvConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("closure") && err.contains("ee_delta"), "{err}");
    let from_toml = TaskConfig::from_toml("handover-r2h", "closure = \"latch\"", "t.toml");
    let err = from_toml.unwrap_err().to_string();
    assert!(err.contains("closure") || err.contains("latch"), "{err}");
}
