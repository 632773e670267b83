//! The robot side of telemanipulation: the dial grasp and the retargeting of an intended dial
//! angle to the 16 Allegro joints.
//!
//! Contract: [`DialGrasp`] fixes where the palm is (palm up, by inverse kinematics of the arm),
//! where the dial sits in the hand (its axis along the palm normal, the camera's viewing axis)
//! and where each fingertip touches its rim. [`HandRetarget::build`] then follows [glove-telemanip]'s twist
//! scheme: the object twist of a rotation `d psi` about the dial axis moves every contact point
//! along the rim (`J_o`); damped least squares on each finger's site Jacobian (`J_R^+`) turns it
//! into joint increments, integrated from `psi = 0` outward (eq. 1, `q_g = q + J_R^+ J_o d psi`)
//! and refined to the contact points at every grid angle. The result is a table of joint targets
//! over the feasible angles; [`HandRetarget::targets`] interpolates it. The fingertips aim a
//! `squeeze` inside the rim so that the position servos press on the dial.

use nalgebra::{DVector, Matrix3, Rotation3, UnitQuaternion};

use crate::task::ik::{dls_step, site_jacobian};

use crate::error::{SimResult, bad_input};
use crate::world::World;

/// Radius of the fingertip pads (capsules of `assets/allegro_right.xml`), m.
pub const PAD_RADIUS: f64 = 0.012;

/// Where the palm, the dial and the fingertips are.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DialGrasp {
    /// Arm joint angles (rad) that hold the hand, palm face up (tilted 21 degrees toward the
    /// robot: the arm's wrist limit allows no more at this distance) in front of the robot.
    pub arm: [f64; 7],
    /// Dial centre in the palm frame (m): along the normal, lateral, along the fingers.
    pub centre: [f64; 3],
    /// Contact angle of each fingertip on the rim (rad, index, middle, ring, thumb), measured in
    /// the dial frame from the finger direction.
    pub contact_angles: [f64; 4],
    /// How far inside the rim the fingertips aim (m).
    pub squeeze: f64,
    /// Largest dial angle the table covers either way (rad).
    pub max_angle: f64,
    /// Offline calibration of the contact model: the pads roll on the rim, so the dial turns
    /// more than the rigid-contact model predicts; fingertip turns are scaled by this factor
    /// (chosen by sweeping the dial in simulation; `sim/tests/telemanip.rs` checks that the dial
    /// settles within 0.04 rad of +-0.4 rad with it and overshoots without it).
    pub calibration: f64,
}

impl Default for DialGrasp {
    fn default() -> Self {
        Self {
            arm: [0.0, 1.03, 0.0, -1.31, 0.0, 2.0, 0.0],
            centre: [0.1, 0.0, 0.015],
            contact_angles: [-0.6, 0.0, 0.6, std::f64::consts::PI],
            squeeze: 0.004,
            max_angle: 0.8,
            calibration: 0.88,
        }
    }
}

/// The retargeting table: joint targets by dial angle.
#[derive(Debug, Clone)]
pub struct HandRetarget {
    /// Arm joint angles that hold the palm in place.
    pub arm: [f64; 7],
    /// Dial mount position (m) and orientation (w x y z).
    pub mount: ([f64; 3], [f64; 4]),
    step: f64,
    min: f64,
    table: Vec<[f64; 16]>,
    rest: [f64; 16],
    /// Worst fingertip distance to its contact point over the table (m).
    pub residual: f64,
}

/// The rotation matrix of the palm site (world from palm).
fn palm_rotation(world: &World) -> Matrix3<f64> {
    let m = world.site_mat(world.handles().palm_site);
    Matrix3::new(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8])
}

/// Damped least-squares position IK of all four fingers (4 joints each) toward `targets`
/// (world, m), one forward pass per iteration for all of them; returns the worst remaining
/// distance.
fn fingers_ik(world: &mut World, targets: &[[f64; 3]; 4], iters: usize) -> SimResult<f64> {
    let h = world.handles().clone();
    let ranges: Vec<[f64; 2]> = h
        .hand
        .iter()
        .map(|j| world.model().jnt_range()[j.joint])
        .collect();
    let mut worst = f64::INFINITY;
    for _ in 0..iters {
        world.kinematics();
        worst = 0.0;
        let mut hand = world.hand_qpos();
        for (f, target) in targets.iter().enumerate() {
            let site = h.fingertips[f];
            let p = world.site_pos(site);
            let e =
                DVector::from_column_slice(&[target[0] - p[0], target[1] - p[1], target[2] - p[2]]);
            worst = worst.max(e.norm());
            let dofs: Vec<usize> = h.hand[4 * f..4 * f + 4].iter().map(|j| j.dof).collect();
            let j = site_jacobian(world, site, &dofs, false)?;
            let dq = dls_step(&j, &e, 1e-5, world.time(), "finger IK")?;
            for k in 0..4 {
                let i = 4 * f + k;
                hand[i] = (hand[i] + 0.8 * dq[k]).clamp(ranges[i][0], ranges[i][1]);
            }
        }
        if worst < 1e-4 {
            break;
        }
        let arm = world.arm_qpos();
        world.set_robot_qpos(&arm, &hand)?;
    }
    Ok(worst)
}

impl DialGrasp {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> SimResult<()> {
        if !(0.0..=0.02).contains(&self.squeeze) {
            return bad_input(
                "grasp.squeeze",
                format!("{} m: expected 0..0.02", self.squeeze),
            );
        }
        if !(0.05..=1.5).contains(&self.max_angle) {
            return bad_input(
                "grasp.max_angle",
                format!("{} rad: expected 0.05..1.5", self.max_angle),
            );
        }
        if !(0.5..=1.5).contains(&self.calibration) {
            return bad_input(
                "grasp.calibration",
                format!("{}: expected 0.5..1.5", self.calibration),
            );
        }
        let finite = self
            .arm
            .iter()
            .chain(&self.centre)
            .chain(&self.contact_angles);
        if finite.clone().any(|v| !v.is_finite()) {
            return bad_input("grasp", "arm, centre and contact angles must be finite");
        }
        Ok(())
    }

    /// Contact targets (world, m) of the four fingertips at dial angle `psi`.
    fn contacts(
        &self,
        world: &World,
        mount: &([f64; 3], Matrix3<f64>),
        psi: f64,
        squeeze: f64,
    ) -> [[f64; 3]; 4] {
        let radius = world.handles().dial.radius;
        let rho = radius + PAD_RADIUS - squeeze;
        // The pads touch the rim at `radius`: a dial rotation `psi` moves each contact (and the
        // fingertip with it) by `radius * psi` along the rim, which turns the fingertip site,
        // on the circle of radius `rho`, by `psi * radius / rho` (the object Jacobian J_o).
        let turn = self.calibration * psi * radius / rho;
        let (pos, rot) = mount;
        self.contact_angles.map(|phi| {
            let local =
                nalgebra::Vector3::new(rho * (phi + turn).cos(), rho * (phi + turn).sin(), 0.0);
            let w = rot * local;
            [pos[0] + w[0], pos[1] + w[1], pos[2] + w[2]]
        })
    }
}

impl HandRetarget {
    /// Solves the arm pose, places the dial and tabulates the finger joint targets every
    /// `step` radians over `[-max_angle, max_angle]`. Uses `world` as scratch (its state is
    /// overwritten).
    pub fn build(world: &mut World, grasp: &DialGrasp, step: f64) -> SimResult<Self> {
        grasp.validate()?;
        world.reset();
        let open = [
            0.0, 0.6, 0.8, 0.6, 0.0, 0.6, 0.8, 0.6, 0.0, 0.6, 0.8, 0.6, 1.3, 0.3, 0.5, 0.5,
        ];
        world.set_robot_qpos(&grasp.arm, &open)?;
        world.forward();
        let arm = grasp.arm;
        let p = world.site_pos(world.handles().palm_site);
        let r = palm_rotation(world);
        let c = r * nalgebra::Vector3::from(grasp.centre);
        let pos = [p[0] + c[0], p[1] + c[1], p[2] + c[2]];
        // Dial frame: x along the fingers (palm z), z along the palm normal (palm x).
        let (px, pz) = (r.column(0).into_owned(), r.column(2).into_owned());
        let rot = Matrix3::from_columns(&[pz, px.cross(&pz), px]);
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rot));
        let quat = [q.w, q.i, q.j, q.k];
        world.set_dial(&pos, &quat, 0.0)?;
        let mount = (pos, rot);
        let n = (grasp.max_angle / step).round() as usize;
        let mut table = vec![[0.0; 16]; 2 * n + 1];
        let mut residual: f64 = 0.0;
        let solve = |world: &mut World, psi: f64, residual: &mut f64| -> SimResult<[f64; 16]> {
            let targets = grasp.contacts(world, &mount, psi, grasp.squeeze);
            *residual = residual.max(fingers_ik(world, &targets, 80)?);
            Ok(world.hand_qpos())
        };
        let mut rest_residual = 0.0;
        fingers_ik(world, &grasp.contacts(world, &mount, 0.0, 0.0), 80)
            .map(|r| rest_residual = r)?;
        let rest = world.hand_qpos();
        residual = residual.max(rest_residual);
        table[n] = solve(world, 0.0, &mut residual)?;
        for dir in [1.0, -1.0] {
            let arm_now = world.arm_qpos();
            world.set_robot_qpos(&arm_now, &table[n])?;
            for k in 1..=n {
                let idx = if dir > 0.0 { n + k } else { n - k };
                table[idx] = solve(world, dir * k as f64 * step, &mut residual)?;
            }
        }
        Ok(Self {
            arm,
            mount: (pos, quat),
            step,
            min: -(n as f64) * step,
            table,
            rest,
            residual,
        })
    }

    /// Joint targets for dial angle `psi` (rad), clamped to the table's range.
    pub fn targets(&self, psi: f64) -> [f64; 16] {
        let x = ((psi - self.min) / self.step).clamp(0.0, (self.table.len() - 1) as f64);
        let i = (x.floor() as usize).min(self.table.len() - 2);
        let a = x - i as f64;
        let mut q = [0.0; 16];
        for (k, v) in q.iter_mut().enumerate() {
            *v = (1.0 - a) * self.table[i][k] + a * self.table[i + 1][k];
        }
        q
    }

    /// The grasp at angle 0 with the fingertips just on the rim (no squeeze): the start pose.
    pub fn rest(&self) -> [f64; 16] {
        self.rest
    }

    /// The covered angles (rad).
    pub fn range(&self) -> [f64; 2] {
        [self.min, -self.min]
    }
}
