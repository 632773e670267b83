//! Physics presets: what each changes in the compiled scene, and what it leaves alone.

use std::path::PathBuf;
use std::sync::Arc;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::mujoco_rs::prelude::*;
use hrigym_sim::physics::{Physics, PhysicsSettings};
use hrigym_sim::scene::{load_model, load_model_with};
use hrigym_sim::task::handover::HandoverConfig;

fn scene() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/scene.xml")
}

/// What a geom is, by the body it hangs on (the scene's names).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    Arm { base: bool },
    Hand,
    Human,
    Object,
    Static,
}

fn parts(model: &MjModel) -> Vec<Option<Part>> {
    let body_name = |b: usize| {
        model
            .id_to_name(MjtObjBase::mjOBJ_BODY, b)
            .unwrap_or("")
            .to_string()
    };
    (0..model.ffi().ngeom as usize)
        .map(|g| {
            if model.geom_contype()[g] == 0 && model.geom_conaffinity()[g] == 0 {
                return None;
            }
            let b = model.geom_bodyid()[g] as usize;
            let name = body_name(b);
            Some(if name.starts_with("hand/") {
                Part::Hand
            } else if let Some(link) = name.strip_prefix("arm/") {
                Part::Arm {
                    base: matches!(link, "base" | "link1" | "link2"),
                }
            } else if name.starts_with("human") || name.starts_with("h_") {
                Part::Human
            } else if name.starts_with("cube") || name == "dial" {
                Part::Object
            } else {
                Part::Static
            })
        })
        .collect()
}

fn collide(model: &MjModel, a: usize, b: usize) -> bool {
    let (t, c) = (model.geom_contype(), model.geom_conaffinity());
    (t[a] & c[b]) != 0 || (t[b] & c[a]) != 0
}

/// The filtering's rule, stated on parts: the robot (arm and hand) never meets itself, the
/// arm's first three bodies never meet the static world, the human never meets itself or the
/// static world; every other pair may collide.
fn should_collide(a: Part, b: Part) -> bool {
    use Part::*;
    let robot = |p: Part| matches!(p, Arm { .. } | Hand);
    match (a, b) {
        (x, y) if robot(x) && robot(y) => false,
        (Arm { base: true }, Static) | (Static, Arm { base: true }) => false,
        (Human, Human) | (Human, Static) | (Static, Human) => false,
        (Static, Static) => false,
        _ => true,
    }
}

#[test]
fn filtering_keeps_exactly_the_pairs_the_tasks_need() {
    let model = load_model_with(scene(), Physics::Filtered).unwrap();
    let parts = parts(&model);
    let mut checked = 0;
    for a in 0..parts.len() {
        for b in a + 1..parts.len() {
            let (Some(pa), Some(pb)) = (parts[a], parts[b]) else {
                continue;
            };
            assert_eq!(
                collide(&model, a, b),
                should_collide(pa, pb),
                "geoms {a} ({pa:?}) and {b} ({pb:?})"
            );
            checked += 1;
        }
    }
    assert!(checked > 1000, "only {checked} pairs checked");
    // The visual-only dial mark stays out of collision.
    let none = parts.iter().filter(|p| p.is_none()).count();
    assert!(none >= 1);
}

#[test]
fn the_default_preset_is_the_scene_as_written() {
    let plain = load_model(scene()).unwrap();
    let preset = load_model_with(scene(), Physics::Default).unwrap();
    assert_eq!(plain.geom_contype(), preset.geom_contype());
    assert_eq!(plain.geom_conaffinity(), preset.geom_conaffinity());
    assert_eq!(plain.opt().timestep, 0.002);
    assert_eq!(PhysicsSettings::of(&plain), PhysicsSettings::default());
    // The scene as written lets the robot's links touch each other (what filtering removes).
    let parts = parts(&plain);
    let robot_pairs = (0..parts.len())
        .flat_map(|a| (a + 1..parts.len()).map(move |b| (a, b)))
        .filter(|&(a, b)| {
            matches!(parts[a], Some(Part::Hand)) && matches!(parts[b], Some(Part::Hand))
        })
        .filter(|&(a, b)| collide(&plain, a, b))
        .count();
    assert!(robot_pairs > 0);
    for p in Physics::ALL {
        let m = load_model_with(scene(), p).unwrap();
        assert_eq!(PhysicsSettings::of(&m), p.settings(), "{}", p.name());
    }
    let zero = PhysicsSettings {
        step_multiple: 0,
        ..PhysicsSettings::default()
    };
    let err = hrigym_sim::scene::load_model_settings(scene(), &zero)
        .unwrap_err()
        .to_string();
    assert!(err.contains("step_multiple"), "{err}");
}

#[test]
fn resting_cubes_sleep_and_the_actors_never_do() {
    let model = Arc::new(load_model_with(scene(), Physics::Filtered).unwrap());
    let mut data = MjData::new(model.clone());
    for _ in 0..400 {
        data.step();
    }
    let name = |b: usize| model.id_to_name(MjtObjBase::mjOBJ_BODY, b).unwrap_or("");
    let asleep: Vec<&str> = (0..model.ffi().nbody as usize)
        .filter(|&b| data.body_awake()[b] == MjtSleepState::mjS_ASLEEP)
        .map(name)
        .collect();
    for cube in ["cube_small", "cube_medium", "cube_large"] {
        assert!(asleep.contains(&cube), "{cube} awake; asleep: {asleep:?}");
    }
    assert!(
        !asleep
            .iter()
            .any(|b| b.starts_with("arm/") || b.starts_with("hand/") || b.starts_with("human")),
        "an actuated body slept: {asleep:?}"
    );
    // Asleep, the cubes' table contacts leave the contact list.
    assert_eq!(data.ffi().ncon, 0);
    let plain = Arc::new(load_model(scene()).unwrap());
    let mut d = MjData::new(plain);
    for _ in 0..400 {
        d.step();
    }
    assert_eq!(
        d.ffi().ncon,
        12,
        "three boxes resting on the table, 4 points each"
    );
}

fn env(model: Arc<MjModel>, physics: Physics) -> hrigym_sim::SimResult<Env> {
    let handles = Arc::new(SceneHandles::resolve(&model).unwrap());
    let cfg = HandoverConfig {
        physics,
        ..HandoverConfig::default()
    };
    Env::new(model, handles, "handover-h2r", cfg, EnvConfig::default())
}

#[test]
fn the_fast_step_keeps_the_control_period() {
    let slow = env(Arc::new(load_model(scene()).unwrap()), Physics::Default).unwrap();
    let fast = env(
        Arc::new(load_model_with(scene(), Physics::Fast).unwrap()),
        Physics::Fast,
    )
    .unwrap();
    assert_eq!(slow.substeps(), 10);
    assert_eq!(fast.substeps(), 5);
    assert!((slow.dt() - fast.dt()).abs() < 1e-15);
    // Same seed, same fast env: bit for bit.
    let run = |mut e: Env| {
        let mut obs = e.reset(Some(3)).unwrap();
        for _ in 0..60 {
            obs = e.step(&[0.0; 7]).unwrap().obs;
        }
        obs
    };
    let model = Arc::new(load_model_with(scene(), Physics::Fast).unwrap());
    let a = run(env(model.clone(), Physics::Fast).unwrap());
    let b = run(env(model, Physics::Fast).unwrap());
    assert_eq!(
        a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}

#[test]
fn a_model_of_other_physics_than_the_task_is_refused() {
    let plain = Arc::new(load_model(scene()).unwrap());
    let err = env(plain, Physics::Fast).unwrap_err().to_string();
    assert!(err.contains("physics") && err.contains("\"fast\""), "{err}");
    let fast = Arc::new(load_model_with(scene(), Physics::Fast).unwrap());
    let err = env(fast, Physics::Default).unwrap_err().to_string();
    assert!(err.contains("\"default\""), "{err}");
}

#[test]
fn configs_name_a_preset_and_a_wrong_name_lists_them() {
    for task in ["handover-h2r", "telemanip"] {
        let cfg = TaskConfig::from_toml(task, "physics = \"fast\"", "test.toml").unwrap();
        assert_eq!(cfg.settings().physics(), Physics::Fast);
        let err = TaskConfig::from_toml(task, "physics = \"quick\"", "test.toml")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("quick") && err.contains("filtered") && err.contains("fast"),
            "{err}"
        );
    }
}

#[test]
fn kinematics_are_the_same_under_every_preset() {
    // The presets change how the scene is simulated, never where its bodies are for a pose:
    // forward kinematics (checked against the reference models in tests/fk_reference.rs) agree
    // bit for bit.
    let plain = Arc::new(load_model(scene()).unwrap());
    let nq = plain.ffi().nq as usize;
    let qpos: Vec<f64> = (0..nq)
        .map(|i| 0.1 * ((i * 7919) % 13) as f64 - 0.6)
        .collect();
    let pose = |model: Arc<MjModel>| {
        let mut d = MjData::new(model);
        d.qpos_mut().copy_from_slice(&qpos);
        d.forward();
        d.xpos()
            .iter()
            .flat_map(|p| p.iter().map(|v| v.to_bits()))
            .collect::<Vec<_>>()
    };
    let reference = pose(plain);
    for p in [Physics::Filtered, Physics::Fast] {
        let m = Arc::new(load_model_with(scene(), p).unwrap());
        assert_eq!(pose(m), reference, "{}", p.name());
    }
}
