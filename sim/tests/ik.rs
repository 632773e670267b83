//! The end-effector action mode does what it says: a constant palm-delta action moves the palm
//! along the commanded direction by about the commanded distance, and a rotation command turns
//! the palm about the commanded axis.

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::task::action::ActionMode;
use hrigym_sim::task::handover::HandoverConfig;
use hrigym_sim::task::palm_track::{LEAD_STEPS, PalmTracker};

fn palm(e: &Env) -> ([f64; 3], [f64; 9]) {
    let h = e.world().handles().clone();
    (
        e.world().site_pos(h.palm_site),
        e.world().site_mat(h.palm_site),
    )
}

/// A handover env of `task` with the default `ee_delta` mode, tracked (closed loop on the
/// commanded palm pose) or not, reset with `seed`.
fn handover_env(task: &str, seed: u64, track: bool) -> Env {
    let (m, h) = shared();
    let TaskConfig::Handover(c) = TaskConfig::default_for(task).unwrap() else {
        panic!("{task} is a handover task");
    };
    let cfg = HandoverConfig {
        action_mode: ActionMode::EeDelta {
            max_translation: 0.02,
            max_rotation: 0.05,
            track,
        },
        ..c
    };
    let mut e = Env::new(m, h, task, cfg, EnvConfig::default()).unwrap();
    e.reset(Some(seed)).unwrap();
    e
}

/// The palm pose after 10 settling steps from h2r's start (seed 2), 10 steps of `command` on
/// `axis` and 15 still steps, tracked or not.
fn palm_pose_after(axis: usize, command: f64, track: bool) -> ([f64; 3], [f64; 9]) {
    let mut e = handover_env("handover-h2r", 2, track);
    let mut a = vec![0.0; 7];
    a[6] = -1.0;
    for k in 0..35 {
        a[axis] = if (10..20).contains(&k) { command } else { 0.0 };
        e.step(&a).unwrap();
    }
    palm(&e)
}

/// The angle (rad) between two palm orientations (row-major rotation matrices).
fn angle_between(r0: &[f64; 9], r1: &[f64; 9]) -> f64 {
    let trace: f64 = (0..3)
        .map(|i| (0..3).map(|k| r1[3 * i + k] * r0[3 * i + k]).sum::<f64>())
        .sum();
    ((trace - 1.0) / 2.0).clamp(-1.0, 1.0).acos()
}

/// Moves from h2r's start pose at 0.2 and 0.5 of the step limit along each axis, each against
/// the same episode without the command (the arm's own settling cancels out): asserts each move
/// covers the commanded distance within 20 % and drifts sideways by less than `drift[axis]` of
/// it. `-- --nocapture` prints the drifts the callers' comments report.
fn assert_line_moves(track: bool, drift: [f64; 3]) {
    for cmd in [0.2, 0.5] {
        for axis in 0..3 {
            let (still, r_still) = palm_pose_after(axis, 0.0, track);
            let (moved, r_moved) = palm_pose_after(axis, cmd, track);
            let turned = angle_between(&r_still, &r_moved);
            let d: Vec<f64> = (0..3).map(|i| moved[i] - still[i]).collect();
            let want = 10.0 * 0.02 * cmd;
            let off: f64 = (0..3)
                .filter(|i| *i != axis)
                .map(|i| d[i] * d[i])
                .sum::<f64>()
                .sqrt();
            eprintln!(
                "track {track}, axis {axis}, command {cmd}: moved {:.4} m (commanded {want:.3}), \
                 {:.1} % sideways, palm turned {turned:.3} rad",
                d[axis],
                100.0 * off / d[axis].abs()
            );
            assert!(
                (d[axis] - want).abs() < 0.2 * want,
                "track {track}, axis {axis}, command {cmd}: moved {:.4} m along it (commanded \
                 {want:.3})",
                d[axis]
            );
            assert!(
                off < drift[axis] * d[axis].abs(),
                "track {track}, axis {axis}, command {cmd}: {off:.4} m off the commanded line \
                 ({d:?})"
            );
        }
    }
}

#[test]
fn ee_delta_moves_the_palm_as_commanded() {
    // Largest sideways drift per axis as a share of the distance moved. Measured at 0.2 and 0.5
    // of the step limit from h2r's start pose: x 2 % and 5 %, y 14 % and 7 %, z 32 % and 24 %.
    // Vertical moves from the start pose drift sideways by about a third of their length: a known
    // limitation of `ee_delta` there (not the servo-lead clamp, which never engages in these
    // moves); the bounds fail a worse drift.
    assert_line_moves(false, [0.1, 0.2, 0.4]);
}

#[test]
fn tracked_ee_delta_moves_the_palm_along_the_commanded_line() {
    // The same moves with `track = true`. Measured: x 0.3 % and 0.4 %, y 0.6 % and 0.2 %, z 1.3 %
    // and 1.1 %. The closed loop keeps the position on the line; where the elbow's limit makes
    // the pose unreachable the orientation gives (`-- --nocapture`: the palm turns 0.2 rad over
    // the 10 cm vertical move, 0.1 rad open loop).
    assert_line_moves(true, [0.03, 0.03, 0.03]);
}

#[test]
fn ee_delta_turns_the_palm_about_the_commanded_axis() {
    assert_turns(false);
}

#[test]
fn tracked_ee_delta_turns_the_palm_about_the_commanded_axis() {
    assert_turns(true);
}

/// From r2h's start (seed 1), 8 steps at half the rotation limit about world z turn the palm
/// by 0.2 rad about z, tracked or not.
fn assert_turns(track: bool) {
    let mut e = handover_env("handover-r2h", 1, track);
    let mut a = vec![0.0; 7];
    a[6] = 1.0;
    for _ in 0..10 {
        e.step(&a).unwrap();
    }
    let (_, r0) = palm(&e);
    // Rotate about world z at 0.5 of the 0.05 rad step limit for 8 steps: 0.2 rad.
    a[5] = 0.5;
    for _ in 0..8 {
        e.step(&a).unwrap();
    }
    a[5] = 0.0;
    for _ in 0..15 {
        e.step(&a).unwrap();
    }
    let (_, r1) = palm(&e);
    // Relative rotation R1 R0^T; its angle and its axis (world frame).
    let m0 = |r: &[f64; 9], i: usize, j: usize| r[3 * i + j];
    let rel: [[f64; 3]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|j| (0..3).map(|k| m0(&r1, i, k) * m0(&r0, j, k)).sum())
    });
    let angle = ((rel[0][0] + rel[1][1] + rel[2][2] - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos();
    let axis = [
        rel[2][1] - rel[1][2],
        rel[0][2] - rel[2][0],
        rel[1][0] - rel[0][1],
    ];
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    assert!(
        (angle - 0.2).abs() < 0.04,
        "track {track}: turned {angle:.3} rad (commanded 0.200)"
    );
    assert!(
        axis[2] / n > 0.95,
        "track {track}: about {:?}",
        axis.map(|v| v / n)
    );
}

/// A full-rate retreat (-x) for 25 steps after 8 steps of advance from r2h's start (seed
/// 3012): the palm's displacement over the retreat, and the share of it off the retreat line.
fn retreat(track: bool) -> ([f64; 3], f64) {
    let mut e = handover_env("handover-r2h", 3012, track);
    let mut a = vec![0.0; 7];
    a[6] = 1.0;
    a[0] = 1.0;
    for _ in 0..8 {
        e.step(&a).unwrap();
    }
    let start = palm(&e).0;
    a[0] = -1.0;
    for _ in 0..25 {
        e.step(&a).unwrap();
    }
    let end = palm(&e).0;
    let d: [f64; 3] = std::array::from_fn(|i| end[i] - start[i]);
    let off = (d[1] * d[1] + d[2] * d[2]).sqrt();
    let j4 = e.world().handles().arm[3];
    let range = e.world().model().jnt_range()[j4.joint];
    eprintln!(
        "retreat (track {track}): moved {:.3} m back, {:.3} m sideways, {:.3} m up ({:.0} % of \
         the retreat off it); joint 4 at {:.3} rad (range {:.3}..{:.3}), its servo target {:.3}",
        -d[0],
        d[1].abs(),
        d[2],
        100.0 * off / d[0].abs(),
        e.world().arm_qpos()[3],
        range[0],
        range[1],
        e.world().data().ctrl()[j4.actuator]
    );
    (d, off)
}

#[test]
fn ee_delta_retreat_from_r2h_start_drifts_no_worse_than_measured() {
    // A known limitation (docs/environments/handover.md, action modes): from r2h's start pose joint 4 sits at its limit,
    // and a full-rate retreat (-x) after a short advance drifts sideways and up about as far as it
    // goes back (measured: 0.18 m back, 0.19 m sideways, 0.11 m up, 121 % of the retreat). The
    // bounds fail a retreat that stalls or drifts worse; `-- --nocapture` prints the numbers.
    let (d, off) = retreat(false);
    assert!(d[0] < -0.12, "retreated only {:.3} m ({d:?})", d[0]);
    assert!(off < 1.5 * d[0].abs(), "{off:.3} m off the line ({d:?})");
}

#[test]
fn tracked_ee_delta_retreats_from_r2h_start_along_the_line() {
    // The same retreat with `track = true`. Measured: 0.175 m back, 0.088 m sideways, 0.010 m
    // down, 50 % of the retreat off the line (121 % open loop). Not straight: joint 4 (the elbow)
    // starts at its limit, which fixes the shoulder-wrist distance until the other joints have
    // moved the wrist, and the command the palm cannot follow is pulled back toward it.
    let (d, off) = retreat(true);
    assert!(d[0] < -0.12, "retreated only {:.3} m ({d:?})", d[0]);
    assert!(off < 0.7 * d[0].abs(), "{off:.3} m off the line ({d:?})");
}

#[test]
fn a_blocked_tracked_command_stays_within_its_lead() {
    // Driving the tracker past what the arm can reach (down into the table, then back at the
    // elbow's limit): the command never leads the palm by more than its lead plus one step.
    let mut e = handover_env("handover-r2h", 3012, true);
    let mut tracker = PalmTracker::new();
    let site = e.world().handles().palm_site;
    let lead = LEAD_STEPS * 0.02 + 0.02 + 1e-9;
    for (k, dp) in [[0.0, 0.0, -0.02], [-0.02, 0.0, 0.0]]
        .iter()
        .flat_map(|d| std::iter::repeat_n(*d, 40))
        .enumerate()
    {
        tracker
            .step(e.world_mut(), dp, [0.0; 3], 0.02, 0.05)
            .unwrap();
        e.world_mut().step_n(10).unwrap();
        let (c, _) = tracker.command().unwrap();
        let p = e.world().site_pos(site);
        let gap = ((c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2) + (c[2] - p[2]).powi(2)).sqrt();
        assert!(
            gap <= lead,
            "step {k}: the command leads the palm by {gap:.3} m"
        );
    }
}

#[test]
fn tracked_ee_delta_needs_a_task_that_keeps_the_command() {
    let mut e = handover_env("handover-r2h", 1, false);
    let mode = ActionMode::EeDelta {
        max_translation: 0.02,
        max_rotation: 0.05,
        track: true,
    };
    let err = mode
        .apply(e.world_mut(), &[0.0; 7])
        .unwrap_err()
        .to_string();
    assert!(err.contains("track = true"), "{err}");
    // Through a handover env it works and moves the palm.
    let mut e = handover_env("handover-r2h", 1, true);
    let before = palm(&e).0;
    let mut a = vec![0.0; 7];
    a[6] = 1.0;
    a[2] = 1.0;
    for _ in 0..10 {
        e.step(&a).unwrap();
    }
    assert!(
        palm(&e).0[2] - before[2] > 0.1,
        "{before:?} -> {:?}",
        palm(&e).0
    );
}

#[test]
fn the_tracked_mode_is_a_config_field_and_a_misspelt_one_is_refused() {
    let cfg = TaskConfig::from_toml(
        "handover-r2h",
        "[action_mode.ee_delta]\ntrack = true\n",
        "tracked.toml",
    )
    .unwrap();
    let TaskConfig::Handover(c) = &cfg else {
        panic!("a handover config");
    };
    assert!(matches!(
        c.action_mode,
        ActionMode::EeDelta { track: true, max_translation, .. } if max_translation == 0.02
    ));
    assert!(cfg.to_toml().contains("track = true"), "{}", cfg.to_toml());
    // The open-loop default writes no `track`, so configs saved before it existed read the same.
    let default = TaskConfig::default_for("handover-r2h").unwrap().to_toml();
    assert!(!default.contains("track"), "{default}");
    let err = TaskConfig::from_toml(
        "handover-r2h",
        "[action_mode.ee_delta]\ntrak = true\n",
        "typo.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("trak") && err.contains("typo.toml"), "{err}");
}
