//! The world: one MuJoCo model and data with typed handles.
//!
//! Contract: a [`World`] owns an `MjData` over a shared `Arc<MjModel>` (many worlds may share one
//! model across threads) and the scene's [`SceneHandles`], resolved once when it is built. It
//! steps, resets (to the model's initial state or to a named keyframe) and reports divergence as
//! a [`SimError::Diverged`] value, never a panic. Setters validate lengths and finiteness.

use std::path::Path;
use std::sync::Arc;

use mujoco_rs::prelude::*;

use crate::divergence::{DivergenceGuard, DivergenceLimits};
use crate::error::{SimError, SimResult};
use crate::handles::{CubeHandle, SceneHandles, ServoJoint};
use crate::scene::load_model;

/// A simulated hrigym scene.
#[derive(Debug)]
pub struct World {
    model: Arc<MjModel>,
    data: MjData<Arc<MjModel>>,
    handles: Arc<SceneHandles>,
    guard: DivergenceGuard,
}

fn check_vector(what: &'static str, values: &[f64], expected: usize) -> SimResult<()> {
    if values.len() != expected {
        return Err(SimError::BadInput {
            what,
            message: format!("expected {expected} values, got {}", values.len()),
        });
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(SimError::BadInput {
            what,
            message: format!("element {i} is {}, expected a finite number", values[i]),
        });
    }
    Ok(())
}

impl World {
    /// Loads a scene file (with its mounts) and resolves its handles.
    pub fn load(path: impl AsRef<Path>) -> SimResult<Self> {
        let model = Arc::new(load_model(path)?);
        let handles = Arc::new(SceneHandles::resolve(&model)?);
        Ok(Self::with_handles(model, handles))
    }

    /// A world over an already compiled, shared model and its resolved handles.
    pub fn with_handles(model: Arc<MjModel>, handles: Arc<SceneHandles>) -> Self {
        let mut data = MjData::new(model.clone());
        data.forward();
        let mut guard = DivergenceGuard::new(DivergenceLimits::default());
        guard.rearm(&data);
        Self {
            model,
            data,
            handles,
            guard,
        }
    }

    /// The shared model.
    pub fn model(&self) -> &Arc<MjModel> {
        &self.model
    }

    /// The resolved handles.
    pub fn handles(&self) -> &Arc<SceneHandles> {
        &self.handles
    }

    /// Read access to MuJoCo's data.
    pub fn data(&self) -> &MjData<Arc<MjModel>> {
        &self.data
    }

    /// Write access to MuJoCo's data (for code that needs the raw state).
    pub fn data_mut(&mut self) -> &mut MjData<Arc<MjModel>> {
        &mut self.data
    }

    /// Simulation time in seconds.
    pub fn time(&self) -> f64 {
        self.data.ffi().time
    }

    /// Physics time step in seconds.
    pub fn timestep(&self) -> f64 {
        self.model.opt().timestep
    }

    /// One physics step, then the divergence check.
    pub fn step(&mut self) -> SimResult<()> {
        self.data.step();
        self.guard.check(&self.data)
    }

    /// `n` physics steps; stops at the first divergence.
    pub fn step_n(&mut self, n: usize) -> SimResult<()> {
        for _ in 0..n {
            self.step()?;
        }
        Ok(())
    }

    /// Resets to the model's initial state (`qpos0`, zero velocity and controls).
    pub fn reset(&mut self) {
        self.data.reset();
        self.data.forward();
        self.guard.rearm(&self.data);
    }

    /// The model's keyframe names.
    pub fn keyframe_names(&self) -> Vec<String> {
        (0..self.model.ffi().nkey as usize)
            .filter_map(|k| {
                self.model
                    .id_to_name(MjtObjBase::mjOBJ_KEY, k)
                    .map(str::to_string)
            })
            .collect()
    }

    /// Resets to the named keyframe.
    pub fn reset_keyframe(&mut self, name: &str) -> SimResult<()> {
        let key = self
            .model
            .name_to_id(MjtObjBase::mjOBJ_KEY, name)
            .ok_or_else(|| SimError::UnknownKeyframe {
                name: name.to_string(),
                valid: self.keyframe_names(),
            })?;
        self.data
            .reset_keyframe(key)
            .map_err(|e| SimError::BadInput {
                what: "keyframe",
                message: e.to_string(),
            })?;
        self.data.forward();
        self.guard.rearm(&self.data);
        Ok(())
    }

    /// Arm joint angles (rad).
    pub fn arm_qpos(&self) -> [f64; 7] {
        let q = self.data.qpos();
        self.handles.arm.map(|j| q[j.qpos])
    }

    /// Hand joint angles (rad), index, middle, ring, thumb.
    pub fn hand_qpos(&self) -> [f64; 16] {
        let q = self.data.qpos();
        self.handles.hand.map(|j| q[j.qpos])
    }

    /// Writes validated servo targets of `joints` into `ctrl`.
    fn set_targets(
        &mut self,
        what: &'static str,
        joints: &[ServoJoint],
        targets: &[f64],
    ) -> SimResult<()> {
        check_vector(what, targets, joints.len())?;
        let ctrl = self.data.ctrl_mut();
        for (j, t) in joints.iter().zip(targets) {
            ctrl[j.actuator] = *t;
        }
        Ok(())
    }

    /// Sets the arm's joint-position targets (7 values, rad).
    pub fn set_arm_targets(&mut self, targets: &[f64]) -> SimResult<()> {
        let arm = self.handles.arm;
        self.set_targets("arm targets", &arm, targets)
    }

    /// Sets the hand's joint-position targets (16 values, rad).
    pub fn set_hand_targets(&mut self, targets: &[f64]) -> SimResult<()> {
        let hand = self.handles.hand;
        self.set_targets("hand targets", &hand, targets)
    }

    /// Directly sets arm and hand joint angles (for kinematic tests and resets); call
    /// [`World::forward`] afterwards to update positions.
    pub fn set_robot_qpos(&mut self, arm: &[f64], hand: &[f64]) -> SimResult<()> {
        check_vector("arm qpos", arm, 7)?;
        check_vector("hand qpos", hand, 16)?;
        let (arm_h, hand_h) = (self.handles.arm, self.handles.hand);
        let q = self.data.qpos_mut();
        for (j, v) in arm_h.iter().zip(arm) {
            q[j.qpos] = *v;
        }
        for (j, v) in hand_h.iter().zip(hand) {
            q[j.qpos] = *v;
        }
        Ok(())
    }

    /// Recomputes positions, velocities and forces from the current state, without stepping.
    pub fn forward(&mut self) {
        self.data.forward();
    }

    /// Recomputes positions and centre-of-mass frames only (enough for site positions and
    /// Jacobians; no collisions or forces), for kinematic solvers.
    pub fn kinematics(&mut self) {
        self.data.kinematics();
        self.data.com_pos();
    }

    /// World position of a site.
    pub fn site_pos(&self, site: usize) -> [f64; 3] {
        self.data.site_xpos()[site]
    }

    /// World orientation (row-major 3x3) of a site.
    pub fn site_mat(&self, site: usize) -> [f64; 9] {
        self.data.site_xmat()[site]
    }

    /// Fingertip positions: index, middle, ring, thumb.
    pub fn fingertip_pos(&self) -> [[f64; 3]; 4] {
        self.handles.fingertips.map(|s| self.site_pos(s))
    }

    /// The handle of cube `i`, or an error naming the valid range.
    fn cube(&self, i: usize) -> SimResult<CubeHandle> {
        self.handles
            .cubes
            .get(i)
            .copied()
            .ok_or_else(|| SimError::BadInput {
                what: "cube index",
                message: format!("{i} is out of range, expected 0..3"),
            })
    }

    /// Moves the close-up camera's focus a share `alpha` (0..=1) of the way from where it is to
    /// `target` (1: onto it); nothing in a scene without the focus body. The focus has no geoms,
    /// so the physics never sees it.
    pub fn follow_focus(&mut self, target: [f64; 3], alpha: f64) {
        if let Some(m) = self.handles.exchange_focus {
            let p = &mut self.data.mocap_pos_mut()[m];
            for k in 0..3 {
                p[k] += alpha.clamp(0.0, 1.0) * (target[k] - p[k]);
            }
        }
    }

    /// Position and orientation (w, x, y, z) of cube `i` (0 small, 1 medium, 2 large).
    pub fn cube_pose(&self, i: usize) -> SimResult<([f64; 3], [f64; 4])> {
        let cube = self.cube(i)?;
        let q = &self.data.qpos()[cube.qpos..cube.qpos + 7];
        Ok(([q[0], q[1], q[2]], [q[3], q[4], q[5], q[6]]))
    }

    /// Moves the human wrist's mocap target (position in m, orientation w x y z).
    pub fn set_human_wrist_target(&mut self, pos: &[f64], quat: &[f64]) -> SimResult<()> {
        check_vector("human wrist position", pos, 3)?;
        check_vector("human wrist quaternion", quat, 4)?;
        let norm = quat.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm < 1e-9 {
            return Err(SimError::BadInput {
                what: "human wrist quaternion",
                message: "zero quaternion".into(),
            });
        }
        let m = self.handles.human.mocap;
        self.data.mocap_pos_mut()[m] = [pos[0], pos[1], pos[2]];
        self.data.mocap_quat_mut()[m] = [
            quat[0] / norm,
            quat[1] / norm,
            quat[2] / norm,
            quat[3] / norm,
        ];
        Ok(())
    }

    /// Sets the human finger actuators' targets (20 values, rad, in
    /// [`crate::handles::HUMAN_FINGER_ACTUATORS`] order).
    pub fn set_human_finger_targets(&mut self, targets: &[f64]) -> SimResult<()> {
        check_vector("human finger targets", targets, 20)?;
        let acts = self.handles.human.finger_actuators;
        let ctrl = self.data.ctrl_mut();
        for (a, t) in acts.iter().zip(targets) {
            ctrl[*a] = *t;
        }
        Ok(())
    }

    /// Places cube `i` at `pos` with orientation `quat` (w, x, y, z), at rest.
    pub fn set_cube_pose(&mut self, i: usize, pos: &[f64], quat: &[f64]) -> SimResult<()> {
        check_vector("cube position", pos, 3)?;
        check_vector("cube quaternion", quat, 4)?;
        let cube = self.cube(i)?;
        let q = self.data.qpos_mut();
        q[cube.qpos..cube.qpos + 3].copy_from_slice(pos);
        q[cube.qpos + 3..cube.qpos + 7].copy_from_slice(quat);
        self.data.qvel_mut()[cube.dof..cube.dof + 6].fill(0.0);
        Ok(())
    }

    /// Places the dial's mount (position in m, orientation w x y z) and sets the dial's angle
    /// (rad) at rest.
    pub fn set_dial(&mut self, pos: &[f64], quat: &[f64], angle: f64) -> SimResult<()> {
        check_vector("dial position", pos, 3)?;
        check_vector("dial quaternion", quat, 4)?;
        check_vector("dial angle", &[angle], 1)?;
        let norm = quat.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm < 1e-9 {
            return Err(SimError::BadInput {
                what: "dial quaternion",
                message: "zero quaternion".into(),
            });
        }
        let d = self.handles.dial;
        self.data.mocap_pos_mut()[d.mocap] = [pos[0], pos[1], pos[2]];
        self.data.mocap_quat_mut()[d.mocap] = [
            quat[0] / norm,
            quat[1] / norm,
            quat[2] / norm,
            quat[3] / norm,
        ];
        self.data.qpos_mut()[d.qpos] = angle;
        self.data.qvel_mut()[d.dof] = 0.0;
        Ok(())
    }

    /// The dial's angle (rad) and angular velocity (rad/s) about its axis.
    pub fn dial_state(&self) -> (f64, f64) {
        let d = self.handles.dial;
        (self.data.qpos()[d.qpos], self.data.qvel()[d.dof])
    }

    /// Which robot fingers (index, middle, ring, thumb: their distal and medial links) are in
    /// contact with geom `geom` now.
    pub fn fingers_touching(&self, geom: usize) -> [bool; 4] {
        let mut touched = [false; 4];
        for (a, b) in self.contact_pairs() {
            let other = if a == geom {
                b
            } else if b == geom {
                a
            } else {
                continue;
            };
            for (f, geoms) in self.handles.finger_geoms.iter().enumerate() {
                if geoms.contains(&other) {
                    touched[f] = true;
                }
            }
        }
        touched
    }

    /// Activates or deactivates an equality constraint (a weld) by id.
    pub fn set_equality(&mut self, eq: usize, active: bool) {
        if let Some(slot) = self.data.eq_active_mut().get_mut(eq) {
            *slot = active;
        }
    }

    /// Whether an equality constraint is active.
    pub fn equality_active(&self, eq: usize) -> bool {
        self.data.eq_active().get(eq).copied().unwrap_or(false)
    }

    /// Geom pairs of the current contacts (no forces computed: cheap).
    pub fn contact_pairs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.data
            .contact()
            .iter()
            .map(|c| (c.geom[0] as usize, c.geom[1] as usize))
    }

    /// Largest normal force (N) among the contacts whose geom pair satisfies `keep` (0 if none);
    /// forces are computed only for those contacts.
    pub fn max_contact_force_where(&self, keep: impl Fn(usize, usize) -> bool) -> f64 {
        self.data
            .contact()
            .iter()
            .enumerate()
            .filter(|(_, c)| keep(c.geom[0] as usize, c.geom[1] as usize))
            .map(|(i, _)| self.data.contact_force(i)[0].abs())
            .fold(0.0, f64::max)
    }

    /// World positions of the 22 keypoint sites.
    pub fn keypoints(&self) -> [[f64; 3]; 22] {
        self.handles.human.keypoints.map(|s| self.site_pos(s))
    }
}
