//! The `handover_close` camera frames the exchange: through oracle handovers in both directions
//! the handed cube projects into the central third of its image and appears several times larger
//! than in the room-wide `front` camera; it renders; and following the cube changes no physics
//! (the focus is a mocap body without geoms).

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::human::camera::SensorCamera;
use hrigym_sim::registry::make_controller;
use hrigym_sim::render::{RenderOptions, Renderer};
use hrigym_sim::task::handover::HandoverConfig;

fn env(task: &str) -> Env {
    let (m, h) = shared();
    let cfg: TaskConfig = HandoverConfig {
        privileged: true,
        ..Default::default()
    }
    .into();
    Env::new(m, h, task, cfg, EnvConfig::default()).unwrap()
}

/// The handed cube's centre and edge length (the task's cube is the one that moves most).
fn cube(e: &Env, start: &[[f64; 3]; 3]) -> ([f64; 3], f64) {
    let w = e.world();
    let (i, _) = (0..3)
        .map(|i| {
            let p = w.cube_pose(i).unwrap().0;
            (i, hrigym_sim::math::dist3(p, start[i]))
        })
        .fold((0, -1.0), |b, x| if x.1 > b.1 { x } else { b });
    (w.cube_pose(i).unwrap().0, w.handles().cubes[i].edge)
}

#[test]
fn the_close_up_keeps_the_handed_cube_central_and_large() {
    let (w, h) = (320u32, 240u32);
    for task in ["handover-r2h", "handover-h2r"] {
        let mut e = env(task);
        e.reset(Some(7)).unwrap();
        let mut ctrl = make_controller("oracle", e.task()).unwrap();
        let start: [[f64; 3]; 3] = std::array::from_fn(|i| e.world().cube_pose(i).unwrap().0);
        let mut a = vec![0.0; 7];
        let (mut checked, mut ratio_min) = (0, f64::INFINITY);
        for k in 0..300 {
            let p = e.task().privileged(e.world());
            ctrl.act(e.world(), &p, &mut a);
            let s = e.step(&a).unwrap();
            if k % 5 == 4 && k >= 20 {
                let (c, edge) = cube(&e, &start);
                let close =
                    SensorCamera::from_data(e.world().data(), "handover_close", w, h).unwrap();
                let front = SensorCamera::from_data(e.world().data(), "front", w, h).unwrap();
                let px = close
                    .project(c)
                    .expect("the cube is in front of the camera");
                assert!(
                    px[0] > w as f64 / 3.0
                        && px[0] < 2.0 * w as f64 / 3.0
                        && px[1] > h as f64 / 3.0
                        && px[1] < 2.0 * h as f64 / 3.0,
                    "{task} step {k}: the cube projects to {px:?} in a {w}x{h} close-up"
                );
                // Apparent size: the focal length over the depth, per camera.
                let size = |cam: &SensorCamera| cam.focal() * edge / cam.depth(c);
                ratio_min = ratio_min.min(size(&close) / size(&front));
                checked += 1;
            }
            if s.terminated || s.truncated {
                break;
            }
        }
        assert!(checked >= 10, "{task}: only {checked} frames checked");
        assert!(
            ratio_min > 2.5,
            "{task}: the close-up magnifies the cube only {ratio_min:.2}x"
        );
        let mut r = Renderer::new(
            e.world().model(),
            &RenderOptions {
                width: w,
                height: h,
                camera: "handover_close".into(),
                ..Default::default()
            },
        )
        .unwrap();
        assert_eq!(
            r.render(e.world_mut().data_mut()).unwrap().len(),
            (w * h * 3) as usize
        );
    }
}

#[test]
fn following_the_cube_changes_no_physics() {
    // The shipped scene without the focus body and its camera: the same episode, bit for bit.
    let tmp = tempfile::tempdir().unwrap();
    let assets = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets");
    for f in ["scene.xml", "allegro_right.xml", "iiwa14.xml"] {
        std::fs::copy(assets.join(f), tmp.path().join(f)).unwrap();
    }
    let path = tmp.path().join("scene.xml");
    let text = std::fs::read_to_string(&path).unwrap();
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            !l.contains("name=\"exchange_focus\"") && !l.contains("name=\"handover_close\"")
        })
        .collect();
    assert_eq!(kept.len() + 2, text.lines().count());
    std::fs::write(&path, kept.join("\n")).unwrap();
    let bare = std::sync::Arc::new(hrigym_sim::scene::load_model(&path).unwrap());
    let bare_h = std::sync::Arc::new(hrigym_sim::handles::SceneHandles::resolve(&bare).unwrap());
    assert!(bare_h.exchange_focus.is_none());
    for task in ["handover-r2h", "handover-h2r"] {
        let cfg: TaskConfig = HandoverConfig {
            privileged: true,
            ..Default::default()
        }
        .into();
        let mut without = Env::new(
            bare.clone(),
            bare_h.clone(),
            task,
            cfg,
            EnvConfig::default(),
        )
        .unwrap();
        let mut with = env(task);
        for e in [&mut with, &mut without] {
            e.reset(Some(11)).unwrap();
        }
        let mut ctrl = make_controller("oracle", with.task()).unwrap();
        let mut a = vec![0.0; 7];
        for k in 0..150 {
            let p = with.task().privileged(with.world());
            ctrl.act(with.world(), &p, &mut a);
            let (s, t) = (with.step(&a).unwrap(), without.step(&a).unwrap());
            assert_eq!(s.obs, t.obs, "{task} step {k}");
            assert_eq!(
                with.world().data().qpos(),
                without.world().data().qpos(),
                "{task} step {k}"
            );
            if s.terminated || s.truncated {
                break;
            }
        }
    }
}
