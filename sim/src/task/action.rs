//! Action modes: normalised joint targets, or an end-effector delta pose plus hand closure.
//!
//! Contract: every action is a vector in [-1, 1] of the mode's length ([`ActionMode::len`]);
//! [`ActionMode::apply`] validates it (length, finiteness, bounds) and turns it into position-servo
//! targets. Joint targets map [-1, 1] linearly onto each servo's control range (7 arm, then 16
//! hand). The end-effector mode moves the palm by up to `max_translation` metres and
//! `max_rotation` radians per environment step (x, y, z, then rotation vector) by damped
//! least-squares inverse kinematics on the arm, and sets the hand along a grasp synergy from
//! open (-1) to closed (1). With `track = true` the delta moves a commanded palm pose that the
//! task keeps and the arm closes the loop on it ([`ActionMode::apply_tracked`], `palm_track`).

use nalgebra::DVector;

use super::ik::{MAX_LEAD, dls_step, site_jacobian};
use super::palm_track::PalmTracker;

use crate::error::{SimError, SimResult};
use crate::world::World;

/// Allegro joint targets of the closed grasp synergy (index, middle, ring, thumb). The outer
/// fingers twist toward the middle one (joint 0) so all three close on a small object.
pub const HAND_CLOSED: [f64; 16] = [
    -0.2, 1.3, 1.1, 0.9, 0.0, 1.3, 1.1, 0.9, 0.2, 1.3, 1.1, 0.9, 1.3, 0.6, 1.0, 1.0,
];
/// Allegro joint targets of the open hand.
pub const HAND_OPEN: [f64; 16] = [
    0.0, 0.1, 0.1, 0.1, 0.0, 0.1, 0.1, 0.1, 0.0, 0.1, 0.1, 0.1, 0.9, 0.1, 0.1, 0.1,
];

/// How actions command the robot.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ActionMode {
    /// 23 normalised joint targets (7 arm, 16 hand).
    JointTargets,
    /// 16 normalised hand joint targets; the arm holds the pose the task gave it.
    HandTargets,
    /// Palm delta pose (6) and hand closure (1).
    EeDelta {
        /// Largest palm translation per step (m).
        #[serde(default = "default_max_translation")]
        max_translation: f64,
        /// Largest palm rotation per step (rad).
        #[serde(default = "default_max_rotation")]
        max_rotation: f64,
        /// Close the loop on a commanded palm pose that each step's delta moves
        /// ([`PalmTracker`]), so sideways drift does not accumulate where the arm can follow;
        /// false (the default, every result in the docs): integrate each step's delta into
        /// the servo targets, open loop. Needs a task that keeps the command (the handover
        /// tasks).
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        track: bool,
    },
}

fn default_max_translation() -> f64 {
    0.02
}

fn default_max_rotation() -> f64 {
    0.05
}

impl Default for ActionMode {
    fn default() -> Self {
        Self::EeDelta {
            max_translation: default_max_translation(),
            max_rotation: default_max_rotation(),
            track: false,
        }
    }
}

/// The normalised action in [-1, 1] that commands hand joint targets `q` (rad) in
/// [`ActionMode::HandTargets`] (clamped to the servo ranges).
pub fn normalise_hand_targets(world: &World, q: &[f64; 16], out: &mut [f64]) {
    normalise_in_ranges(&hand_servo_ranges(world), q, out);
}

/// The 16 hand servos' target ranges (rad), in joint order.
pub fn hand_servo_ranges(world: &World) -> [[f64; 2]; 16] {
    let ranges = world.model().actuator_ctrlrange();
    std::array::from_fn(|i| ranges[world.handles().hand[i].actuator])
}

/// [`normalise_hand_targets`] with the ranges of [`hand_servo_ranges`] given.
pub fn normalise_in_ranges(ranges: &[[f64; 2]; 16], q: &[f64; 16], out: &mut [f64]) {
    for ((o, [lo, hi]), v) in out.iter_mut().zip(ranges).zip(q) {
        *o = (2.0 * (v - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0);
    }
}

/// Hand joint targets at closure `c` in [0, 1].
pub fn hand_synergy(c: f64) -> [f64; 16] {
    let c = c.clamp(0.0, 1.0);
    let mut q = [0.0; 16];
    for i in 0..16 {
        q[i] = HAND_OPEN[i] + c * (HAND_CLOSED[i] - HAND_OPEN[i]);
    }
    q
}

impl ActionMode {
    /// Action length.
    pub fn len(&self) -> usize {
        match self {
            Self::JointTargets => 23,
            Self::HandTargets => 16,
            Self::EeDelta { .. } => 7,
        }
    }

    /// Always false: every mode has actions.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Checks the mode's settings: an end-effector step of at most 0.2 m and 1 rad (a step
    /// limit of infinity or NaN made NaN servo targets); errors name the field.
    pub fn validate(&self) -> SimResult<()> {
        if let Self::EeDelta {
            max_translation,
            max_rotation,
            ..
        } = *self
        {
            if !(max_translation > 0.0 && max_translation <= 0.2) {
                return Err(crate::error::SimError::bad(
                    "action_mode.ee_delta.max_translation",
                    format!("{max_translation} m: expected 0 < step <= 0.2"),
                ));
            }
            if !(max_rotation > 0.0 && max_rotation <= 1.0) {
                return Err(crate::error::SimError::bad(
                    "action_mode.ee_delta.max_rotation",
                    format!("{max_rotation} rad: expected 0 < step <= 1"),
                ));
            }
        }
        Ok(())
    }

    /// Checks `action`: the mode's length, finite, within [-1, 1]; errors name the element.
    pub fn check(&self, action: &[f64]) -> SimResult<()> {
        if action.len() != self.len() {
            return Err(SimError::BadInput {
                what: "action",
                message: format!("expected {} values, got {}", self.len(), action.len()),
            });
        }
        if let Some(i) = action.iter().position(|v| !v.is_finite()) {
            return Err(SimError::BadInput {
                what: "action",
                message: format!("element {i} is {}, expected a finite number", action[i]),
            });
        }
        if let Some(i) = action.iter().position(|v| v.abs() > 1.0 + 1e-9) {
            return Err(SimError::BadInput {
                what: "action",
                message: format!("element {i} is {}, expected a value in [-1, 1]", action[i]),
            });
        }
        Ok(())
    }

    /// Validates `action` ([`Self::check`]) and sets the servo targets of `world`.
    pub fn apply(&self, world: &mut World, action: &[f64]) -> SimResult<()> {
        self.check(action)?;
        match *self {
            Self::HandTargets => {
                let ranges = world.model().actuator_ctrlrange();
                let hand: Vec<f64> = world
                    .handles()
                    .hand
                    .iter()
                    .zip(action)
                    .map(|(j, a)| {
                        let [lo, hi] = ranges[j.actuator];
                        lo + 0.5 * (a + 1.0) * (hi - lo)
                    })
                    .collect();
                world.set_hand_targets(&hand)
            }
            Self::JointTargets => {
                let h = world.handles().clone();
                let ranges = world.model().actuator_ctrlrange().to_vec();
                let map = |a: f64, act: usize| {
                    let [lo, hi] = ranges[act];
                    lo + 0.5 * (a + 1.0) * (hi - lo)
                };
                let arm: Vec<f64> = h
                    .arm
                    .iter()
                    .zip(&action[..7])
                    .map(|(j, a)| map(*a, j.actuator))
                    .collect();
                let hand: Vec<f64> = h
                    .hand
                    .iter()
                    .zip(&action[7..])
                    .map(|(j, a)| map(*a, j.actuator))
                    .collect();
                world.set_arm_targets(&arm)?;
                world.set_hand_targets(&hand)
            }
            Self::EeDelta { track: true, .. } => Err(SimError::BadInput {
                what: "action_mode",
                message: "ee_delta with track = true needs a task that keeps the palm command \
                          (the handover tasks)"
                    .into(),
            }),
            Self::EeDelta {
                max_translation,
                max_rotation,
                track: false,
            } => {
                let dp: Vec<f64> = action[..3].iter().map(|a| a * max_translation).collect();
                let dr: Vec<f64> = action[3..6].iter().map(|a| a * max_rotation).collect();
                let dq = palm_ik(world, &dp, &dr)?;
                // Integrate the servo targets (not the measured angles, which lag the servos),
                // keeping them within MAX_LEAD of the measured angles against wind-up.
                let q = world.arm_qpos();
                let ctrl = world.data().ctrl();
                let base: Vec<f64> = world
                    .handles()
                    .arm
                    .iter()
                    .map(|j| ctrl[j.actuator])
                    .collect();
                let targets: Vec<f64> = base
                    .iter()
                    .zip(&dq)
                    .zip(&q)
                    .map(|((b, d), q)| (b + d).clamp(q - MAX_LEAD, q + MAX_LEAD))
                    .collect();
                world.set_arm_targets(&targets)?;
                world.set_hand_targets(&hand_synergy(0.5 * (action[6] + 1.0)))
            }
        }
    }

    /// [`Self::apply`], with `tracker` keeping the palm command of `ee_delta` with
    /// `track = true` (other modes ignore it).
    pub fn apply_tracked(
        &self,
        world: &mut World,
        action: &[f64],
        tracker: &mut PalmTracker,
    ) -> SimResult<()> {
        match *self {
            Self::EeDelta {
                max_translation,
                max_rotation,
                track: true,
            } => {
                self.check(action)?;
                let dp = std::array::from_fn(|i| action[i] * max_translation);
                let dr = std::array::from_fn(|i| action[3 + i] * max_rotation);
                tracker.step(world, dp, dr, max_translation, max_rotation)?;
                world.set_hand_targets(&hand_synergy(0.5 * (action[6] + 1.0)))
            }
            _ => self.apply(world, action),
        }
    }
}

/// Damped least-squares joint step that moves the palm site by `dp` (m) and rotates it by the
/// rotation vector `dr` (rad), both in the world frame.
pub fn palm_ik(world: &World, dp: &[f64], dr: &[f64]) -> SimResult<Vec<f64>> {
    let h = world.handles();
    let dofs: Vec<usize> = h.arm.iter().map(|j| j.dof).collect();
    let j = site_jacobian(world, h.palm_site, &dofs, true)?;
    let e = DVector::from_column_slice(&[dp[0], dp[1], dp[2], dr[0], dr[1], dr[2]]);
    let dq = dls_step(&j, &e, 1e-4, world.time(), "IK")?;
    Ok(dq.iter().copied().collect())
}

/// Palm axes (the palm frame's x, y and z in world coordinates) of the receiving pose: the palm
/// face up under the cube, the fingers toward the human (+x), the flange axis horizontal.
pub const PALM_UP: [[f64; 3]; 3] = [[0.0, 0.0, 1.0], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0]];

/// Rotation vector (world frame, small-angle form) that turns the palm's axes toward `target`.
pub fn orientation_error(world: &World, target: &[[f64; 3]; 3]) -> [f64; 3] {
    let m = world.site_mat(world.handles().palm_site);
    let cur = [[m[0], m[3], m[6]], [m[1], m[4], m[7]], [m[2], m[5], m[8]]];
    let mut e = [0.0; 3];
    for i in 0..3 {
        let (a, b) = (cur[i], target[i]);
        e[0] += 0.5 * (a[1] * b[2] - a[2] * b[1]);
        e[1] += 0.5 * (a[2] * b[0] - a[0] * b[2]);
        e[2] += 0.5 * (a[0] * b[1] - a[1] * b[0]);
    }
    e
}

/// Moves the arm kinematically (no dynamics) until the palm site reaches `pos` with axes
/// `target`, within joint limits; returns the remaining position error (m).
pub fn solve_palm_pose(
    world: &mut World,
    pos: [f64; 3],
    target: &[[f64; 3]; 3],
    iters: usize,
) -> SimResult<f64> {
    let ranges: Vec<[f64; 2]> = world
        .handles()
        .arm
        .iter()
        .map(|j| world.model().jnt_range()[j.joint])
        .collect();
    let mut err = f64::INFINITY;
    for _ in 0..iters {
        world.forward();
        let p = world.site_pos(world.handles().palm_site);
        let dp = [pos[0] - p[0], pos[1] - p[1], pos[2] - p[2]];
        err = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]).sqrt();
        let dr = orientation_error(world, target);
        let dq = palm_ik(world, &dp.map(|v| 0.5 * v), &dr.map(|v| 0.5 * v))?;
        let q: Vec<f64> = world
            .arm_qpos()
            .iter()
            .zip(&dq)
            .zip(&ranges)
            .map(|((q, d), r)| (q + d).clamp(r[0], r[1]))
            .collect();
        let hand = world.hand_qpos();
        world.set_robot_qpos(&q, &hand)?;
    }
    world.forward();
    Ok(err)
}
