//! `kalman-ca` for `handover-h2r`: a predictive robot that sees only the observation.
//!
//! Contract: a constant-acceleration Kalman filter (the reach benchmark's settings) tracks the
//! cube position the observation carries; its stop point is the predicted handover point. The
//! policy moves the palm, palm up, so that its grip point (where the hand holds a cube, a fixed
//! point of the robot's hand calibrated from the robot's own model at construction) waits
//! `STANDOFF` below the predicted point, rises under the cube once the track has come to rest
//! (the stop point within `REST_RADIUS` of the cube and the speed under `REST_SPEED`, after
//! the cube has travelled `MIN_TRAVEL`),
//! closes when the grip point is within `CLOSE_RADIUS` of the cube, and once the cube has
//! followed the closed hand for `HOLD_TIME` takes it down and back as the oracle does; if the cube does not follow (farther than
//! `LOST_RADIUS`), it opens and tries again. Nothing
//! privileged is read: no phase, no hold point, no handover point, no contact state. It draws
//! its predicted point and the forecast path for overlays.

use hrigym_sim::World;
use hrigym_sim::env::Env;
use hrigym_sim::error::SimResult;
use hrigym_sim::math::dist3;
use hrigym_sim::overlay::{GoalMarker, Overlay};
use hrigym_sim::policy::Policy;
use hrigym_sim::task::action::{ActionMode, PALM_UP};
use hrigym_sim::task::handover::robot_grip_point;
use hrigym_sim::task::segment_range;

use crate::eval::presets::{Benchmark, EvalRun};
use crate::learn::LearnError;
use crate::predict::Predictor;
use crate::predict::kalman::KalmanFilter;

/// Standoff below the predicted point while the human moves (m).
pub(crate) const STANDOFF: f64 = 0.08;
/// The track is at rest when its stop point is this close to the cube (m).
const REST_RADIUS: f64 = 0.02;
/// ... and the cube's estimated speed is under this (m/s).
const REST_SPEED: f64 = 0.05;
/// The cube must have travelled this far before the track can be at rest (m).
const MIN_TRAVEL: f64 = 0.1;
/// Close the hand when the grip point is this close to the cube (m).
pub(crate) const CLOSE_RADIUS: f64 = 0.025;
/// The cube has followed the closed hand this long: the robot holds it (s).
const HOLD_TIME: f64 = 0.3;
/// A held cube farther than this from the grip point was not held after all (m).
pub(crate) const LOST_RADIUS: f64 = 0.04;
/// Fraction of the position error removed per step (the oracle's gain).
const GAIN: f64 = 0.5;

/// The policy.
#[derive(Debug)]
pub struct KalmanHandover {
    kf: KalmanFilter,
    grip_offset: [f64; 3],
    idx: Indices,
    max_translation: f64,
    max_rotation: f64,
    start: Option<[f64; 3]>,
    arrived: bool,
    closed_for: f64,
    last_t: f64,
    holding: bool,
    shown: Option<([f64; 3], Vec<[f64; 3]>)>,
}

#[derive(Debug, Clone)]
struct Indices {
    palm_pos: std::ops::Range<usize>,
    palm_axes: std::ops::Range<usize>,
    cube_pos: std::ops::Range<usize>,
    time: usize,
}

fn arr(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

/// The robot's own calibration: where its hand holds each cube (edge, offset in the palm frame).
pub(crate) fn grip_offsets(env: &Env) -> Vec<(f64, [f64; 3])> {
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
pub(crate) fn grip_offset(env: &Env) -> [f64; 3] {
    grip_offsets(env)[1].1
}

/// The palm frame's axes (x, y, z) from the observation's two stored axes.
pub(crate) fn palm_axes(obs: &[f64], range: std::ops::Range<usize>) -> [[f64; 3]; 3] {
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
pub(crate) fn ee_delta_limits(env: &Env, policy: &str) -> Result<(f64, f64), LearnError> {
    match env.task().action_mode() {
        ActionMode::EeDelta {
            max_translation,
            max_rotation,
            ..
        } => Ok((max_translation, max_rotation)),
        _ => Err(LearnError::bad(
            "policy",
            format!("{policy} needs action_mode = ee_delta"),
        )),
    }
}

/// The world-frame grip point of a palm at `palm` with axes `axes`.
pub(crate) fn grip_point(palm: [f64; 3], axes: &[[f64; 3]; 3], offset: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| palm[i] + (0..3).map(|k| axes[k][i] * offset[k]).sum::<f64>())
}

/// The rotation part of an ee_delta action that turns the palm (axes `axes`) palm up.
pub(crate) fn palm_up_rotation(axes: &[[f64; 3]; 3], max_rotation: f64, out: &mut [f64]) {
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
pub(crate) fn translation(e: [f64; 3], d: f64, max_translation: f64, out: &mut [f64]) {
    let limit = (d / 0.01 * 0.05 * 0.02 / max_translation).clamp(0.15, 1.0);
    for i in 0..3 {
        out[i] = (GAIN * e[i] / max_translation).clamp(-limit, limit);
    }
}

/// Builds the policy for `env` (a `handover-h2r` env with `ee_delta` actions).
pub fn build(env: &Env) -> Result<Box<dyn Policy>, LearnError> {
    let (max_translation, max_rotation) = ee_delta_limits(env, "kalman-ca")?;
    let layout = env.observation_layout();
    let seg = |n: &str| {
        segment_range(&layout, n)
            .ok_or_else(|| LearnError::bad("policy", format!("observation has no '{n}'")))
    };
    let idx = Indices {
        palm_pos: seg("palm_pos")?,
        palm_axes: seg("palm_axes")?,
        cube_pos: seg("cube_pos")?,
        time: seg("time")?.start,
    };
    let grip_offset = grip_offset(env);
    Ok(Box::new(KalmanHandover {
        kf: KalmanFilter::new(3, EvalRun::for_task(Benchmark::Reach, 0).kalman_ca),
        grip_offset,
        idx,
        max_translation,
        max_rotation,
        start: None,
        arrived: false,
        closed_for: 0.0,
        last_t: 0.0,
        holding: false,
        shown: None,
    }))
}

impl Policy for KalmanHandover {
    fn name(&self) -> &str {
        "kalman-ca"
    }

    fn reset(&mut self, _seed: u64) {
        self.kf.reset();
        self.start = None;
        self.arrived = false;
        self.closed_for = 0.0;
        self.last_t = 0.0;
        self.holding = false;
        self.shown = None;
    }

    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        let t = obs[self.idx.time];
        let dt = (t - self.last_t).max(0.0);
        self.last_t = t;
        let cube = arr(&obs[self.idx.cube_pos.clone()]);
        let palm = arr(&obs[self.idx.palm_pos.clone()]);
        let axes = palm_axes(obs, self.idx.palm_axes.clone());
        let grip = grip_point(palm, &axes, self.grip_offset);
        self.kf
            .observe(t, &cube)
            .map_err(|e| hrigym_sim::SimError::bad("kalman-ca", e.to_string()))?;
        let start = *self.start.get_or_insert(cube);
        let stop = self
            .kf
            .predict(&[cube.to_vec()])
            .map(|p| arr(&p.endpoint))
            .unwrap_or(cube);
        let path: Vec<[f64; 3]> = (0..=10)
            .filter_map(|k| self.kf.forecast(0.05 * k as f64).map(|v| arr(&v)))
            .collect();
        self.shown = Some((stop, path));
        if !self.arrived {
            let (_, v, _) = self.kf.state();
            let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            self.arrived = dist3(cube, start) > MIN_TRAVEL
                && dist3(stop, cube) < REST_RADIUS
                && speed < REST_SPEED;
        }
        let near = dist3(grip, cube) < CLOSE_RADIUS;
        let closing = self.holding || (self.arrived && near);
        // The cube follows the closed hand: it is held.
        self.closed_for = if closing && dist3(grip, cube) < 0.03 {
            self.closed_for + dt
        } else {
            0.0
        };
        if self.closed_for >= HOLD_TIME {
            self.holding = true;
        }
        // The cube did not follow the retreating hand: the grasp failed; open and try again.
        if self.holding && dist3(grip, cube) > LOST_RADIUS {
            self.holding = false;
            self.closed_for = 0.0;
        }
        let target = if self.holding {
            [grip[0] - 0.2, grip[1], grip[2] - 0.05]
        } else if self.arrived {
            cube
        } else {
            [stop[0], stop[1], stop[2] - STANDOFF]
        };
        let e = [0, 1, 2].map(|i| target[i] - grip[i]);
        translation(e, dist3(grip, cube), self.max_translation, out);
        palm_up_rotation(&axes, self.max_rotation, out);
        out[6] = if closing { 1.0 } else { -1.0 };
        Ok(())
    }

    fn draw(&self, out: &mut Overlay) {
        if let Some((stop, path)) = &self.shown {
            out.goals.push(GoalMarker {
                pos: *stop,
                probability: 1.0,
            });
            out.path = path.clone();
            out.text = Some(format!(
                "kalman-ca: predicted stop ({:.2}, {:.2}, {:.2}) m{}",
                stop[0],
                stop[1],
                stop[2],
                if self.holding {
                    ", holding"
                } else if self.arrived {
                    ", taking"
                } else {
                    ""
                }
            ));
        }
    }
}
