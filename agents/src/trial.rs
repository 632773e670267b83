//! A trial: one recorded movement as the predictors and the harness see it.
//!
//! Contract: samples are `(t, position)` pairs in time order, every position of one dimension
//! (3 for reaches, 2 for walking); `goal` indexes the candidate goals of its dataset. `gaze` is
//! what an eye tracker reported during the recording (time order, from the recording's start,
//! which may precede the first sample; empty when the dataset has no gaze).

/// One eye-tracker sample: what a robot's tracker reports, never the true fixation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GazeObs {
    /// Time (s), on the samples' clock.
    pub t: f64,
    /// Eye position (m).
    pub eye: [f64; 3],
    /// Unit gaze direction (None during a dropout).
    pub direction: Option<[f64; 3]>,
    /// Tracker confidence in [0, 1] (0 during a dropout).
    pub confidence: f64,
}

/// One trial: timestamped positions and the true goal.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Identifier (file name).
    pub id: String,
    /// Participant index (training and evaluation splits are by participant).
    pub participant: usize,
    /// True goal index.
    pub goal: usize,
    /// (t, position) samples.
    pub samples: Vec<(f64, Vec<f64>)>,
    /// Eye-tracker samples (empty without gaze data).
    pub gaze: Vec<GazeObs>,
}
