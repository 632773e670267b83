//! The task registry: one table of every task, read by [`crate::env::Env`], the command line and
//! the Python package.
//!
//! Contract: [`TASKS`] lists each task once with its name, its Gymnasium id, its settings type
//! (default, parsers), its scripted (privileged) controllers with their builders, its action
//! modes and the bound of its observation space (the episode length is the env's,
//! [`crate::env::EnvConfig::max_episode_steps`]); [`task_spec`] looks a name up (an unknown one
//! is an error listing the valid names), [`TaskSpec::build`] makes the task for a world and
//! [`make_controller`] a scripted controller for it. A task's settings are a [`TaskConfig`];
//! what learners and tools change on any task goes through [`TaskSettings`] (`privileged`, the
//! learner's discount) and [`TaskConfig::with_overrides`] (a table of fields, checked by the
//! task's own type). Nothing else restates these facts: the Python package registers its
//! environments from [`TASKS`]. Adding a task: `docs/guides/add-a-task.md`.

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{SimError, SimResult};
use crate::physics::Physics;
use crate::task::Task;
use crate::task::controllers::{Controller, HandoverController, Kind, TeleController, TeleSource};
use crate::task::handover::{Direction, Handover, HandoverConfig};
use crate::task::telemanip::{Telemanip, TelemanipConfig};
use crate::world::World;

pub use crate::physics::SCENE_TIMESTEP;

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

/// What learners and tools set on any task's settings.
pub trait TaskSettings {
    /// Appends ground truth to the observation (`privileged = true`) or not.
    fn set_privileged(&mut self, privileged: bool);
    /// Whether the observation carries ground truth.
    fn privileged(&self) -> bool;
    /// The discount of the learner that trains on the task: a task whose reward shaping is
    /// potential-based takes it so the shaped task keeps the optimal policies of the unshaped
    /// one (Ng, Harada and Russell 1999); others ignore it.
    fn set_discount(&mut self, _gamma: f64) {}
    /// How the task's scene is simulated: the model it runs on must be loaded with this
    /// preset ([`crate::scene::load_model_with`]).
    fn physics(&self) -> Physics;
    /// Fields a trained policy needs the same where it is deployed: they change what its
    /// actions mean (none by default).
    fn deployment_fields(&self) -> &'static [&'static str] {
        &[]
    }
}

impl TaskSettings for HandoverConfig {
    fn set_privileged(&mut self, privileged: bool) {
        self.privileged = privileged;
    }
    fn privileged(&self) -> bool {
        self.privileged
    }
    fn set_discount(&mut self, gamma: f64) {
        self.shaping_discount = gamma;
    }
    fn physics(&self) -> Physics {
        self.physics
    }
    fn deployment_fields(&self) -> &'static [&'static str] {
        &["action_mode", "closure"]
    }
}

impl TaskSettings for TelemanipConfig {
    fn set_privileged(&mut self, privileged: bool) {
        self.privileged = privileged;
    }
    fn physics(&self) -> Physics {
        self.physics
    }
    fn privileged(&self) -> bool {
        self.privileged
    }
    fn deployment_fields(&self) -> &'static [&'static str] {
        &["action_mode"]
    }
}

impl SettingsType {
    /// The settings type `C` whose defaults depend on a level: a config's `level` picks them,
    /// its other fields override them ([`crate::human::level::leveled_from_toml`]).
    pub const fn leveled<C>() -> Self
    where
        C: crate::human::level::Leveled + Default + Into<TaskConfig>,
    {
        Self {
            default: || C::default().into(),
            from_toml: |t| crate::human::level::leveled_from_toml::<C>(t).map(Into::into),
            from_json: |v| crate::human::level::leveled_from_json::<C>(v).map(Into::into),
        }
    }
}

/// How a task's settings type is made and read.
#[derive(Debug, Clone, Copy)]
pub struct SettingsType {
    default: fn() -> TaskConfig,
    from_toml: fn(&str) -> Result<TaskConfig, String>,
    from_json: fn(serde_json::Value) -> Result<TaskConfig, String>,
}

impl SettingsType {
    /// The settings type `C`.
    pub const fn of<C>() -> Self
    where
        C: Default + Serialize + DeserializeOwned + Into<TaskConfig>,
    {
        Self {
            default: || C::default().into(),
            from_toml: |t| {
                toml::from_str::<C>(t)
                    .map(Into::into)
                    .map_err(|e| e.to_string())
            },
            // The path-tracking deserializer names the field of a wrong type ("goal_jitter:
            // invalid type: string"); serde_json alone gives only a position.
            from_json: |v| {
                serde_path_to_error::deserialize::<_, C>(v)
                    .map(Into::into)
                    .map_err(|e| e.to_string())
            },
        }
    }
}

/// One scripted controller of a task; every one reads privileged ground truth.
#[derive(Debug, Clone, Copy)]
pub struct ControllerSpec {
    /// Name (`oracle`, ...).
    pub name: &'static str,
    /// One line on what it does.
    pub summary: &'static str,
    build: fn(&dyn Task) -> SimResult<Box<dyn Controller>>,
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
    /// Its settings type.
    pub settings: SettingsType,
    /// Its scripted controllers; all of them read privileged ground truth.
    pub controllers: &'static [ControllerSpec],
    /// Action modes it accepts, the default first.
    pub action_modes: &'static [&'static str],
    /// Bound on every observation element (the Gymnasium observation space is
    /// `[-bound, bound]`).
    pub observation_bound: f64,
    build: fn(&World, TaskConfig, f64) -> SimResult<Box<dyn Task>>,
}

fn mismatch(name: &str, expected: &str) -> SimError {
    SimError::bad(
        "task config",
        format!("task '{name}' needs a {expected} config"),
    )
}

const HANDOVER_CONTROLLERS_H2R: &[ControllerSpec] = &[
    ControllerSpec {
        name: "oracle",
        summary: "goes straight for the true handover point (the bound predictors chase)",
        build: |t| HandoverController::build(Kind::Oracle, Direction::HumanToRobot, t),
    },
    ControllerSpec {
        name: "reactive",
        summary: "servoes toward where the human's grip is now, then grasps",
        build: |t| HandoverController::build(Kind::Reactive, Direction::HumanToRobot, t),
    },
];

const HANDOVER_CONTROLLERS_R2H: &[ControllerSpec] = &[
    ControllerSpec {
        name: "oracle",
        summary: "goes straight for the true handover point (the bound predictors chase)",
        build: |t| HandoverController::build(Kind::Oracle, Direction::RobotToHuman, t),
    },
    ControllerSpec {
        name: "reactive",
        summary: "servoes toward where the human's grip is now, then releases",
        build: |t| HandoverController::build(Kind::Reactive, Direction::RobotToHuman, t),
    },
];

const TELEMANIP_CONTROLLERS: &[ControllerSpec] = &[
    ControllerSpec {
        name: "naive",
        summary: "applies the retargeted glove commands as they arrive over the network",
        build: |_| Ok(TeleController::build(TeleSource::Received)),
    },
    ControllerSpec {
        name: "oracle",
        summary: "applies them without the network (no delay, no loss): the bound a delay-compensating predictor chases",
        build: |_| Ok(TeleController::build(TeleSource::Now)),
    },
    ControllerSpec {
        name: "oracle-lead",
        summary: "applies the operator's planned intent 0.15 s ahead (knows the future: a teacher that leads the servos' lag)",
        build: |_| Ok(TeleController::build(TeleSource::Lead)),
    },
];

/// Every task.
pub const TASKS: &[TaskSpec] = &[
    TaskSpec {
        name: "handover-h2r",
        gym_id: "hrigym/HandoverH2R-v0",
        summary: "the synthetic human hands a cube to the robot",
        settings: SettingsType::leveled::<HandoverConfig>(),
        controllers: HANDOVER_CONTROLLERS_H2R,
        action_modes: &["ee_delta", "joint_targets"],
        observation_bound: crate::task::handover::OBS_BOUND,
        build: |w, cfg, dt| match cfg {
            TaskConfig::Handover(c) => {
                Ok(Box::new(Handover::new(w, Direction::HumanToRobot, c, dt)?))
            }
            _ => Err(mismatch("handover-h2r", "handover")),
        },
    },
    TaskSpec {
        name: "handover-r2h",
        gym_id: "hrigym/HandoverR2H-v0",
        summary: "the robot hands a cube to the synthetic human",
        settings: SettingsType::leveled::<HandoverConfig>(),
        controllers: HANDOVER_CONTROLLERS_R2H,
        action_modes: &["ee_delta", "joint_targets"],
        observation_bound: crate::task::handover::OBS_BOUND,
        build: |w, cfg, dt| match cfg {
            TaskConfig::Handover(c) => {
                Ok(Box::new(Handover::new(w, Direction::RobotToHuman, c, dt)?))
            }
            _ => Err(mismatch("handover-r2h", "handover")),
        },
    },
    TaskSpec {
        name: "telemanip",
        gym_id: "hrigym/Telemanip-v0",
        summary: "a glove operator turns a dial in the Allegro hand over a delayed network",
        settings: SettingsType::leveled::<TelemanipConfig>(),
        controllers: TELEMANIP_CONTROLLERS,
        action_modes: &["hand_targets"],
        observation_bound: crate::task::telemanip::OBS_BOUND,
        build: |w, cfg, dt| match cfg {
            TaskConfig::Telemanip(c) => Ok(Box::new(Telemanip::new(w, c, dt)?)),
            _ => Err(mismatch("telemanip", "telemanip")),
        },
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
        (self.settings.default)()
    }

    /// Builds the task for `world` with environment step `dt` (s).
    pub fn build(&self, world: &World, cfg: TaskConfig, dt: f64) -> SimResult<Box<dyn Task>> {
        (self.build)(world, cfg, dt)
    }

    /// The names of its scripted controllers, in table order.
    pub fn controller_names(&self) -> Vec<&'static str> {
        self.controllers.iter().map(|c| c.name).collect()
    }

    /// Whether `name` is one of its scripted controllers.
    pub fn has_controller(&self, name: &str) -> bool {
        self.controllers.iter().any(|c| c.name == name)
    }
}

/// The scripted controller `name` for `task`, or an error listing the task's controllers.
pub fn make_controller(name: &str, task: &dyn Task) -> SimResult<Box<dyn Controller>> {
    let spec = task_spec(task.name())?;
    match spec.controllers.iter().find(|c| c.name == name) {
        Some(c) => (c.build)(task),
        None => Err(SimError::BadInput {
            what: "controller",
            message: format!(
                "unknown controller '{name}' for {}; valid: {}",
                task.name(),
                spec.controller_names().join(", ")
            ),
        }),
    }
}

/// Sets `base[k]` to `v` for every field of `overrides`, descending into tables (a field `base`
/// lacks is added: the settings type then refuses it by name, or takes an optional field).
fn merge(
    base: &mut serde_json::Map<String, serde_json::Value>,
    overrides: &serde_json::Map<String, serde_json::Value>,
) {
    for (k, v) in overrides {
        match (base.get_mut(k), v) {
            (Some(serde_json::Value::Object(b)), serde_json::Value::Object(o)) => merge(b, o),
            (Some(slot), _) => *slot = v.clone(),
            (None, _) => {
                base.insert(k.clone(), v.clone());
            }
        }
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
        (task_spec(name)?.settings.from_toml)(text)
            .map_err(|e| SimError::bad("task config", format!("{origin}: {e}")))
    }

    /// Parses task `name`'s settings from a JSON value (unknown fields refused).
    pub fn from_json(name: &str, value: serde_json::Value) -> SimResult<Self> {
        (task_spec(name)?.settings.from_json)(value).map_err(|e| SimError::bad("task config", e))
    }

    /// The settings as a JSON value (every field; JSON keeps 64-bit seeds that TOML integers
    /// cannot hold).
    pub fn to_json(&self) -> serde_json::Value {
        // Plain data of numbers, strings and tables: serialising it cannot fail.
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }

    /// Serialises the settings as TOML (what run folders and reports save).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# not serialisable: {e}\n"))
    }

    /// What every task's settings have in common.
    pub fn settings(&self) -> &dyn TaskSettings {
        match self {
            Self::Handover(c) => c,
            Self::Telemanip(c) => c,
        }
    }

    /// As [`TaskConfig::settings`], to change them.
    pub fn settings_mut(&mut self) -> &mut dyn TaskSettings {
        match self {
            Self::Handover(c) => c,
            Self::Telemanip(c) => c,
        }
    }

    /// These settings of task `name` with the fields of `overrides` replaced (nested tables
    /// merged field by field); the result is parsed by the task's settings type, so an unknown
    /// field or a wrong value is an error naming it and `origin`.
    pub fn with_overrides(
        &self,
        name: &str,
        overrides: &toml::Table,
        origin: &str,
    ) -> SimResult<Self> {
        let err = |e: String| SimError::bad("task config", format!("{origin}: {e}"));
        let serde_json::Value::Object(mut base) = self.to_json() else {
            return Err(err("the settings are not a table".into()));
        };
        let serde_json::Value::Object(o) =
            serde_json::to_value(overrides).map_err(|e| err(e.to_string()))?
        else {
            return Err(err("the overrides are not a table".into()));
        };
        merge(&mut base, &o);
        (task_spec(name)?.settings.from_json)(serde_json::Value::Object(base)).map_err(err)
    }
}
