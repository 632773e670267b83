//! Grip geometry of the handover tasks: where the grasp-assist welds hold a cube, and how far
//! the robot hand has closed.
//!
//! Contract: pure reads of the world's current state (weld offsets from the model's equality
//! data, body poses from the last forward pass).

use crate::math::rotate;
use crate::world::World;

/// Position (3) and orientation (4) of body2 in body1's frame of weld `eq`.
pub(crate) fn weld_relpose(world: &World, eq: usize) -> ([f64; 3], [f64; 4]) {
    let d = &world.model().eq_data()[eq];
    ([d[3], d[4], d[5]], [d[6], d[7], d[8], d[9]])
}

/// The point a body frame (pos, quat) carries at offset `rel`.
pub(crate) fn carry(pos: [f64; 3], quat: [f64; 4], rel: [f64; 3]) -> [f64; 3] {
    let r = rotate(quat, rel);
    [pos[0] + r[0], pos[1] + r[1], pos[2] + r[2]]
}

/// Where the robot's weld `eq` (a grasp-assist or presenting weld) holds a cube now.
pub fn robot_grip_point(world: &World, eq: usize) -> [f64; 3] {
    let h = world.handles();
    let (rel, _) = weld_relpose(world, eq);
    let pos = world.data().xpos()[h.link7];
    let quat = world.data().xquat()[h.link7];
    carry(pos, quat, rel)
}

/// The robot hand's closure in [0, 1] along the grasp synergy, from its joint angles.
pub fn hand_closure(world: &World) -> f64 {
    use crate::task::action::{HAND_CLOSED, HAND_OPEN};
    let q = world.hand_qpos();
    let (mut s, mut n) = (0.0, 0.0);
    for i in 0..16 {
        let span = HAND_CLOSED[i] - HAND_OPEN[i];
        if span.abs() > 0.2 {
            s += (q[i] - HAND_OPEN[i]) / span;
            n += 1.0;
        }
    }
    (s / n).clamp(0.0, 1.0)
}
