//! The task registry: one table of every task, read by [`crate::env::Env`], the command line and
//! the Python package.
//!
//! Contract: [`TASKS`] lists each task once with its name, its Gymnasium id, its default settings,
//! its scripted (privileged) controllers, its action modes and its default episode length;
//! [`task_spec`] looks a name up (an unknown one is an error listing the valid names) and
//! [`TaskSpec::build`] makes the task for a world. The observation layout of a built task is
//! [`crate::task::Task::observation_layout`]. Nothing else restates these facts: the Python
//! package registers its environments from [`TASKS`].

use crate::error::{SimError, SimResult};
use crate::task::Task;
use crate::task::handover::{Direction, Handover, HandoverConfig};
use crate::task::telemanip::{Telemanip, TelemanipConfig};
use crate::world::World;

/// The physics step of the shipped scene (s); `assets/scene.xml` sets it and a test checks it.
pub const SCENE_TIMESTEP: f64 = 0.002;

/// A task's settings: which config type depends on the task.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(untagged)]
pub enum TaskConfig {
    /// Settings of `handover-h2r` and `handover-r2h`.
    Handover(HandoverConfig),
    /// Settings of `telemanip`.
    Telemanip(TelemanipConfig),
}

impl From<HandoverConfig> for TaskConfig {
    fn from(c: HandoverConfig) -> Self {
        Self::Handover(c)
    }
}

impl From<TelemanipConfig> for TaskConfig {
    fn from(c: TelemanipConfig) -> Self {
        Self::Telemanip(c)
    }
}

/// Which family of settings a task takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigKind {
    /// [`HandoverConfig`].
    Handover,
    /// [`TelemanipConfig`].
    Telemanip,
}

/// One registered task.
#[derive(Debug)]
pub struct TaskSpec {
    /// Registry name (`handover-h2r`, ...), used by the command line and the env.
    pub name: &'static str,
    /// Gymnasium id (`hrigym/HandoverH2R-v0`, ...).
    pub gym_id: &'static str,
    /// One line on what the task is.
    pub summary: &'static str,
    /// Which settings it takes.
    pub config_kind: ConfigKind,
    /// Its scripted controllers; all of them read privileged ground truth.
    pub controllers: &'static [&'static str],
    /// Action modes it accepts, the default first.
    pub action_modes: &'static [&'static str],
    build: fn(&World, TaskConfig, f64) -> SimResult<Box<dyn Task>>,
}

fn mismatch(name: &str, expected: &str) -> SimError {
    SimError::bad(
        "task config",
        format!("task '{name}' needs a {expected} config"),
    )
}

fn build_handover(
    dir: Direction,
    world: &World,
    cfg: TaskConfig,
    dt: f64,
) -> SimResult<Box<dyn Task>> {
    match cfg {
        TaskConfig::Handover(c) => Ok(Box::new(Handover::new(world, dir, c, dt)?)),
        TaskConfig::Telemanip(_) => {
            let name = match dir {
                Direction::HumanToRobot => "handover-h2r",
                Direction::RobotToHuman => "handover-r2h",
            };
            Err(mismatch(name, "handover"))
        }
    }
}

fn build_h2r(world: &World, cfg: TaskConfig, dt: f64) -> SimResult<Box<dyn Task>> {
    build_handover(Direction::HumanToRobot, world, cfg, dt)
}

fn build_r2h(world: &World, cfg: TaskConfig, dt: f64) -> SimResult<Box<dyn Task>> {
    build_handover(Direction::RobotToHuman, world, cfg, dt)
}

fn build_telemanip(world: &World, cfg: TaskConfig, dt: f64) -> SimResult<Box<dyn Task>> {
    match cfg {
        TaskConfig::Telemanip(c) => Ok(Box::new(Telemanip::new(world, c, dt)?)),
        TaskConfig::Handover(_) => Err(mismatch("telemanip", "telemanip")),
    }
}

/// Every task.
pub const TASKS: &[TaskSpec] = &[
    TaskSpec {
        name: "handover-h2r",
        gym_id: "hrigym/HandoverH2R-v0",
        summary: "the synthetic human hands a cube to the robot",
        config_kind: ConfigKind::Handover,
        controllers: &["oracle", "reactive"],
        action_modes: &["ee_delta", "joint_targets"],
        build: build_h2r,
    },
    TaskSpec {
        name: "handover-r2h",
        gym_id: "hrigym/HandoverR2H-v0",
        summary: "the robot hands a cube to the synthetic human",
        config_kind: ConfigKind::Handover,
        controllers: &["oracle", "reactive"],
        action_modes: &["ee_delta", "joint_targets"],
        build: build_r2h,
    },
    TaskSpec {
        name: "telemanip",
        gym_id: "hrigym/Telemanip-v0",
        summary: "a glove operator turns a dial in the Allegro hand over a delayed network",
        config_kind: ConfigKind::Telemanip,
        controllers: &["naive", "oracle"],
        action_modes: &["hand_targets"],
        build: build_telemanip,
    },
];

/// The registered names, in table order.
pub fn task_names() -> Vec<&'static str> {
    TASKS.iter().map(|t| t.name).collect()
}

/// The task called `name`, or an error listing the valid names.
pub fn task_spec(name: &str) -> SimResult<&'static TaskSpec> {
    TASKS.iter().find(|t| t.name == name).ok_or_else(|| {
        SimError::bad(
            "task",
            format!("unknown task '{name}'; valid: {}", task_names().join(", ")),
        )
    })
}

impl TaskSpec {
    /// The default settings.
    pub fn default_config(&self) -> TaskConfig {
        match self.config_kind {
            ConfigKind::Handover => HandoverConfig::default().into(),
            ConfigKind::Telemanip => TelemanipConfig::default().into(),
        }
    }

    /// Default episode length in environment steps (the default env's time limit over its
    /// step, on the shipped scene): Gymnasium's `max_episode_steps`.
    pub fn max_episode_steps(&self) -> usize {
        let e = crate::env::EnvConfig::default();
        (e.time_limit / (e.frame_skip as f64 * SCENE_TIMESTEP)).round() as usize
    }

    /// Builds the task for `world` with environment step `dt` (s).
    pub fn build(&self, world: &World, cfg: TaskConfig, dt: f64) -> SimResult<Box<dyn Task>> {
        (self.build)(world, cfg, dt)
    }
}

impl TaskConfig {
    /// The default settings of task `name`.
    pub fn default_for(name: &str) -> SimResult<Self> {
        Ok(task_spec(name)?.default_config())
    }

    /// Parses task `name`'s settings from TOML text (unknown fields refused); `origin` names
    /// the source in errors.
    pub fn from_toml(name: &str, text: &str, origin: &str) -> SimResult<Self> {
        let err = |e: toml::de::Error| SimError::bad("task config", format!("{origin}: {e}"));
        match task_spec(name)?.config_kind {
            ConfigKind::Handover => Ok(Self::Handover(toml::from_str(text).map_err(err)?)),
            ConfigKind::Telemanip => Ok(Self::Telemanip(toml::from_str(text).map_err(err)?)),
        }
    }

    /// Parses task `name`'s settings from a JSON value (unknown fields refused).
    pub fn from_json(name: &str, value: serde_json::Value) -> SimResult<Self> {
        let err = |e: serde_json::Error| SimError::bad("task config", e.to_string());
        match task_spec(name)?.config_kind {
            ConfigKind::Handover => Ok(Self::Handover(serde_json::from_value(value).map_err(err)?)),
            ConfigKind::Telemanip => {
                Ok(Self::Telemanip(serde_json::from_value(value).map_err(err)?))
            }
        }
    }

    /// Serialises the settings as TOML (what run folders and reports save).
    pub fn to_toml(&self) -> String {
        match self {
            Self::Handover(c) => toml::to_string_pretty(c),
            Self::Telemanip(c) => toml::to_string_pretty(c),
        }
        .unwrap_or_else(|e| format!("# not serialisable: {e}\n"))
    }
}
