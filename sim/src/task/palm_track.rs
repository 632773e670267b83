//! Closed-loop palm tracking: the `ee_delta` action mode with `track = true`.
//!
//! Contract: a [`PalmTracker`] keeps one episode's commanded palm pose (position and
//! orientation, world frame). It starts at the measured palm pose on the first step after
//! [`PalmTracker::reset`]; every step moves it by the action's delta (translation added, the
//! rotation vector composed on the left), then pulled back to within [`LEAD_STEPS`] steps'
//! travel of the measured pose if it got further (anti-wind-up: a blocked palm drags its command
//! along). The arm's servo targets are then the measured joint angles plus the damped
//! least-squares step that closes the whole remaining pose error at the measured configuration,
//! the orientation error weighted by [`ROTATION_WEIGHT`] so that where the pose cannot be met in
//! full the position is. Joints near a limit that the step would push toward it have their
//! Jacobian columns scaled down (to 0 at the limit) and the step is solved again, so the other
//! joints make up the motion. Targets
//! stay within the joint ranges and within [`crate::task::ik::MAX_LEAD`] of the measured angles. Because every
//! step corrects the error against the commanded path, sideways drift does not accumulate as in
//! the open-loop default, which integrates each step's delta into the servo targets (docs/environments/handover.md,
//! action modes; `sim/tests/ik.rs` measures both).

use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Vector3};

use super::ik::MAX_LEAD;
use super::ik::{dls_step, site_jacobian};
use crate::error::SimResult;
use crate::world::World;

/// How many steps of full-rate travel the command may lead the measured palm by. The arm's
/// servos (kp 2000, kv 200) lag a ramp by kv / kp = 0.1 s, 5 environment steps at 50 Hz, so
/// 6 steps let the palm move at the full rate while a blocked palm's command stays within
/// 6 x `max_translation` (12 cm at the default) of it.
pub const LEAD_STEPS: f64 = 6.0;

/// Within this distance of a limit (rad), a joint the step moves toward it has its Jacobian
/// column scaled down in proportion (to 0 at the limit): a smooth hand-over to the other joints,
/// where a hard switch at the limit multiplied the palm's jerk (the sweep:
/// `reports/2026-12-22-palm-tracking.md`).
const LIMIT_ZONE: f64 = 0.1;

/// Weight of the orientation error against the position error in the IK (m per rad).
pub const ROTATION_WEIGHT: f64 = 0.03;

/// The damped least-squares damping (lambda^2) of the weighted system, as the open-loop mode's.
const DAMPING: f64 = 1e-4;

/// One episode's commanded palm pose.
#[derive(Debug, Clone, Default)]
pub struct PalmTracker {
    cmd: Option<(Vector3<f64>, Rotation3<f64>)>,
}

/// The palm site's measured position and orientation.
fn measured_palm(world: &World) -> (Vector3<f64>, Rotation3<f64>) {
    let site = world.handles().palm_site;
    let p = world.site_pos(site);
    let m = world.site_mat(site);
    // MuJoCo's site matrix is row-major, as `Matrix3::new` takes its arguments.
    let r = Matrix3::new(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]);
    (
        Vector3::new(p[0], p[1], p[2]),
        Rotation3::from_matrix_unchecked(r),
    )
}

impl PalmTracker {
    /// A tracker with no command yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets the command: the next step starts from the measured palm pose.
    pub fn reset(&mut self) {
        self.cmd = None;
    }

    /// The commanded palm position and orientation, once a step has set them.
    pub fn command(&self) -> Option<(Vector3<f64>, Rotation3<f64>)> {
        self.cmd
    }

    /// Moves the command by `dp` (m) and the rotation vector `dr` (rad), both world frame, and
    /// sets the arm's servo targets toward it; `max_translation` and `max_rotation` are the
    /// mode's per-step limits, which scale the lead.
    pub fn step(
        &mut self,
        world: &mut World,
        dp: [f64; 3],
        dr: [f64; 3],
        max_translation: f64,
        max_rotation: f64,
    ) -> SimResult<()> {
        let (p, r) = measured_palm(world);
        let (old_p, old_r) = self.cmd.unwrap_or((p, r));
        let (lead_p, lead_r) = (LEAD_STEPS * max_translation, LEAD_STEPS * max_rotation);
        // Anti-wind-up: a command that the delta takes further than the lead from the measured
        // pose is pulled back onto the lead's sphere around it, so a blocked palm drags its
        // command along instead of the command running away (or freezing: dropping such deltas
        // deadlocks a palm pressed on the table, `reports/2026-12-22-palm-tracking.md`).
        let mut ep = old_p + Vector3::from(dp) - p;
        if ep.norm() > lead_p {
            ep *= lead_p / ep.norm();
        }
        let mut er = (Rotation3::new(Vector3::from(dr)) * old_r * r.inverse()).scaled_axis();
        if er.norm() > lead_r {
            er *= lead_r / er.norm();
        }
        // The errors are the command relative to the measured pose, computed once.
        self.cmd = Some((p + ep, Rotation3::new(er) * r));

        let h = world.handles();
        let dofs: Vec<usize> = h.arm.iter().map(|j| j.dof).collect();
        // An unlimited joint (MuJoCo stores its range as [0, 0]) gets an unbounded range.
        let ranges: Vec<[f64; 2]> = h
            .arm
            .iter()
            .map(|j| match world.model().jnt_range()[j.joint] {
                [lo, hi] if lo < hi => [lo, hi],
                _ => [f64::NEG_INFINITY, f64::INFINITY],
            })
            .collect();
        let mut jac = site_jacobian(world, h.palm_site, &dofs, true)?;
        let q = world.arm_qpos();
        let t = world.time();
        // Orientation rows weighted by ROTATION_WEIGHT (m per rad): where the pose cannot be
        // met in full (a joint at its limit), the position error is what the step closes.
        let mut e = DVector::from_column_slice(&[ep[0], ep[1], ep[2], er[0], er[1], er[2]]);
        for row in 3..6 {
            jac.row_mut(row).scale_mut(ROTATION_WEIGHT);
            e[row] *= ROTATION_WEIGHT;
        }
        let solve = |jac: &DMatrix<f64>| dls_step(jac, &e, DAMPING, t, "palm tracking IK");
        let mut dq = solve(&jac)?;
        // Each joint's room (rad) before its limit in the direction the unconstrained step moves
        // it; a joint with less than LIMIT_ZONE left has its column scaled down in proportion
        // (to 0 at the limit) and the step is solved again, so the other joints take over the
        // motion smoothly instead of switching it on and off at the limit.
        let scale: Vec<f64> = (0..dofs.len())
            .map(|i| {
                let room = if dq[i] > 0.0 {
                    ranges[i][1] - q[i]
                } else {
                    q[i] - ranges[i][0]
                };
                (room / LIMIT_ZONE).clamp(0.0, 1.0)
            })
            .collect();
        if scale.iter().any(|s| *s < 1.0) {
            let mut free = jac.clone();
            for (i, s) in scale.iter().enumerate() {
                free.column_mut(i).scale_mut(*s);
            }
            let dq_free = solve(&free)?;
            dq = DVector::from_iterator(dofs.len(), (0..dofs.len()).map(|i| dq_free[i] * scale[i]));
        }
        let targets: Vec<f64> = (0..dofs.len())
            .map(|i| {
                (q[i] + dq[i])
                    .clamp(q[i] - MAX_LEAD, q[i] + MAX_LEAD)
                    .clamp(ranges[i][0], ranges[i][1])
            })
            .collect();
        world.set_arm_targets(&targets)
    }
}
