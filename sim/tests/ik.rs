//! The end-effector action mode does what it says: a constant palm-delta action moves the palm
//! along the commanded direction by about the commanded distance, and a rotation command turns
//! the palm about the commanded axis.

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};

fn palm(e: &Env) -> ([f64; 3], [f64; 9]) {
    let h = e.world().handles().clone();
    (
        e.world().site_pos(h.palm_site),
        e.world().site_mat(h.palm_site),
    )
}

/// A `handover-r2h` env reset with `seed`.
fn r2h_env(seed: u64) -> Env {
    let (m, h) = shared();
    let cfg = TaskConfig::default_for("handover-r2h").unwrap();
    let mut e = Env::new(m, h, "handover-r2h", cfg, EnvConfig::default()).unwrap();
    e.reset(Some(seed)).unwrap();
    e
}

/// The palm after 10 settling steps, 10 steps of `command` on `axis` and 15 still steps.
fn palm_after(axis: usize, command: f64) -> [f64; 3] {
    let (m, h) = shared();
    let cfg = TaskConfig::default_for("handover-h2r").unwrap();
    let mut e = Env::new(m, h, "handover-h2r", cfg, EnvConfig::default()).unwrap();
    e.reset(Some(2)).unwrap();
    let mut a = vec![0.0; 7];
    a[6] = -1.0;
    for k in 0..35 {
        a[axis] = if (10..20).contains(&k) { command } else { 0.0 };
        e.step(&a).unwrap();
    }
    palm(&e).0
}

#[test]
fn ee_delta_moves_the_palm_as_commanded() {
    // Largest sideways drift per axis as a share of the distance moved. Measured at 0.2 and 0.5
    // of the step limit from h2r's start pose: x 2 % and 5 %, y 14 % and 7 %, z 32 % and 24 %.
    // Vertical moves from the start pose drift sideways by about a third of their length: a known
    // limitation of `ee_delta` there (not the servo-lead clamp, which never engages in these
    // moves); the bounds fail a worse drift.
    let drift = [0.1, 0.2, 0.4];
    for cmd in [0.2, 0.5] {
        for axis in 0..3 {
            // Against the same episode without the command (the arm's own settling cancels out).
            let still = palm_after(axis, 0.0);
            let moved = palm_after(axis, cmd);
            let d: Vec<f64> = (0..3).map(|i| moved[i] - still[i]).collect();
            let want = 10.0 * 0.02 * cmd;
            let off: f64 = (0..3)
                .filter(|i| *i != axis)
                .map(|i| d[i] * d[i])
                .sum::<f64>()
                .sqrt();
            // `cargo test --test ik -- --nocapture` prints the drift the comment above reports.
            eprintln!(
                "axis {axis}, command {cmd}: moved {:.4} m (commanded {want:.3}), {:.1} % sideways",
                d[axis],
                100.0 * off / d[axis].abs()
            );
            assert!(
                (d[axis] - want).abs() < 0.2 * want,
                "axis {axis}, command {cmd}: moved {:.4} m along it (commanded {want:.3})",
                d[axis]
            );
            let off: f64 = (0..3)
                .filter(|i| *i != axis)
                .map(|i| d[i] * d[i])
                .sum::<f64>()
                .sqrt();
            assert!(
                off < drift[axis] * d[axis].abs(),
                "axis {axis}, command {cmd}: {off:.4} m off the commanded line ({d:?})"
            );
        }
    }
}

#[test]
fn ee_delta_turns_the_palm_about_the_commanded_axis() {
    let mut e = r2h_env(1);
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
        "turned {angle:.3} rad (commanded 0.200)"
    );
    assert!(axis[2] / n > 0.95, "about {:?}", axis.map(|v| v / n));
}

#[test]
fn ee_delta_retreat_from_r2h_start_drifts_no_worse_than_measured() {
    // A known limitation (README, action modes): from r2h's start pose joint 4 sits at its limit,
    // and a full-rate retreat (-x) after a short advance drifts sideways and up about as far as it
    // goes back (measured: 0.18 m back, 0.19 m sideways, 0.11 m up, 121 % of the retreat). The
    // bounds fail a retreat that stalls or drifts worse; `-- --nocapture` prints the numbers.
    let mut e = r2h_env(3012);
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
    let d: Vec<f64> = (0..3).map(|i| end[i] - start[i]).collect();
    let off = (d[1] * d[1] + d[2] * d[2]).sqrt();
    let j4 = e.world().handles().arm[3];
    let range = e.world().model().jnt_range()[j4.joint];
    eprintln!(
        "retreat: moved {:.3} m back, {:.3} m sideways, {:.3} m up ({:.0} % of the retreat off \
         it); joint 4 at {:.3} rad (range {:.3}..{:.3}), its servo target {:.3}",
        -d[0],
        d[1].abs(),
        d[2],
        100.0 * off / d[0].abs(),
        e.world().arm_qpos()[3],
        range[0],
        range[1],
        e.world().data().ctrl()[j4.actuator]
    );
    assert!(d[0] < -0.12, "retreated only {:.3} m ({d:?})", d[0]);
    assert!(off < 1.5 * d[0].abs(), "{off:.3} m off the line ({d:?})");
}
