//! One contract test over every task (after dm_control's suite test): spaces are honoured, the
//! same seed gives bit-identical trajectories (observations are owned `Vec`s, so none aliases the
//! env's buffers by type), no observation element is constant, initial states are randomised, 1000 random-action steps give
//! no NaN, a VecEnv matches sequential envs at 1 and 2 threads, a diverging simulation ends the
//! episode as truncated with a reason, and bad input is a clear error.

use std::sync::Arc;

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, TaskConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::registry::make_controller;
use hrigym_sim::registry::task_names;
use hrigym_sim::task::handover::HandoverConfig;
use hrigym_sim::task::telemanip::TelemanipConfig;
use hrigym_sim::vec_env::VecEnv;
use rand::{Rng, SeedableRng};

fn env(task: &str) -> Env {
    let (m, h) = shared();
    Env::new(m, h, task, defaults(task), EnvConfig::default()).unwrap()
}

fn defaults(task: &str) -> TaskConfig {
    TaskConfig::default_for(task).unwrap()
}

/// The task's default config with privileged observations, and how many values they add.
fn privileged(task: &str) -> (TaskConfig, usize) {
    match defaults(task) {
        TaskConfig::Handover(c) => (
            HandoverConfig {
                privileged: true,
                ..c
            }
            .into(),
            7,
        ),
        TaskConfig::Telemanip(c) => (
            TelemanipConfig {
                privileged: true,
                ..c
            }
            .into(),
            13,
        ),
    }
}

/// Default action length: end-effector mode for handover, hand targets for telemanip.
fn action_len(task: &str) -> usize {
    if task == "telemanip" { 16 } else { 7 }
}

fn random_action(rng: &mut impl Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| rng.random_range(-1.0..=1.0)).collect()
}

fn rollout(task: &str, seed: u64, steps: usize) -> Vec<Vec<f64>> {
    let mut e = env(task);
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut obs = vec![e.reset(Some(seed)).unwrap()];
    for _ in 0..steps {
        let s = e.step(&random_action(&mut rng, e.action_len())).unwrap();
        // A divergence would end the episode as truncated and the rollout would go on: fail.
        assert!(s.info.diverged.is_none(), "{task}: {:?}", s.info.diverged);
        obs.push(s.obs.clone());
        if s.terminated || s.truncated {
            obs.push(e.reset(None).unwrap());
        }
    }
    obs
}

#[test]
fn spaces_are_honoured() {
    for task in task_names() {
        let mut e = env(task);
        let obs = e.reset(Some(0)).unwrap();
        assert_eq!(obs.len(), e.observation_len(), "{task}");
        assert_eq!(
            e.action_len(),
            action_len(task),
            "{task}: default action mode"
        );
        let s = e.step(&vec![0.0; e.action_len()]).unwrap();
        assert_eq!(s.obs.len(), e.observation_len());
        let (cfg, extra) = privileged(task);
        let (m, h) = shared();
        let mut p = Env::new(m, h, task, cfg, EnvConfig::default()).unwrap();
        assert_eq!(p.reset(Some(0)).unwrap().len(), e.observation_len() + extra);
    }
}

#[test]
fn observations_stay_within_the_registry_bound() {
    // Random actions and each scripted controller, plain and privileged: every element of every
    // observation lies within the task's observation_bound (the Gymnasium space).
    for task in task_names() {
        let bound = hrigym_sim::registry::task_spec(task)
            .unwrap()
            .observation_bound;
        let mut worst = 0.0f64;
        for obs in rollout(task, 11, 800) {
            worst = obs.iter().fold(worst, |m, v| m.max(v.abs()));
        }
        for (cfg, _) in [(defaults(task), 0), privileged(task)] {
            let (m, h) = shared();
            let mut e = Env::new(m, h, task, cfg, EnvConfig::default()).unwrap();
            for name in hrigym_sim::registry::task_spec(task)
                .unwrap()
                .controller_names()
            {
                let mut c = make_controller(name, e.task()).unwrap();
                let obs = e.reset(Some(3)).unwrap();
                worst = obs.iter().fold(worst, |m, v| m.max(v.abs()));
                let mut a = vec![0.0; e.action_len()];
                loop {
                    let p = e.task().privileged(e.world());
                    c.act(e.world(), &p, &mut a);
                    let st = e.step(&a).unwrap();
                    worst = st.obs.iter().fold(worst, |m, v| m.max(v.abs()));
                    if st.terminated || st.truncated {
                        break;
                    }
                }
            }
        }
        assert!(
            worst.is_finite() && worst <= bound,
            "{task}: |obs| reached {worst}, bound {bound}"
        );
        assert!(
            worst > 1.0,
            "{task}: the observations were never checked ({worst})"
        );
    }
}

#[test]
fn same_seed_gives_bit_identical_trajectories() {
    for task in task_names() {
        let (a, b) = (rollout(task, 5, 60), rollout(task, 5, 60));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert!(
                x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()),
                "{task}: trajectories differ"
            );
        }
        assert!(
            rollout(task, 6, 5)[0] != a[0],
            "{task}: another seed gives the same start"
        );
    }
}

#[test]
fn a_seeded_reset_after_an_episode_matches_a_fresh_env() {
    // Envs are reused across episodes (eval-controllers keeps one per worker): a seeded reset
    // must leave nothing of the previous episode behind.
    for task in task_names() {
        let mut used = env(task);
        let mut rng = rand::rngs::StdRng::seed_from_u64(4);
        used.reset(Some(11)).unwrap();
        for _ in 0..150 {
            let s = used
                .step(&random_action(&mut rng, used.action_len()))
                .unwrap();
            if s.terminated || s.truncated {
                break;
            }
        }
        let (a, b) = (
            used.reset(Some(5)).unwrap(),
            env(task).reset(Some(5)).unwrap(),
        );
        assert_eq!(a, b, "{task}: first observation");
        let mut fresh = env(task);
        fresh.reset(Some(5)).unwrap();
        for _ in 0..60 {
            let action = random_action(&mut rng, used.action_len());
            let (x, y) = (used.step(&action).unwrap(), fresh.step(&action).unwrap());
            assert!(
                x.obs
                    .iter()
                    .zip(&y.obs)
                    .all(|(p, q)| p.to_bits() == q.to_bits())
                    && x.reward.to_bits() == y.reward.to_bits(),
                "{task}: a reused env diverges from a fresh one"
            );
            if x.terminated || x.truncated {
                break;
            }
        }
    }
}

#[test]
fn initial_states_are_randomised_and_no_element_is_constant() {
    for task in task_names() {
        let mut e = env(task);
        let starts: Vec<Vec<f64>> = (0..6).map(|s| e.reset(Some(100 + s)).unwrap()).collect();
        assert!(
            starts.windows(2).all(|w| w[0] != w[1]),
            "{task}: resets repeat"
        );
        let obs = rollout(task, 9, 200);
        let n = obs[0].len();
        // Properties of the episode (the cube's edge) are constant within it by design: they
        // must differ between episodes instead.
        let per_episode: Vec<usize> = e
            .observation_layout()
            .iter()
            .filter(|s| s.name == "cube_size")
            .flat_map(|s| hrigym_sim::task::segment_range(&e.observation_layout(), s.name).unwrap())
            .collect();
        for &k in &per_episode {
            assert!(
                starts.iter().any(|o| o[k] != starts[0][k]),
                "{task}: per-episode element {k} is the same in every episode"
            );
        }
        let constant: Vec<usize> = (0..n)
            .filter(|&k| !per_episode.contains(&k) && obs.iter().all(|o| o[k] == obs[0][k]))
            .collect();
        assert!(
            constant.is_empty(),
            "{task}: observation elements {constant:?} never change"
        );
    }
}

#[test]
fn a_thousand_random_steps_give_no_nan() {
    for task in task_names() {
        let obs = rollout(task, 3, 1000);
        assert!(
            obs.iter().flatten().all(|v| v.is_finite()),
            "{task}: non-finite observation"
        );
    }
}

#[test]
fn vec_env_matches_sequential_envs_at_one_and_two_threads() {
    let (m, h) = shared();
    for task in task_names() {
        let n = 3;
        let steps = 40;
        let a_len = action_len(task);
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let actions: Vec<Vec<f64>> = (0..steps)
            .map(|_| random_action(&mut rng, a_len * n))
            .collect();
        let mut runs = Vec::new();
        for threads in [1, 2] {
            let mut v = VecEnv::new(
                m.clone(),
                h.clone(),
                task,
                &defaults(task),
                &EnvConfig::default(),
                n,
                threads,
            )
            .unwrap();
            let mut out = v.reset(20).unwrap();
            for a in &actions {
                out.extend(v.step(a).unwrap().into_iter().map(|s| s.obs));
            }
            runs.push(out);
        }
        // Sequential reference, with the same next-step autoreset.
        let mut seq: Vec<Vec<f64>> = Vec::new();
        let mut envs: Vec<Env> = (0..n)
            .map(|_| {
                Env::new(
                    m.clone(),
                    h.clone(),
                    task,
                    defaults(task),
                    EnvConfig::default(),
                )
                .unwrap()
            })
            .collect();
        let mut done = vec![false; n];
        for (i, e) in envs.iter_mut().enumerate() {
            seq.push(e.reset(Some(20 + i as u64)).unwrap());
        }
        for a in &actions {
            for (i, e) in envs.iter_mut().enumerate() {
                if done[i] {
                    done[i] = false;
                    seq.push(e.reset(None).unwrap());
                } else {
                    let s = e.step(&a[a_len * i..a_len * (i + 1)]).unwrap();
                    done[i] = s.terminated || s.truncated;
                    seq.push(s.obs);
                }
            }
        }
        for r in &runs {
            assert_eq!(r.len(), seq.len());
            assert!(
                r.iter()
                    .zip(&seq)
                    .all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits())),
                "{task}: VecEnv differs from sequential"
            );
        }
    }
}

#[test]
fn a_diverging_simulation_ends_the_episode_as_truncated() {
    for task in task_names() {
        let mut e = env(task);
        e.reset(Some(0)).unwrap();
        let dof = e.world().handles().cubes[2].dof;
        e.world_mut().data_mut().qvel_mut()[dof] = 1e9;
        let s = e.step(&vec![0.0; e.action_len()]).unwrap();
        assert!(s.truncated && !s.terminated, "{task}");
        assert!(
            s.info
                .diverged
                .as_deref()
                .is_some_and(|r| r.contains("diverged")),
            "{task}: {:?}",
            s.info
        );
        assert!(s.obs.iter().all(|v| v.is_finite()));
        let msg = e.step(&vec![0.0; e.action_len()]).unwrap_err().to_string();
        assert!(msg.contains("reset"), "{msg}");
        e.reset(Some(1)).unwrap();
    }
}

#[test]
fn bad_input_is_a_clear_error() {
    let mut e = env("handover-h2r");
    assert!(
        e.step(&[0.0; 7])
            .unwrap_err()
            .to_string()
            .contains("before reset")
    );
    e.reset(Some(0)).unwrap();
    let msg = e.step(&[0.0; 6]).unwrap_err().to_string();
    assert!(msg.contains("expected 7") && msg.contains("got 6"), "{msg}");
    let msg = e
        .step(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("element 1"), "{msg}");
    let msg = e
        .step(&[0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("[-1, 1]"), "{msg}");
    let (m, h) = shared();
    let build_error = |task: &str, cfg: HandoverConfig, env_cfg: EnvConfig| {
        Env::new(m.clone(), h.clone(), task, cfg, env_cfg)
            .unwrap_err()
            .to_string()
    };
    let msg = build_error("juggling", HandoverConfig::default(), EnvConfig::default());
    assert!(
        msg.contains("juggling") && msg.contains("handover-h2r"),
        "{msg}"
    );
    let msg = build_error(
        "handover-h2r",
        HandoverConfig {
            cubes: vec![5],
            ..Default::default()
        },
        EnvConfig::default(),
    );
    assert!(msg.contains("cubes"), "{msg}");
    let msg = build_error(
        "handover-r2h",
        HandoverConfig {
            goal_jitter: 1.0,
            ..Default::default()
        },
        EnvConfig::default(),
    );
    assert!(msg.contains("goal_jitter"), "{msg}");
    for bad in [0.0, 1.5, f64::NAN] {
        let msg = build_error(
            "handover-r2h",
            HandoverConfig {
                shaping_discount: bad,
                ..Default::default()
            },
            EnvConfig::default(),
        );
        assert!(msg.contains("shaping_discount"), "{msg}");
    }
    let msg = build_error(
        "handover-r2h",
        HandoverConfig::default(),
        EnvConfig {
            frame_skip: 0,
            ..Default::default()
        },
    );
    assert!(msg.contains("frame_skip"), "{msg}");
    let msg = make_controller("telepathic", e.task())
        .err()
        .expect("unknown controller is an error")
        .to_string();
    assert!(
        msg.contains("telepathic") && msg.contains("oracle, reactive"),
        "{msg}"
    );
    let mut v = VecEnv::new(
        m.clone(),
        h.clone(),
        "handover-h2r",
        &defaults("handover-h2r"),
        &EnvConfig::default(),
        2,
        1,
    )
    .unwrap();
    v.reset(0).unwrap();
    assert!(
        v.step(&[0.0; 7])
            .unwrap_err()
            .to_string()
            .contains("expected 2 x 7")
    );
}

#[test]
fn handover_welds_hold_the_cube_where_the_hand_kinematics_say() {
    // The human hold: the cube centre 0.35 edge below the thumb-index tips' midpoint (world z in
    // the presenting pose), which the scene's weld relposes must encode.
    use hrigym_sim::human::hand::HumanHand;
    use hrigym_sim::human::layout::HANDOVER_QUAT;
    use hrigym_sim::math::rotate;
    let (m, h) = shared();
    let hand = HumanHand::new(&m).unwrap();
    let mut data = m.make_data();
    let q = HANDOVER_QUAT;
    let inv = [q[0], -q[1], -q[2], -q[3]];
    let up = rotate(inv, [0.0, 0.0, 1.0]);
    for (i, eq) in h.human_holds.iter().enumerate() {
        let edge = h.cubes[i].edge;
        let mid = hand.tip_midpoint(&mut data, edge);
        let expected: Vec<f64> = (0..3).map(|k| mid[k] - 0.35 * edge * up[k]).collect();
        let rel = &m.eq_data()[*eq][3..6];
        let err: f64 = (0..3)
            .map(|k| (rel[k] - expected[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!(
            err < 1e-3,
            "cube {i}: relpose {rel:?} is {err} m from the kinematics' {expected:?}"
        );
    }
}

#[test]
fn the_closed_hand_grips_the_small_cube_at_its_grasp_assist_pose() {
    // The small cube's robot_holds weld sits where the closing thumb meets the index and middle
    // fingertips: held there, the closed hand touches it with the thumb and at least two fingers
    // (the h2r release rule). With the weld pose of the larger cubes (out along the fingers) the
    // thumb cannot reach a 2.5 cm cube, and every small-cube handover timed out.
    use hrigym_sim::handles::ARM_HOME;
    use hrigym_sim::task::action::{HAND_CLOSED, HAND_OPEN};
    // Which fingers touch the small cube after the hand closes on it, held by its weld.
    let closed_on_small = |m: Arc<hrigym_sim::mujoco_rs::prelude::MjModel>,
                           h: Arc<SceneHandles>| {
        let mut w = hrigym_sim::World::with_handles(m, h.clone());
        w.set_robot_qpos(&ARM_HOME, &HAND_OPEN).unwrap();
        w.set_arm_targets(&ARM_HOME).unwrap();
        w.set_hand_targets(&HAND_CLOSED).unwrap();
        w.set_equality(h.robot_holds[0], true);
        w.set_human_wrist_target(&[2.0, 2.0, 1.0], &[1.0, 0.0, 0.0, 0.0])
            .unwrap();
        w.forward();
        w.step_n(500).unwrap();
        w.fingers_touching(h.cubes[0].geom)
    };
    let (m, h) = shared();
    let touched = closed_on_small(m, h);
    let fingers = touched[..3].iter().filter(|t| **t).count();
    assert!(
        touched[3] && fingers >= 2,
        "thumb {} and {fingers} fingers touch the small cube",
        touched[3]
    );
    // The old pose, out along the fingers, fails the same check.
    let assets = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets");
    let dir = tempfile::tempdir().unwrap();
    for f in ["iiwa14.xml", "allegro_right.xml"] {
        std::fs::copy(assets.join(f), dir.path().join(f)).unwrap();
    }
    let scene = std::fs::read_to_string(assets.join("scene.xml")).unwrap();
    let old = scene.replace(
        "relpose=\"0.085 0.009 0.155 1 0 0 0\"",
        "relpose=\"0.045 0 0.19 1 0 0 0\"",
    );
    assert_ne!(old, scene, "the small cube's weld pose is in the scene");
    std::fs::write(dir.path().join("scene.xml"), old).unwrap();
    let m2 = Arc::new(hrigym_sim::scene::load_model(dir.path().join("scene.xml")).unwrap());
    let h2 = Arc::new(SceneHandles::resolve(&m2).unwrap());
    assert!(
        !closed_on_small(m2, h2)[3],
        "the thumb reaches the old pose"
    );
}

#[test]
fn max_steps_truncates_the_episode() {
    let (m, h) = shared();
    let cfg = EnvConfig {
        max_steps: Some(3),
        ..Default::default()
    };
    let mut e = Env::new(m, h, "handover-r2h", HandoverConfig::default(), cfg).unwrap();
    e.reset(Some(0)).unwrap();
    let flags: Vec<bool> = (0..3)
        .map(|_| e.step(&[0.0; 7]).unwrap().truncated)
        .collect();
    assert_eq!(flags, vec![false, false, true]);
    e.reset(Some(0)).unwrap();
    assert!(
        !e.step(&[0.0; 7]).unwrap().truncated,
        "the step count restarts at reset"
    );
}

#[test]
fn an_end_effector_mode_without_limits_takes_the_default_limits() {
    // The Python side sends `{"ee_delta": {}}` and relies on these defaults.
    let cfg = TaskConfig::from_json(
        "handover-h2r",
        serde_json::json!({"action_mode": {"ee_delta": {}}}),
    )
    .unwrap();
    assert_eq!(cfg, defaults("handover-h2r"));
    let cfg = TaskConfig::from_json(
        "handover-h2r",
        serde_json::json!({"action_mode": {"ee_delta": {"max_rotation": 0.1}}}),
    )
    .unwrap();
    assert_ne!(cfg, defaults("handover-h2r"));
}
