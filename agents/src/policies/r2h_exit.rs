//! The robot-to-human exit: how a robot that lets go of the cube it presents takes its hand away
//! without taking the cube back.
//!
//! Contract: once a policy decides to release, [`Exit::step`] gives the palm target every step
//! (the hand commanded open throughout):
//! - for [`SETTLE_TIME`] the palm holds where it was when the hand began to open (the fingers
//!   open, and the weld of the robot's grasp lets go, within it);
//! - then it drops straight down, out from under the cube, until [`WITHDRAW_DROP`] below that
//!   point or until it stops descending (a step under [`STALL_DESCENT`] after [`STALL_AFTER`]:
//!   where the arm cannot go lower its solution slides the palm toward the human instead);
//! - then it backs away from the human (-x).
//!
//! Dropping before backing away keeps the open fingers from dragging the cube out of a grasp the
//! human has only just closed (how the exit was chosen, on which seeds:
//! `reports/2026-12-17-bip-handover.md`).

/// How long the opening palm holds still before it withdraws (s).
pub const SETTLE_TIME: f64 = 0.1;
/// How far the open palm drops, out from under the cube, before it backs away (m).
pub const WITHDRAW_DROP: f64 = 0.05;
/// A drop step shorter than this (m) means the arm cannot take the palm lower.
pub const STALL_DESCENT: f64 = 0.001;
/// How long the drop runs before a stall counts (s): the palm first gathers speed.
pub const STALL_AFTER: f64 = 0.1;
/// How far ahead of the palm the back-away target lies (m).
const BACK_AWAY: f64 = 0.1;
/// A distance to the human's grip that lifts the near-human speed limit of the policies'
/// translation: the open palm moving down and away does not approach the human.
pub const AWAY: f64 = 1.0;

/// Where an exit is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The hand opens, the palm holding still.
    Opening,
    /// The palm drops out from under the cube.
    Dropping,
    /// The palm backs away.
    Backing,
}

/// One exit, from the step the hand began to open.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exit {
    at: [f64; 3],
    since: f64,
    last_z: Option<f64>,
    stage: Stage,
}

impl Exit {
    /// An exit whose hand begins to open with the palm at `palm`.
    pub fn new(palm: [f64; 3]) -> Self {
        Self {
            at: palm,
            since: 0.0,
            last_z: None,
            stage: Stage::Opening,
        }
    }

    /// Where the exit is.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// The palm target after `dt` more seconds with the palm at `palm`, and the distance to the
    /// human's grip that sets the speed limit (`near` while opening, [`AWAY`] after).
    pub fn step(&mut self, dt: f64, palm: [f64; 3], near: f64) -> ([f64; 3], f64) {
        self.since += dt;
        if self.since < SETTLE_TIME {
            return (self.at, near);
        }
        if self.stage == Stage::Opening {
            self.stage = Stage::Dropping;
        }
        if self.stage == Stage::Dropping {
            let stalled = self.since > SETTLE_TIME + STALL_AFTER
                && self.last_z.is_some_and(|z| z - palm[2] < STALL_DESCENT);
            if palm[2] <= self.at[2] - WITHDRAW_DROP || stalled {
                self.stage = Stage::Backing;
            }
        }
        self.last_z = Some(palm[2]);
        let target = match self.stage {
            Stage::Backing => [palm[0] - BACK_AWAY, palm[1], palm[2]],
            _ => [palm[0], palm[1], self.at[2] - WITHDRAW_DROP - 0.01],
        };
        (target, AWAY)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.02;

    /// Runs an exit on a palm that moves half-way to its target each step, no lower than
    /// `floor`; returns (stage, palm) after every step.
    fn run(floor: f64, steps: usize) -> Vec<(Stage, [f64; 3])> {
        let mut palm = [0.05, 0.01, 0.9];
        let mut exit = Exit::new(palm);
        (0..steps)
            .map(|_| {
                let (target, _) = exit.step(DT, palm, 0.02);
                palm = [0, 1, 2].map(|i| palm[i] + 0.5 * (target[i] - palm[i]));
                palm[2] = palm[2].max(floor);
                (exit.stage(), palm)
            })
            .collect()
    }

    #[test]
    fn opens_still_then_drops_straight_down_then_backs_away() {
        let trace = run(0.0, 40);
        let settle = (SETTLE_TIME / DT).round() as usize - 1;
        for (stage, palm) in &trace[..settle] {
            assert_eq!(*stage, Stage::Opening);
            assert_eq!(*palm, [0.05, 0.01, 0.9]);
        }
        let dropping: Vec<_> = trace.iter().filter(|s| s.0 == Stage::Dropping).collect();
        assert!(!dropping.is_empty());
        for (_, palm) in &dropping {
            assert_eq!((palm[0], palm[1]), (0.05, 0.01), "the drop moved sideways");
            assert!(palm[2] < 0.9);
        }
        let first_back = trace.iter().position(|s| s.0 == Stage::Backing).unwrap();
        assert!(trace[first_back - 1].1[2] <= 0.9 - WITHDRAW_DROP + 1e-9);
        let last = trace.last().unwrap().1;
        assert!(last[0] < 0.05 - 0.05, "did not back away: {last:?}");
        assert!((last[2] - trace[first_back - 1].1[2]).abs() < 0.01);
    }

    #[test]
    fn a_palm_that_cannot_drop_backs_away() {
        // The arm stops 1 cm down: the exit must not keep pushing for the full drop.
        let trace = run(0.89, 40);
        let first_back = trace
            .iter()
            .position(|s| s.0 == Stage::Backing)
            .expect("never backed away");
        let t = (first_back + 1) as f64 * DT;
        assert!(
            t <= SETTLE_TIME + STALL_AFTER + 3.0 * DT,
            "stalled for {t} s"
        );
        assert!(trace.last().unwrap().1[0] < 0.0);
    }

    #[test]
    fn the_speed_limit_is_lifted_only_after_opening() {
        let mut exit = Exit::new([0.0, 0.0, 1.0]);
        assert_eq!(exit.step(DT, [0.0, 0.0, 1.0], 0.02).1, 0.02);
        for _ in 0..10 {
            exit.step(DT, [0.0, 0.0, 1.0], 0.02);
        }
        assert_eq!(exit.step(DT, [0.0, 0.0, 1.0], 0.02).1, AWAY);
    }
}
