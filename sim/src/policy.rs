//! What drives an environment: policies that see only the observation, and the scripted
//! controllers that read ground truth, labelled as such.
//!
//! Contract: a [`Policy`] sees exactly what a Gymnasium agent sees: the observation vector of an
//! env built with `privileged = false` (its layout is [`crate::env::Env::observation_layout`]),
//! and `reset(seed)` at the start of every episode. It writes an action in [-1, 1] of the
//! env's action length. Policies built on learned predictors live in `hrigym-agents` and
//! implement this trait; `hrigym-sim` never depends on them. A [`Driver`] is either such a
//! policy or a privileged scripted [`Controller`] (`oracle`, `reactive`, `naive`): those read the
//! world and the task's ground truth, so they are baselines and upper bounds, never a robot one
//! could deploy. Both may draw what they believe into an [`Overlay`].

use crate::env::Env;
use crate::error::SimResult;
use crate::overlay::Overlay;
use crate::task::controllers::Controller;

/// A policy on the observation.
pub trait Policy: Send {
    /// Name (as the command line knows it).
    fn name(&self) -> &str;
    /// A new episode starts; the env was reset with `seed`.
    fn reset(&mut self, seed: u64);
    /// Writes the action for observation `obs` into `out`.
    fn act(&mut self, obs: &[f64], out: &mut [f64]) -> SimResult<()>;
    /// Draws what the policy predicts (goals, forecast path, text); nothing by default.
    fn draw(&self, _out: &mut Overlay) {}
}

/// Something that acts in an env: an observation-only policy or a privileged controller.
pub enum Driver {
    /// Sees only the observation.
    Observation(Box<dyn Policy>),
    /// Scripted, reads ground truth (privileged).
    Privileged(Box<dyn Controller>),
}

impl std::fmt::Debug for Driver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Driver({}{})",
            self.name(),
            if self.is_privileged() {
                ", privileged"
            } else {
                ""
            }
        )
    }
}

impl Driver {
    /// Name.
    pub fn name(&self) -> &str {
        match self {
            Self::Observation(p) => p.name(),
            Self::Privileged(c) => c.name(),
        }
    }

    /// Reads ground truth.
    pub fn is_privileged(&self) -> bool {
        matches!(self, Self::Privileged(_))
    }

    /// A new episode starts.
    pub fn reset(&mut self, seed: u64) {
        if let Self::Observation(p) = self {
            p.reset(seed);
        }
    }

    /// Writes the action for the env's current state (`obs` is its latest observation).
    pub fn act(&mut self, env: &Env, obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        match self {
            Self::Observation(p) => p.act(obs, out),
            Self::Privileged(c) => {
                let p = env.task().privileged(env.world());
                c.act(env.world(), &p, out);
                Ok(())
            }
        }
    }

    /// Draws what the driver believes.
    pub fn draw(&self, out: &mut Overlay) {
        if let Self::Observation(p) = self {
            p.draw(out);
        }
    }
}
