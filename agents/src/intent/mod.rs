//! Telemanipulation intent lookahead ([glove-telemanip], section 2.3): predict the next m values of the
//! intent the robot side estimates from the glove, from its last r values, and so compensate
//! the network delay.
//!
//! Contract: [`data`] generates and reads the datasets (episodes split by operator, windows);
//! [`attention`] and [`lstm`] are the two networks; [`model`] wraps either with the shared
//! normalisation and the weights' save and restore; [`eval`] scores predictors per lookahead on
//! each split beside a hold-last-value baseline; [`config`] holds their shapes and [`infer`]
//! runs a trained network without libtorch (what the predictive policies use). Training runs are `hrigym train intent`
//! ([`crate::intent::learner`]); the delay-compensating policies are
//! [`crate::intent::policy`].

#[cfg(feature = "torch")]
pub mod attention;
pub mod config;
pub mod data;
#[cfg(feature = "torch")]
pub mod eval;
pub mod infer;
#[cfg(feature = "torch")]
pub mod learner;
#[cfg(feature = "torch")]
pub mod lstm;
#[cfg(feature = "torch")]
pub mod model;
pub mod policy;

/// The algorithm's name (`hrigym train intent`).
pub const ALGO: &str = "intent";
