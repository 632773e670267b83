//! Rollouts: the one episode loop of the library, and batched rollouts over a [`VecEnv`] for
//! on-policy learners.
//!
//! Contract: [`run_episode`] resets the env with a seed, tells the driver, and alternates
//! `act` and `step` until the episode ends, calling the hook after the reset and after every
//! step (for recording, videos and overlays); it returns the episode's [`EpisodeEnd`]. Every
//! command that runs episodes (`eval-controllers`, `render`, the tests, learners that collect
//! episodes) goes through it. [`VecRunner::collect`] steps all envs of a [`VecEnv`] for a given
//! number of steps with one batched policy call per step and returns a [`Rollout`]. The vector
//! env resets in Gymnasium's next-step mode, so the step after an episode's end is an autoreset
//! step: [`Rollout::reset_steps`] marks it (its action was ignored, its reward is 0, it is no
//! transition), and the observation stored on that row is the ended episode's final
//! observation, which a learner bootstraps from when the episode was truncated.

use crate::env::{Env, Step};
use crate::error::{SimError, SimResult};
use crate::overlay::Overlay;
use crate::policy::Driver;
use crate::task::{EpisodeMetrics, Failure};
use crate::vec_env::VecEnv;

/// How an episode ended.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EpisodeEnd {
    /// The seed it was reset with (none for a vector env's autoreset, which continues the
    /// env's stream).
    pub seed: Option<u64>,
    /// Its metrics.
    pub metrics: EpisodeMetrics,
    /// Environment steps.
    pub steps: usize,
    /// Sum of rewards.
    pub episode_return: f64,
    /// Ended by success or failure.
    pub terminated: bool,
    /// Ended by the time limit or a divergence.
    pub truncated: bool,
    /// The divergence message, if it diverged.
    pub diverged: Option<String>,
    /// Simulation time at the end (s).
    pub time: f64,
}

impl EpisodeEnd {
    /// One line on the outcome ([`outcome_line`]).
    pub fn describe(&self) -> String {
        outcome_line(&self.metrics, None, self.time)
    }
}

/// One line on an episode's outcome at simulation time `time`: `success at 2.10 s`,
/// `failure: drop at 3.02 s` (human contact, timeout, diverged), `ended at 10.00 s`; the
/// telemanipulation task adds its angle MSE. `failure` is the env's own reason where the
/// metrics record none.
pub fn outcome_line(m: &EpisodeMetrics, failure: Option<Failure>, time: f64) -> String {
    let mut line = match (m.success, m.failure.or(failure)) {
        (true, _) => format!("success at {:.2} s", m.execution_time.unwrap_or(time)),
        (false, Some(f)) => format!("failure: {} at {time:.2} s", f.label()),
        (false, None) => format!("ended at {time:.2} s"),
    };
    if let Some(t) = &m.telemanip {
        line.push_str(&format!(", angle MSE {:.2e} rad^2", t.angle_mse));
    }
    line
}

/// Called by [`run_episode`] as the episode runs.
pub trait EpisodeHook {
    /// Whether the hook uses the overlay (it is built only then).
    fn wants_overlay(&self) -> bool {
        false
    }
    /// After the reset; `obs` is the first observation.
    fn on_reset(&mut self, _env: &mut Env, _obs: &[f64], _overlay: &Overlay) -> SimResult<()> {
        Ok(())
    }
    /// After every step (also the last).
    fn on_step(&mut self, _env: &mut Env, _step: &Step, _overlay: &Overlay) -> SimResult<()> {
        Ok(())
    }
}

/// A hook that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHook;

impl EpisodeHook for NoHook {}

fn overlay(env: &Env, driver: &Driver, hook: &dyn EpisodeHook, out: &mut Overlay) {
    if hook.wants_overlay() {
        *out = Overlay::default();
        env.task().draw_truth(env.world(), out);
        driver.draw(out);
    }
}

/// Runs one episode of `driver` in `env` from `seed`; see the module docs.
pub fn run_episode(
    env: &mut Env,
    driver: &mut Driver,
    seed: u64,
    hook: &mut dyn EpisodeHook,
) -> SimResult<EpisodeEnd> {
    let mut obs = env.reset(Some(seed))?;
    driver.reset(seed);
    let mut drawn = Overlay::default();
    overlay(env, driver, hook, &mut drawn);
    hook.on_reset(env, &obs, &drawn)?;
    let mut action = vec![0.0; env.action_len()];
    let (mut steps, mut episode_return) = (0, 0.0);
    loop {
        driver.act(env, &obs, &mut action)?;
        let s = env.step(&action)?;
        steps += 1;
        episode_return += s.reward;
        overlay(env, driver, hook, &mut drawn);
        hook.on_step(env, &s, &drawn)?;
        if s.terminated || s.truncated {
            return Ok(EpisodeEnd {
                seed: Some(seed),
                metrics: s.info.metrics,
                steps,
                episode_return,
                terminated: s.terminated,
                truncated: s.truncated,
                diverged: s.info.diverged,
                time: s.info.time,
            });
        }
        obs = s.obs;
    }
}

/// A policy that acts for a whole batch of observations at once.
pub trait BatchPolicy {
    /// `obs` holds `n * obs_len` values (env after env); writes `n * action_len` values.
    fn act_batch(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()>;
}

/// Steps of every env of a vector env, row-major `[step][env][...]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    /// Environments.
    pub num_envs: usize,
    /// Steps per env.
    pub steps: usize,
    /// Observation length.
    pub obs_len: usize,
    /// Action length.
    pub action_len: usize,
    /// The observation each action was chosen on (`steps * num_envs * obs_len`).
    pub obs: Vec<f64>,
    /// Actions (`steps * num_envs * action_len`).
    pub actions: Vec<f64>,
    /// Rewards (`steps * num_envs`).
    pub rewards: Vec<f64>,
    /// The step ended its episode by success or failure.
    pub terminated: Vec<bool>,
    /// The step ended its episode by the time limit or a divergence.
    pub truncated: Vec<bool>,
    /// The step was an autoreset (its action ignored, reward 0): not a transition.
    pub reset_steps: Vec<bool>,
    /// The observation after the last step (`num_envs * obs_len`), to bootstrap from.
    pub last_obs: Vec<f64>,
    /// Episodes that ended during the rollout, in the order they ended.
    pub episodes: Vec<EpisodeEnd>,
}

/// Batched rollouts over a vector env; keeps the envs' state between calls.
#[derive(Debug)]
pub struct VecRunner {
    vec: VecEnv,
    obs: Vec<f64>,
    resetting: Vec<bool>,
    returns: Vec<f64>,
    lengths: Vec<usize>,
    seeds: Vec<Option<u64>>,
}

impl VecRunner {
    /// Resets every env (env `i` with `seed + i`).
    pub fn new(mut vec: VecEnv, seed: u64) -> SimResult<Self> {
        let n = vec.len();
        let obs = vec.reset(seed)?.concat();
        Ok(Self {
            vec,
            obs,
            resetting: vec![false; n],
            returns: vec![0.0; n],
            lengths: vec![0; n],
            seeds: (0..n as u64).map(|i| Some(seed + i)).collect(),
        })
    }

    /// The vector env.
    pub fn vec_env(&self) -> &VecEnv {
        &self.vec
    }

    /// Steps every env `steps` times with `policy`; see the module docs.
    pub fn collect(&mut self, policy: &mut dyn BatchPolicy, steps: usize) -> SimResult<Rollout> {
        let n = self.vec.len();
        let obs_len = self.vec.envs()[0].observation_len();
        let action_len = self.vec.envs()[0].action_len();
        let mut r = Rollout {
            num_envs: n,
            steps,
            obs_len,
            action_len,
            obs: Vec::with_capacity(steps * n * obs_len),
            actions: Vec::with_capacity(steps * n * action_len),
            rewards: Vec::with_capacity(steps * n),
            terminated: Vec::with_capacity(steps * n),
            truncated: Vec::with_capacity(steps * n),
            reset_steps: Vec::with_capacity(steps * n),
            last_obs: Vec::new(),
            episodes: Vec::new(),
        };
        let mut action = vec![0.0; n * action_len];
        for _ in 0..steps {
            policy.act_batch(&self.obs, &mut action)?;
            if let Some(i) = action.iter().position(|a| !a.is_finite()) {
                return Err(SimError::bad(
                    "batch policy",
                    format!(
                        "env {}: action element {} is {}",
                        i / action_len,
                        i % action_len,
                        action[i]
                    ),
                ));
            }
            r.obs.extend_from_slice(&self.obs);
            r.actions.extend_from_slice(&action);
            let results = self.vec.step(&action)?;
            for (i, s) in results.into_iter().enumerate() {
                let was_reset = self.resetting[i];
                r.reset_steps.push(was_reset);
                r.rewards.push(s.reward);
                r.terminated.push(s.terminated);
                r.truncated.push(s.truncated);
                self.obs[i * obs_len..(i + 1) * obs_len].copy_from_slice(&s.obs);
                if was_reset {
                    self.resetting[i] = false;
                    self.returns[i] = 0.0;
                    self.lengths[i] = 0;
                    self.seeds[i] = None;
                    continue;
                }
                self.returns[i] += s.reward;
                self.lengths[i] += 1;
                if s.terminated || s.truncated {
                    self.resetting[i] = true;
                    r.episodes.push(EpisodeEnd {
                        seed: self.seeds[i],
                        metrics: s.info.metrics,
                        steps: self.lengths[i],
                        episode_return: self.returns[i],
                        terminated: s.terminated,
                        truncated: s.truncated,
                        diverged: s.info.diverged,
                        time: s.info.time,
                    });
                }
            }
        }
        r.last_obs = self.obs.clone();
        Ok(r)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::TeleMetrics;

    #[test]
    fn the_outcome_line_names_success_failure_and_the_angle_error() {
        let mut m = EpisodeMetrics {
            success: true,
            execution_time: Some(2.1),
            ..Default::default()
        };
        assert_eq!(outcome_line(&m, None, 2.5), "success at 2.10 s");
        m.success = false;
        m.failure = Some(Failure::HumanContact);
        assert_eq!(
            outcome_line(&m, None, 1.234),
            "failure: human contact at 1.23 s"
        );
        m.failure = None;
        assert_eq!(
            outcome_line(&m, Some(Failure::Timeout), 10.0),
            "failure: timeout at 10.00 s"
        );
        assert_eq!(outcome_line(&m, None, 3.0), "ended at 3.00 s");
        m.telemanip = Some(TeleMetrics {
            angle_mse: 1.5e-3,
            ..Default::default()
        });
        assert_eq!(
            outcome_line(&m, None, 3.0),
            "ended at 3.00 s, angle MSE 1.50e-3 rad^2"
        );
    }
}
