//! Settings of a telemanipulation intent dataset and the split of its operators.
//!
//! Contract: [`IntentDataConfig`] loads from TOML with unknown fields refused, every field
//! documented and defaulted, and is checked whole before anything is written; [`Split`] names the
//! part of the data an operator belongs to (by index: train, validation, test).

use std::path::Path;

use hrigym_sim::human::level::{Level, Leveled};
use hrigym_sim::task::telemanip::TelemanipConfig;

use crate::grasp_data::DataError;

/// Settings of a telemanipulation intent dataset (TOML; every field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntentDataConfig {
    /// Difficulty level of the operators: the defaults of `task` are the task's at this level
    /// (`task.level` must agree).
    pub level: Level,
    /// Operators (people) in the dataset.
    pub operators: usize,
    /// Episodes per operator.
    pub episodes: usize,
    /// Master seed: the operator pool (`operator_seed`) and every episode's seed.
    pub seed: u64,
    /// Share of the operators (by index, first) that train.
    pub train_share: f64,
    /// Share of the operators (next by index) that validate; the rest test.
    pub validation_share: f64,
    /// Samples a predictor sees ([glove-telemanip]: r = 20).
    pub window: usize,
    /// Future samples a window's targets hold ([glove-telemanip]: m up to 20).
    pub lookahead: usize,
    /// Control period (s): the env's step (`frame_skip` 10 x 2 ms).
    pub dt: f64,
    /// Longest episode (s): the env's time limit.
    pub time_limit: f64,
    /// The task's settings (operator model, network); its operator-pool fields are set by the
    /// generator.
    pub task: TelemanipConfig,
}

/// The most control steps (all episodes together) one dataset may hold: the generator keeps every
/// episode in memory until it is written, so this bounds both memory and disk.
pub const MAX_STEPS: u64 = 4_000_000;

/// Disk bytes per control step (episode CSV and training windows), measured on the default
/// dataset (20 MB for 40548 steps) and rounded up.
pub const BYTES_PER_STEP: u64 = 600;

/// Longest episode time limit (s).
pub const MAX_TIME_LIMIT: f64 = 600.0;

impl Default for IntentDataConfig {
    fn default() -> Self {
        Self {
            level: Level::Easy,
            operators: 10,
            episodes: 20,
            seed: 0,
            train_share: 0.6,
            validation_share: 0.2,
            window: 20,
            lookahead: 20,
            dt: 0.02,
            time_limit: 8.0,
            task: TelemanipConfig::default(),
        }
    }
}

/// Which part of the data an operator belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Split {
    /// Training operators.
    Train,
    /// Validation operators (early stopping, model choice).
    Validation,
    /// Test operators (reported only).
    Test,
}

impl Split {
    /// All splits, in file order.
    pub const ALL: [Split; 3] = [Split::Train, Split::Validation, Split::Test];

    /// Name in files.
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Validation => "validation",
            Split::Test => "test",
        }
    }

    pub(crate) fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|x| x.name() == s)
    }
}

impl Leveled for IntentDataConfig {
    /// The task's operators at `level`.
    fn at_level(level: Level) -> Self {
        Self {
            level,
            task: TelemanipConfig::at_level(level),
            ..Self::default()
        }
    }
    fn level(&self) -> Level {
        self.level
    }
}

impl IntentDataConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), DataError> {
        let bad = |field: &str, msg: String| Err(DataError::path(Path::new(field), msg));
        if self.task.level != self.level {
            return bad(
                "task.level",
                format!(
                    "{} contradicts level = {}",
                    self.task.level.name(),
                    self.level.name()
                ),
            );
        }
        if self.operators < 3 {
            return bad(
                "operators",
                format!(
                    "{}: expected at least 3 (train, validation, test)",
                    self.operators
                ),
            );
        }
        if self.episodes == 0 {
            return bad("episodes", "0: expected at least 1".into());
        }
        for (f, v) in [
            ("train_share", self.train_share),
            ("validation_share", self.validation_share),
        ] {
            if !(0.0..1.0).contains(&v) {
                return bad(f, format!("{v}: expected 0 <= share < 1"));
            }
        }
        if self.train_share + self.validation_share >= 1.0 {
            return bad(
                "validation_share",
                format!(
                    "train_share + validation_share = {}: expected below 1 (test needs operators)",
                    self.train_share + self.validation_share
                ),
            );
        }
        if self.window == 0 || self.window > 200 {
            return bad("window", format!("{}: expected 1..200", self.window));
        }
        if self.lookahead == 0 || self.lookahead > 100 {
            return bad("lookahead", format!("{}: expected 1..100", self.lookahead));
        }
        if !(1e-3..=0.5).contains(&self.dt) {
            return bad("dt", format!("{} s: expected 0.001..0.5", self.dt));
        }
        if !(self.time_limit > 0.0 && self.time_limit.is_finite()) {
            return bad(
                "time_limit",
                format!("{}: expected a positive time", self.time_limit),
            );
        }
        if self.time_limit > MAX_TIME_LIMIT {
            return bad(
                "time_limit",
                format!("{} s: expected at most {MAX_TIME_LIMIT} s", self.time_limit),
            );
        }
        let rows = (self.time_limit / self.dt).round() as usize;
        let steps = (self.operators as u64)
            .checked_mul(self.episodes as u64)
            .and_then(|e| e.checked_mul(rows as u64))
            .filter(|s| *s <= MAX_STEPS);
        if steps.is_none() {
            return bad(
                "episodes",
                format!(
                    "{} operators x {} episodes x {rows} steps is more than {MAX_STEPS} steps \
                     (about {:.1} GB of memory and disk)",
                    self.operators,
                    self.episodes,
                    (MAX_STEPS * BYTES_PER_STEP) as f64 / 1e9
                ),
            );
        }
        if rows < self.window + self.lookahead + 1 {
            return bad(
                "time_limit",
                format!(
                    "{} s holds {rows} steps: fewer than window + lookahead + 1",
                    self.time_limit
                ),
            );
        }
        self.task
            .validate()
            .map_err(|e| DataError::path(Path::new("task"), e.to_string()))
    }

    /// The split of operator `k`.
    pub fn split_of(&self, k: usize) -> Split {
        let n = self.operators;
        let train = ((self.train_share * n as f64).round() as usize).clamp(1, n - 2);
        let val = ((self.validation_share * n as f64).round() as usize).clamp(1, n - 1 - train);
        if k < train {
            Split::Train
        } else if k < train + val {
            Split::Validation
        } else {
            Split::Test
        }
    }

    /// The task config that replays operator `k`'s episodes.
    pub fn task_for(&self, k: usize) -> TelemanipConfig {
        let mut t = self.task.clone();
        t.operators = self.operators;
        t.operator_seed = self.seed;
        t.only_operator = Some(k);
        t
    }
}
