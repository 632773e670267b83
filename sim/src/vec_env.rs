//! A batch of environments over one shared model, stepped on a thread pool.
//!
//! Contract: [`VecEnv::new`] builds `n` (1..=[`MAX_ENVS`]) environments of one task sharing an `Arc<MjModel>`;
//! [`VecEnv::reset`] seeds environment `i` with `seed + i` ([`VecEnv::reset_each`] takes one
//! seed per environment); a bad action names the environment; [`VecEnv::step`] takes the actions
//! of all environments back to back and steps them in parallel on its own pool of `threads`
//! threads. Environment `i` depends only on its own seed and actions, so results are identical
//! to stepping the same environments one after another, whatever the thread count. Autoreset is
//! Gymnasium's "next step" mode: the step after an episode ends resets that environment (its
//! action is ignored) and returns the first observation with reward 0. That reset continues the
//! environment's own generator unless [`VecEnv::set_autoreset_seed`] named its seed (learners
//! that must replay an episode after a resume choose every episode's seed that way).

use std::sync::Arc;

use mujoco_rs::prelude::*;
use rayon::prelude::*;

use crate::env::{Env, EnvConfig, Step, StepInfo, TaskConfig};
use crate::error::{SimError, SimResult};
use crate::handles::SceneHandles;

/// The most environments one batch may hold (each holds its own MuJoCo data, about 1 MB).
pub const MAX_ENVS: usize = 1024;

/// The most threads one batch may step on.
pub const MAX_THREADS: usize = 256;

/// Environments stepped together.
#[derive(Debug)]
pub struct VecEnv {
    envs: Vec<Env>,
    done: Vec<bool>,
    next_seed: Vec<Option<u64>>,
    pool: rayon::ThreadPool,
}

impl VecEnv {
    /// `n` environments of task `name` stepped on `threads` threads.
    pub fn new(
        model: Arc<MjModel>,
        handles: Arc<SceneHandles>,
        name: &str,
        task_cfg: &TaskConfig,
        cfg: &EnvConfig,
        n: usize,
        threads: usize,
    ) -> SimResult<Self> {
        if !(1..=MAX_ENVS).contains(&n) {
            return Err(SimError::BadInput {
                what: "num_envs",
                message: format!("{n}: expected 1..={MAX_ENVS}"),
            });
        }
        if threads > MAX_THREADS {
            return Err(SimError::BadInput {
                what: "threads",
                message: format!("{threads}: expected at most {MAX_THREADS}"),
            });
        }
        let envs = (0..n)
            .map(|_| {
                Env::new(
                    model.clone(),
                    handles.clone(),
                    name,
                    task_cfg.clone(),
                    cfg.clone(),
                )
            })
            .collect::<SimResult<Vec<_>>>()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .map_err(|e| SimError::BadInput {
                what: "threads",
                message: e.to_string(),
            })?;
        Ok(Self {
            envs,
            done: vec![false; n],
            next_seed: vec![None; n],
            pool,
        })
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Never empty.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The environments.
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// Resets every environment; environment `i` gets seed `seed + i` (an overflow is an error).
    pub fn reset(&mut self, seed: u64) -> SimResult<Vec<Vec<f64>>> {
        let n = self.envs.len() as u64;
        let seeds = (0..n)
            .map(|i| seed.checked_add(i))
            .collect::<Option<Vec<u64>>>()
            .ok_or_else(|| {
                SimError::bad(
                    "seed",
                    format!("{seed} + {} overflows 64 bits (env i uses seed + i)", n - 1),
                )
            })?;
        self.reset_each(&seeds)
    }

    /// Resets environment `i` with `seeds[i]` (one seed per environment).
    pub fn reset_each(&mut self, seeds: &[u64]) -> SimResult<Vec<Vec<f64>>> {
        if seeds.len() != self.envs.len() {
            return Err(SimError::bad(
                "seeds",
                format!("expected {} seeds, got {}", self.envs.len(), seeds.len()),
            ));
        }
        self.done.iter_mut().for_each(|d| *d = false);
        self.next_seed.iter_mut().for_each(|s| *s = None);
        let envs = &mut self.envs;
        self.pool.install(|| {
            envs.par_iter_mut()
                .zip(seeds.par_iter())
                .map(|(e, s)| e.reset(Some(*s)))
                .collect()
        })
    }

    /// Environment `i`'s next autoreset uses `seed` (once; afterwards it continues its own
    /// generator again). An index out of range is an error.
    pub fn set_autoreset_seed(&mut self, i: usize, seed: u64) -> SimResult<()> {
        let n = self.envs.len();
        let slot = self.next_seed.get_mut(i).ok_or_else(|| {
            SimError::bad(
                "env",
                format!("index {i} out of range for {n} environments"),
            )
        })?;
        *slot = Some(seed);
        Ok(())
    }

    /// Rebuilds environment `i`'s episode: resets it with `seed` and applies `actions` (back to
    /// back, `action_len` each) one step at a time, as [`VecEnv::step`] would have; returns the
    /// last observation. Deterministic physics makes the state identical to the original
    /// episode's, which is how a learner restores its environments after a resume. An episode
    /// that ended before the last action is an error.
    pub fn replay(&mut self, i: usize, seed: u64, actions: &[f64]) -> SimResult<Vec<f64>> {
        self.replay_visiting(i, seed, actions, &mut |_, _, _| {})
    }

    /// As [`VecEnv::replay`], showing `visit` every state on the way: `visit(env, obs, acted)`
    /// after the reset and after each step, `acted` true where one of `actions` is applied next
    /// (false only for the last state), so whatever a learner kept per step (the newest
    /// observations, a stateful teacher's labels) is rebuilt with the env.
    pub fn replay_visiting(
        &mut self,
        i: usize,
        seed: u64,
        actions: &[f64],
        visit: &mut dyn FnMut(&Env, &[f64], bool),
    ) -> SimResult<Vec<f64>> {
        let n = self.envs.len();
        let env = self.envs.get_mut(i).ok_or_else(|| {
            SimError::bad(
                "env",
                format!("index {i} out of range for {n} environments"),
            )
        })?;
        let a = env.action_len();
        if !actions.len().is_multiple_of(a) {
            return Err(SimError::bad(
                "actions",
                format!("{} values is not a multiple of {a}", actions.len()),
            ));
        }
        let mut obs = env.reset(Some(seed))?;
        let mut done = false;
        for (k, act) in actions.chunks_exact(a).enumerate() {
            if done {
                return Err(SimError::bad(
                    "actions",
                    format!("env {i}: the episode ended at step {k}, before its last action"),
                ));
            }
            visit(env, &obs, true);
            let s = env.step(act)?;
            done = s.terminated || s.truncated;
            obs = s.obs;
        }
        visit(env, &obs, false);
        self.done[i] = done;
        self.next_seed[i] = None;
        Ok(obs)
    }

    /// Whether environment `i`'s episode has ended, so its next step is an autoreset.
    pub fn needs_reset(&self, i: usize) -> bool {
        self.done.get(i).copied().unwrap_or(false)
    }

    /// Steps all environments; `actions` holds `len() * action_len` values.
    pub fn step(&mut self, actions: &[f64]) -> SimResult<Vec<Step>> {
        let a = self.envs[0].action_len();
        if actions.len() != a * self.envs.len() {
            return Err(SimError::BadInput {
                what: "actions",
                message: format!(
                    "expected {} x {a} = {} values, got {}",
                    self.envs.len(),
                    a * self.envs.len(),
                    actions.len()
                ),
            });
        }
        let (envs, done, seeds) = (&mut self.envs, &mut self.done, &mut self.next_seed);
        let results: Vec<SimResult<Step>> = self.pool.install(|| {
            envs.par_iter_mut()
                .zip(done.par_iter_mut())
                .zip(seeds.par_iter_mut())
                .zip(actions.par_chunks(a))
                .enumerate()
                .map(|(i, (((env, done), seed), act))| {
                    if *done {
                        *done = false;
                        let obs = env.reset(seed.take())?;
                        let time = env.world().time();
                        return Ok(Step {
                            obs,
                            reward: 0.0,
                            terminated: false,
                            truncated: false,
                            info: StepInfo {
                                metrics: env.metrics(),
                                failure: None,
                                diverged: None,
                                time,
                            },
                        });
                    }
                    let s = env.step(act).map_err(|e| match e {
                        SimError::BadInput { what, message } => {
                            SimError::bad(what, format!("env {i}: {message}"))
                        }
                        other => other,
                    })?;
                    *done = s.terminated || s.truncated;
                    Ok(s)
                })
                .collect()
        });
        results.into_iter().collect()
    }
}
