//! Damped least-squares inverse kinematics, shared by the end-effector action mode and the
//! telemanipulation retargeting.
//!
//! Contract: [`site_jacobian`] extracts the columns of chosen degrees of freedom from MuJoCo's
//! site Jacobian (position rows, then rotation rows if asked); [`dls_step`] returns the joint
//! step `J^T (J J^T + lambda^2 I)^-1 e` that moves the site by the task-space error `e`, or a
//! divergence error when the damped system is singular. [`MAX_LEAD`] bounds how far the
//! integrated servo targets may lead the measured joint angles.

use nalgebra::{DMatrix, DVector};

use crate::error::{SimError, SimResult};
use crate::world::World;

/// Largest lead of an arm servo target over the measured joint angle in end-effector mode (rad):
/// the servo targets integrate the IK steps, and this bound keeps them from winding up.
pub const MAX_LEAD: f64 = 0.2;

/// The Jacobian of `site` restricted to the degrees of freedom `dofs`: 3 position rows, plus 3
/// rotation rows when `rotation` is set.
pub fn site_jacobian(
    world: &World,
    site: usize,
    dofs: &[usize],
    rotation: bool,
) -> SimResult<DMatrix<f64>> {
    let nv = world.model().ffi().nv as usize;
    let (jp, jr) = world.data().jac_site(true, rotation, site);
    if jp.len() != 3 * nv || (rotation && jr.len() != 3 * nv) {
        return Err(SimError::Render("unexpected Jacobian size".into()));
    }
    let rows = if rotation { 6 } else { 3 };
    let mut j = DMatrix::zeros(rows, dofs.len());
    for (c, &dof) in dofs.iter().enumerate() {
        for r in 0..3 {
            j[(r, c)] = jp[r * nv + dof];
            if rotation {
                j[(r + 3, c)] = jr[r * nv + dof];
            }
        }
    }
    Ok(j)
}

/// One damped least-squares step for task-space error `e` with damping `lambda2` (lambda^2);
/// `what` names the system in the error (raised at simulation time `time`).
pub fn dls_step(
    j: &DMatrix<f64>,
    e: &DVector<f64>,
    lambda2: f64,
    time: f64,
    what: &str,
) -> SimResult<DVector<f64>> {
    let n = j.nrows();
    let jjt = j * j.transpose() + DMatrix::identity(n, n) * lambda2;
    let x = jjt.lu().solve(e).ok_or_else(|| SimError::Diverged {
        time,
        reason: format!("singular {what} system"),
    })?;
    Ok(j.transpose() * x)
}
