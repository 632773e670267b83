//! Handover reach: carry a cube held in a pinch to a handover location in front of the robot,
//! present it, hold it still, and release it on a signal.
//!
//! Contract: [`HandoverMotion::new`] is a pure function of (participant, goal, seed); the release
//! is event-driven, so [`HandoverMotion::release_at`] sets the signal time afterwards (the task
//! calls it when the robot holds the cube). Before the release the aperture equals the cube's
//! edge; after it the hand opens 3.5 cm in 0.35 s, rises 3 cm and withdraws 15 cm toward its start.

use rand::Rng;

use super::layout::HandoverLayout;
use super::participant::Participant;
use super::profile::min_jerk;
use super::reach::ReachTransport;
use super::state::{HandState, Motion};
use super::variation::{ReachVariability, ReachVariation};
use crate::math::lerp3;

/// Ground truth of a handover reach.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HandoverTruth {
    /// Goal index in the layout.
    pub goal: usize,
    /// Movement onset (s).
    pub onset: f64,
    /// Transport time (s).
    pub movement_time: f64,
    /// Arrival at the handover location (s).
    pub arrival: f64,
    /// Release signal time (s), once known.
    pub release: Option<f64>,
}

/// A handover reach.
#[derive(Debug, Clone, PartialEq)]
pub struct HandoverMotion {
    /// The wrist transport to the handover location.
    pub transport: ReachTransport,
    /// Ground truth.
    pub truth: HandoverTruth,
    quat: [f64; 4],
    edge: f64,
    hold: f64,
}

/// Time the hand takes to open after the release signal (s).
pub const RELEASE_DURATION: f64 = 0.35;
/// Time the hand takes to withdraw after opening (s).
pub const WITHDRAW_DURATION: f64 = 0.6;

impl HandoverMotion {
    /// Draws a handover reach of `participant` to goal `goal` holding a cube of edge `edge`.
    pub fn new(
        participant: &Participant,
        layout: &HandoverLayout,
        goal: usize,
        edge: f64,
        onset: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let transport = ReachTransport::new(
            participant,
            layout.start,
            layout.goals[goal],
            layout.tolerance,
            onset,
            rng,
        );
        let truth = HandoverTruth {
            goal,
            onset,
            movement_time: transport.movement_time,
            arrival: transport.contact_time(),
            release: None,
        };
        Self {
            transport,
            truth,
            quat: layout.quat,
            edge,
            hold: layout.hold,
        }
    }

    /// Applies a trial's variation to the transport; the movement time and arrival grow by
    /// what it adds.
    pub fn vary(
        &mut self,
        v: &ReachVariation,
        cfg: &ReachVariability,
        first_aim: Option<[f64; 3]>,
    ) {
        self.transport.vary(v, cfg, first_aim);
        self.truth.movement_time = self.transport.movement_time;
        self.truth.arrival = self.transport.contact_time();
    }

    /// Sets the release signal time.
    pub fn release_at(&mut self, t: f64) {
        self.truth.release = Some(t.max(self.truth.onset));
    }

    /// Cube edge held (m).
    pub fn edge(&self) -> f64 {
        self.edge
    }
}

impl Motion for HandoverMotion {
    fn at(&self, t: f64) -> HandState {
        let mut wrist = self.transport.pos(t);
        let mut aperture = self.edge;
        if let Some(r) = self.truth.release.filter(|r| t > *r) {
            aperture = self.edge + 0.035 * min_jerk((t - r) / RELEASE_DURATION);
            let at = self.transport.pos(r);
            let raised = [
                at[0],
                at[1],
                at[2] + 0.03 * min_jerk((t - r) / RELEASE_DURATION),
            ];
            let w = min_jerk((t - r - RELEASE_DURATION) / WITHDRAW_DURATION);
            let d = crate::math::dist3(self.transport.goal, self.transport.start).max(0.15);
            let back = lerp3(self.transport.goal, self.transport.start, 0.15 / d);
            wrist = lerp3(raised, [back[0], back[1], back[2] + 0.03], w);
        }
        HandState {
            t,
            wrist,
            quat: self.quat,
            aperture,
            phase: ((t - self.truth.onset) / self.truth.movement_time).clamp(0.0, 1.0),
        }
    }

    fn end_time(&self) -> f64 {
        match self.truth.release {
            Some(r) => r + RELEASE_DURATION + WITHDRAW_DURATION,
            None => self.truth.arrival + self.hold,
        }
    }
}
