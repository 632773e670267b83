//! `bip` and `ebip` for `handover-h2r` and `handover-r2h`: robots that move to where the human
//! will be, from a Bayesian interaction primitive conditioned on what their sensors see.
//!
//! Contract: the policy feeds the human DoFs of every observation ([`crate::bip::dofs`]) to
//! its filter ([`crate::bip::BipEkf`] for `bip`, [`crate::bip::BipEnkf`] for `ebip`) in chunks
//! of `filter.chunk` samples from the detected onset of the human's movement, and commands the
//! palm toward the robot DoFs the primitive predicts at the estimated phase plus
//! `filter.lookahead`, palm up, with the oracle's gain and speed limit near the human. Before
//! the onset it follows the prior's path. Grasp and release follow the oracle's rules with
//! estimates in place of ground truth:
//! - h2r: until phase [`ARRIVED_PHASE`] (the oracle's "human has nearly arrived") the grip point
//!   stays at least `STANDOFF` below the predicted handover point, as the oracle waits below the
//!   true one; from then on it lines up under the observed cube (then at, or within
//!   centimetres of, the handover point) and rises to it, as the oracle rises; the hand closes when
//!   the grip point is within `CLOSE_RADIUS` of the observed cube, and stays closed, the grip
//!   point held where the cube was when the hand began to close (the oracle holds it on the
//!   fixed handover point; chasing the observed cube pushes it and the giver's hand upward),
//!   while the cube stays within `LOST_RADIUS`. The robot knows it holds
//!   the cube the way a person does: the giver lets go and withdraws (the wrist keypoint,
//!   smoothed, moves [`WITHDRAW_THRESHOLD`] from where it was when the hand closed); then it
//!   takes the cube down and back as the oracle does. A hand closed for [`RETRY_TIME`] without
//!   the giver letting go opens and tries again, as does one whose cube is lost.
//! - r2h: the hand stays closed on the cube until the estimated phase has stayed at or above
//!   [`RELEASE_PHASE`] for [`RELEASE_DELAY`] (the human has closed on the cube); then it opens
//!   and takes its hand away by [`crate::policies::r2h_exit`]: still while the fingers open, then
//!   straight down out from under the cube, then back.
//!
//! The grip point is the robot's own calibration for the cube of the observed edge
//! (`cube_size`). `ebip`'s ensemble noise restarts from one fixed seed at every episode, so an
//! episode's actions depend only on its observations.
//!
//! Nothing privileged is read. It draws the predicted handover point and the predicted path
//! (h2r: the human's cube; r2h: the cube in the robot's hand) for overlays.

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::error::{SimError, SimResult};
use hrigym_sim::math::dist3;
use hrigym_sim::overlay::{GoalMarker, Overlay};
use hrigym_sim::policy::Policy;

use crate::bip::dofs::{DofLayout, Onset, Side};
use crate::bip::{BipEkf, BipEnkf, FilterConfig, PhaseFilter, Primitive, Sample};
use crate::error::Error;
use crate::policies::entry::{PolicyEntry, run_needed};
use crate::policies::handover_control::HoldTimer;
use crate::policies::handover_control::{
    CLOSE_RADIUS, LOST_RADIUS, STANDOFF, ee_delta_limits, grip_offsets, grip_point, palm_axes,
    palm_up_rotation, translation,
};
use crate::policies::r2h_exit::{Exit, Stage};

/// h2r: the estimated phase from which the human counts as arrived (the oracle's 0.85).
pub const ARRIVED_PHASE: f64 = 0.85;
/// h2r: the giver's withdrawal that tells the robot it holds the cube: the smoothed wrist
/// keypoint's displacement (normalised pixels, ~8 px; the giver rises 3 cm and withdraws 15 cm).
pub const WITHDRAW_THRESHOLD: f64 = 0.025;
/// h2r: a closed hand the giver has not let go of after this long opens and tries again (s);
/// the fingers need over a second of closing before the giver lets go.
pub const RETRY_TIME: f64 = 3.0;
/// Smoothing of the wrist keypoint (exponential, per step).
const WRIST_SMOOTHING: f64 = 0.2;
/// r2h: the estimated phase that means the human's hand has reached the cube.
pub const RELEASE_PHASE: f64 = 0.98;
/// r2h: how long the phase must stay there before the hand opens (s): shorter opens before the
/// human holds (chosen on the demonstrators' population, never the evaluation participants:
/// `reports/2026-12-17-bip-handover.md`).
pub const RELEASE_DELAY: f64 = 0.3;

/// Which filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// The EKF (`bip`).
    Ekf,
    /// The ensemble filter (`ebip`).
    Enkf,
}

impl Variant {
    /// The policy's name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ekf => "bip",
            Self::Enkf => "ebip",
        }
    }
}

/// The policy.
#[derive(Debug)]
pub struct BipHandover {
    variant: Variant,
    filter: Box<dyn PhaseFilter>,
    cfg: FilterConfig,
    dofs: DofLayout,
    grip_offsets: Vec<(f64, [f64; 3])>,
    max_translation: f64,
    max_rotation: f64,
    onset: Onset,
    started: bool,
    chunk: Vec<Sample>,
    last_t: f64,
    closed_for: f64,
    closed_at: Option<([f64; 2], [f64; 3])>,
    wrist: Option<[f64; 2]>,
    holding: bool,
    release_for: HoldTimer,
    /// r2h: the exit, once the hand has begun to open.
    exit: Option<Exit>,
    /// What it believes after the last step, for [`Policy::draw`]: the predicted handover point,
    /// the phase, and the cube's offset from the palm (r2h: the cube rides in the hand).
    shown: Option<([f64; 3], f64, [f64; 3])>,
}

/// Builds `variant` for `env` from primitive `prim` (learned for the same task).
pub fn new_policy(
    env: &Env,
    prim: Primitive,
    cfg: FilterConfig,
    variant: Variant,
) -> Result<BipHandover, Error> {
    let (max_translation, max_rotation) = ee_delta_limits(env, variant.name())?;
    let dofs = DofLayout::new(env)?;
    if prim.dofs != dofs.names() {
        return Err(Error::bad(
            "policy",
            format!(
                "the primitive's DoFs {:?} are not this task's {:?}: was it learned for {}?",
                prim.dofs,
                dofs.names(),
                env.task().name()
            ),
        ));
    }
    let bip = |e: crate::bip::BipError| Error::bad("filter", e.to_string());
    let filter: Box<dyn PhaseFilter> = match variant {
        Variant::Ekf => Box::new(BipEkf::new(prim, cfg).map_err(bip)?),
        Variant::Enkf => Box::new(BipEnkf::new(prim, cfg, 0).map_err(bip)?),
    };
    Ok(BipHandover {
        variant,
        filter,
        cfg,
        grip_offsets: grip_offsets(env),
        dofs,
        max_translation,
        max_rotation,
        onset: Onset::default(),
        started: false,
        chunk: Vec::new(),
        last_t: 0.0,
        closed_for: 0.0,
        closed_at: None,
        wrist: None,
        holding: false,
        release_for: HoldTimer::default(),
        exit: None,
        shown: None,
    })
}

/// Loads `variant` from run folder `run` (a `hrigym train bip` run of the env's task).
pub fn load(run: &Path, env: &Env, variant: Variant) -> Result<Box<dyn Policy>, Error> {
    let (prim, cfg, task) = crate::bip::learner::load_primitive(run)?;
    if task != env.task().name() {
        return Err(Error::path(
            run,
            format!("learned primitives for {task}, not {}", env.task().name()),
        ));
    }
    Ok(Box::new(new_policy(env, prim, cfg, variant)?))
}

impl BipHandover {
    /// Estimated phase and its velocity.
    pub fn phase(&self) -> (f64, f64) {
        if self.started {
            self.filter.phase()
        } else {
            (0.0, self.filter.primitive().velocity[0])
        }
    }

    /// The predicted handover point (where the cube's centre will be) for the current palm.
    pub fn handover_point(&self, obs: &[f64]) -> [f64; 3] {
        let end = self.filter.predict(1.0);
        match self.dofs.side {
            Side::HumanToRobot => [end[0], end[1], end[2]],
            Side::RobotToHuman => {
                // The cube rides in the hand: its offset from the palm stays.
                let r = self.dofs.robot_start();
                let palm = &obs[self.dofs.palm_pos.clone()];
                let cube = &obs[self.dofs.cube_pos.clone()];
                [0, 1, 2].map(|i| end[r + i] + cube[i] - palm[i])
            }
        }
    }
}

fn arr(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

impl BipHandover {
    /// r2h: the palm target, whether the hand stays closed, and the distance that sets the
    /// speed limit near the human (module docs: present, then exit).
    fn present(
        &mut self,
        phase: f64,
        dt: f64,
        palm: [f64; 3],
        near: f64,
        path_palm: [f64; 3],
    ) -> ([f64; 3], bool, f64) {
        if self.exit.is_none()
            && !self
                .release_for
                .due(phase >= RELEASE_PHASE, dt, RELEASE_DELAY)
        {
            return (path_palm, true, near);
        }
        let exit = self.exit.get_or_insert_with(|| Exit::new(palm));
        let (target, d) = exit.step(dt, palm, near);
        (target, false, d)
    }
}

impl Policy for BipHandover {
    fn name(&self) -> &str {
        self.variant.name()
    }

    fn reset(&mut self, _seed: u64) {
        self.filter.reset(0.0);
        self.onset.reset();
        self.started = false;
        self.chunk.clear();
        self.last_t = 0.0;
        self.closed_for = 0.0;
        self.closed_at = None;
        self.wrist = None;
        self.holding = false;
        self.release_for = HoldTimer::default();
        self.exit = None;
        self.shown = None;
    }

    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        let t = self.dofs.time(obs);
        let dt = (t - self.last_t).max(0.0);
        self.last_t = t;
        let err = |e: crate::bip::BipError| SimError::bad(self.variant.name(), e.to_string());
        if let Some(t0) = self.onset.feed(&self.dofs, obs) {
            if !self.started {
                self.filter.reset(t0);
                self.started = true;
            }
            self.chunk.push(Sample {
                t,
                y: self.dofs.human(obs),
            });
            if self.chunk.len() >= self.cfg.chunk {
                let chunk = std::mem::take(&mut self.chunk);
                self.filter.update(&chunk).map_err(err)?;
            } else {
                self.filter.advance(t);
            }
        }
        let (phase, _) = self.phase();
        let palm = arr(&obs[self.dofs.palm_pos.clone()]);
        let cube = arr(&obs[self.dofs.cube_pos.clone()]);
        let axes = palm_axes(obs, self.dofs.palm_axes.clone());
        let edge = obs[self.dofs.cube_size];
        let offset = self
            .grip_offsets
            .iter()
            .min_by(|a, b| (a.0 - edge).abs().total_cmp(&(b.0 - edge).abs()))
            .map_or([0.0; 3], |o| o.1);
        let grip = grip_point(palm, &axes, offset);
        let r = self.dofs.robot_start();
        let ahead = self.filter.predict((phase + self.cfg.lookahead).min(1.0));
        let path_palm = [ahead[r], ahead[r + 1], ahead[r + 2]];
        let handover = self.handover_point(obs);
        let (target_palm, close, d_human) = match self.dofs.side {
            Side::HumanToRobot => {
                let w = self.dofs.wrist(obs);
                let smooth = match self.wrist {
                    Some(e) => [0, 1].map(|i| e[i] + WRIST_SMOOTHING * (w[i] - e[i])),
                    None => w,
                };
                self.wrist = Some(smooth);
                let near = dist3(grip, cube) < CLOSE_RADIUS;
                if !self.holding {
                    if self.closed_at.is_none() && near && phase >= ARRIVED_PHASE {
                        self.closed_at = Some((smooth, cube));
                        self.closed_for = 0.0;
                    }
                    if let Some((at, _)) = self.closed_at {
                        self.closed_for += dt;
                        let moved =
                            ((smooth[0] - at[0]).powi(2) + (smooth[1] - at[1]).powi(2)).sqrt();
                        if moved > WITHDRAW_THRESHOLD {
                            self.holding = true;
                        } else if self.closed_for > RETRY_TIME || dist3(grip, cube) > LOST_RADIUS {
                            self.closed_at = None;
                        }
                    }
                } else if dist3(grip, cube) > LOST_RADIUS {
                    // The cube did not come along: open and try again.
                    self.holding = false;
                    self.closed_at = None;
                }
                let closing = self.holding || self.closed_at.is_some();
                let target = if self.holding {
                    // Take the cube down and back toward the robot.
                    let g = [grip[0] - 0.2, grip[1], grip[2] - 0.05];
                    [0, 1, 2].map(|i| palm[i] + g[i] - grip[i])
                } else if let Some((_, at)) = self.closed_at {
                    // Closing: keep the grip where the cube was when the hand began to close
                    // (chasing the cube would push it, and the giver's hand, upward).
                    [0, 1, 2].map(|i| palm[i] + at[i] - grip[i])
                } else if phase >= ARRIVED_PHASE {
                    // Rise under the cube as the oracle does: first line up below it, then up.
                    let horiz = ((grip[0] - cube[0]).powi(2) + (grip[1] - cube[1]).powi(2)).sqrt();
                    let g = if horiz > 0.015 && grip[2] < cube[2] - 0.02 {
                        [cube[0], cube[1], grip[2].min(cube[2] - STANDOFF)]
                    } else {
                        cube
                    };
                    [0, 1, 2].map(|i| palm[i] + g[i] - grip[i])
                } else {
                    // The predicted path, kept the oracle's standoff below the handover point.
                    let gz = path_palm[2] + grip[2] - palm[2];
                    let cap = handover[2] - STANDOFF;
                    [
                        path_palm[0],
                        path_palm[1],
                        path_palm[2] - (gz - cap).max(0.0),
                    ]
                };
                (target, closing, dist3(grip, cube))
            }
            Side::RobotToHuman => self.present(phase, dt, palm, dist3(cube, handover), path_palm),
        };
        let e = [0, 1, 2].map(|i| target_palm[i] - palm[i]);
        translation(e, d_human, self.max_translation, out);
        palm_up_rotation(&axes, self.max_rotation, out);
        out[6] = if close { 1.0 } else { -1.0 };
        // What it believes, for overlays and the prediction-error curves; the path is drawn
        // only when asked for (`draw`), off the control loop.
        self.shown = Some((handover, phase, [0, 1, 2].map(|i| cube[i] - palm[i])));
        Ok(())
    }

    fn draw(&self, out: &mut Overlay) {
        if let Some((point, phase, offset)) = &self.shown {
            out.goals.push(GoalMarker {
                pos: *point,
                probability: 1.0,
            });
            let r = self.dofs.robot_start();
            out.path = (0..=10)
                .map(|k| {
                    let v = self.filter.predict(phase + (1.0 - phase) * k as f64 / 10.0);
                    match self.dofs.side {
                        Side::HumanToRobot => [v[0], v[1], v[2]],
                        Side::RobotToHuman => [0, 1, 2].map(|i| v[r + i] + offset[i]),
                    }
                })
                .collect();
            out.text = Some(format!(
                "{}: phase {:.2}, handover ({:.2}, {:.2}, {:.2}) m{}",
                self.variant.name(),
                phase,
                point[0],
                point[1],
                point[2],
                if self.holding {
                    ", holding"
                } else if let Some(e) = &self.exit {
                    match e.stage() {
                        Stage::Opening => ", opening",
                        _ => ", released",
                    }
                } else {
                    ""
                }
            ));
        }
    }
}

/// The policies of a bip run: `bip` (the EKF) and `ebip` (the ensemble Kalman filter).
pub const POLICIES: &[PolicyEntry] = &[
    PolicyEntry {
        name: "bip",
        tasks: &["handover-h2r", "handover-r2h"],
        summary: "follows the robot path of a Bayesian interaction primitive conditioned by an EKF (a bip run)",
        build: |env, run| from_run(env, run, Variant::Ekf),
    },
    PolicyEntry {
        name: "ebip",
        tasks: &["handover-h2r", "handover-r2h"],
        summary: "as bip, conditioned by the ensemble Kalman filter over the demonstrations (a bip run)",
        build: |env, run| from_run(env, run, Variant::Enkf),
    },
];

/// The `variant` policy of the bip run `run` (which must be given and be a bip run).
fn from_run(env: &Env, run: Option<&Path>, variant: Variant) -> Result<Box<dyn Policy>, Error> {
    let train = format!("bip --task {}", env.task().name());
    let run = run_needed(run, variant.name(), "primitives", &train)?;
    if crate::run::folder::run_algo_name(run)? != crate::bip::learner::ALGO {
        return Err(Error::path(run, "is not a bip run"));
    }
    load(run, env, variant)
}
