//! Telemanipulation intent lookahead (seed 002, section 2.3): predict the next m values of the
//! intent the robot side estimates from the glove, from its last r values, and so compensate
//! the network delay.
//!
//! Contract: [`data`] generates and reads the datasets (episodes split by operator, windows);
//! [`attention`] and [`lstm`] are the two networks; [`model`] wraps either with the shared
//! normalisation and the weights' save and restore; [`eval`] scores predictors per lookahead on
//! each split beside a hold-last-value baseline. Training runs are `hrigym train intent`
//! ([`crate::learn::intent`]); the delay-compensating policies are
//! [`crate::policies::predictive_intent`].

pub mod attention;
pub mod data;
pub mod eval;
pub mod lstm;
pub mod model;
