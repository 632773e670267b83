//! Behaviour cloning before InfoGAIL: the folds' results and the fold whose generator InfoGAIL
//! starts from.
//!
//! Contract: a [`FoldResult`] holds one fold's training and validation MSE per epoch;
//! [`chosen_fold`] is the fold with the lowest final validation MSE (`[infogail-thesis]`
//! table 4.5), 0 before any fold ran.

/// One BC fold's result.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FoldResult {
    /// Fold (1-based).
    pub fold: usize,
    /// Training MSE per epoch.
    pub train: Vec<f64>,
    /// Validation MSE per epoch.
    pub val: Vec<f64>,
}

/// The fold with the lowest final validation MSE (0 before any).
pub fn chosen_fold(folds: &[FoldResult]) -> usize {
    folds
        .iter()
        .min_by(|a, b| {
            let (x, y) = (a.val.last(), b.val.last());
            x.partial_cmp(&y).unwrap_or(std::cmp::Ordering::Equal)
        })
        .map(|f| f.fold)
        .unwrap_or(0)
}
