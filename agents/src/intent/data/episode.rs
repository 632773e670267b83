//! A recorded episode of the robot side's view of the intent, and a dataset read back.

use std::path::PathBuf;

use crate::intent::data::config::{IntentDataConfig, Split};

/// One recorded episode.
#[derive(Debug, Clone, PartialEq)]
pub struct IntentEpisode {
    /// Index in the dataset.
    pub index: usize,
    /// Operator index.
    pub operator: usize,
    /// The operator's split.
    pub split: Split,
    /// The env seed that replays it.
    pub seed: u64,
    /// The received estimate per row (rad).
    pub estimate: Vec<f64>,
    /// Age of the newest packet per row (s).
    pub age: Vec<f64>,
    /// The true intent per row (rad; ground truth).
    pub intent: Vec<f64>,
    /// The estimate from the undelayed glove per row (rad; ground truth).
    pub estimate_now: Vec<f64>,
    /// A newer packet arrived at this row.
    pub new_packet: Vec<bool>,
    /// Packets sent and lost so far, per row.
    pub packets: Vec<(u64, u64)>,
    /// The operator's tempo factor.
    pub tempo: f64,
    /// End of the last rotation (s).
    pub plan_end: f64,
}

/// A dataset folder read back.
#[derive(Debug, Clone)]
pub struct IntentDataset {
    /// The folder.
    pub dir: PathBuf,
    /// How it was made.
    pub config: IntentDataConfig,
    /// Every episode, in order.
    pub episodes: Vec<IntentEpisode>,
}

impl IntentDataset {
    /// The episodes of `split`.
    pub fn split(&self, split: Split) -> Vec<&IntentEpisode> {
        self.episodes.iter().filter(|e| e.split == split).collect()
    }
}

/// What [`crate::intent::data::generate`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct GenerateSummary {
    /// Episodes.
    pub episodes: usize,
    /// Rows over all episodes.
    pub rows: usize,
    /// Complete windows per split (train, validation, test).
    pub windows: [usize; 3],
}
