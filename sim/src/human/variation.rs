//! Trial-level departures of a reach from the plain minimum-jerk transport: mid-reach goal
//! switches, hesitations, endpoint scatter and a varied start posture.
//!
//! Contract: [`ReachVariability`] is a config section whose defaults are all off (the `easy`
//! level); [`ReachVariability::draw`] turns it into one trial's [`ReachVariation`] from the
//! generator passed in, and [`super::reach::ReachTransport::vary`] applies it. A switch follows
//! Flash & Henis (1991): the corrected movement is the original minimum-jerk reach plus a second
//! one from the first goal to the new goal, starting a correction latency after the switch is
//! perceived, which lengthens the movement. A hesitation slows the movement's clock around one
//! moment so the speed dips to `1 - hesitation_depth` of its value there; the movement lasts the
//! lost time longer. Sources of each default of the `study` level: [`super::level`].

use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::error::SimResult;

/// How reaches of a dataset depart from the plain transport (all off by default).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReachVariability {
    /// Share of reaches that start toward another goal and switch mid-reach (0 to below 1).
    pub switch_probability: f64,
    /// Earliest moment the switch is perceived, as a fraction of the first reach's movement time.
    pub switch_earliest: f64,
    /// Latest moment the switch is perceived (fraction of movement time).
    pub switch_latest: f64,
    /// Delay from perceiving the switch to the start of the correction (s).
    pub switch_latency: f64,
    /// How much longer a switched reach lasts than the first reach would have (s).
    pub switch_extension: f64,
    /// Share of reaches with a hesitation (0 to below 1).
    pub hesitation_probability: f64,
    /// Depth of the speed dip at the hesitation's centre (0 = none, 1 = a full stop; at most 0.95).
    pub hesitation_depth: f64,
    /// Duration of the hesitation window (s).
    pub hesitation_width: f64,
    /// Standard deviation of the wrist's endpoint across the movement direction (m, horizontal).
    pub endpoint_sd_across: f64,
    /// Standard deviation of the wrist's endpoint along the movement direction (m).
    pub endpoint_sd_along: f64,
    /// Standard deviation of the start position per axis (m): the resting posture varies.
    pub start_sd: f64,
}

impl Default for ReachVariability {
    fn default() -> Self {
        Self {
            switch_probability: 0.0,
            switch_earliest: 0.1,
            switch_latest: 0.4,
            switch_latency: 0.12,
            switch_extension: 0.07,
            hesitation_probability: 0.0,
            hesitation_depth: 0.8,
            hesitation_width: 0.25,
            endpoint_sd_across: 0.0,
            endpoint_sd_along: 0.0,
            start_sd: 0.0,
        }
    }
}

/// A mid-reach goal switch as drawn.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Switch {
    /// The goal the reach started toward.
    pub first_goal: usize,
    /// When the switch is perceived, as a fraction of the first reach's movement time.
    pub at_fraction: f64,
}

/// A hesitation as drawn.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Hesitation {
    /// Centre of the hesitation as a fraction of the movement time.
    pub at_fraction: f64,
}

/// One trial's departures from the plain transport.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, Default)]
pub struct ReachVariation {
    /// The goal switch, if any.
    pub switch: Option<Switch>,
    /// The hesitation, if any.
    pub hesitation: Option<Hesitation>,
    /// Endpoint offset (m, world frame).
    pub endpoint: [f64; 3],
    /// Start offset (m, world frame).
    pub start: [f64; 3],
}

impl ReachVariability {
    /// Whether any departure is switched on: an inactive section draws nothing, so datasets
    /// without it are unchanged by its existence.
    pub fn is_active(&self) -> bool {
        self.switch_probability > 0.0
            || self.hesitation_probability > 0.0
            || self.endpoint_sd_across > 0.0
            || self.endpoint_sd_along > 0.0
            || self.start_sd > 0.0
    }

    /// Ranges of every field; errors name the field under `prefix` (e.g. `reach`).
    pub fn validate(&self) -> SimResult<()> {
        use crate::check::{in_range, probability_below_one};
        probability_below_one("reach.switch_probability", self.switch_probability)?;
        in_range("reach.switch_earliest", self.switch_earliest, 0.0, 0.9)?;
        in_range(
            "reach.switch_latest",
            self.switch_latest,
            self.switch_earliest,
            0.9,
        )?;
        in_range("reach.switch_latency", self.switch_latency, 0.0, 1.0)?;
        in_range("reach.switch_extension", self.switch_extension, 0.0, 2.0)?;
        probability_below_one("reach.hesitation_probability", self.hesitation_probability)?;
        in_range("reach.hesitation_depth", self.hesitation_depth, 0.0, 0.95)?;
        in_range("reach.hesitation_width", self.hesitation_width, 0.01, 2.0)?;
        in_range(
            "reach.endpoint_sd_across",
            self.endpoint_sd_across,
            0.0,
            0.1,
        )?;
        in_range("reach.endpoint_sd_along", self.endpoint_sd_along, 0.0, 0.1)?;
        in_range("reach.start_sd", self.start_sd, 0.0, 0.2)
    }

    /// Draws one trial's variation of a reach from `start` to goal `goal` of `goals` (2-D or
    /// 3-D positions; the first goal of a switch is one of the two goals nearest the true one,
    /// since changes of mind are between targets that are easy to confuse).
    pub fn draw(
        &self,
        start: [f64; 3],
        goals: &[[f64; 3]],
        goal: usize,
        rng: &mut impl Rng,
    ) -> ReachVariation {
        let std = Normal::new(0.0, 1.0).expect("finite");
        // Every draw is made whatever the probabilities, so one setting does not shift another's.
        let (u_switch, u_at, u_pick) = (rng.random::<f64>(), rng.random::<f64>(), rng.random());
        let (u_hes, u_hes_at) = (rng.random::<f64>(), rng.random::<f64>());
        let e = [std.sample(rng), std.sample(rng)];
        let s = [std.sample(rng), std.sample(rng), std.sample(rng)];
        let switch = (u_switch < self.switch_probability && goals.len() > 1).then(|| {
            let mut others: Vec<(f64, usize)> = (0..goals.len())
                .filter(|g| *g != goal)
                .map(|g| (crate::math::dist3(goals[g], goals[goal]), g))
                .collect();
            others.sort_by(|a, b| a.0.total_cmp(&b.0));
            let pick: bool = u_pick;
            let first_goal = others[usize::from(pick && others.len() > 1)].1;
            Switch {
                first_goal,
                at_fraction: self.switch_earliest
                    + (self.switch_latest - self.switch_earliest) * u_at,
            }
        });
        let hesitation = (u_hes < self.hesitation_probability).then_some(Hesitation {
            at_fraction: 0.3 + 0.4 * u_hes_at,
        });
        let g = goals[goal];
        let (dx, dy) = (g[0] - start[0], g[1] - start[1]);
        let h = (dx * dx + dy * dy).sqrt().max(1e-9);
        let (along, across) = ([dx / h, dy / h], [-dy / h, dx / h]);
        let (a, c) = (
            self.endpoint_sd_along * e[0],
            self.endpoint_sd_across * e[1],
        );
        ReachVariation {
            switch,
            hesitation,
            endpoint: [
                a * along[0] + c * across[0],
                a * along[1] + c * across[1],
                0.0,
            ],
            start: s.map(|v| self.start_sd * v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn an_inactive_section_draws_no_departure() {
        let v = ReachVariability::default();
        assert!(!v.is_active());
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let goals = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]];
        let d = v.draw([0.5, 0.0, 0.0], &goals, 0, &mut rng);
        assert_eq!(d, ReachVariation::default());
    }

    #[test]
    fn switches_go_to_a_near_goal_at_their_rate() {
        let v = ReachVariability {
            switch_probability: 0.2,
            ..Default::default()
        };
        let goals = [
            [0.0, 0.0, 0.0],
            [0.1, 0.0, 0.0],
            [0.0, 0.12, 0.0],
            [0.5, 0.5, 0.0],
        ];
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 2000;
        let mut switched = 0;
        for _ in 0..n {
            if let Some(s) = v.draw([0.6, 0.0, 0.0], &goals, 0, &mut rng).switch {
                switched += 1;
                assert!(s.first_goal == 1 || s.first_goal == 2, "{s:?}");
                assert!((0.1..=0.4).contains(&s.at_fraction));
            }
        }
        // Binomial 95 % interval of 2000 draws at p = 0.2: +- 1.96 sqrt(p (1 - p) / n) = 0.0175.
        let share = switched as f64 / n as f64;
        assert!((share - 0.2).abs() < 0.0175, "share {share}");
    }

    #[test]
    fn endpoint_scatter_has_its_sd_along_and_across() {
        let v = ReachVariability {
            endpoint_sd_along: 0.009,
            endpoint_sd_across: 0.006,
            ..Default::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let goals = [[0.0, 0.0, 0.0]];
        // Movement along -x: along = x, across = y.
        let n = 4000;
        let (mut sx, mut sy) = (0.0, 0.0);
        for _ in 0..n {
            let e = v.draw([0.5, 0.0, 0.0], &goals, 0, &mut rng).endpoint;
            sx += e[0] * e[0];
            sy += e[1] * e[1];
        }
        let (sdx, sdy) = ((sx / n as f64).sqrt(), (sy / n as f64).sqrt());
        // The SD of a sample SD of 4000 normals is sd / sqrt(2 n) = 1.1 % of sd; 5 % is > 4 sigma.
        assert!((sdx / 0.009 - 1.0).abs() < 0.05, "along {sdx}");
        assert!((sdy / 0.006 - 1.0).abs() < 0.05, "across {sdy}");
    }
}
