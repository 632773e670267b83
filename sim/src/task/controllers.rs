//! Scripted controllers: handover (end-effector delta mode) and telemanipulation (hand targets).
//!
//! Contract: [`Controller::act`] writes an action in [-1, 1] from the world and the task's
//! ground truth. Handover: `oracle` goes straight for the true handover point (the upper bound
//! predictors chase); `reactive` servoes toward where the human's grip is now, then grasps or
//! releases; both take the cube from below, palm up, fingers toward the human. Telemanipulation:
//! `naive` applies the retargeted glove commands as they arrive over the network; `oracle`
//! applies them without the network (no delay, no loss), the bound a delay-compensating
//! predictor chases; `oracle-lead` applies the operator's planned intent the servos' lag ahead
//! (it reads the future: a teacher for students, not a bound on what a robot can do).

use super::action::{PALM_UP, orientation_error};
use super::{Privileged, Task};
use crate::error::{SimError, SimResult};
use crate::math::dist3;
use crate::world::World;

/// Which handover a controller serves.
pub use super::handover::Direction;

/// A scripted policy.
pub trait Controller: Send {
    /// Name (`oracle`, `reactive`).
    fn name(&self) -> &'static str;
    /// Writes the action for the current state.
    fn act(&mut self, world: &World, p: &Privileged, out: &mut [f64]);
}

/// Kinds of scripted controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Straight to the true handover point.
    Oracle,
    /// Servo toward the human's grip as it is now.
    Reactive,
}

/// A handover controller.
#[derive(Debug, Clone)]
pub struct HandoverController {
    kind: Kind,
    dir: Direction,
    /// Proportional gain: fraction of the position error removed per step.
    pub gain: f64,
    max_translation: f64,
    max_rotation: f64,
}

impl HandoverController {
    /// A `kind` controller for the `dir` handover of `task` (which needs `ee_delta` actions).
    pub fn build(kind: Kind, dir: Direction, task: &dyn Task) -> SimResult<Box<dyn Controller>> {
        let (max_translation, max_rotation) = match task.action_mode() {
            super::action::ActionMode::EeDelta {
                max_translation,
                max_rotation,
                ..
            } => (max_translation, max_rotation),
            super::action::ActionMode::JointTargets | super::action::ActionMode::HandTargets => {
                return Err(SimError::BadInput {
                    what: "controller",
                    message: "scripted controllers need action_mode = ee_delta".into(),
                });
            }
        };
        Ok(Box::new(Self {
            kind,
            dir,
            gain: 0.5,
            max_translation,
            max_rotation,
        }))
    }
}

impl Controller for HandoverController {
    fn name(&self) -> &'static str {
        match self.kind {
            Kind::Oracle => "oracle",
            Kind::Reactive => "reactive",
        }
    }

    fn act(&mut self, world: &World, p: &Privileged, out: &mut [f64]) {
        let Privileged::Handover(p) = p else {
            out.fill(0.0);
            return;
        };
        let grip = p.grip_point;
        let (target, close) = match (self.dir, self.kind) {
            (Direction::HumanToRobot, kind) => {
                if p.robot_holds {
                    // Take the cube down and back toward the robot.
                    ([grip[0] - 0.2, grip[1], grip[2] - 0.05], 1.0)
                } else {
                    let goal = if kind == Kind::Oracle {
                        p.handover_point
                    } else {
                        p.hold_point
                    };
                    // Wait 8 cm below the cube until the human has (nearly) arrived, then rise
                    // under it and close.
                    let arrived = kind == Kind::Reactive || p.phase > 0.85;
                    let near = dist3(grip, p.hold_point) < 0.025;
                    let standoff = if arrived { 0.0 } else { 0.08 };
                    (
                        [goal[0], goal[1], goal[2] - standoff],
                        if near && arrived { 1.0 } else { -1.0 },
                    )
                }
            }
            (Direction::RobotToHuman, kind) => {
                if p.human_holds {
                    // Let go and back off.
                    ([grip[0] - 0.1, grip[1], grip[2]], -1.0)
                } else {
                    let goal = if kind == Kind::Oracle {
                        p.handover_point
                    } else {
                        p.hold_point
                    };
                    (goal, 1.0)
                }
            }
        };
        let e = [
            target[0] - grip[0],
            target[1] - grip[1],
            target[2] - grip[2],
        ];
        // Slow down near the human: at most `gain` of the error per step, and no faster than
        // 0.05 m/s per centimetre of remaining distance to the human's grip.
        let d = dist3(grip, p.hold_point);
        let limit = (d / 0.01 * 0.05 * 0.02 / self.max_translation).clamp(0.15, 1.0);
        let step: Vec<f64> = e
            .iter()
            .map(|v| (self.gain * v / self.max_translation).clamp(-limit, limit))
            .collect();
        let r = orientation_error(world, &PALM_UP);
        out[..3].copy_from_slice(&step);
        for i in 0..3 {
            out[3 + i] = (0.5 * r[i] / self.max_rotation).clamp(-1.0, 1.0);
        }
        out[6] = close;
    }
}

/// Which hand targets a telemanipulation controller applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TeleSource {
    /// `naive`: retargeted from the newest glove packet received (the network's delay and loss).
    Received,
    /// `oracle`: retargeted from the glove as it reads now (no network).
    Now,
    /// `oracle-lead`: retargeted from the operator's planned intent
    /// [`super::telemanip::TEACHER_LEAD`] ahead (knows the future; a teacher for students).
    Lead,
}

/// A telemanipulation controller: retargeted glove commands, delayed, undelayed or ahead.
#[derive(Debug, Clone, Copy)]
pub struct TeleController {
    source: TeleSource,
}

impl TeleController {
    /// The controller applying `source`'s targets.
    pub fn build(source: TeleSource) -> Box<dyn Controller> {
        Box::new(Self { source })
    }
}

impl Controller for TeleController {
    fn name(&self) -> &'static str {
        match self.source {
            TeleSource::Received => "naive",
            TeleSource::Now => "oracle",
            TeleSource::Lead => "oracle-lead",
        }
    }

    fn act(&mut self, world: &World, p: &Privileged, out: &mut [f64]) {
        let Privileged::Telemanip(view) = p else {
            out.fill(0.0);
            return;
        };
        let q = match self.source {
            TeleSource::Received => view.targets_received,
            TeleSource::Now => view.targets_now,
            TeleSource::Lead => view.targets_lead,
        };
        super::action::normalise_hand_targets(world, &q, out);
    }
}
