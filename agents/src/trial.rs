//! A trial: one recorded movement as the predictors and the harness see it.
//!
//! Contract: samples are `(t, position)` pairs in time order, every position of one dimension
//! (3 for reaches, 2 for walking); `goal` indexes the candidate goals of its dataset.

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
}
