//! `still`: the do-nothing floor of the handover tasks.
//!
//! Contract: the palm never moves (zero `ee_delta` translation and rotation) and the hand keeps
//! the closure it starts with (closed on the cube in `handover-r2h`, open in `handover-h2r`), so
//! whatever succeeds is the human's doing; a policy that scores no better has learned nothing
//! a robot needs. It reads nothing of the observation but its length. It is also the example of
//! `docs/guides/add-a-policy.md`.

use hrigym_sim::env::Env;
use hrigym_sim::error::SimResult;
use hrigym_sim::policy::Policy;

use crate::error::Error;
use crate::policies::entry::PolicyEntry;
use crate::policies::handover_control::ee_delta_limits;

/// The policy.
#[derive(Debug, Clone)]
pub struct Still {
    closure: f64,
}

impl Policy for Still {
    fn name(&self) -> &str {
        "still"
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, _obs: &[f64], out: &mut [f64]) -> SimResult<()> {
        out.fill(0.0);
        out[6] = self.closure;
        Ok(())
    }
}

/// Builds `still` for `env` (a handover env with `ee_delta` actions).
pub fn build(env: &Env) -> Result<Box<dyn Policy>, Error> {
    ee_delta_limits(env, "still")?;
    let closure = match env.task().name() {
        "handover-r2h" => 1.0,
        _ => -1.0,
    };
    Ok(Box::new(Still { closure }))
}

/// Its entry in the registry ([`crate::drivers::BASELINES`]).
pub const STILL: PolicyEntry = PolicyEntry {
    name: "still",
    tasks: &["handover-h2r", "handover-r2h"],
    summary: "the do-nothing floor: the palm never moves, the hand keeps its starting closure",
    build: |env, _run| build(env),
};
