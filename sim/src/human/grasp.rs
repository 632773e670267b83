//! Reach-to-grasp: the wrist transport plus the thumb-index aperture.
//!
//! Contract: [`GraspMovement::new`] is a pure function of (participant, start, goal, object size,
//! seed). The aperture opens from the rest aperture to a maximum grip aperture (MGA) that grows
//! linearly with object size (slope ~0.8, a little wider than the object; Smeets & Brenner 1999),
//! reached at 60-75 % of the movement time and later for larger objects (Jeannerod 1984), then
//! closes onto the object at contact. The wrist turns from its start orientation to the grasp
//! orientation with the transport. The recording ends one camera frame before contact.

use rand::Rng;
use rand_distr::{Distribution, Normal};

use super::participant::Participant;
use super::profile::min_jerk;
use super::reach::ReachTransport;
use super::state::{HandState, Motion};
use super::variation::{ReachVariability, ReachVariation};
use crate::math::slerp;

/// Ground truth of one movement.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraspTruth {
    /// Goal index in the layout.
    pub goal: usize,
    /// Object edge (m).
    pub object_size: f64,
    /// Movement onset (s).
    pub onset: f64,
    /// Movement time (s).
    pub movement_time: f64,
    /// Time of maximum grip aperture (s, absolute).
    pub t_mga: f64,
    /// Maximum grip aperture (m).
    pub mga: f64,
    /// Contact time (s, absolute).
    pub contact_time: f64,
    /// Fitts index of difficulty of the reach (bits).
    pub index_of_difficulty: f64,
}

/// One reach-to-grasp movement.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspMovement {
    /// The wrist transport.
    pub transport: ReachTransport,
    /// Ground truth.
    pub truth: GraspTruth,
    /// The trial's departures from the plain transport, once [`GraspMovement::vary`] applied them.
    pub variation: Option<ReachVariation>,
    rest_aperture: f64,
    start_quat: [f64; 4],
    grasp_quat: [f64; 4],
    end: f64,
}

impl GraspMovement {
    /// Draws one movement to `goal` (wrist position at contact) for an object of edge `size`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        participant: &Participant,
        goal_index: usize,
        start: [f64; 3],
        goal: [f64; 3],
        start_quat: [f64; 4],
        grasp_quat: [f64; 4],
        size: f64,
        onset: f64,
        end_before_contact: f64,
        rng: &mut impl Rng,
    ) -> Self {
        let transport = ReachTransport::new(participant, start, goal, size, onset, rng);
        let mt = transport.movement_time;
        let std = Normal::new(0.0, 1.0).expect("finite");
        let mga = participant.mga_slope * size
            + participant.mga_intercept
            + participant.mga_noise * std.sample(rng);
        let mga = mga.max(size + 0.005);
        let frac = (participant.mga_timing
            + participant.mga_timing_per_size * (size - 0.025)
            + 0.015 * std.sample(rng))
        .clamp(0.5, 0.85);
        let truth = GraspTruth {
            goal: goal_index,
            object_size: size,
            onset,
            movement_time: mt,
            t_mga: onset + frac * mt,
            mga,
            contact_time: onset + mt,
            index_of_difficulty: super::reach::index_of_difficulty(
                crate::math::dist3(start, goal),
                size,
            ),
        };
        Self {
            transport,
            truth,
            variation: None,
            rest_aperture: participant.rest_aperture,
            start_quat,
            grasp_quat,
            end: onset + mt - end_before_contact,
        }
    }

    /// Applies a trial's variation to the transport and moves the truth's times with it: the
    /// movement time, contact and the end grow by what the variation adds, and maximum grip
    /// aperture keeps its fraction of the movement time.
    pub fn vary(
        &mut self,
        v: &ReachVariation,
        cfg: &ReachVariability,
        first_aim: Option<[f64; 3]>,
    ) {
        let before = self.transport.movement_time;
        self.transport.vary(v, cfg, first_aim);
        let after = self.transport.movement_time;
        let g = &mut self.truth;
        let frac = (g.t_mga - g.onset) / before;
        g.movement_time = after;
        g.contact_time = g.onset + after;
        g.t_mga = g.onset + frac * after;
        self.end += after - before;
        self.variation = Some(*v);
    }

    /// Thumb-index aperture at time `t`.
    pub fn aperture(&self, t: f64) -> f64 {
        let g = &self.truth;
        if t <= g.onset {
            self.rest_aperture
        } else if t <= g.t_mga {
            self.rest_aperture
                + (g.mga - self.rest_aperture) * min_jerk((t - g.onset) / (g.t_mga - g.onset))
        } else {
            g.mga + (g.object_size - g.mga) * min_jerk((t - g.t_mga) / (g.contact_time - g.t_mga))
        }
    }
}

impl Motion for GraspMovement {
    fn at(&self, t: f64) -> HandState {
        let s = self.transport.progress(t);
        HandState {
            t,
            wrist: self.transport.pos(t),
            quat: slerp(self.start_quat, self.grasp_quat, s),
            aperture: self.aperture(t),
            phase: ((t - self.truth.onset) / self.truth.movement_time).clamp(0.0, 1.0),
        }
    }

    fn end_time(&self) -> f64 {
        self.end
    }
}
