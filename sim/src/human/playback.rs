//! Playback of a motion in the physics world.
//!
//! Contract: [`Playback::apply`] drives the human hand of a [`World`] to the motion's state at
//! the world's current time: the wrist mocap target (which the weld follows) and the 20 finger
//! position servos at the synergy posture of the motion's aperture. It never writes the human's
//! joint state directly, so contacts with cubes and the robot stay physical.

use super::hand::HumanHand;
use super::state::Motion;
use crate::error::SimResult;
use crate::world::World;

/// Plays a motion back into a world.
#[derive(Debug, Clone)]
pub struct Playback<M: Motion> {
    /// The motion.
    pub motion: M,
    hand: HumanHand,
    /// Time offset: motion time = world time - offset.
    pub offset: f64,
}

impl<M: Motion> Playback<M> {
    /// Plays `motion` from world time `offset` on, with the hand kinematics of the world's model.
    pub fn new(world: &World, motion: M, offset: f64) -> SimResult<Self> {
        Ok(Self {
            motion,
            hand: HumanHand::new(world.model())?,
            offset,
        })
    }

    /// Sets the human's commands for the world's current time.
    pub fn apply(&self, world: &mut World) -> SimResult<()> {
        let t = (world.time() - self.offset).max(0.0);
        let s = self.motion.at(t);
        world.set_human_wrist_target(&s.wrist, &s.quat)?;
        world.set_human_finger_targets(&self.hand.posture(s.aperture))
    }

    /// Places the human hand exactly at the motion's state at time 0 (for a reset), fingers too.
    pub fn place(&self, world: &mut World) -> SimResult<()> {
        let s = self.motion.at(0.0);
        world.set_human_wrist_target(&s.wrist, &s.quat)?;
        let posture = self.hand.posture(s.aperture);
        world.set_human_finger_targets(&posture)?;
        let data = world.data_mut();
        self.hand.keypoints(data, s.wrist, s.quat, &posture);
        world.forward();
        Ok(())
    }

    /// The hand kinematics in use.
    pub fn hand(&self) -> &HumanHand {
        &self.hand
    }
}
