//! Feature-based Bayesian interaction primitives (FBIP), [target-pred]'s Algorithm "Target
//! Prediction using FBIP": features of the expert dataset, a Gaussian radial basis over them,
//! an EKF over the basis weights, the forecast Phi(t + dt)^T w*, the goal from the forecast.
//!
//! Contract: [`features`] computes the study's four features (distance, velocity,
//! acceleration, jerk) of a sampled trajectory and of the primitive's own trajectory;
//! [`basis`] is the Gaussian basis of time since the onset; [`primitive`] fits the weights of
//! every training demonstration and their prior (pooled, or one per goal); [`ekf`] conditions
//! the weights on observed features; [`predictor`] is the method as an `eval-predictors`
//! predictor. The phase-based primitives (Campbell and Ben Amor's BIP / eBIP) are
//! [`crate::bip`], a different method. Departures from the slides are listed in
//! `docs/algorithms/fbip.md`.

pub mod basis;
pub mod ekf;
pub mod features;
pub mod predictor;
pub mod primitive;

pub use features::Feature;
pub use predictor::{FbipConfig, FbipPredictor};
pub use primitive::{FeaturePrimitive, PrimitiveConfig, Prior, Reach};
