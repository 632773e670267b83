//! The world layer: loading, handles, stepping, resets, divergence and bad input.

use std::path::PathBuf;

use hrigym_sim::{SimError, World};

fn scene() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/scene.xml")
}

#[test]
fn scene_loads_with_every_handle() {
    let world = World::load(scene()).expect("scene loads");
    let h = world.handles();
    assert_eq!(world.model().ffi().nu, 7 + 16 + 20);
    let edges: Vec<f64> = h.cubes.iter().map(|c| c.edge).collect();
    assert_eq!(edges, vec![0.025, 0.055, 0.075]);
    assert_eq!(h.human.keypoints.len(), 22);
    assert!(!h.robot_geoms.is_empty() && !h.human.geoms.is_empty());
    // Robot and human geoms are disjoint sets.
    assert!(h.robot_geoms.iter().all(|g| !h.human.geoms.contains(g)));
}

#[test]
fn cubes_have_realistic_masses() {
    let world = World::load(scene()).unwrap();
    let masses = world.model().body_mass();
    for (cube, expected) in world.handles().cubes.iter().zip([0.0109, 0.1165, 0.2953]) {
        let m = masses[cube.body];
        assert!(
            (m - expected).abs() < 1e-3,
            "cube mass {m} kg, expected {expected} (wood, 700 kg/m^3)"
        );
    }
}

#[test]
fn arm_holds_home_and_cubes_rest_on_the_table() {
    let mut world = World::load(scene()).unwrap();
    world.reset_keyframe("arm/home").unwrap();
    let home = hrigym_sim::handles::ARM_HOME;
    world.set_arm_targets(&home).unwrap();
    world.step_n(1500).expect("3 s without divergence");
    let q = world.arm_qpos();
    for (a, b) in q.iter().zip(home) {
        assert!((a - b).abs() < 0.01, "arm drifted from home: {q:?}");
    }
    for i in 0..3 {
        let (p, _) = world.cube_pose(i).unwrap();
        let half = world.handles().cubes[i].edge / 2.0;
        assert!(
            (p[2] - (0.75 + half)).abs() < 2e-3,
            "cube {i} not resting on the table: z = {}",
            p[2]
        );
    }
}

#[test]
fn human_wrist_follows_its_mocap_target() {
    let mut world = World::load(scene()).unwrap();
    let target = [0.45, 0.0, 0.95];
    world
        .set_human_wrist_target(&target, &[0.0, 0.0, 0.0, 1.0])
        .unwrap();
    world.step_n(500).unwrap();
    let root = world.handles().human.root_body;
    let p = world.data().xpos()[root];
    let err: f64 = (0..3)
        .map(|i| (p[i] - target[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(err < 5e-3, "human wrist is {err} m from its target");
}

#[test]
fn human_fingers_close_on_command() {
    let mut world = World::load(scene()).unwrap();
    let open = world.keypoints();
    let aperture = |kp: &[[f64; 3]; 22]| {
        let (t, i) = (kp[5], kp[9]);
        ((t[0] - i[0]).powi(2) + (t[1] - i[1]).powi(2) + (t[2] - i[2]).powi(2)).sqrt()
    };
    let mut close = [0.0; 20];
    close[1] = 0.8;
    close[2] = 0.6;
    close[3] = 0.8;
    close[5] = 1.2;
    close[6] = 1.2;
    close[7] = 0.8;
    world.set_human_finger_targets(&close).unwrap();
    world.step_n(500).unwrap();
    let closed = world.keypoints();
    assert!(
        aperture(&closed) < aperture(&open) - 0.02,
        "thumb-index aperture did not close: {} -> {}",
        aperture(&open),
        aperture(&closed)
    );
}

#[test]
fn stepping_is_deterministic() {
    let run = || {
        let mut w = World::load(scene()).unwrap();
        w.reset_keyframe("arm/home").unwrap();
        w.set_hand_targets(&[0.5; 16]).unwrap();
        w.step_n(300).unwrap();
        w.data().qpos().to_vec()
    };
    let (a, b) = (run(), run());
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
}

#[test]
fn exploding_state_is_an_error_value() {
    let mut world = World::load(scene()).unwrap();
    let dof = world.handles().cubes[0].dof;
    world.data_mut().qvel_mut()[dof] = 1e6;
    match world.step() {
        Err(SimError::Diverged { reason, .. }) => assert!(!reason.is_empty()),
        other => panic!("expected divergence, got {other:?}"),
    }
}

#[test]
fn nan_state_is_an_error_value() {
    let mut world = World::load(scene()).unwrap();
    let q = world.handles().arm[1].qpos;
    world.data_mut().qpos_mut()[q] = f64::NAN;
    let err = world.step().unwrap_err();
    assert!(matches!(err, SimError::Diverged { .. }), "got {err}");
    // After a reset the world runs again.
    world.reset();
    world.step_n(10).unwrap();
}

#[test]
fn unknown_keyframe_lists_the_valid_ones() {
    let mut world = World::load(scene()).unwrap();
    let msg = world.reset_keyframe("nope").unwrap_err().to_string();
    assert!(msg.contains("nope") && msg.contains("arm/home"), "{msg}");
}

#[test]
fn wrong_length_and_non_finite_commands_are_rejected() {
    let mut world = World::load(scene()).unwrap();
    let msg = world.set_arm_targets(&[0.0; 6]).unwrap_err().to_string();
    assert!(msg.contains("expected 7") && msg.contains("got 6"), "{msg}");
    let mut bad = [0.0; 16];
    bad[3] = f64::INFINITY;
    let msg = world.set_hand_targets(&bad).unwrap_err().to_string();
    assert!(msg.contains("element 3"), "{msg}");
    assert!(world.set_human_wrist_target(&[0.0; 3], &[0.0; 4]).is_err());
    assert!(world.cube_pose(3).is_err());
}

#[test]
fn missing_file_names_the_file() {
    let msg = World::load("/no/such/scene.xml").unwrap_err().to_string();
    assert!(msg.contains("/no/such/scene.xml"), "{msg}");
}

#[test]
fn malformed_mjcf_names_the_file_and_mujocos_message() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.xml");
    std::fs::write(
        &path,
        "<mujoco><worldbody><body><geom type='box'/></body></worldbody>",
    )
    .unwrap();
    let msg = World::load(&path).unwrap_err().to_string();
    assert!(msg.contains("broken.xml"), "{msg}");
    std::fs::write(
        &path,
        "<mujoco><worldbody><geom type='sphere' size='-1'/></worldbody></mujoco>",
    )
    .unwrap();
    let msg = World::load(&path).unwrap_err().to_string();
    assert!(msg.contains("broken.xml") && msg.len() > 40, "{msg}");
}

#[test]
fn a_scene_without_the_hrigym_names_says_which_is_missing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.xml");
    std::fs::write(
        &path,
        "<mujoco><worldbody><geom type='plane' size='1 1 1'/></worldbody></mujoco>",
    )
    .unwrap();
    let msg = World::load(&path).unwrap_err().to_string();
    assert!(msg.contains("arm/joint1"), "{msg}");
}

#[test]
fn malformed_mount_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.xml");
    std::fs::write(
        &path,
        "<mujoco><custom><text name='hrigym:mount:x/' data='a.xml world 0 0'/></custom><worldbody/></mujoco>",
    )
    .unwrap();
    let msg = World::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("hrigym:mount:x/") && msg.contains("expected 9 fields"),
        "{msg}"
    );
}
