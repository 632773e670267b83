//! InfoGAIL on the grasp study ([infogail-thesis], sections 3.2, 4.4 and 5): imitate the reaches and
//! recover the object size, the latent code, from a partial reach.
//!
//! Contract: [`data`] reads the preprocessed `.npz` arrays into expert trajectories and fits
//! the input statistics; [`nets`] holds the generator, discriminator, posterior (with its
//! target) and value networks; [`generate`] is the environment (5-frame states, frame
//! differences as actions, episodes from the 0-80 % starts); [`eval`] is the thesis's
//! evaluation (posterior accuracy on expert pairs, size recovery from generated trajectories,
//! per-class precision / recall / F1 and macro averages beside the paper's values) and
//! [`baseline`] the supervised reference on the same pairs; [`plots`] draws the figures and
//! [`reach`] maps a generated reach back to pixels for playing it in the scene. The
//! training itself is [`crate::infogail::learner`] (`hrigym train infogail`).

#[cfg(feature = "torch")]
pub mod baseline;
#[cfg(feature = "torch")]
pub mod bc;
#[cfg(feature = "torch")]
pub mod config;
#[cfg(feature = "torch")]
pub mod data;
#[cfg(feature = "torch")]
pub mod eval;
#[cfg(feature = "torch")]
pub mod generate;
#[cfg(feature = "torch")]
pub mod learner;
#[cfg(feature = "torch")]
pub mod nets;
#[cfg(feature = "torch")]
pub mod plots;
#[cfg(feature = "torch")]
pub mod reach;

/// The algorithm's name (`hrigym train infogail`).
pub const ALGO: &str = "infogail";
