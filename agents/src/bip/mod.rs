//! Phase-based Bayesian interaction primitives (Campbell and Ben Amor's BIP and its
//! ensemble variant).
//!
//! Contract: a [`Primitive`] describes every degree of freedom (DoF) of an interaction (the
//! human's observed ones and the robot's) as a weighted sum of Gaussian basis functions of one
//! shared phase in [0, 1] ([`basis::Basis`]). It is learned from [`Demo`]s: least-squares
//! (ridge) weights per demonstration, a Gaussian prior over the stacked weights, a phase-velocity
//! prior from the demonstrations' durations and an observation noise per DoF from the fit
//! residuals. Two filters condition it on a partial observation of the human DoFs and share one
//! interface, [`PhaseFilter`]: [`ekf::BipEkf`] (an EKF over [phase, phase velocity, weights]
//! with the basis Jacobian in the observation model) and [`enkf::BipEnkf`] (an ensemble Kalman
//! filter whose members are the demonstrations' weights, with perturbed observations). Both take
//! observations in chunks (each sample at its own time, so its own phase), clip the phase to
//! [0, 1] after every update, and predict every DoF (the unobserved robot DoFs included) at any
//! phase. DoFs a filter does not observe enter no update (the limit of infinite observation
//! noise, the reference's "effectively unobserved"), which is exact and cheaper.
//!
//! Weights are stored DoF-major: weight `k` of DoF `d` is element `d * bases + k`.

pub mod basis;
pub mod demos;
pub mod dofs;
pub mod ekf;
pub mod enkf;
pub mod learner;
pub mod plots;
pub mod policy;
pub mod predictor;
pub mod primitive;

pub use basis::{Basis, BasisConfig};
pub use ekf::BipEkf;
pub use enkf::BipEnkf;
pub use primitive::{Demo, FilterConfig, Primitive};

use nalgebra::DVector;

/// Errors of primitives and filters.
#[derive(Debug, thiserror::Error)]
pub enum BipError {
    /// Demonstrations or a setting are unusable.
    #[error("{what}: {message}")]
    Bad {
        /// What is wrong.
        what: String,
        /// Details.
        message: String,
    },
}

impl BipError {
    /// A bad input.
    pub fn bad(what: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Bad {
            what: what.into(),
            message: message.into(),
        }
    }
}

/// One sample of the observed DoFs: its time (s) and the values of the filter's observed DoFs,
/// in the order of [`Primitive::observed`].
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// Observed values.
    pub y: Vec<f64>,
}

/// Checks a chunk for both filters: `observed` finite values per sample, times non-decreasing.
pub(crate) fn check_chunk(chunk: &[Sample], observed: usize) -> Result<(), BipError> {
    for (i, s) in chunk.iter().enumerate() {
        if s.y.len() != observed || s.y.iter().any(|v| !v.is_finite()) {
            return Err(BipError::bad(
                format!("sample {i}"),
                format!("{:?}: expected {observed} finite observed values", s.y),
            ));
        }
        if !s.t.is_finite() || (i > 0 && s.t < chunk[i - 1].t) {
            return Err(BipError::bad(
                format!("sample {i}"),
                format!(
                    "time {}: expected finite times, none before the previous sample's",
                    s.t
                ),
            ));
        }
    }
    Ok(())
}

/// What both filters do.
pub trait PhaseFilter: Send + std::fmt::Debug {
    /// Starts a new interaction at time `t0` (phase 0, the prior).
    fn reset(&mut self, t0: f64);
    /// Conditions on a chunk of samples (times non-decreasing, not before the filter's time);
    /// the filter's time becomes the last sample's.
    fn update(&mut self, chunk: &[Sample]) -> Result<(), BipError>;
    /// Moves the estimate forward to time `t` without an observation.
    fn advance(&mut self, t: f64);
    /// Phase and phase velocity (1/s) now.
    fn phase(&self) -> (f64, f64);
    /// The mean of the weights.
    fn weights(&self) -> DVector<f64>;
    /// The primitive it filters.
    fn primitive(&self) -> &Primitive;
    /// Every DoF at phase `phase` under the mean weights.
    fn predict(&self, phase: f64) -> Vec<f64> {
        self.primitive().values(&self.weights(), phase)
    }
}
