//! The human hand's kinematics: the finger synergy and the keypoints it produces.
//!
//! Contract: [`HumanHand::new`] resolves the human's joints and keypoint sites in a compiled scene
//! and tabulates the thumb-index aperture along the grasp synergy by forward kinematics;
//! [`HumanHand::posture`] turns a wanted aperture into the 20 finger joint angles (clamped to the
//! reachable range), and [`HumanHand::keypoints`] places the hand and returns the 22 keypoints.
//!
//! The synergy (after Santello, Flanders & Soechting 1998, whose first postural synergy co-varies
//! the flexion of all fingers): one closure variable s in [0, 1] moves thumb and index linearly
//! from an open posture to a pinch; the middle, ring and little fingers follow with gains 0.9,
//! 0.8 and 0.7 of the index finger's flexion, and the finger abductions spread as the hand opens.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;

use crate::error::{SimError, SimResult};
use crate::handles::{HUMAN_FINGER_ACTUATORS, HUMAN_ROOT, KEYPOINT_SITES};

/// Index of the thumb tip in the 22 keypoints.
pub const THUMB_TIP: usize = 5;
/// Index of the index fingertip in the 22 keypoints.
pub const INDEX_TIP: usize = 9;

/// Finger joint angles (rad) of the open hand, in [`HUMAN_FINGER_ACTUATORS`] order.
pub const OPEN_POSTURE: [f64; 20] = [
    -0.55, -0.25, -0.15, -0.2, // thumb: CMC abduction, CMC flexion, MCP, IP
    -0.2, -0.3, 0.0, 0.0, // index: abduction, MCP, PIP, DIP
    0.0, -0.3, 0.0, 0.0, // middle
    0.12, -0.3, 0.0, 0.0, // ring
    0.25, -0.3, 0.0, 0.0, // little
];
/// Finger joint angles (rad) of the closed pinch.
pub const PINCH_POSTURE: [f64; 20] = [
    -0.42, 0.39, -0.05, 1.08, // thumb
    -0.2, 0.53, 1.68, 0.05, // index (tip pad meets the thumb tip)
    0.0, 0.6, 1.7, 0.3, // middle
    0.0, 0.6, 1.7, 0.3, // ring
    0.0, 0.6, 1.7, 0.3, // little
];
/// Gains of the middle, ring and little fingers on the index finger's closure.
pub const FOLLOW_GAINS: [f64; 3] = [0.9, 0.8, 0.7];

const TABLE: usize = 201;

/// The human hand of a compiled scene.
#[derive(Debug, Clone)]
pub struct HumanHand {
    root_qpos: usize,
    finger_qpos: [usize; 20],
    keypoint_sites: [usize; 22],
    /// Aperture (m) at closure s = i / (TABLE - 1), strictly decreasing.
    table: Vec<f64>,
}

fn find(model: &MjModel, kind: MjtObjBase, what: &'static str, name: &str) -> SimResult<usize> {
    model
        .name_to_id(kind, name)
        .ok_or_else(|| SimError::MissingName {
            kind: what,
            name: name.to_string(),
            needed_by: "human hand kinematics",
        })
}

/// Joint angles at closure `s`.
pub fn synergy(s: f64) -> [f64; 20] {
    let s = s.clamp(0.0, 1.0);
    let mut q = [0.0; 20];
    for i in 0..8 {
        q[i] = OPEN_POSTURE[i] + s * (PINCH_POSTURE[i] - OPEN_POSTURE[i]);
    }
    for (f, gain) in FOLLOW_GAINS.iter().enumerate() {
        let base = 8 + 4 * f;
        for j in 0..4 {
            let k = gain * s;
            q[base + j] =
                OPEN_POSTURE[base + j] + k * (PINCH_POSTURE[base + j] - OPEN_POSTURE[base + j]);
        }
    }
    q
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

impl HumanHand {
    /// Resolves the hand in `model` and tabulates its synergy (uses a scratch `MjData`).
    pub fn new(model: &MjModel) -> SimResult<Self> {
        let root_body = find(model, MjtObjBase::mjOBJ_BODY, "body", HUMAN_ROOT)?;
        let root_joint =
            usize::try_from(model.body_jntadr()[root_body]).map_err(|_| SimError::MissingName {
                kind: "free joint of body",
                name: HUMAN_ROOT.into(),
                needed_by: "human hand kinematics",
            })?;
        let mut finger_qpos = [0; 20];
        for (slot, name) in finger_qpos.iter_mut().zip(HUMAN_FINGER_ACTUATORS) {
            let j = find(model, MjtObjBase::mjOBJ_JOINT, "joint", name)?;
            *slot = model.jnt_qposadr()[j] as usize;
        }
        let mut keypoint_sites = [0; 22];
        for (slot, name) in keypoint_sites.iter_mut().zip(KEYPOINT_SITES) {
            *slot = find(model, MjtObjBase::mjOBJ_SITE, "site", name)?;
        }
        let mut hand = Self {
            root_qpos: model.jnt_qposadr()[root_joint] as usize,
            finger_qpos,
            keypoint_sites,
            table: Vec::new(),
        };
        let mut data = model.make_data();
        hand.table = (0..TABLE)
            .map(|i| {
                let s = i as f64 / (TABLE - 1) as f64;
                let kp = hand.keypoints(&mut data, [0.0; 3], [1.0, 0.0, 0.0, 0.0], &synergy(s));
                distance(kp[THUMB_TIP], kp[INDEX_TIP])
            })
            .collect();
        if hand.table.windows(2).any(|w| w[1] >= w[0]) {
            return Err(SimError::BadInput {
                what: "human hand synergy",
                message: "aperture does not decrease monotonically along the synergy".into(),
            });
        }
        Ok(hand)
    }

    /// Largest and smallest reachable thumb-index aperture (m).
    pub fn aperture_range(&self) -> (f64, f64) {
        (self.table[TABLE - 1], self.table[0])
    }

    /// The synergy closure in [0, 1] that gives `aperture` (clamped to the reachable range).
    pub fn closure_for(&self, aperture: f64) -> f64 {
        let (lo, hi) = self.aperture_range();
        let a = aperture.clamp(lo, hi);
        let i = self
            .table
            .iter()
            .position(|&v| v <= a)
            .unwrap_or(TABLE - 1)
            .max(1);
        let (a0, a1) = (self.table[i - 1], self.table[i]);
        let frac = if a0 > a1 { (a0 - a) / (a0 - a1) } else { 0.0 };
        ((i - 1) as f64 + frac) / (TABLE - 1) as f64
    }

    /// A pinch at `aperture` with the middle, ring and little fingers tucked into the palm (how a
    /// giver holds a small object out of the receiver's way).
    pub fn pinch_posture(&self, aperture: f64) -> [f64; 20] {
        let mut q = self.posture(aperture);
        for f in 0..3 {
            let base = 8 + 4 * f;
            q[base] = 0.0;
            q[base + 1] = 1.5;
            q[base + 2] = 1.8;
            q[base + 3] = 1.2;
        }
        q
    }

    /// Finger joint angles for a thumb-index aperture (m).
    pub fn posture(&self, aperture: f64) -> [f64; 20] {
        synergy(self.closure_for(aperture))
    }

    /// Places the hand's root at `wrist` with orientation `quat` (w, x, y, z) and the fingers at
    /// `posture`, runs forward kinematics on `data` and returns the 22 keypoints (world frame).
    pub fn keypoints<M: ModelType>(
        &self,
        data: &mut MjData<M>,
        wrist: [f64; 3],
        quat: [f64; 4],
        posture: &[f64; 20],
    ) -> [[f64; 3]; 22] {
        let q = data.qpos_mut();
        q[self.root_qpos..self.root_qpos + 3].copy_from_slice(&wrist);
        q[self.root_qpos + 3..self.root_qpos + 7].copy_from_slice(&quat);
        for (adr, v) in self.finger_qpos.iter().zip(posture) {
            q[*adr] = *v;
        }
        data.kinematics();
        let x = data.site_xpos();
        self.keypoint_sites.map(|s| x[s])
    }

    /// Midpoint of the thumb and index tips in the hand frame at `aperture`: where the object's
    /// centre sits when the hand holds it.
    pub fn tip_midpoint<M: ModelType>(&self, data: &mut MjData<M>, aperture: f64) -> [f64; 3] {
        let kp = self.keypoints(
            data,
            [0.0; 3],
            [1.0, 0.0, 0.0, 0.0],
            &self.posture(aperture),
        );
        [0, 1, 2].map(|i| 0.5 * (kp[INDEX_TIP][i] + kp[THUMB_TIP][i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn synergy_reaches_the_grasp_apertures() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/scene.xml");
        let model = crate::scene::load_model(path).unwrap();
        let hand = HumanHand::new(&model).unwrap();
        let (lo, hi) = hand.aperture_range();
        eprintln!("aperture range {lo:.4} .. {hi:.4} m");
        assert!(lo < 0.02 && hi > 0.12, "range {lo}..{hi}");
        let mut data = model.make_data();
        for a in [0.03, 0.06, 0.09] {
            let kp = hand.keypoints(&mut data, [0.0; 3], [1.0, 0.0, 0.0, 0.0], &hand.posture(a));
            assert!((distance(kp[THUMB_TIP], kp[INDEX_TIP]) - a).abs() < 1e-3);
        }
    }
}
