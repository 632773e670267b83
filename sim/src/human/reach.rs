//! Reach transport of the wrist: minimum jerk with Fitts-law timing, a lengthened deceleration
//! phase, slight path curvature, lift and tremor, optionally varied by a trial's
//! [`ReachVariation`] (a goal switch, a hesitation, endpoint scatter, another start).
//!
//! Contract: [`ReachTransport::new`] is a pure function of (participant, start, goal, target
//! width, seed-drawn noise); [`ReachTransport::pos`] and [`ReachTransport::progress`] are pure
//! functions of time.

use rand::Rng;
use rand_distr::{Distribution, Normal};

use super::participant::Participant;
use super::profile::{decel_warp, min_jerk};
use super::tremor::Tremor;
use super::variation::{ReachVariability, ReachVariation};
use crate::math::{dist3, lerp3};

/// Fitts' index of difficulty, Shannon form: log2(D / W + 1) (MacKenzie 1992).
pub fn index_of_difficulty(distance: f64, width: f64) -> f64 {
    (distance / width + 1.0).log2()
}

/// A second minimum-jerk movement added to the first (Flash & Henis 1991).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Correction {
    delta: [f64; 3],
    begin: f64,
    duration: f64,
}

/// A slowed stretch of the primary profile's clock.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pause {
    from: f64,
    width: f64,
    delay: f64,
}

fn add3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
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
    /// Duration of the primary minimum-jerk profile (s): the movement time before a
    /// [`ReachVariation`] lengthened it.
    pub base_time: f64,
    /// Where the primary profile goes: the goal, or the first goal of a switched reach.
    pub aim: [f64; 3],
    /// A switched reach's correction toward the goal.
    correction: Option<Correction>,
    /// A hesitation: the clock of the primary profile slows around it.
    pause: Option<Pause>,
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
            base_time: movement_time,
            aim: goal,
            correction: None,
            pause: None,
            lateral,
            curvature,
            lift: participant.lift,
            tremor: Tremor::draw(participant.tremor, rng),
        }
    }

    /// Applies one trial's variation (drawn by [`ReachVariability::draw`]); `first_aim` is the
    /// wrist position the first goal of a switch would be reached at. The movement time grows by
    /// the hesitation's lost time and a switch's extension.
    pub fn vary(
        &mut self,
        v: &ReachVariation,
        cfg: &ReachVariability,
        first_aim: Option<[f64; 3]>,
    ) {
        self.start = add3(self.start, v.start);
        self.goal = add3(self.goal, v.endpoint);
        self.aim = self.goal;
        if let Some(h) = v.hesitation {
            let width = cfg.hesitation_width;
            // The clock's rate is 1 - (delay / width) min_jerk_rate, lowest (1 - depth) at the
            // window's centre where min_jerk_rate peaks at 1.875.
            let delay = cfg.hesitation_depth * width / 1.875;
            self.pause = Some(Pause {
                from: self.onset + h.at_fraction * self.base_time - 0.5 * width,
                width,
                delay,
            });
            self.movement_time += delay;
        }
        if let (Some(s), Some(first)) = (v.switch, first_aim) {
            self.aim = add3(first, v.endpoint);
            let begin = self.onset + s.at_fraction * self.base_time + cfg.switch_latency;
            let end = (self.onset + self.movement_time + cfg.switch_extension).max(begin + 0.2);
            self.correction = Some(Correction {
                delta: [0, 1, 2].map(|i| self.goal[i] - self.aim[i]),
                begin,
                duration: end - begin,
            });
            self.movement_time = end - self.onset;
        }
        let (dx, dy) = (self.aim[0] - self.start[0], self.aim[1] - self.start[1]);
        let h = (dx * dx + dy * dy).sqrt().max(1e-9);
        self.lateral = [-dy / h, dx / h, 0.0];
    }

    /// Path progress s in [0, 1] of the primary profile at time `t` (0 before onset, 1 from its
    /// end on; without a variation its end is contact).
    pub fn progress(&self, t: f64) -> f64 {
        let elapsed = match &self.pause {
            None => t - self.onset,
            Some(p) => t - self.onset - p.delay * min_jerk((t - p.from) / p.width),
        };
        min_jerk(decel_warp(elapsed / self.base_time, self.skew))
    }

    /// Wrist position at time `t`.
    pub fn pos(&self, t: f64) -> [f64; 3] {
        let s = self.progress(t);
        let base = lerp3(self.start, self.aim, s);
        let bump = (std::f64::consts::PI * s).sin();
        let d = dist3(self.start, self.aim);
        let tr = self.tremor.at(t);
        let p = [0, 1, 2].map(|i| {
            base[i]
                + self.lateral[i] * self.curvature * d * bump
                + tr[i]
                + if i == 2 { self.lift * bump } else { 0.0 }
        });
        match &self.correction {
            None => p,
            Some(c) => {
                let k = min_jerk((t - c.begin) / c.duration);
                [0, 1, 2].map(|i| p[i] + c.delta[i] * k)
            }
        }
    }

    /// Whether a switch redirected this reach.
    pub fn switched(&self) -> bool {
        self.correction.is_some()
    }

    /// Contact time (s): onset plus movement time.
    pub fn contact_time(&self) -> f64 {
        self.onset + self.movement_time
    }
}
