//! `still`, the example of `docs/guides/add-a-policy.md`: the registry lists and builds it on
//! the handover tasks only, and in an episode its palm stays where it started while the hand
//! keeps its starting closure.

use hrigym_agents::drivers::{driver_names, make_driver};
use hrigym_sim::env::{Env, EnvConfig, Step, TaskConfig};
use hrigym_sim::error::SimResult;
use hrigym_sim::overlay::Overlay;
use hrigym_sim::policy::Driver;
use hrigym_sim::rollout::{EpisodeHook, run_episode};
use hrigym_sim::task::segment_range;

fn env_of(task: &str) -> Env {
    let mut cfg = TaskConfig::default_for(task).unwrap();
    cfg.settings_mut().set_privileged(false);
    Env::from_scene(hrigym_sim::DEFAULT_SCENE, task, cfg, EnvConfig::default()).unwrap()
}

/// The palm positions of an episode.
struct Palm {
    range: std::ops::Range<usize>,
    seen: Vec<[f64; 3]>,
}

impl Palm {
    fn push(&mut self, obs: &[f64]) {
        let p = &obs[self.range.clone()];
        self.seen.push([p[0], p[1], p[2]]);
    }
}

impl EpisodeHook for Palm {
    fn on_reset(&mut self, _env: &mut Env, obs: &[f64], _o: &Overlay) -> SimResult<()> {
        self.push(obs);
        Ok(())
    }
    fn on_step(&mut self, _env: &mut Env, step: &Step, _o: &Overlay) -> SimResult<()> {
        self.push(&step.obs);
        Ok(())
    }
}

#[test]
fn still_is_registered_for_the_handover_tasks_only() {
    for task in ["handover-h2r", "handover-r2h"] {
        let names = driver_names(task).unwrap();
        assert!(
            names.iter().any(|d| d.name == "still" && !d.privileged),
            "{task}: {names:?}"
        );
    }
    let tele = driver_names("telemanip").unwrap();
    assert!(tele.iter().all(|d| d.name != "still"), "{tele:?}");
    let err = make_driver("still", &env_of("telemanip"))
        .expect_err("still on telemanip")
        .to_string();
    assert!(
        err.contains("unknown controller or policy 'still'"),
        "{err}"
    );
}

#[test]
fn the_palm_stays_put_and_the_hand_keeps_its_closure() {
    for (task, closure) in [("handover-h2r", -1.0), ("handover-r2h", 1.0)] {
        let mut env = env_of(task);
        let Driver::Observation(mut policy) = make_driver("still", &env).unwrap() else {
            panic!("still is observation-only")
        };
        let obs = env.reset(Some(1000)).unwrap();
        let mut a = vec![9.0; env.action_len()];
        policy.act(&obs, &mut a).unwrap();
        assert_eq!(a, [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, closure], "{task}");
        let range = segment_range(&env.observation_layout(), "palm_pos").unwrap();
        let mut palm = Palm {
            range,
            seen: Vec::new(),
        };
        let mut driver = Driver::Observation(policy);
        let end = run_episode(&mut env, &mut driver, 1000, &mut palm).unwrap();
        assert!(end.steps > 10, "{task}: {} steps", end.steps);
        let first = palm.seen[0];
        let drift = palm
            .seen
            .iter()
            .map(|p| {
                (0..3)
                    .map(|i| (p[i] - first[i]).powi(2))
                    .sum::<f64>()
                    .sqrt()
            })
            .fold(0.0, f64::max);
        assert!(drift < 0.01, "{task}: the palm moved {drift} m");
    }
}
