//! The library's episode loop and batched rollouts: `run_episode` equals a hand-written loop,
//! hooks see every step, and the vector runner's autoreset steps are marked, carry reward 0 and
//! false flags, ignore their action, and return the next episode's first observation (the
//! ended episode's final observation stays on the row before), with every env matching a
//! sequential single env.

mod common;
use common::shared;

use hrigym_sim::env::{Env, EnvConfig, Step, TaskConfig};
use hrigym_sim::error::SimResult;
use hrigym_sim::overlay::Overlay;
use hrigym_sim::policy::{Driver, Policy};
use hrigym_sim::registry::make_controller;
use hrigym_sim::rollout::{BatchPolicy, EpisodeHook, NoHook, VecRunner, run_episode};
use hrigym_sim::vec_env::VecEnv;

fn env(task: &str, max_steps: Option<usize>) -> Env {
    let (m, h) = shared();
    let cfg = EnvConfig {
        max_steps,
        ..Default::default()
    };
    Env::new(m, h, task, TaskConfig::default_for(task).unwrap(), cfg).unwrap()
}

/// A deterministic open-loop policy: a sine of the step count on every action element.
struct Wave {
    k: usize,
}

impl Policy for Wave {
    fn name(&self) -> &str {
        "wave"
    }
    fn reset(&mut self, _seed: u64) {
        self.k = 0;
    }
    fn act(&mut self, _obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        for (i, o) in out.iter_mut().enumerate() {
            *o = (0.1 * self.k as f64 + i as f64).sin();
        }
        self.k += 1;
        Ok(())
    }
    fn draw(&self, out: &mut Overlay) {
        out.text = Some(format!("step {}", self.k));
    }
}

#[derive(Default)]
struct Recorder {
    resets: usize,
    rewards: Vec<f64>,
    texts: Vec<Option<String>>,
}

impl EpisodeHook for Recorder {
    fn wants_overlay(&self) -> bool {
        true
    }
    fn on_reset(&mut self, _env: &mut Env, _obs: &[f64], o: &Overlay) -> SimResult<()> {
        self.resets += 1;
        self.texts.push(o.text.clone());
        Ok(())
    }
    fn on_step(&mut self, _env: &mut Env, s: &Step, o: &Overlay) -> SimResult<()> {
        self.rewards.push(s.reward);
        self.texts.push(o.text.clone());
        Ok(())
    }
}

#[test]
fn run_episode_equals_a_hand_written_loop_and_the_hook_sees_every_step() {
    for task in ["handover-r2h", "telemanip"] {
        let mut a = env(task, Some(60));
        let mut hook = Recorder::default();
        let mut driver = Driver::Observation(Box::new(Wave { k: 0 }));
        let end = run_episode(&mut a, &mut driver, 7, &mut hook).unwrap();

        let mut b = env(task, Some(60));
        let mut w = Wave { k: 0 };
        let mut obs = b.reset(Some(7)).unwrap();
        let mut act = vec![0.0; b.action_len()];
        let mut rewards = Vec::new();
        loop {
            w.act(&obs, &mut act).unwrap();
            let s = b.step(&act).unwrap();
            rewards.push(s.reward);
            if s.terminated || s.truncated {
                assert_eq!(s.info.metrics, end.metrics, "{task}");
                break;
            }
            obs = s.obs;
        }
        assert_eq!(hook.rewards, rewards, "{task}");
        assert_eq!(end.steps, rewards.len());
        assert_eq!(end.episode_return, rewards.iter().sum::<f64>());
        assert_eq!(hook.resets, 1);
        // The driver's overlay is drawn after its action: "step 0" at the reset, then 1, 2, ...
        assert_eq!(hook.texts[0].as_deref(), Some("step 0"));
        assert_eq!(hook.texts[3].as_deref(), Some("step 3"));
        assert!(end.truncated || end.terminated);
    }
}

#[test]
fn the_oracle_through_run_episode_gives_the_task_truth_in_the_overlay() {
    let mut e = env("handover-r2h", None);
    let mut d = Driver::Privileged(make_controller("oracle", e.task()).unwrap());
    assert!(d.is_privileged());
    struct Truth(Vec<Option<[f64; 3]>>);
    impl EpisodeHook for Truth {
        fn wants_overlay(&self) -> bool {
            true
        }
        fn on_step(&mut self, _e: &mut Env, _s: &Step, o: &Overlay) -> SimResult<()> {
            self.0.push(o.truth_goal);
            Ok(())
        }
    }
    let mut hook = Truth(Vec::new());
    let end = run_episode(&mut e, &mut d, 3, &mut hook).unwrap();
    assert!(end.metrics.success, "{}", end.describe());
    let first = hook.0[0].expect("handover tasks draw their true goal");
    assert!(
        hook.0.iter().all(|g| *g == Some(first)),
        "the goal is fixed per episode"
    );
    let no_hook = run_episode(&mut e, &mut d, 3, &mut NoHook).unwrap();
    assert_eq!(no_hook, end, "a hook changes nothing");
}

/// Zero actions for every env, counting the calls.
struct Zero(usize);
impl BatchPolicy for Zero {
    fn act_batch(&mut self, _obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        self.0 += 1;
        out.fill(0.0);
        Ok(())
    }
}

#[test]
fn vec_runner_marks_autoreset_steps_and_matches_sequential_envs() {
    for task in hrigym_sim::registry::task_names() {
        autoreset_matches_sequential(task);
    }
}

/// Episodes of 7 steps (max_steps), 20 steps of 3 envs: two resets each.
fn autoreset_matches_sequential(task: &str) {
    let (m, h) = shared();
    let cfg = EnvConfig {
        max_steps: Some(7),
        ..Default::default()
    };
    let tc = TaskConfig::default_for(task).unwrap();
    let vec = VecEnv::new(m, h, task, &tc, &cfg, 3, 2).unwrap();
    let mut runner = VecRunner::new(vec, 100).unwrap();
    let mut pol = Zero(0);
    let r = runner.collect(&mut pol, 20).unwrap();
    assert_eq!(pol.0, 20);
    let (n, ol) = (r.num_envs, r.obs_len);
    assert_eq!(r.obs.len(), 20 * n * ol);
    assert_eq!(
        r.episodes.len(),
        2 * n,
        "two episodes of 7 steps ended per env"
    );
    for i in 0..n {
        let mut single = env(task, Some(7));
        let mut obs = single.reset(Some(100 + i as u64)).unwrap();
        let zero = vec![0.0; single.action_len()];
        for t in 0..20 {
            let row = t * n + i;
            assert_eq!(
                &r.obs[row * ol..(row + 1) * ol],
                &obs[..],
                "env {i} step {t}"
            );
            if (t + 1) % 8 == 0 {
                // The step after an episode's end: an autoreset.
                assert!(r.reset_steps[row], "env {i} step {t} is an autoreset");
                assert_eq!(r.rewards[row], 0.0);
                assert!(!r.terminated[row] && !r.truncated[row]);
                obs = single.reset(None).unwrap();
                continue;
            }
            assert!(!r.reset_steps[row], "env {i} step {t}");
            let s = single.step(&zero).unwrap();
            assert_eq!(r.rewards[row], s.reward, "env {i} step {t}");
            assert_eq!(r.truncated[row], s.truncated);
            assert_eq!(
                r.truncated[row],
                (t + 2) % 8 == 0,
                "truncated at the 7th step"
            );
            obs = s.obs;
        }
        assert_eq!(&r.last_obs[i * ol..(i + 1) * ol], &obs[..]);
    }
    for e in &r.episodes {
        assert_eq!(e.steps, 7);
        assert!(e.truncated && !e.terminated);
    }
    assert_eq!(r.episodes[0].seed, Some(100));
    assert_eq!(
        r.episodes[n].seed, None,
        "later episodes continue the env's stream"
    );
}

#[test]
fn a_batch_policy_writing_nan_is_an_error_naming_the_env() {
    struct Bad;
    impl BatchPolicy for Bad {
        fn act_batch(&mut self, _obs: &[f64], out: &mut [f64]) -> SimResult<()> {
            out.fill(0.0);
            out[7 + 2] = f64::NAN;
            Ok(())
        }
    }
    let (m, h) = shared();
    let tc = TaskConfig::default_for("handover-r2h").unwrap();
    let vec = VecEnv::new(m, h, "handover-r2h", &tc, &EnvConfig::default(), 2, 1).unwrap();
    let mut runner = VecRunner::new(vec, 0).unwrap();
    let e = runner.collect(&mut Bad, 1).unwrap_err().to_string();
    assert!(e.contains("env 1") && e.contains("element 2"), "{e}");
}
