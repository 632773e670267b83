//! Where the human starts, where the goals are, and how the hand is turned.
//!
//! Contract: typed, TOML-loadable layouts with documented defaults matching `assets/scene.xml`
//! (table top at z = 0.75, the human at +x reaching toward the robot at -x).

use crate::math::{axis_angle, quat_mul};

/// Wrist orientation at contact of a grasp (w, x, y, z): the thumb-index axis horizontal and
/// across the sensor's image (world y), fingers toward the robot and down. Found with the scene's
/// hand kinematics (a test checks the axis).
pub const GRASP_QUAT: [f64; 4] = [0.339966, -0.265793, -0.142629, 0.890749];

/// Wrist orientation (w, x, y, z) while presenting or taking a cube in a handover: a pinch from
/// above, fingers pointing down and toward the robot, the thumb-index axis along the approach
/// (world x, the index on the robot's side), so a receiver's fingers close on the free faces.
pub const HANDOVER_QUAT: [f64; 4] = [0.296001, 0.267674, 0.680082, -0.614998];

/// Orientation (w, x, y, z) of the hand at the start of a reach: the grasp orientation pitched
/// 20 degrees up about the (horizontal) grasp axis, so the fingers point more forward.
pub fn rest_quat() -> [f64; 4] {
    quat_mul(axis_angle([0.0, 1.0, 0.0], 0.35), GRASP_QUAT)
}

/// Layout of the reach-to-grasp study.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GraspLayout {
    /// Wrist start position (m): the fixed point every movement starts from.
    pub start: [f64; 3],
    /// Cube centre positions on the table (x, y; m). The cube rests on the table top.
    pub goals: Vec<[f64; 2]>,
    /// Height of the table top (m).
    pub table_height: f64,
    /// Wrist orientation at the start (w, x, y, z).
    pub start_quat: [f64; 4],
    /// Wrist orientation at contact (w, x, y, z): the thumb-index axis horizontal and across the
    /// sensor's image (world y), fingers toward the robot and down.
    pub grasp_quat: [f64; 4],
    /// The recording ends this long before contact (s): "just before the grasp".
    pub end_before_contact: f64,
}

impl Default for GraspLayout {
    fn default() -> Self {
        Self {
            start: [0.52, -0.06, 0.80],
            goals: vec![[0.20, 0.10], [0.10, 0.0], [0.0, -0.10]],
            table_height: 0.75,
            start_quat: rest_quat(),
            grasp_quat: GRASP_QUAT,
            end_before_contact: 1.0 / 60.0,
        }
    }
}

impl GraspLayout {
    /// Centre of a cube of edge `size` at goal `g`.
    pub fn cube_center(&self, g: usize, size: f64) -> [f64; 3] {
        let [x, y] = self.goals[g];
        [x, y, self.table_height + 0.5 * size]
    }
}

/// Layout of the human-to-robot handover reach.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HandoverLayout {
    /// Wrist start position (m), holding the cube near the body.
    pub start: [f64; 3],
    /// Candidate handover wrist positions in front of the robot (m).
    pub goals: Vec<[f64; 3]>,
    /// Wrist orientation while carrying and presenting, and at the end of the reach that takes a
    /// cube from the robot (w, x, y, z).
    pub quat: [f64; 4],
    /// Tolerance of the handover location (m), the W of Fitts' law.
    pub tolerance: f64,
    /// How long the hand is held still at the handover location before the recording ends (s).
    pub hold: f64,
}

impl Default for HandoverLayout {
    fn default() -> Self {
        Self {
            start: [0.55, -0.08, 1.02],
            goals: vec![
                [0.14, 0.15, 1.17],
                [0.1, 0.0, 1.22],
                [0.14, -0.15, 1.17],
                [0.22, 0.0, 1.1],
            ],
            quat: HANDOVER_QUAT,
            tolerance: 0.1,
            hold: 0.5,
        }
    }
}
