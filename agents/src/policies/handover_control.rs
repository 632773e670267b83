//! Palm control every handover policy shares: the robot's grip calibration, the palm frame
//! from the observation, the `ee_delta` step limits and the action pieces that move the palm.
//!
//! Contract: everything here reads only the observation and the robot's own model (no ground
//! truth): [`grip_offsets`] calibrates where the hand holds each cube from the robot's model,
//! [`palm_axes`] rebuilds the palm frame from the observation's two stored axes,
//! [`ee_delta_limits`] reads the env's step limits, and [`translation`] / [`palm_up_rotation`]
//! write the translation and rotation parts of an `ee_delta` action (the oracle's gain and
//! speed limit); [`HoldTimer`] times how long a condition has held. The distances below are the ones the handover policies share.

use hrigym_sim::World;
use hrigym_sim::env::Env;
use hrigym_sim::task::action::{ActionMode, PALM_UP};
use hrigym_sim::task::handover::robot_grip_point;

use crate::error::Error;

/// Standoff below the predicted point while the human moves (m).
pub const STANDOFF: f64 = 0.08;
/// Close the hand when the grip point is this close to the cube (m).
pub const CLOSE_RADIUS: f64 = 0.025;
/// A held cube farther than this from the grip point was not held after all (m).
pub const LOST_RADIUS: f64 = 0.04;
/// Fraction of the position error removed per step (the oracle's gain).
const GAIN: f64 = 0.5;

/// How long a condition has held without a break (s): a policy lets go (or counts a cube as
/// held) once it has held for the policy's delay.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HoldTimer(f64);

impl HoldTimer {
    /// Counts `dt` while `holds` and restarts from 0 when it does not; true once the condition
    /// has held for `delay`.
    pub fn due(&mut self, holds: bool, dt: f64, delay: f64) -> bool {
        self.0 = if holds { self.0 + dt } else { 0.0 };
        self.0 >= delay
    }
}

/// The robot's own calibration: where its hand holds each cube (edge, offset in the palm frame).
pub fn grip_offsets(env: &Env) -> Vec<(f64, [f64; 3])> {
    let mut w = World::with_handles(env.world().model().clone(), env.world().handles().clone());
    w.forward();
    let h = w.handles().clone();
    let palm = w.site_pos(h.palm_site);
    let m = w.site_mat(h.palm_site);
    (0..3)
        .map(|k| {
            let g = robot_grip_point(&w, h.robot_holds[k]);
            let d = [g[0] - palm[0], g[1] - palm[1], g[2] - palm[2]];
            (
                h.cubes[k].edge,
                [0, 1, 2].map(|c| d[0] * m[c] + d[1] * m[3 + c] + d[2] * m[6 + c]),
            )
        })
        .collect()
}

/// Where the hand holds a medium cube (the calibration `kalman-ca` uses for every cube).
pub fn grip_offset(env: &Env) -> [f64; 3] {
    grip_offsets(env)[1].1
}

/// The palm frame's axes (x, y, z) from the observation's two stored axes.
pub fn palm_axes(obs: &[f64], range: std::ops::Range<usize>) -> [[f64; 3]; 3] {
    let a = &obs[range];
    let x = [a[0], a[1], a[2]];
    let y = [a[3], a[4], a[5]];
    let z = [
        x[1] * y[2] - x[2] * y[1],
        x[2] * y[0] - x[0] * y[2],
        x[0] * y[1] - x[1] * y[0],
    ];
    [x, y, z]
}

/// The palm step limits of `env`'s `ee_delta` actions, or an error naming `policy`, which needs
/// them.
pub fn ee_delta_limits(env: &Env, policy: &str) -> Result<(f64, f64), Error> {
    match env.task().action_mode() {
        ActionMode::EeDelta {
            max_translation,
            max_rotation,
            ..
        } => Ok((max_translation, max_rotation)),
        _ => Err(Error::bad(
            "policy",
            format!("{policy} needs action_mode = ee_delta"),
        )),
    }
}

/// The world-frame grip point of a palm at `palm` with axes `axes`.
pub fn grip_point(palm: [f64; 3], axes: &[[f64; 3]; 3], offset: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| palm[i] + (0..3).map(|k| axes[k][i] * offset[k]).sum::<f64>())
}

/// The rotation part of an ee_delta action that turns the palm (axes `axes`) palm up.
pub fn palm_up_rotation(axes: &[[f64; 3]; 3], max_rotation: f64, out: &mut [f64]) {
    let mut r = [0.0; 3];
    for (a, b) in axes.iter().zip(&PALM_UP) {
        r[0] += 0.5 * (a[1] * b[2] - a[2] * b[1]);
        r[1] += 0.5 * (a[2] * b[0] - a[0] * b[2]);
        r[2] += 0.5 * (a[0] * b[1] - a[1] * b[0]);
    }
    for i in 0..3 {
        out[3 + i] = (0.5 * r[i] / max_rotation).clamp(-1.0, 1.0);
    }
}

/// The translation part of an ee_delta action: `GAIN` of the error `e` per step, no faster than
/// the oracle's 0.05 m/s per centimetre of distance `d` to the human's grip.
pub fn translation(e: [f64; 3], d: f64, max_translation: f64, out: &mut [f64]) {
    let limit = (d / 0.01 * 0.05 * 0.02 / max_translation).clamp(0.15, 1.0);
    for i in 0..3 {
        out[i] = (GAIN * e[i] / max_translation).clamp(-limit, limit);
    }
}

/// The constant-acceleration Kalman filter the kalman-ca policies track with: the reach
/// settings they were measured with (q 500, r 0.002, initial acceleration sd 5, 0.5 s horizon),
/// kept apart from `eval-predictors`' presets so that re-tuning the benchmark does not change
/// the policies' published results.
pub fn tracker_config() -> crate::predict::kalman::KalmanConfig {
    crate::predict::kalman::KalmanConfig {
        model: crate::predict::kalman::KalmanModel::ConstantAcceleration,
        q: 500.0,
        r: 0.002,
        init_acceleration_sd: 5.0,
        horizon: 0.5,
        goal_scale: 0.04,
        ..Default::default()
    }
}
