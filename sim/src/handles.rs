//! Typed handles: every name the world needs, resolved to an index once, when the world is built.
//!
//! Contract: [`SceneHandles::resolve`] either finds every arm joint, hand joint, fingertip site,
//! cube, human mocap body, human finger actuator, keypoint site and camera of the hrigym scene
//! (`assets/scene.xml`), or fails with [`SimError::MissingName`] naming the first one missing.
//! Nothing looks a name up per step.

use mujoco_rs::prelude::*;

use crate::error::{SimError, SimResult};

/// Arm joint names (the arm is attached with prefix `arm/`).
pub const ARM_JOINTS: [&str; 7] = [
    "arm/joint1",
    "arm/joint2",
    "arm/joint3",
    "arm/joint4",
    "arm/joint5",
    "arm/joint6",
    "arm/joint7",
];
/// Arm actuator names, in joint order.
pub const ARM_ACTUATORS: [&str; 7] = [
    "arm/actuator1",
    "arm/actuator2",
    "arm/actuator3",
    "arm/actuator4",
    "arm/actuator5",
    "arm/actuator6",
    "arm/actuator7",
];
/// The arm's `home` pose (rad), exactly the numbers of the `home` keyframe in `assets/iiwa14.xml`
/// (scene keyframe `arm/home`), so that servoing to it holds the keyframe.
#[allow(clippy::approx_constant)]
pub const ARM_HOME: [f64; 7] = [0.0, 0.785398, 0.0, -1.5708, 0.0, 0.0, 0.0];
/// Flange site of the arm.
pub const FLANGE_SITE: &str = "arm/attachment_site";
/// Hand joint names (mounted with prefix `hand/`): index (ff), middle, ring, thumb; 4 each.
pub const HAND_JOINTS: [&str; 16] = [
    "hand/ffj0",
    "hand/ffj1",
    "hand/ffj2",
    "hand/ffj3",
    "hand/mfj0",
    "hand/mfj1",
    "hand/mfj2",
    "hand/mfj3",
    "hand/rfj0",
    "hand/rfj1",
    "hand/rfj2",
    "hand/rfj3",
    "hand/thj0",
    "hand/thj1",
    "hand/thj2",
    "hand/thj3",
];
/// Hand actuator names, in joint order.
pub const HAND_ACTUATORS: [&str; 16] = [
    "hand/ffa0",
    "hand/ffa1",
    "hand/ffa2",
    "hand/ffa3",
    "hand/mfa0",
    "hand/mfa1",
    "hand/mfa2",
    "hand/mfa3",
    "hand/rfa0",
    "hand/rfa1",
    "hand/rfa2",
    "hand/rfa3",
    "hand/tha0",
    "hand/tha1",
    "hand/tha2",
    "hand/tha3",
];
/// Fingertip sites: index, middle, ring, thumb.
pub const FINGERTIP_SITES: [&str; 4] = ["hand/ff_tip", "hand/mf_tip", "hand/rf_tip", "hand/th_tip"];
/// Palm site of the hand.
pub const PALM_SITE: &str = "hand/palm";
/// Cube names (body, free joint and geom share the name): 2.5, 5.5 and 7.5 cm.
pub const CUBES: [&str; 3] = ["cube_small", "cube_medium", "cube_large"];
/// The human wrist's mocap body.
pub const HUMAN_MOCAP: &str = "human_wrist_target";
/// The human hand's root body (free joint, welded to the mocap body).
pub const HUMAN_ROOT: &str = "human_hand";
/// The weld that drives the human wrist.
pub const HUMAN_WELD: &str = "human_wrist";
/// Human finger actuators: thumb CMC abduction, CMC flexion, MCP, IP; then abduction, MCP, PIP,
/// DIP for index, middle, ring and little finger.
pub const HUMAN_FINGER_ACTUATORS: [&str; 20] = [
    "h_thumb_cmc_abd",
    "h_thumb_cmc_flex",
    "h_thumb_mcp",
    "h_thumb_ip",
    "h_index_abd",
    "h_index_mcp",
    "h_index_pip",
    "h_index_dip",
    "h_middle_abd",
    "h_middle_mcp",
    "h_middle_pip",
    "h_middle_dip",
    "h_ring_abd",
    "h_ring_mcp",
    "h_ring_pip",
    "h_ring_dip",
    "h_pinky_abd",
    "h_pinky_mcp",
    "h_pinky_pip",
    "h_pinky_dip",
];
/// The 22 OpenPose keypoints of the grasp study, in its order: the body model's RWrist, then the
/// 21 hand points (wrist/palm base, thumb 1-4, index 1-4, middle 1-4, ring 1-4, little 1-4).
pub const KEYPOINT_SITES: [&str; 22] = [
    "kp_rwrist",
    "kp_wrist",
    "kp_thumb1",
    "kp_thumb2",
    "kp_thumb3",
    "kp_thumb4",
    "kp_index1",
    "kp_index2",
    "kp_index3",
    "kp_index4",
    "kp_middle1",
    "kp_middle2",
    "kp_middle3",
    "kp_middle4",
    "kp_ring1",
    "kp_ring2",
    "kp_ring3",
    "kp_ring4",
    "kp_pinky1",
    "kp_pinky2",
    "kp_pinky3",
    "kp_pinky4",
];

/// A hinge joint with its state addresses and its position actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServoJoint {
    /// Joint id.
    pub joint: usize,
    /// Index into `qpos`.
    pub qpos: usize,
    /// Index into `qvel`.
    pub dof: usize,
    /// Index into `ctrl`.
    pub actuator: usize,
}

/// A free cube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubeHandle {
    /// Body id.
    pub body: usize,
    /// Geom id.
    pub geom: usize,
    /// First of its 7 `qpos` entries (position, then quaternion w x y z).
    pub qpos: usize,
    /// First of its 6 `qvel` entries.
    pub dof: usize,
    /// Edge length in metres.
    pub edge: f64,
}

/// The human hand's drivers and keypoints.
#[derive(Debug, Clone, PartialEq)]
pub struct HumanHandles {
    /// Index into `mocap_pos` / `mocap_quat` of the wrist target.
    pub mocap: usize,
    /// Root body of the hand.
    pub root_body: usize,
    /// First `qpos` entry of the root's free joint.
    pub root_qpos: usize,
    /// First `qvel` entry of the root's free joint.
    pub root_dof: usize,
    /// Finger actuators, in [`HUMAN_FINGER_ACTUATORS`] order.
    pub finger_actuators: [usize; 20],
    /// Keypoint sites, in [`KEYPOINT_SITES`] order.
    pub keypoints: [usize; 22],
    /// Every geom of the human (for contact classification).
    pub geoms: Vec<usize>,
}

/// Robot fingers in fingertip order: index, middle, ring, thumb (distal and medial bodies).
pub const FINGER_BODIES: [[&str; 2]; 4] = [
    ["hand/ff_distal", "hand/ff_medial"],
    ["hand/mf_distal", "hand/mf_medial"],
    ["hand/rf_distal", "hand/rf_medial"],
    ["hand/th_distal", "hand/th_medial"],
];
/// Welds with which the human holds each cube (handover tasks).
pub const HUMAN_HOLDS: [&str; 3] = [
    "human_holds_cube_small",
    "human_holds_cube_medium",
    "human_holds_cube_large",
];
/// Welds with which the robot presents each cube out on its fingers (robot-to-human handover).
pub const ROBOT_PRESENTS: [&str; 3] = [
    "robot_presents_cube_small",
    "robot_presents_cube_medium",
    "robot_presents_cube_large",
];
/// Grasp-assist welds of the robot for each cube (handover tasks).
pub const ROBOT_HOLDS: [&str; 3] = [
    "robot_holds_cube_small",
    "robot_holds_cube_medium",
    "robot_holds_cube_large",
];

/// Every handle of the hrigym scene.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneHandles {
    /// The 7 arm joints.
    pub arm: [ServoJoint; 7],
    /// Arm flange site.
    pub flange_site: usize,
    /// The 16 hand joints.
    pub hand: [ServoJoint; 16],
    /// Fingertip sites: index, middle, ring, thumb.
    pub fingertips: [usize; 4],
    /// Palm site.
    pub palm_site: usize,
    /// Small, medium and large cube.
    pub cubes: [CubeHandle; 3],
    /// The human hand.
    pub human: HumanHandles,
    /// Every robot geom (arm and hand).
    pub robot_geoms: Vec<usize>,
    /// Per geom id: is it a robot geom (the same set as `robot_geoms`, for O(1) tests).
    pub is_robot: Vec<bool>,
    /// Per geom id: is it a human geom.
    pub is_human: Vec<bool>,
    /// Geoms of each robot finger's distal and medial links: index, middle, ring, thumb.
    pub finger_geoms: [Vec<usize>; 4],
    /// Equality ids of the human's cube holds.
    pub human_holds: [usize; 3],
    /// Equality ids of the robot's grasp-assist welds (taking a cube).
    pub robot_holds: [usize; 3],
    /// Equality ids of the robot's presenting welds (giving a cube).
    pub robot_presents: [usize; 3],
    /// Body id of the arm's last link (the grasp-assist welds' frame).
    pub link7: usize,
    /// The telemanipulation dial.
    pub dial: DialHandles,
    /// Index into `mocap_pos` of the close-up camera's focus ([`EXCHANGE_FOCUS`]), where the
    /// scene has one (a scene without it simply has no close-up camera).
    pub exchange_focus: Option<usize>,
}

/// The mocap body the `handover_close` camera points at.
pub const EXCHANGE_FOCUS: &str = "exchange_focus";

/// The telemanipulation dial: a cylinder on a hinge, carried by a mocap mount.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DialHandles {
    /// Index into `mocap_pos` / `mocap_quat` of the mount.
    pub mocap: usize,
    /// The dial body.
    pub body: usize,
    /// The dial's collision geom.
    pub geom: usize,
    /// `qpos` entry of the hinge.
    pub qpos: usize,
    /// `qvel` entry of the hinge.
    pub dof: usize,
    /// Radius of the dial (m).
    pub radius: f64,
    /// Half height of the dial (m).
    pub half_height: f64,
}

/// Names of the telemanipulation dial: mount (mocap body), body, hinge joint, geom.
pub const DIAL: [&str; 4] = ["dial_mount", "dial", "dial", "dial"];

fn find(
    model: &MjModel,
    kind: MjtObjBase,
    kind_name: &'static str,
    name: &str,
    needed_by: &'static str,
) -> SimResult<usize> {
    model
        .name_to_id(kind, name)
        .ok_or_else(|| SimError::MissingName {
            kind: kind_name,
            name: name.to_string(),
            needed_by,
        })
}

fn servo(
    model: &MjModel,
    joint: &str,
    actuator: &str,
    needed_by: &'static str,
) -> SimResult<ServoJoint> {
    let j = find(model, MjtObjBase::mjOBJ_JOINT, "joint", joint, needed_by)?;
    let a = find(
        model,
        MjtObjBase::mjOBJ_ACTUATOR,
        "actuator",
        actuator,
        needed_by,
    )?;
    Ok(ServoJoint {
        joint: j,
        qpos: model.jnt_qposadr()[j] as usize,
        dof: model.jnt_dofadr()[j] as usize,
        actuator: a,
    })
}

fn subtree_geoms(model: &MjModel, root: usize) -> Vec<usize> {
    let parents = model.body_parentid();
    let in_subtree = |mut b: usize| loop {
        if b == root {
            return true;
        }
        if b == 0 {
            return false;
        }
        b = parents[b] as usize;
    };
    model
        .geom_bodyid()
        .iter()
        .enumerate()
        .filter(|(_, b)| in_subtree(**b as usize))
        .map(|(g, _)| g)
        .collect()
}

fn mask(model: &MjModel, geoms: &[usize]) -> Vec<bool> {
    let mut m = vec![false; model.ffi().ngeom as usize];
    for &g in geoms {
        m[g] = true;
    }
    m
}

impl SceneHandles {
    /// Resolves every handle of the hrigym scene in `model`.
    pub fn resolve(model: &MjModel) -> SimResult<Self> {
        let mut arm = Vec::with_capacity(7);
        for (j, a) in ARM_JOINTS.iter().zip(ARM_ACTUATORS) {
            arm.push(servo(model, j, a, "arm handles")?);
        }
        let mut hand = Vec::with_capacity(16);
        for (j, a) in HAND_JOINTS.iter().zip(HAND_ACTUATORS) {
            hand.push(servo(model, j, a, "hand handles")?);
        }
        let site = |name: &str, by| find(model, MjtObjBase::mjOBJ_SITE, "site", name, by);
        let mut fingertips = [0; 4];
        for (slot, name) in fingertips.iter_mut().zip(FINGERTIP_SITES) {
            *slot = site(name, "fingertip handles")?;
        }
        let mut cubes = Vec::with_capacity(3);
        for name in CUBES {
            let body = find(model, MjtObjBase::mjOBJ_BODY, "body", name, "cube handles")?;
            let joint = find(
                model,
                MjtObjBase::mjOBJ_JOINT,
                "joint",
                name,
                "cube handles",
            )?;
            let geom = find(model, MjtObjBase::mjOBJ_GEOM, "geom", name, "cube handles")?;
            cubes.push(CubeHandle {
                body,
                geom,
                qpos: model.jnt_qposadr()[joint] as usize,
                dof: model.jnt_dofadr()[joint] as usize,
                edge: 2.0 * model.geom_size()[geom][0],
            });
        }
        let mocap_body = find(
            model,
            MjtObjBase::mjOBJ_BODY,
            "body",
            HUMAN_MOCAP,
            "human handles",
        )?;
        let mocap = usize::try_from(model.body_mocapid()[mocap_body]).map_err(|_| {
            SimError::MissingName {
                kind: "mocap body",
                name: HUMAN_MOCAP.into(),
                needed_by: "human handles",
            }
        })?;
        let root_body = find(
            model,
            MjtObjBase::mjOBJ_BODY,
            "body",
            HUMAN_ROOT,
            "human handles",
        )?;
        let root_joint = model.body_jntadr()[root_body];
        if root_joint < 0 {
            return Err(SimError::MissingName {
                kind: "free joint of body",
                name: HUMAN_ROOT.into(),
                needed_by: "human handles",
            });
        }
        find(
            model,
            MjtObjBase::mjOBJ_EQUALITY,
            "equality",
            HUMAN_WELD,
            "human handles",
        )?;
        let mut finger_actuators = [0; 20];
        for (slot, name) in finger_actuators.iter_mut().zip(HUMAN_FINGER_ACTUATORS) {
            *slot = find(
                model,
                MjtObjBase::mjOBJ_ACTUATOR,
                "actuator",
                name,
                "human handles",
            )?;
        }
        let mut keypoints = [0; 22];
        for (slot, name) in keypoints.iter_mut().zip(KEYPOINT_SITES) {
            *slot = site(name, "keypoint handles")?;
        }
        let arm_base = find(
            model,
            MjtObjBase::mjOBJ_BODY,
            "body",
            "arm/base",
            "arm handles",
        )?;
        let mut finger_geoms: [Vec<usize>; 4] = Default::default();
        for (slot, bodies) in finger_geoms.iter_mut().zip(FINGER_BODIES) {
            for b in bodies {
                let id = find(model, MjtObjBase::mjOBJ_BODY, "body", b, "finger handles")?;
                slot.extend(
                    model
                        .geom_bodyid()
                        .iter()
                        .enumerate()
                        .filter(|(_, g)| **g as usize == id)
                        .map(|(i, _)| i),
                );
            }
        }
        let eq = |name: &str| {
            find(
                model,
                MjtObjBase::mjOBJ_EQUALITY,
                "equality",
                name,
                "handover welds",
            )
        };
        let human_holds = [
            eq(HUMAN_HOLDS[0])?,
            eq(HUMAN_HOLDS[1])?,
            eq(HUMAN_HOLDS[2])?,
        ];
        let robot_holds = [
            eq(ROBOT_HOLDS[0])?,
            eq(ROBOT_HOLDS[1])?,
            eq(ROBOT_HOLDS[2])?,
        ];
        let robot_presents = [
            eq(ROBOT_PRESENTS[0])?,
            eq(ROBOT_PRESENTS[1])?,
            eq(ROBOT_PRESENTS[2])?,
        ];
        let link7 = find(
            model,
            MjtObjBase::mjOBJ_BODY,
            "body",
            "arm/link7",
            "arm handles",
        )?;
        let dial = {
            let need = "dial handles";
            let mount = find(model, MjtObjBase::mjOBJ_BODY, "body", DIAL[0], need)?;
            let mocap = usize::try_from(model.body_mocapid()[mount]).map_err(|_| {
                SimError::MissingName {
                    kind: "mocap body",
                    name: DIAL[0].into(),
                    needed_by: need,
                }
            })?;
            let body = find(model, MjtObjBase::mjOBJ_BODY, "body", DIAL[1], need)?;
            let joint = find(model, MjtObjBase::mjOBJ_JOINT, "joint", DIAL[2], need)?;
            let geom = find(model, MjtObjBase::mjOBJ_GEOM, "geom", DIAL[3], need)?;
            DialHandles {
                mocap,
                body,
                geom,
                qpos: model.jnt_qposadr()[joint] as usize,
                dof: model.jnt_dofadr()[joint] as usize,
                radius: model.geom_size()[geom][0],
                half_height: model.geom_size()[geom][1],
            }
        };
        let exchange_focus = model
            .name_to_id(MjtObjBase::mjOBJ_BODY, EXCHANGE_FOCUS)
            .and_then(|b| usize::try_from(model.body_mocapid()[b]).ok());
        let robot_geoms = subtree_geoms(model, arm_base);
        let human_geoms = subtree_geoms(model, root_body);
        Ok(Self {
            arm: arm.try_into().expect("7 arm joints"),
            flange_site: site(FLANGE_SITE, "arm handles")?,
            hand: hand.try_into().expect("16 hand joints"),
            fingertips,
            palm_site: site(PALM_SITE, "hand handles")?,
            cubes: cubes.try_into().expect("3 cubes"),
            human: HumanHandles {
                mocap,
                root_body,
                root_qpos: model.jnt_qposadr()[root_joint as usize] as usize,
                root_dof: model.jnt_dofadr()[root_joint as usize] as usize,
                finger_actuators,
                keypoints,
                geoms: human_geoms.clone(),
            },
            is_robot: mask(model, &robot_geoms),
            is_human: mask(model, &human_geoms),
            robot_geoms,
            finger_geoms,
            human_holds,
            robot_holds,
            robot_presents,
            link7,
            dial,
            exchange_focus,
        })
    }
}
