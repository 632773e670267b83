//! The DoFs of the joint human-robot primitives, read from the observation.
//!
//! Contract: the human DoFs are what a robot's sensors give it: the `sensor` camera's
//! normalised pixel coordinates of four hand keypoints (wrist, thumb tip, index tip, little
//! knuckle: position, plus the spread that carries the hand's distance from the camera) and, in
//! `handover-h2r`, the observed position of the cube the human carries (an object tracker's
//! output, already in the observation). `handover-h2r` uses the cube and the wrist only (the
//! cube is the hold point itself); `handover-r2h`, whose cube sits in the robot's hand, uses the
//! four keypoints. The robot DoFs are the palm position (m). Order: human DoFs first (the
//! observed ones), then the robot's three. The onset of the human's movement is detected when
//! the wrist keypoint has moved [`ONSET_THRESHOLD`] from its first observed position.

use std::ops::Range;

use hrigym_sim::env::Env;
use hrigym_sim::task::segment_range;

use crate::error::Error;

/// Keypoints used (index in the observation's 22, name).
pub const KEYPOINTS: [(usize, &str); 4] = [
    (0, "wrist"),
    (5, "thumb_tip"),
    (9, "index_tip"),
    (18, "pinky_knuckle"),
];

/// Wrist displacement (normalised pixel units, ~10 px) that marks the movement's onset.
pub const ONSET_THRESHOLD: f64 = 0.03;

/// Which handover.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// `handover-h2r`.
    HumanToRobot,
    /// `handover-r2h`.
    RobotToHuman,
}

/// Observation indices of the DoFs.
#[derive(Debug, Clone)]
pub struct DofLayout {
    /// Which handover.
    pub side: Side,
    /// Palm position.
    pub palm_pos: Range<usize>,
    /// Palm axes (x, y).
    pub palm_axes: Range<usize>,
    /// Cube position.
    pub cube_pos: Range<usize>,
    /// Cube edge (the robot's box detection).
    pub cube_size: usize,
    keypoints: Range<usize>,
    time: usize,
}

impl Side {
    /// The side of task `name`, or none where it is not a handover task.
    pub fn of_task(name: &str) -> Option<Self> {
        match name {
            "handover-h2r" => Some(Self::HumanToRobot),
            "handover-r2h" => Some(Self::RobotToHuman),
            _ => None,
        }
    }
}

impl DofLayout {
    /// The layout of `env`'s observation (a handover task).
    pub fn new(env: &Env) -> Result<Self, Error> {
        let name = env.task().name();
        let side = Side::of_task(name).ok_or_else(|| {
            Error::bad(
                "task",
                format!("'{name}': BIP primitives are for handover-h2r and handover-r2h"),
            )
        })?;
        let layout = env.observation_layout();
        let seg = |n: &str| {
            segment_range(&layout, n)
                .ok_or_else(|| Error::bad("observation", format!("has no '{n}' segment")))
        };
        Ok(Self {
            side,
            palm_pos: seg("palm_pos")?,
            palm_axes: seg("palm_axes")?,
            cube_pos: seg("cube_pos")?,
            cube_size: seg("cube_size")?.start,
            keypoints: seg("keypoints")?,
            time: seg("time")?.start,
        })
    }

    /// DoF names, human first.
    pub fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        let kps: &[(usize, &str)] = match self.side {
            Side::HumanToRobot => {
                v.extend(["cube_x", "cube_y", "cube_z"].map(String::from));
                &KEYPOINTS[..1]
            }
            Side::RobotToHuman => &KEYPOINTS,
        };
        for (_, n) in kps {
            v.push(format!("{n}_u"));
            v.push(format!("{n}_v"));
        }
        v.extend(["palm_x", "palm_y", "palm_z"].map(String::from));
        v
    }

    /// Number of human (observed) DoFs.
    pub fn human_len(&self) -> usize {
        match self.side {
            Side::HumanToRobot => 5,
            Side::RobotToHuman => 8,
        }
    }

    /// Indices of the observed DoFs.
    pub fn observed(&self) -> Vec<usize> {
        (0..self.human_len()).collect()
    }

    /// Index of the first robot DoF (palm x; y and z follow).
    pub fn robot_start(&self) -> usize {
        self.human_len()
    }

    /// The human DoFs of observation `obs`.
    pub fn human(&self, obs: &[f64]) -> Vec<f64> {
        let mut v = Vec::with_capacity(self.human_len());
        let kps: &[(usize, &str)] = match self.side {
            Side::HumanToRobot => {
                v.extend_from_slice(&obs[self.cube_pos.clone()]);
                &KEYPOINTS[..1]
            }
            Side::RobotToHuman => &KEYPOINTS,
        };
        for (k, _) in kps {
            let i = self.keypoints.start + 3 * k;
            v.extend_from_slice(&obs[i..i + 2]);
        }
        v
    }

    /// Every DoF of `obs` (human, then the palm).
    pub fn all(&self, obs: &[f64]) -> Vec<f64> {
        let mut v = self.human(obs);
        v.extend_from_slice(&obs[self.palm_pos.clone()]);
        v
    }

    /// The observation's time (s).
    pub fn time(&self, obs: &[f64]) -> f64 {
        obs[self.time]
    }

    /// The wrist keypoint (normalised pixels).
    pub fn wrist(&self, obs: &[f64]) -> [f64; 2] {
        let i = self.keypoints.start;
        [obs[i], obs[i + 1]]
    }
}

/// Detects the onset of the human's movement from the wrist keypoint.
#[derive(Debug, Clone, Default)]
pub struct Onset {
    first: Option<[f64; 2]>,
    at: Option<f64>,
}

impl Onset {
    /// Forgets the episode.
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Feeds one observation; returns the onset time once detected.
    pub fn feed(&mut self, dofs: &DofLayout, obs: &[f64]) -> Option<f64> {
        if self.at.is_none() {
            let w = dofs.wrist(obs);
            let f = *self.first.get_or_insert(w);
            if ((w[0] - f[0]).powi(2) + (w[1] - f[1]).powi(2)).sqrt() > ONSET_THRESHOLD {
                self.at = Some(dofs.time(obs));
            }
        }
        self.at
    }
}
