//! FBIP for the handover tasks: what of the observation becomes a primitive's DoFs, and how the
//! demonstrations are collected.
//!
//! Contract: [`dofs::DofLayout`] maps one observation of a non-privileged handover env to the
//! joint human-robot DoFs (the human's from what a robot's sensors see, the robot's palm from
//! its proprioception) and is used identically when demonstrations are recorded and when a
//! policy runs, so no ground truth can enter at run time. [`demos::collect`] runs the
//! privileged `oracle` controller for one seeded episode and keeps, from the detected onset of
//! the human's movement to its end, the samples of a successful episode; ground truth decides
//! only where a demonstration ends.

pub mod demos;
pub mod dofs;
