//! The environment: a task in a world, with frame skip, time limit, seeding and reset rules.
//!
//! Contract (Gymnasium semantics): [`Env::reset`] with a seed reseeds the episode generator
//! (without one it continues the previous stream) and returns the first observation;
//! [`Env::step`] validates the action, applies it, lets the task prepare the step, runs
//! the physics steps that `frame_skip` 2 ms steps span (the task's substep before each; fewer,
//! longer ones under a physics preset with a step multiple, [`crate::physics`]), and returns the
//! observation (a fresh vector, never an alias of internal
//! state), reward, `terminated` (success or failure), `truncated` (time limit or divergence) and
//! info with the metrics and the failure reason. Stepping before the first reset or after the end
//! of an episode is an error. A diverging simulation ends the episode as truncated with the
//! reason in the info; it never panics.

use std::sync::Arc;

use mujoco_rs::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::error::{SimError, SimResult};
use crate::handles::SceneHandles;
use crate::physics::PhysicsSettings;
use crate::registry::{SCENE_TIMESTEP, task_spec};
use crate::task::{EpisodeMetrics, Failure, Segment, Task};
use crate::world::World;

pub use crate::registry::TaskConfig;

/// Environment settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    /// Physics steps per environment step (2 ms each: 10 gives 50 Hz control).
    pub frame_skip: usize,
    /// Episode time limit (s).
    pub time_limit: f64,
    /// Episode length limit in environment steps (Gymnasium's `max_episode_steps`); none by
    /// default, the time limit applies either way.
    pub max_steps: Option<usize>,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            frame_skip: 10,
            time_limit: 8.0,
            max_steps: None,
        }
    }
}

impl EnvConfig {
    /// The time limit in environment steps on the shipped scene (its physics step is
    /// [`SCENE_TIMESTEP`]): Gymnasium's `max_episode_steps`.
    pub fn max_episode_steps(&self) -> usize {
        (self.time_limit / (self.frame_skip as f64 * SCENE_TIMESTEP)).round() as usize
    }
}

/// What `step` returns besides the observation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StepInfo {
    /// Episode metrics so far.
    pub metrics: EpisodeMetrics,
    /// Why the episode ended, if it did.
    pub failure: Option<Failure>,
    /// Divergence message, if the simulation diverged.
    pub diverged: Option<String>,
    /// Simulation time (s).
    pub time: f64,
}

/// One step's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Observation.
    pub obs: Vec<f64>,
    /// Reward.
    pub reward: f64,
    /// Success or failure ended the episode.
    pub terminated: bool,
    /// The time limit or a divergence ended the episode.
    pub truncated: bool,
    /// Metrics and reasons.
    pub info: StepInfo,
}

/// A task in a world.
#[derive(Debug)]
pub struct Env {
    world: World,
    task: Box<dyn Task>,
    task_cfg: TaskConfig,
    cfg: EnvConfig,
    rng: ChaCha8Rng,
    obs: Vec<f64>,
    state: State,
    physics_seconds: f64,
    steps: usize,
    /// Physics steps per env step: the frame skip over the physics' step multiple.
    substeps: usize,
    /// A failure the env decided (timeout, divergence); the task's own come from its metrics.
    env_failure: Option<Failure>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    NeedsReset,
    Running,
    Done,
}

impl Env {
    /// An environment of task `name` over a shared model, which must have been loaded with the
    /// task's physics preset ([`crate::scene::load_model_with`]; an error names both).
    pub fn new(
        model: Arc<MjModel>,
        handles: Arc<SceneHandles>,
        name: &str,
        task_cfg: impl Into<TaskConfig>,
        cfg: EnvConfig,
    ) -> SimResult<Self> {
        let task_cfg: TaskConfig = task_cfg.into();
        let physics = task_cfg.settings().physics();
        let loaded = PhysicsSettings::of(&model);
        if loaded != physics.settings() {
            return Err(SimError::BadInput {
                what: "physics",
                message: format!(
                    "the task asks for physics \"{}\" but the model was loaded with {loaded:?}; \
                     load it with scene::load_model_with(path, Physics::{physics:?})",
                    physics.name()
                ),
            });
        }
        Self::build(model, handles, name, task_cfg, cfg, loaded)
    }

    /// An environment over a model loaded with any physics settings
    /// ([`crate::scene::load_model_settings`]), whatever preset the task names: for benchmarks
    /// that compare single levers.
    pub fn with_loaded_physics(
        model: Arc<MjModel>,
        handles: Arc<SceneHandles>,
        name: &str,
        task_cfg: impl Into<TaskConfig>,
        cfg: EnvConfig,
    ) -> SimResult<Self> {
        let loaded = PhysicsSettings::of(&model);
        Self::build(model, handles, name, task_cfg, cfg, loaded)
    }

    /// The env over a model whose physics settings are `loaded`.
    fn build(
        model: Arc<MjModel>,
        handles: Arc<SceneHandles>,
        name: &str,
        task_cfg: impl Into<TaskConfig>,
        cfg: EnvConfig,
        loaded: PhysicsSettings,
    ) -> SimResult<Self> {
        if cfg.frame_skip == 0 {
            return Err(SimError::BadInput {
                what: "frame_skip",
                message: "expected at least 1".into(),
            });
        }
        if !cfg.time_limit.is_finite() || cfg.time_limit <= 0.0 {
            return Err(SimError::BadInput {
                what: "time_limit",
                message: format!("{}: expected a positive time", cfg.time_limit),
            });
        }
        let task_cfg: TaskConfig = task_cfg.into();
        let substeps = cfg.frame_skip / loaded.step_multiple;
        if substeps == 0 || substeps * loaded.step_multiple != cfg.frame_skip {
            return Err(SimError::BadInput {
                what: "frame_skip",
                message: format!(
                    "{} is not a multiple of the physics' step multiple {}",
                    cfg.frame_skip, loaded.step_multiple
                ),
            });
        }
        let world = World::with_handles(model, handles);
        let dt = substeps as f64 * world.timestep();
        let task = task_spec(name)?.build(&world, task_cfg.clone(), dt)?;
        Ok(Self {
            world,
            task,
            task_cfg,
            cfg,
            rng: ChaCha8Rng::seed_from_u64(0),
            obs: Vec::new(),
            state: State::NeedsReset,
            physics_seconds: 0.0,
            steps: 0,
            substeps,
            env_failure: None,
        })
    }

    /// Loads the scene and builds the named environment.
    pub fn from_scene(
        scene: impl AsRef<std::path::Path>,
        name: &str,
        task_cfg: impl Into<TaskConfig>,
        cfg: EnvConfig,
    ) -> SimResult<Self> {
        let task_cfg: TaskConfig = task_cfg.into();
        let physics = task_cfg.settings().physics();
        let model = Arc::new(crate::scene::load_model_with(scene, physics)?);
        let handles = Arc::new(SceneHandles::resolve(&model)?);
        Self::new(model, handles, name, task_cfg, cfg)
    }

    /// The task's settings.
    pub fn task_config(&self) -> &TaskConfig {
        &self.task_cfg
    }

    /// Observation length.
    pub fn observation_len(&self) -> usize {
        self.task.observation_len()
    }

    /// What each observation element is, in order (privileged segments flagged).
    pub fn observation_layout(&self) -> Vec<Segment> {
        self.task.observation_layout()
    }

    /// The episode's metrics so far, with the env's own failure (timeout, divergence) applied.
    pub fn metrics(&self) -> EpisodeMetrics {
        let mut m = self.task.metrics();
        if let Some(f) = self.env_failure {
            m.fail(f);
        }
        m
    }

    /// Action length.
    pub fn action_len(&self) -> usize {
        self.task.action_mode().len()
    }

    /// The task.
    pub fn task(&self) -> &dyn Task {
        self.task.as_ref()
    }

    /// The world (read only).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The world, for tests and renderers that need the raw data.
    pub fn world_mut(&mut self) -> &mut World {
        &mut self.world
    }

    /// Wall-clock seconds spent inside MuJoCo's physics steps so far (for the benchmark that
    /// measures how much of an env step is physics, on the env's own workload).
    pub fn physics_seconds(&self) -> f64 {
        self.physics_seconds
    }

    /// Environment step length (s).
    pub fn dt(&self) -> f64 {
        self.substeps as f64 * self.world.timestep()
    }

    /// Physics steps per env step (the frame skip of 2 ms steps over the physics' step
    /// multiple, [`crate::physics::PhysicsSettings::step_multiple`]).
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Starts an episode; see the module docs.
    pub fn reset(&mut self, seed: Option<u64>) -> SimResult<Vec<f64>> {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.task.reset(&mut self.world, &mut self.rng)?;
        self.task.observe(&self.world, &mut self.rng, &mut self.obs);
        self.state = State::Running;
        self.steps = 0;
        self.env_failure = None;
        Ok(self.obs.clone())
    }

    /// One environment step; see the module docs.
    pub fn step(&mut self, action: &[f64]) -> SimResult<Step> {
        match self.state {
            State::NeedsReset => {
                return Err(SimError::BadInput {
                    what: "step",
                    message: "called before reset".into(),
                });
            }
            State::Done => {
                return Err(SimError::BadInput {
                    what: "step",
                    message: "the episode has ended; call reset".into(),
                });
            }
            State::Running => {}
        }
        self.task.apply_action(&mut self.world, action)?;
        let mut diverged = self
            .task
            .prepare(&mut self.world)
            .err()
            .map(|e| e.to_string());
        let substeps = if diverged.is_some() { 0 } else { self.substeps };
        for _ in 0..substeps {
            if let Err(e) = self.task.substep(&mut self.world) {
                diverged = Some(e.to_string());
                break;
            }
            let t0 = std::time::Instant::now();
            let stepped = self.world.step();
            self.physics_seconds += t0.elapsed().as_secs_f64();
            if let Err(e) = stepped {
                diverged = Some(e.to_string());
                break;
            }
        }
        if let Some(reason) = diverged {
            self.env_failure = Some(Failure::Diverged);
            self.state = State::Done;
            return Ok(Step {
                obs: self.obs.clone(),
                reward: 0.0,
                terminated: false,
                truncated: true,
                info: StepInfo {
                    metrics: self.metrics(),
                    failure: Some(Failure::Diverged),
                    diverged: Some(reason),
                    time: self.world.time(),
                },
            });
        }
        let outcome = self.task.evaluate(&self.world);
        self.task.observe(&self.world, &mut self.rng, &mut self.obs);
        let terminated = outcome.success || outcome.failure.is_some();
        self.steps += 1;
        let out_of_steps = self.cfg.max_steps.is_some_and(|m| self.steps >= m);
        let truncated =
            !terminated && (self.world.time() >= self.cfg.time_limit - 1e-9 || out_of_steps);
        if truncated {
            self.env_failure = Some(Failure::Timeout);
        }
        if terminated || truncated {
            self.state = State::Done;
        }
        let metrics = self.metrics();
        let mut reward = outcome.reward;
        if outcome.success && outcome.failure.is_none() {
            let dt = self.dt();
            let mut left = ((self.cfg.time_limit - self.world.time()) / dt)
                .round()
                .max(0.0);
            if let Some(m) = self.cfg.max_steps {
                left = left.min(m.saturating_sub(self.steps) as f64);
            }
            reward += self.task.success_keeps() * left;
        }
        Ok(Step {
            obs: self.obs.clone(),
            reward,
            terminated,
            truncated,
            info: StepInfo {
                metrics,
                failure: metrics.failure,
                diverged: None,
                time: self.world.time(),
            },
        })
    }
}
