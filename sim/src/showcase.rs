//! A scripted, deterministic showcase motion for videos of the bare scene.
//!
//! Contract: [`Showcase::apply`] sets controls and the human wrist target as a pure function of
//! simulation time: the arm sways around its home pose, the Allegro hand closes and opens, and
//! the human hand reaches toward the medium cube and back, opening and closing its fingers. It
//! exercises every actuator group so a rendered clip shows the whole scene working.

use std::f64::consts::PI;

use crate::error::SimResult;
use crate::handles::ARM_HOME;
use crate::world::World;

/// The showcase motion.
#[derive(Debug, Clone, Copy, Default)]
pub struct Showcase;

fn smooth(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

impl Showcase {
    /// Applies the motion's commands for time `t` (s).
    pub fn apply(&self, world: &mut World, t: f64) -> SimResult<()> {
        let mut arm = ARM_HOME;
        arm[0] += 0.35 * (2.0 * PI * t / 6.0).sin();
        arm[1] += 0.15 * (2.0 * PI * t / 4.0).sin();
        arm[3] += 0.2 * (2.0 * PI * t / 5.0).sin();
        arm[5] = 0.6 * (2.0 * PI * t / 5.0).sin();
        world.set_arm_targets(&arm)?;

        let close = 0.5 - 0.5 * (2.0 * PI * t / 3.0).cos();
        let mut hand = [0.0; 16];
        for f in 0..3 {
            hand[4 * f + 1] = 1.2 * close;
            hand[4 * f + 2] = 1.0 * close;
            hand[4 * f + 3] = 0.8 * close;
        }
        hand[12] = 0.3 + 0.9 * close;
        hand[13] = 0.6 * close;
        hand[14] = 0.8 * close;
        hand[15] = 0.8 * close;
        world.set_hand_targets(&hand)?;

        // Human: reach from the rest pose toward the medium cube in 1.5 s, hold, come back.
        let cycle = t % 4.0;
        let s = if cycle < 2.0 {
            smooth(cycle / 1.5)
        } else {
            1.0 - smooth((cycle - 2.0) / 1.5)
        };
        let rest = [0.62, 0.05, 0.98];
        let (cube, _) = world.cube_pose(1)?;
        let goal = [cube[0] + 0.16, cube[1] - 0.01, cube[2] + 0.09];
        let pos: Vec<f64> = (0..3).map(|i| rest[i] + s * (goal[i] - rest[i])).collect();
        world.set_human_wrist_target(&pos, &[0.0, 0.0, 0.0, 1.0])?;
        let grip = 1.0 - s;
        let mut fingers = [0.0; 20];
        fingers[1] = 0.4 * grip;
        fingers[2] = 0.3 * grip;
        fingers[3] = 0.4 * grip;
        for f in 0..4 {
            fingers[4 + 4 * f + 1] = 0.9 * grip;
            fingers[4 + 4 * f + 2] = 1.0 * grip;
            fingers[4 + 4 * f + 3] = 0.6 * grip;
        }
        world.set_human_finger_targets(&fingers)
    }
}
