//! A batch of environments over one shared model, stepped on a thread pool.
//!
//! Contract: [`VecEnv::new`] builds `n` environments of one task sharing an `Arc<MjModel>`;
//! [`VecEnv::reset`] seeds environment `i` with `seed + i` ([`VecEnv::reset_each`] takes one
//! seed per environment); a bad action names the environment; [`VecEnv::step`] takes the actions
//! of all environments back to back and steps them in parallel on its own pool of `threads`
//! threads. Environment `i` depends only on its own seed and actions, so results are identical
//! to stepping the same environments one after another, whatever the thread count. Autoreset is
//! Gymnasium's "next step" mode: the step after an episode ends resets that environment (its
//! action is ignored) and returns the first observation with reward 0.

use std::sync::Arc;

use mujoco_rs::prelude::*;
use rayon::prelude::*;

use crate::env::{Env, EnvConfig, Step, StepInfo, TaskConfig};
use crate::error::{SimError, SimResult};
use crate::handles::SceneHandles;

/// Environments stepped together.
#[derive(Debug)]
pub struct VecEnv {
    envs: Vec<Env>,
    done: Vec<bool>,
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
        if n == 0 {
            return Err(SimError::BadInput {
                what: "num_envs",
                message: "expected at least 1".into(),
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
        let envs = &mut self.envs;
        self.pool.install(|| {
            envs.par_iter_mut()
                .zip(seeds.par_iter())
                .map(|(e, s)| e.reset(Some(*s)))
                .collect()
        })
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
        let (envs, done) = (&mut self.envs, &mut self.done);
        let results: Vec<SimResult<Step>> = self.pool.install(|| {
            envs.par_iter_mut()
                .zip(done.par_iter_mut())
                .zip(actions.par_chunks(a))
                .enumerate()
                .map(|(i, ((env, done), act))| {
                    if *done {
                        *done = false;
                        let obs = env.reset(None)?;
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
