//! Reach transport of the wrist: minimum jerk with Fitts-law timing, a lengthened deceleration
//! phase, slight path curvature, lift and tremor.
//!
//! Contract: [`ReachTransport::new`] is a pure function of (participant, start, goal, target
//! width, seed-drawn noise); [`ReachTransport::pos`] and [`ReachTransport::progress`] are pure
//! functions of time.

use rand::Rng;
use rand_distr::{Distribution, Normal};

use super::participant::Participant;
use super::profile::{decel_warp, min_jerk};
use super::tremor::Tremor;
use crate::math::{dist3, lerp3};

/// Fitts' index of difficulty, Shannon form: log2(D / W + 1) (MacKenzie 1992).
pub fn index_of_difficulty(distance: f64, width: f64) -> f64 {
    (distance / width + 1.0).log2()
}

/// The wrist's transport from a start to a goal.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachTransport {
    /// Start position (m).
    pub start: [f64; 3],
    /// Goal position (m).
    pub goal: [f64; 3],
    /// Movement onset (s).
    pub onset: f64,
    /// Movement time (s).
    pub movement_time: f64,
    /// Deceleration skew of the participant.
    pub skew: f64,
    lateral: [f64; 3],
    curvature: f64,
    lift: f64,
    tremor: Tremor,
}

impl ReachTransport {
    /// Draws a reach of `participant` to a target of width `width` (m).
    pub fn new(
        participant: &Participant,
        start: [f64; 3],
        goal: [f64; 3],
        width: f64,
        onset: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let d = dist3(start, goal);
        let id = index_of_difficulty(d, width);
        let noise = Normal::new(0.0, participant.mt_noise.max(1e-9))
            .expect("finite")
            .sample(rng);
        let movement_time = (participant.fitts_a + participant.fitts_b * id) * noise.exp();
        // Lateral direction: horizontal, perpendicular to the reach.
        let (dx, dy) = (goal[0] - start[0], goal[1] - start[1]);
        let h = (dx * dx + dy * dy).sqrt().max(1e-9);
        let lateral = [-dy / h, dx / h, 0.0];
        let curvature = participant.curvature
            * (1.0 + 0.3 * Normal::new(0.0, 1.0).expect("finite").sample(rng));
        Self {
            start,
            goal,
            onset,
            movement_time,
            skew: participant.decel_skew,
            lateral,
            curvature,
            lift: participant.lift,
            tremor: Tremor::draw(participant.tremor, rng),
        }
    }

    /// Path progress s in [0, 1] at time `t` (0 before onset, 1 from contact on).
    pub fn progress(&self, t: f64) -> f64 {
        min_jerk(decel_warp((t - self.onset) / self.movement_time, self.skew))
    }

    /// Wrist position at time `t`.
    pub fn pos(&self, t: f64) -> [f64; 3] {
        let s = self.progress(t);
        let base = lerp3(self.start, self.goal, s);
        let bump = (std::f64::consts::PI * s).sin();
        let d = dist3(self.start, self.goal);
        let tr = self.tremor.at(t);
        [0, 1, 2].map(|i| {
            base[i]
                + self.lateral[i] * self.curvature * d * bump
                + tr[i]
                + if i == 2 { self.lift * bump } else { 0.0 }
        })
    }

    /// Contact time (s): onset plus movement time.
    pub fn contact_time(&self) -> f64 {
        self.onset + self.movement_time
    }
}
