//! Settings of the handover tasks.
//!
//! Contract: [`HandoverConfig`] loads from TOML or JSON with unknown fields refused; every field
//! has a documented default; [`HandoverConfig::validate`] checks ranges and names the field.

use crate::check::Shown;
use crate::error::{SimResult, bad_input};
use crate::human::layout::HandoverLayout;
use crate::human::level::{Level, Leveled, study_population, study_reach};
use crate::human::participant::Population;
use crate::human::variation::ReachVariability;
use crate::physics::Physics;
use crate::task::action::ActionMode;
use crate::task::handover::latch::ClosureMode;

/// Settings of the handover tasks (TOML-loadable; each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HandoverConfig {
    /// How actions command the robot.
    pub action_mode: ActionMode,
    /// How the closure element of an `ee_delta` action commands the hand: `continuous`
    /// (default: every step) or `latched` (one release or grasp per episode,
    /// [`ClosureMode::Latched`]).
    pub closure: ClosureMode,
    /// Append ground truth (hold point, handover point, phase) to the observation.
    pub privileged: bool,
    /// Difficulty level of the human: picks the defaults of `population` and `reach`
    /// ([`crate::human::level`]); a field the config sets overrides its level's default.
    pub level: Level,
    /// How the human's reaches depart from the plain transport (all off at `easy`).
    pub reach: ReachVariability,
    /// Cubes that may be handed over (0 small, 1 medium, 2 large).
    pub cubes: Vec<usize>,
    /// Difficulty: uniform jitter (m, per axis) of the handover location around the layout's.
    pub goal_jitter: f64,
    /// Participants drawn from (indices 0..participants of the population).
    pub participants: usize,
    /// Seed of the participant population.
    pub population_seed: u64,
    /// The population of participants.
    pub population: Population,
    /// Start and handover locations.
    pub layout: HandoverLayout,
    /// Earliest and latest movement onset (s).
    pub onset: [f64; 2],
    /// Robot-human contact force that counts as a failure (N).
    pub contact_force_limit: f64,
    /// How long the robot must touch the cube before the human lets go (s).
    pub release_hold_time: f64,
    /// Distance between cube and human grip that counts as clear (m).
    pub clear_distance: f64,
    /// How close the cube must be to the human's grip for the human to take it (m).
    pub grasp_tolerance: f64,
    /// Keypoint pixel noise of the camera observation (px).
    pub keypoint_noise: f64,
    /// The step reward: the handover's staged progress (default), potential-based shaping of
    /// the sparse outcome by it, or the distance reward of the first releases.
    pub reward: HandoverReward,
    /// Discount the shaping's potential difference assumes (`shaped` only): set it to the
    /// learner's discount (PPO's and TRPO's default 0.99) and the shaped task has the optimal
    /// policies of the sparse one.
    pub shaping_discount: f64,
    /// How the scene is simulated ([`Physics`]): `default` (the scene as written) or `fast`.
    pub physics: Physics,
}

/// How a handover step is rewarded. Both dense variants are built on the handover's progress
/// `P` ([`crate::task::handover::Handover::progress`], 0 to 5): the cube's closeness to where it
/// must go, then the receiver's hold, the giver letting go and clearing the cube.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HandoverReward {
    /// `P` every step, +10 on success plus the largest `P` (5) for every step left to the time
    /// limit (finishing never earns less than lingering in a good state), -10 on failure: the
    /// staged dense reward of manipulation benchmarks.
    #[default]
    Staged,
    /// Potential-based shaping of the sparse outcome (Ng, Harada and Russell 1999): +10 on
    /// success, -10 on failure, plus `shaping_discount * P(next) - P(now)` with `P` = 0 in a
    /// terminal state, so a discounted return is the sparse return minus the first state's
    /// `P` and the optimal policies are the sparse task's.
    Shaped,
    /// exp(-(d / 0.1)^2) for the distance d of the cube to where it must go, +1 while the
    /// receiver holds it, +10 on success, -10 on failure. A robot that holds the cube jointly
    /// with the human until the time limit earns more than one that completes the handover; kept
    /// to reproduce the results measured with it.
    Distance,
}

impl Default for HandoverConfig {
    fn default() -> Self {
        Self {
            action_mode: ActionMode::default(),
            closure: ClosureMode::default(),
            privileged: false,
            cubes: vec![0, 1, 2],
            goal_jitter: 0.03,
            participants: 8,
            population_seed: 0,
            population: Population::default(),
            level: Level::Easy,
            reach: ReachVariability::default(),
            layout: HandoverLayout::default(),
            onset: [0.2, 0.6],
            contact_force_limit: 15.0,
            release_hold_time: 0.1,
            clear_distance: 0.05,
            grasp_tolerance: 0.03,
            keypoint_noise: 2.0,
            reward: HandoverReward::default(),
            shaping_discount: 0.99,
            physics: Physics::Default,
        }
    }
}

impl Leveled for HandoverConfig {
    /// At `study` the human is the study level's population, and its reaches switch goal,
    /// hesitate and scatter as the study level's datasets do.
    fn at_level(level: Level) -> Self {
        let mut c = Self {
            level,
            ..Self::default()
        };
        if level == Level::Study {
            c.population = study_population();
            c.reach = study_reach();
        }
        c
    }
    fn level(&self) -> Level {
        self.level
    }
}

impl HandoverConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> SimResult<()> {
        if self.cubes.is_empty() || self.cubes.iter().any(|&c| c > 2) {
            return bad_input(
                "cubes",
                format!("{:?}: expected a non-empty list of 0, 1, 2", self.cubes),
            );
        }
        if !(0.0..=0.2).contains(&self.goal_jitter) {
            return bad_input(
                "goal_jitter",
                format!("{} m: expected 0..0.2", Shown(self.goal_jitter)),
            );
        }
        if self.closure == ClosureMode::Latched
            && !matches!(self.action_mode, ActionMode::EeDelta { .. })
        {
            return bad_input(
                "closure",
                "latched applies to action_mode ee_delta (the hand's closure element)",
            );
        }
        self.action_mode.validate()?;
        self.population.validate()?;
        self.reach.validate()?;
        if self.participants == 0 {
            return bad_input("participants", "expected at least 1");
        }
        if self.layout.goals.is_empty() {
            return bad_input("layout.goals", "expected at least one handover location");
        }
        if !(self.onset[0] >= 0.0 && self.onset[1] >= self.onset[0] && self.onset[1] <= 60.0) {
            return bad_input(
                "onset",
                format!("{:?} s: expected 0 <= earliest <= latest <= 60", self.onset),
            );
        }
        if self.contact_force_limit.is_nan() || self.contact_force_limit <= 0.0 {
            return bad_input(
                "contact_force_limit",
                format!(
                    "{}: expected a positive force",
                    Shown(self.contact_force_limit)
                ),
            );
        }
        if !(self.shaping_discount > 0.0 && self.shaping_discount <= 1.0) {
            return bad_input(
                "shaping_discount",
                format!(
                    "{}: expected a discount in (0, 1]",
                    Shown(self.shaping_discount)
                ),
            );
        }
        Ok(())
    }
}
