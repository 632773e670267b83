//! The synthetic human: seeded reach, grasp, handover, gaze and walking motion.
//!
//! Contract: every motion model is a pure function of (participant, goal, seed) and returns an
//! analytic motion that can be evaluated at any time, plus ground truth (goal id, phase, time of
//! maximum grip aperture, contact time). The world only plays motions back ([`playback`]); the
//! camera model ([`camera`]) turns them into OpenPose-like observations. Facts and sources:
//! `../shared/notes/human-motion.md`.

pub mod calibration;
pub mod camera;
pub mod gaze;
pub mod grasp;
pub mod hand;
pub mod handover;
pub mod layout;
pub mod level;
pub mod participant;
pub mod profile;
pub mod reach;
pub mod state;
pub mod tremor;
pub mod variation;
pub mod walk;

pub use state::{HandState, Motion};
pub mod dataset;
pub mod detector;
pub mod playback;
