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

use hrigym_sim::env::Env;
use hrigym_sim::error::SimResult;
use hrigym_sim::math::dist3;
use hrigym_sim::overlay::{GoalMarker, Overlay};
use hrigym_sim::policy::Policy;
use hrigym_sim::task::segment_range;

use crate::error::Error;
use crate::policies::handover_control::{
    CLOSE_RADIUS, HoldTimer, LOST_RADIUS, STANDOFF, ee_delta_limits, grip_offset, grip_point,
    palm_axes, palm_up_rotation, translation,
};
use crate::predict::Predictor;
use crate::predict::kalman::KalmanFilter;

/// The track is at rest when its stop point is this close to the cube (m).
const REST_RADIUS: f64 = 0.02;
/// ... and the cube's estimated speed is under this (m/s).
const REST_SPEED: f64 = 0.05;
/// The cube must have travelled this far before the track can be at rest (m).
const MIN_TRAVEL: f64 = 0.1;
/// The cube has followed the closed hand this long: the robot holds it (s).
const HOLD_TIME: f64 = 0.3;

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
    closed_for: HoldTimer,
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

/// Builds the policy for `env` (a `handover-h2r` env with `ee_delta` actions).
pub fn build(env: &Env) -> Result<Box<dyn Policy>, Error> {
    let (max_translation, max_rotation) = ee_delta_limits(env, "kalman-ca")?;
    let layout = env.observation_layout();
    let seg = |n: &str| {
        segment_range(&layout, n)
            .ok_or_else(|| Error::bad("policy", format!("observation has no '{n}'")))
    };
    let idx = Indices {
        palm_pos: seg("palm_pos")?,
        palm_axes: seg("palm_axes")?,
        cube_pos: seg("cube_pos")?,
        time: seg("time")?.start,
    };
    let grip_offset = grip_offset(env);
    Ok(Box::new(KalmanHandover {
        kf: KalmanFilter::new(3, crate::policies::handover_control::tracker_config()),
        grip_offset,
        idx,
        max_translation,
        max_rotation,
        start: None,
        arrived: false,
        closed_for: HoldTimer::default(),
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
        self.closed_for = HoldTimer::default();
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
        if self
            .closed_for
            .due(closing && dist3(grip, cube) < 0.03, dt, HOLD_TIME)
        {
            self.holding = true;
        }
        // The cube did not follow the retreating hand: the grasp failed; open and try again.
        if self.holding && dist3(grip, cube) > LOST_RADIUS {
            self.holding = false;
            self.closed_for = HoldTimer::default();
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

/// The `kalman-ca` baseline: on h2r the stop point of the observed cube's track; on r2h the
/// wrist track's stop point mapped to a handover pose ([`crate::policies::kalman_r2h`]).
pub const KALMAN_CA: crate::policies::entry::PolicyEntry = crate::policies::entry::PolicyEntry {
    name: "kalman-ca",
    tasks: &["handover-h2r", "handover-r2h"],
    summary: "h2r: goes for the stop point of the observed cube's track; r2h: the wrist track's stop point mapped to a handover pose by a regression on a bip run's demonstrations (constant-acceleration Kalman filter)",
    build: |env, run| match env.task().name() {
        "handover-r2h" => {
            let run = run.ok_or_else(|| {
                Error::bad(
                    "policy",
                    "'kalman-ca' on handover-r2h fits its regression on a bip run's demonstrations: pass --policy-run runs/NAME (made by `hrigym train bip --task handover-r2h`)",
                )
            })?;
            crate::policies::kalman_r2h::load(run, env)
        }
        _ => build(env),
    },
};
