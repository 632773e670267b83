//! Tasks: reset, observation, reward, termination and metrics of one HRI task; no physics code.
//!
//! Contract: a [`Task`] runs inside an [`crate::env::Env`], which owns the world, the frame skip,
//! the time limit and the seeding. Once per step the env calls [`Task::prepare`] (the human's
//! playback), before every physics substep [`Task::substep`] (the task's event logic); after the
//! frame skip it
//! calls [`Task::observe`] and [`Task::evaluate`]. Observations have a fixed layout
//! ([`Task::observation_layout`], named segments); ground truth that a real robot would not see
//! is appended only when the task's config says `privileged = true`, in segments flagged
//! privileged. The env step `dt` is given at construction. Failures the env decides (timeout,
//! divergence) stay with the env ([`crate::env::Env::metrics`]).

pub mod action;
pub mod controllers;
pub mod handover;
pub mod ik;
pub mod motion_metrics;
pub mod palm_track;
pub mod telemanip;

use rand_chacha::ChaCha8Rng;

use crate::error::SimResult;
use crate::world::World;

/// Why an episode failed (HandoverSim's failure classes, plus divergence).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Failure {
    /// The robot touched the human above the force threshold.
    HumanContact,
    /// The cube fell.
    Drop,
    /// The time limit passed.
    Timeout,
    /// The simulation diverged.
    Diverged,
}

impl Failure {
    /// The failure in words (`human contact`, `drop`, `timeout`, `diverged`).
    pub fn label(self) -> &'static str {
        match self {
            Self::HumanContact => "human contact",
            Self::Drop => "drop",
            Self::Timeout => "timeout",
            Self::Diverged => "diverged",
        }
    }
}

/// What [`Task::evaluate`] says after a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Reward of the step.
    pub reward: f64,
    /// The episode succeeded.
    pub success: bool,
    /// The episode failed (terminated) for this reason.
    pub failure: Option<Failure>,
}

/// Per-episode metrics.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct EpisodeMetrics {
    /// The episode succeeded.
    pub success: bool,
    /// Failure class, if it failed.
    pub failure: Option<Failure>,
    /// Time from the start to success (s).
    pub execution_time: Option<f64>,
    /// Smallest distance between the robot's hand (palm and fingertips) and the human's
    /// keypoints (m).
    pub min_human_distance: f64,
    /// Mean squared jerk of the palm (handover) or of the fingertips' centre (telemanip)
    /// (m^2/s^6), from environment-step positions.
    pub jerk: f64,
    /// Telemanipulation metrics (none for the handover tasks).
    pub telemanip: Option<TeleMetrics>,
    /// Index of the cube in play (handover tasks).
    #[serde(default)]
    pub cube: Option<usize>,
    /// Index of the handover location of the episode (handover tasks).
    #[serde(default)]
    pub goal: Option<usize>,
    /// Closest the cube came to where it must go, the receiver's grip (m; handover tasks): how
    /// near a learner got to a handover it did not complete.
    #[serde(default)]
    pub closest_handover: Option<f64>,
}

impl EpisodeMetrics {
    /// Records a failure unless the episode has already succeeded or failed.
    pub fn fail(&mut self, failure: Failure) {
        if !self.success && self.failure.is_none() {
            self.failure = Some(failure);
        }
    }
}

/// Per-episode metrics of the telemanipulation task.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TeleMetrics {
    /// Mean squared error between the object's angle and the operator's intended angle (rad^2).
    pub angle_mse: f64,
    /// Lag of the object's angle behind the intended angle (s): the shift that best aligns them.
    pub lag: f64,
    /// Share of glove packets lost.
    pub packet_loss: f64,
    /// Mean delay of the glove packets the robot used (s).
    pub mean_delay: f64,
    /// Times the hand lost its grip on the object (thumb or all fingers off) for a step or more.
    pub grip_losses: usize,
}

/// Ground truth a scripted controller may use (the "oracle" view), by kind of task.
// A view is built on the stack once per step and read at once; boxing the telemanipulation
// variant's target arrays would add an allocation per step to save a copy of 400 bytes.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Privileged {
    /// The handover tasks' view.
    Handover(HandoverView),
    /// The telemanipulation task's view.
    Telemanip(TeleView),
}

/// What handover controllers may use: where the cube is, will be and who holds it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HandoverView {
    /// Where the human's hold point (the cube, when held) will be at the handover.
    pub handover_point: [f64; 3],
    /// The human's hold point now.
    pub hold_point: [f64; 3],
    /// Human movement phase in [0, 1].
    pub phase: f64,
    /// Index of the cube in play.
    pub cube: usize,
    /// The human holds the cube.
    pub human_holds: bool,
    /// The robot holds the cube.
    pub robot_holds: bool,
    /// Where the robot holds (or would hold) the cube now.
    pub grip_point: [f64; 3],
}

/// What telemanipulation controllers may use: the operator's intent and the retargeted commands
/// with and without the network.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TeleView {
    /// The operator's intended angle now (rad, relative to the start).
    pub intent: f64,
    /// Intent estimated from the glove as it reads now (no network).
    pub estimate_now: f64,
    /// Intent estimated from the newest glove packet received.
    pub estimate_received: f64,
    /// Hand joint targets (rad) retargeted from `estimate_now`.
    pub targets_now: [f64; 16],
    /// Hand joint targets (rad) retargeted from `estimate_received`.
    pub targets_received: [f64; 16],
    /// Hand joint targets (rad) retargeted from the intent [`telemanip::TEACHER_LEAD`] ahead,
    /// read from the operator's plan: knows the future, for teachers only.
    pub targets_lead: [f64; 16],
}

/// A named run of observation elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Segment {
    /// What the elements are (`cube_pos`, `keypoints`, ...).
    pub name: &'static str,
    /// How many elements.
    pub len: usize,
    /// Ground truth a real robot would not see (present only with `privileged = true`).
    pub privileged: bool,
}

impl Segment {
    /// A segment a real robot observes.
    pub const fn seen(name: &'static str, len: usize) -> Self {
        Self {
            name,
            len,
            privileged: false,
        }
    }

    /// A privileged (ground-truth) segment.
    pub const fn truth(name: &'static str, len: usize) -> Self {
        Self {
            name,
            len,
            privileged: true,
        }
    }
}

/// Where segment `name` starts in `layout` and how long it is.
pub fn segment_range(layout: &[Segment], name: &str) -> Option<std::ops::Range<usize>> {
    let mut start = 0;
    for s in layout {
        if s.name == name {
            return Some(start..start + s.len);
        }
        start += s.len;
    }
    None
}

/// One HRI task.
pub trait Task: Send + std::fmt::Debug {
    /// Registry name (`handover-h2r`, ...).
    fn name(&self) -> &'static str;
    /// The observation's segments, in order.
    fn observation_layout(&self) -> Vec<Segment>;
    /// Observation length (the sum of the layout).
    fn observation_len(&self) -> usize {
        self.observation_layout().iter().map(|s| s.len).sum()
    }
    /// Starts an episode.
    fn reset(&mut self, world: &mut World, rng: &mut ChaCha8Rng) -> SimResult<()>;
    /// Called once per environment step, before its physics substeps (the human's playback:
    /// targets are held for the step, 50 Hz by default).
    fn prepare(&mut self, world: &mut World) -> SimResult<()>;
    /// Called before every physics substep (event logic: grasps and releases).
    fn substep(&mut self, world: &mut World) -> SimResult<()>;
    /// Writes the observation (clears `out` first).
    fn observe(&mut self, world: &World, rng: &mut ChaCha8Rng, out: &mut Vec<f64>);
    /// Reward and termination after an environment step.
    fn evaluate(&mut self, world: &World) -> Outcome;
    /// The step reward a success is deemed to keep earning until the time limit: the env adds
    /// it once per step left when an episode succeeds, so that finishing never earns less than
    /// lingering in a rewarded state (0: nothing added).
    fn success_keeps(&self) -> f64 {
        0.0
    }
    /// The episode's metrics so far.
    fn metrics(&self) -> EpisodeMetrics;
    /// Ground truth for scripted controllers.
    fn privileged(&self, world: &World) -> Privileged;
    /// How actions command the robot.
    fn action_mode(&self) -> action::ActionMode;
    /// Sets the servo targets for one env step's `action` (default: the action mode's
    /// [`action::ActionMode::apply`]; a task with per-episode action state, such as the
    /// handover's closure latch, maps the action first).
    fn apply_action(&mut self, world: &mut World, action: &[f64]) -> SimResult<()> {
        self.action_mode().apply(world, action)
    }
    /// Draws the task's ground truth into `out` (for videos; the true goal, ...).
    fn draw_truth(&self, _world: &World, _out: &mut crate::overlay::Overlay) {}
}
