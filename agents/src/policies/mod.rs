//! Observation-only policies: what a policy is to the registry, the baselines, and the handover
//! control they and the algorithms' policies share.
//!
//! Contract: [`entry::PolicyEntry`] describes one policy ([`crate::drivers`] lists and builds
//! every driver of a task: the scripted controllers of the sim registry, the baselines here, the
//! policies each algorithm declares in [`crate::algos::ALGOS`]); [`kalman_handover`] and
//! [`kalman_r2h`] are the `kalman-ca` baseline; [`handover_control`] and [`r2h_exit`] are the
//! palm control and the release/exit logic every handover policy uses. Adding a policy: see
//! `docs/guides/add-a-policy.md`.

pub mod entry;
pub mod handover_control;
pub mod kalman_handover;
pub mod kalman_r2h;
pub mod r2h_exit;
pub mod still;
