//! The hand closure's action semantics in the handover tasks: continuous, or a one-shot latch.
//!
//! Contract: with [`ClosureMode::Continuous`] (the default) the closure element of an
//! `ee_delta` action sets the hand along the grasp synergy every step, as
//! [`crate::task::action::ActionMode::apply`] documents. With [`ClosureMode::Latched`] a
//! [`ClosureLatch`] turns it into a single decision per episode: the hand keeps the state it
//! starts in (closed on the cube in r2h, open in h2r) until the closure element first passes
//! [`LATCH_THRESHOLD`] towards the other state (below `-LATCH_THRESHOLD` when it starts closed,
//! above `+LATCH_THRESHOLD` when it starts open); from that step on the hand is commanded fully
//! to the other state, whatever later actions say, until the next reset. The latch reads only
//! the action, so a policy, a scripted controller and a Python client get the same semantics.
//!
//! Why it exists: a release in the continuous mode takes about 0.5 s of a full "open" command
//! (the servos and the grasp assist's closure threshold), which independent per-step
//! exploration noise averages away; with the latch a release is one step's draw, the parametrised
//! (discrete trigger plus continuous motion) action form of manipulation benchmarks' grippers.

/// How the closure element of an `ee_delta` action commands the hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClosureMode {
    /// The closure element sets the hand along the grasp synergy every step, from open (-1) to
    /// closed (1).
    #[default]
    Continuous,
    /// One-shot: the hand keeps its starting state until the closure element first passes
    /// [`LATCH_THRESHOLD`] towards the other state, then holds the other state to the episode's
    /// end.
    Latched,
}

/// How far past 0 the closure element must go to flip the latch.
pub const LATCH_THRESHOLD: f64 = 0.5;

/// One episode's latch state ([`ClosureMode::Latched`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClosureLatch {
    starts_closed: bool,
    flipped: bool,
}

impl ClosureLatch {
    /// A latch for an episode whose hand starts closed (`true`, r2h) or open (`false`, h2r).
    pub fn new(starts_closed: bool) -> Self {
        Self {
            starts_closed,
            flipped: false,
        }
    }

    /// The closure command (1 closed, -1 open) for closure element `a` in [-1, 1], flipping the
    /// latch when `a` passes the threshold towards the other state.
    pub fn command(&mut self, a: f64) -> f64 {
        if !self.flipped {
            self.flipped = if self.starts_closed {
                a < -LATCH_THRESHOLD
            } else {
                a > LATCH_THRESHOLD
            };
        }
        if self.starts_closed != self.flipped {
            1.0
        } else {
            -1.0
        }
    }

    /// Whether the latch has flipped in this episode.
    pub fn flipped(&self) -> bool {
        self.flipped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_latch_opens_once_and_stays_open() {
        let mut l = ClosureLatch::new(true);
        assert_eq!(l.command(0.0), 1.0);
        assert_eq!(l.command(-0.5), 1.0, "the threshold itself does not flip");
        assert!(!l.flipped());
        assert_eq!(l.command(-0.51), -1.0);
        assert_eq!(
            l.command(1.0),
            -1.0,
            "a flipped latch ignores later actions"
        );
        assert!(l.flipped());
    }

    #[test]
    fn an_open_latch_closes_once_and_stays_closed() {
        let mut l = ClosureLatch::new(false);
        assert_eq!(l.command(0.3), -1.0);
        assert_eq!(l.command(-1.0), -1.0);
        assert_eq!(l.command(0.6), 1.0);
        assert_eq!(l.command(-1.0), 1.0);
    }
}
