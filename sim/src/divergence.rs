//! Divergence detection.
//!
//! Contract: [`DivergenceGuard::check`] looks at the state after a step and returns
//! [`SimError::Diverged`] when any `qpos`/`qvel` entry is NaN or infinite, when a speed exceeds
//! the configured bound (an exploding simulation), or when MuJoCo raised an instability warning
//! (bad `qacc`/`qpos`/`qvel`, after which MuJoCo silently resets the data) since the last check.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::traits::ModelType;

use crate::error::{SimError, SimResult};

/// Bounds beyond which the state counts as exploded.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DivergenceLimits {
    /// Largest admissible |qvel| entry (m/s or rad/s).
    pub max_speed: f64,
    /// Largest admissible |qpos| entry (m or rad); positions of free bodies far off the scene.
    pub max_position: f64,
}

impl Default for DivergenceLimits {
    fn default() -> Self {
        Self {
            max_speed: 500.0,
            max_position: 50.0,
        }
    }
}

/// MuJoCo warnings that mean the integration went unstable.
const INSTABILITY_WARNINGS: [MjtWarning; 3] = [
    MjtWarning::mjWARN_BADQACC,
    MjtWarning::mjWARN_BADQPOS,
    MjtWarning::mjWARN_BADQVEL,
];

/// Remembers MuJoCo's warning counters between checks.
#[derive(Debug, Clone, Default)]
pub struct DivergenceGuard {
    /// The limits in force.
    pub limits: DivergenceLimits,
    seen: [i32; INSTABILITY_WARNINGS.len()],
}

impl DivergenceGuard {
    /// A guard with the given limits.
    pub fn new(limits: DivergenceLimits) -> Self {
        Self {
            limits,
            seen: [0; INSTABILITY_WARNINGS.len()],
        }
    }

    /// Forgets the warning counters (after a reset, which clears them in MuJoCo too).
    pub fn rearm<M: ModelType>(&mut self, data: &MjData<M>) {
        for (slot, w) in self.seen.iter_mut().zip(INSTABILITY_WARNINGS) {
            *slot = data.ffi().warning[w as usize].number;
        }
    }

    /// Checks the state; see the module docs.
    pub fn check<M: ModelType>(&mut self, data: &MjData<M>) -> SimResult<()> {
        let time = data.ffi().time;
        for (slot, w) in self.seen.iter_mut().zip(INSTABILITY_WARNINGS) {
            let now = data.ffi().warning[w as usize].number;
            if now > *slot {
                *slot = now;
                return Err(SimError::Diverged {
                    time,
                    reason: format!("MuJoCo warning {w:?} (MuJoCo reset the state)"),
                });
            }
        }
        if let Some(i) = data
            .qpos()
            .iter()
            .position(|v| !v.is_finite() || v.abs() > self.limits.max_position)
        {
            return Err(SimError::Diverged {
                time,
                reason: format!(
                    "qpos[{i}] = {} (bound {})",
                    data.qpos()[i],
                    self.limits.max_position
                ),
            });
        }
        if let Some(i) = data
            .qvel()
            .iter()
            .position(|v| !v.is_finite() || v.abs() > self.limits.max_speed)
        {
            return Err(SimError::Diverged {
                time,
                reason: format!(
                    "qvel[{i}] = {} (bound {})",
                    data.qvel()[i],
                    self.limits.max_speed
                ),
            });
        }
        Ok(())
    }
}
