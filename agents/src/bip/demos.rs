//! Demonstrations of the joint human-robot motion from the `oracle` controller.
//!
//! Contract: [`collect`] runs one episode of the privileged `oracle` in `env` (built with
//! `privileged = false`: the controller reads ground truth itself, the recorded observation is
//! exactly what a policy sees) and returns the DoFs ([`crate::bip::dofs::DofLayout::all`]) of every
//! step from the detected onset to the handover event (h2r: the robot holds the cube; r2h: the
//! human holds it), or `None` when the episode failed or the handover came fewer than
//! [`MIN_SAMPLES`] steps after the onset.

use hrigym_sim::env::{Env, Step};
use hrigym_sim::overlay::Overlay;
use hrigym_sim::policy::Driver;
use hrigym_sim::rollout::{EpisodeHook, run_episode};
use hrigym_sim::task::Privileged;

use crate::bip::Demo;
use crate::bip::dofs::{DofLayout, Onset, Side};
use crate::error::Error;

/// Shortest usable demonstration (steps).
pub const MIN_SAMPLES: usize = 10;

struct Recorder<'a> {
    dofs: &'a DofLayout,
    onset: Onset,
    demo: Demo,
    ended: bool,
}

impl Recorder<'_> {
    fn record(&mut self, env: &Env, obs: &[f64]) {
        if self.ended || self.onset.feed(self.dofs, obs).is_none() {
            return;
        }
        self.demo.times.push(self.dofs.time(obs));
        self.demo.values.push(self.dofs.all(obs));
        // Ground truth only says where the demonstration ends.
        if let Privileged::Handover(v) = env.task().privileged(env.world()) {
            self.ended = match self.dofs.side {
                Side::HumanToRobot => v.phase >= 1.0,
                Side::RobotToHuman => v.human_holds || v.phase >= 1.0,
            };
        }
    }
}

impl EpisodeHook for Recorder<'_> {
    fn on_reset(
        &mut self,
        env: &mut Env,
        obs: &[f64],
        _overlay: &Overlay,
    ) -> hrigym_sim::SimResult<()> {
        self.record(env, obs);
        Ok(())
    }

    fn on_step(
        &mut self,
        env: &mut Env,
        step: &Step,
        _overlay: &Overlay,
    ) -> hrigym_sim::SimResult<()> {
        self.record(env, &step.obs);
        Ok(())
    }
}

/// One demonstration from episode `seed` of `oracle` (see the module docs).
pub fn collect(
    env: &mut Env,
    dofs: &DofLayout,
    oracle: &mut Driver,
    seed: u64,
) -> Result<Option<Demo>, Error> {
    let mut rec = Recorder {
        dofs,
        onset: Onset::default(),
        demo: Demo {
            times: Vec::new(),
            values: Vec::new(),
        },
        ended: false,
    };
    let end = run_episode(env, oracle, seed, &mut rec)?;
    Ok(
        (end.metrics.success && rec.ended && rec.demo.times.len() >= MIN_SAMPLES)
            .then_some(rec.demo),
    )
}
