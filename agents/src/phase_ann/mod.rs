//! The ANN phase detector of `[target-pred]`: a classifier of the homing phase of a reach or a
//! walk, with the nearest goal in the direction of movement as its prediction.
//!
//! Contract: [`model::PhaseAnn`] is the predictor (features, network, goal choice); its settings
//! per benchmark are [`model::PhaseAnnConfig::for_benchmark`]; [`learner::PhaseAnnLearner`]
//! trains it as a run (`hrigym train phase-ann`) and [`learner::load_detector`] reads a run's
//! detector for `eval-predictors --checkpoint`.

#[cfg(feature = "torch")]
pub mod learner;
#[cfg(feature = "torch")]
pub mod model;
#[cfg(feature = "torch")]
pub mod source;

/// The algorithm's name (`hrigym train phase-ann`).
pub const ALGO: &str = "phase-ann";
