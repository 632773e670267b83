//! `kalman-ca` for `handover-r2h`: the simple predictive baseline beside BIP.
//!
//! Contract: a constant-acceleration Kalman filter (the reach benchmark's settings) tracks the
//! human's wrist keypoint (normalised pixels) from the detected onset; its stop point and the
//! hand's apparent size (the wrist to little-knuckle distance in the image, which carries the
//! distance from the camera) are mapped to the palm position of the handover by an affine
//! least-squares regression [`Regression`] fitted on the demonstrations of a bip run (every
//! sample from [`FIT_FROM`] of the movement on, against the demonstration's final palm). The
//! policy carries the cube, hand closed, palm up, toward the demonstrations' mean handover palm
//! until the track predicts, then toward the regressed palm position with the
//! oracle's gain and speed limit; once the track has come to rest (speed under
//! [`REST_SPEED`] after travelling [`MIN_TRAVEL`]) for [`RELEASE_DELAY`] it opens and takes its
//! hand away as `bip` does ([`super::r2h_exit`]). Nothing privileged is read.

use std::path::Path;

use hrigym_sim::env::Env;
use hrigym_sim::error::{SimError, SimResult};
use hrigym_sim::overlay::{GoalMarker, Overlay};
use hrigym_sim::policy::Policy;
use nalgebra::{DMatrix, DVector};

use crate::bip::Demo;
use crate::bip::dofs::{DofLayout, Onset, Side};
use crate::error::Error;
use crate::policies::handover_control::HoldTimer;
use crate::policies::handover_control::{
    ee_delta_limits, palm_axes, palm_up_rotation, translation,
};
use crate::policies::r2h_exit::Exit;
use crate::predict::Predictor;
use crate::predict::kalman::KalmanFilter;

/// Share of each demonstration from which its samples enter the fit.
pub const FIT_FROM: f64 = 0.3;
/// The wrist track is at rest under this speed (normalised pixels per second): lower, the
/// responsive filter's noisy velocity never comes to rest (chosen on the demonstrators'
/// population: `reports/2026-12-17-bip-handover.md`).
pub const REST_SPEED: f64 = 0.6;
/// ... after the wrist has travelled this far (normalised pixels).
pub const MIN_TRAVEL: f64 = 0.1;
/// The track must stay at rest this long before the hand opens (s).
pub const RELEASE_DELAY: f64 = 0.3;

/// Features: 1, the stop point (u, v) and the hand's apparent size.
const FEATURES: usize = 4;

/// The affine map from track features to the handover palm position (3 x 4, row-major), and
/// the demonstrations' mean handover palm (where the robot goes before the track predicts).
#[derive(Debug, Clone, PartialEq)]
pub struct Regression {
    /// Coefficients, row-major.
    pub coef: Vec<f64>,
    /// Mean final palm of the demonstrations.
    pub mean: [f64; 3],
}

impl Regression {
    /// The palm position for features `f`.
    pub fn apply(&self, f: &[f64; FEATURES]) -> [f64; 3] {
        [0, 1, 2].map(|r| {
            (0..FEATURES)
                .map(|k| self.coef[r * FEATURES + k] * f[k])
                .sum()
        })
    }
}

fn features(stop: &[f64], size: f64) -> [f64; FEATURES] {
    [1.0, stop[0], stop[1], size]
}

/// The wrist (u, v) and apparent hand size of an r2h DoF row (see [`crate::bip::dofs`]).
fn wrist_and_size(row: &[f64]) -> ([f64; 2], f64) {
    // r2h DoFs: wrist u v, thumb tip u v, index tip u v, little knuckle u v, palm x y z.
    let size = ((row[0] - row[6]).powi(2) + (row[1] - row[7]).powi(2)).sqrt();
    ([row[0], row[1]], size)
}

fn tracker() -> KalmanFilter {
    KalmanFilter::new(2, crate::policies::handover_control::tracker_config())
}

/// Fits the regression on r2h demonstrations (see the module docs).
pub fn fit(demos: &[Demo], robot_start: usize) -> Result<Regression, Error> {
    let mut rows: Vec<[f64; FEATURES]> = Vec::new();
    let mut targets: Vec<[f64; 3]> = Vec::new();
    for d in demos {
        let last = d.values.last().expect("demonstrations are non-empty");
        let goal = [
            last[robot_start],
            last[robot_start + 1],
            last[robot_start + 2],
        ];
        let mut kf = tracker();
        for (i, (t, row)) in d.times.iter().zip(&d.values).enumerate() {
            let (w, size) = wrist_and_size(row);
            kf.observe(*t, &w)?;
            if d.phase(i) >= FIT_FROM
                && let Some(p) = kf.predict(&[w.to_vec()])
            {
                rows.push(features(&p.endpoint, size));
                targets.push(goal);
            }
        }
    }
    if rows.len() < 2 * FEATURES {
        return Err(Error::bad(
            "kalman-ca",
            format!("{} samples: too few to fit the regression", rows.len()),
        ));
    }
    let x = DMatrix::from_fn(rows.len(), FEATURES, |i, k| rows[i][k]);
    let mut a = x.transpose() * &x;
    for k in 0..FEATURES {
        a[(k, k)] += 1e-9;
    }
    let chol = a
        .cholesky()
        .ok_or_else(|| Error::bad("kalman-ca", "the regression is singular"))?;
    let mut coef = vec![0.0; 3 * FEATURES];
    for r in 0..3 {
        let y = DVector::from_iterator(rows.len(), targets.iter().map(|t| t[r]));
        let c = chol.solve(&(x.transpose() * y));
        coef[r * FEATURES..(r + 1) * FEATURES].copy_from_slice(c.as_slice());
    }
    let n = demos.len() as f64;
    let mean = [0, 1, 2].map(|r| {
        demos
            .iter()
            .map(|d| d.values.last().expect("non-empty")[robot_start + r])
            .sum::<f64>()
            / n
    });
    Ok(Regression { coef, mean })
}

/// The policy.
#[derive(Debug)]
pub struct KalmanR2h {
    reg: Regression,
    dofs: DofLayout,
    kf: KalmanFilter,
    onset: Onset,
    start: Option<[f64; 2]>,
    max_translation: f64,
    max_rotation: f64,
    last_t: f64,
    rest_for: HoldTimer,
    exit: Option<Exit>,
    shown: Option<[f64; 3]>,
}

/// Loads the policy for `env` (a `handover-r2h` env) from bip run `run`.
pub fn load(run: &Path, env: &Env) -> Result<Box<dyn Policy>, Error> {
    let (max_translation, max_rotation) = ee_delta_limits(env, "kalman-ca")?;
    let dofs = DofLayout::new(env)?;
    if dofs.side != Side::RobotToHuman {
        return Err(Error::bad("policy", "kalman_r2h is for handover-r2h"));
    }
    let (demos, task) = crate::bip::learner::load_demonstrations(run)?;
    if task != "handover-r2h" {
        return Err(Error::path(
            run,
            format!("learned from {task}, not handover-r2h"),
        ));
    }
    let reg = fit(&demos, dofs.robot_start())?;
    Ok(Box::new(KalmanR2h {
        reg,
        dofs,
        kf: tracker(),
        onset: Onset::default(),
        start: None,
        max_translation,
        max_rotation,
        last_t: 0.0,
        rest_for: HoldTimer::default(),
        exit: None,
        shown: None,
    }))
}

impl Policy for KalmanR2h {
    fn name(&self) -> &str {
        "kalman-ca"
    }

    fn reset(&mut self, _seed: u64) {
        self.kf.reset();
        self.onset.reset();
        self.start = None;
        self.last_t = 0.0;
        self.rest_for = HoldTimer::default();
        self.exit = None;
        self.shown = None;
    }

    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        let t = self.dofs.time(obs);
        let dt = (t - self.last_t).max(0.0);
        self.last_t = t;
        let row = self.dofs.all(obs);
        let (w, size) = wrist_and_size(&row);
        let palm = [row[8], row[9], row[10]];
        let cube = &obs[self.dofs.cube_pos.clone()];
        let axes = palm_axes(obs, self.dofs.palm_axes.clone());
        let mut target = self.reg.mean;
        if self.onset.feed(&self.dofs, obs).is_some() {
            self.kf
                .observe(t, &w)
                .map_err(|e| SimError::bad("kalman-ca", e.to_string()))?;
            let start = *self.start.get_or_insert(w);
            if let Some(p) = self.kf.predict(&[w.to_vec()]) {
                target = self.reg.apply(&features(&p.endpoint, size));
                self.shown = Some([0, 1, 2].map(|i| target[i] + cube[i] - palm[i]));
            }
            let (_, v, _) = self.kf.state();
            let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
            let travel = ((w[0] - start[0]).powi(2) + (w[1] - start[1]).powi(2)).sqrt();
            let rest = travel > MIN_TRAVEL && speed < REST_SPEED;
            if self.rest_for.due(rest, dt, RELEASE_DELAY) && self.exit.is_none() {
                self.exit = Some(Exit::new(palm));
            }
        }
        let mut d = self.shown.map_or(1.0, |h| {
            hrigym_sim::math::dist3([cube[0], cube[1], cube[2]], h)
        });
        if let Some(exit) = &mut self.exit {
            (target, d) = exit.step(dt, palm, d);
        }
        let e = [0, 1, 2].map(|i| target[i] - palm[i]);
        translation(e, d, self.max_translation, out);
        palm_up_rotation(&axes, self.max_rotation, out);
        out[6] = if self.exit.is_some() { -1.0 } else { 1.0 };
        Ok(())
    }

    fn draw(&self, out: &mut Overlay) {
        if let Some(p) = self.shown {
            out.goals.push(GoalMarker {
                pos: p,
                probability: 1.0,
            });
            out.text = Some(format!(
                "kalman-ca: handover ({:.2}, {:.2}, {:.2}) m{}",
                p[0],
                p[1],
                p[2],
                if self.exit.is_some() {
                    ", released"
                } else {
                    ""
                }
            ));
        }
    }
}
