//! Inverse reinforcement learning of reaches ([target-pred]'s SMEIRL and MEDIRL): a grid MDP of the
//! reach workspace, features per cell and goal, maximum-entropy planning in log space, rewards
//! learned from the training participants' demonstrations, goal inference by Bayes over goals
//! (uniform or gaze prior) and forecasts by rolling the learned policies forward.
//!
//! Contract: [`grid`] is the MDP, [`features`] the state features, [`demos`] the demonstrations
//! as cell paths, [`soft_vi`] soft value iteration and the forward pass, [`medirl`] and
//! [`smeirl`] the two reward learners, [`model`] the per-goal policies of a learned reward,
//! [`gaze_prior`] p(G | gaze so far), [`predictor`] the [`crate::predict::Predictor`] that
//! `eval-predictors` scores. Everything is deterministic: the only random draws (SMEIRL's sampled
//! trajectories, network initialisation) come from seeded generators.

pub mod demos;
pub mod features;
pub mod gaze_prior;
pub mod grid;
#[cfg(feature = "torch")]
pub mod maps;
#[cfg(feature = "torch")]
pub mod medirl;
#[cfg(feature = "torch")]
pub mod medirl_run;
pub mod model;
#[cfg(feature = "torch")]
pub mod overlay;
pub mod predictor;
#[cfg(feature = "torch")]
pub mod runs;
#[cfg(feature = "torch")]
pub mod smeirl;
#[cfg(feature = "torch")]
pub mod smeirl_run;
pub mod soft_vi;
#[cfg(feature = "torch")]
pub mod source;

/// MEDIRL's name (`hrigym train medirl`).
pub const MEDIRL: &str = "medirl";
/// SMEIRL's name (`hrigym train smeirl`).
pub const SMEIRL: &str = "smeirl";

/// Errors of the IRL code.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IrlError {
    /// A setting or input is wrong.
    #[error("{what}: {message}")]
    Bad {
        /// Which setting or input.
        what: String,
        /// What is wrong.
        message: String,
    },
    /// An iteration did not converge.
    #[error("{what} did not converge in {steps} steps (residual {residual:e})")]
    NotConverged {
        /// Which iteration.
        what: String,
        /// Steps taken.
        steps: usize,
        /// Last residual.
        residual: f64,
    },
}

impl IrlError {
    /// A bad setting or input.
    pub fn bad(what: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Bad {
            what: what.into(),
            message: message.into(),
        }
    }
}
