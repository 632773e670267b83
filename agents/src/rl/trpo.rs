//! Trust region policy optimisation's update (Schulman et al. 2015), as sb3-contrib's `TRPO`.
//!
//! Contract: [`TrpoConfig`] holds sb3-contrib's defaults. [`Trpo::update`] takes one natural
//! gradient step on the whole rollout ([`super::trust_region::natural_step`]): the surrogate `L = mean(r A)` (advantages normalised
//! over the rollout), its gradient `g` over the policy's parameters (mean network and log
//! std), the search direction `x = F^-1 g` by `cg_max_steps` conjugate-gradient iterations on
//! Fisher-vector products (the Hessian of the mean KL(old || new) of the diagonal Gaussians
//! times a vector, by double back-propagation, plus `cg_damping` v), the step
//! `sqrt(2 target_kl / x^T F x) x`, then a backtracking line search (shrinking by
//! `line_search_shrinking_factor`, at most `line_search_max_iter` tries) that accepts the first
//! step with KL <= `target_kl` and a surrogate gain > 0, and otherwise restores the old
//! parameters. The value network trains separately: `n_critic_updates` passes of minibatches of
//! `batch_size` on `(R - V)^2` with Adam at `learning_rate`, in an order from the caller's
//! generator. The Fisher-vector products use every sample (sb3-contrib's
//! `sub_sampling_factor` 1).

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use super::actor_critic::ActorCritic;
use super::ppo::zero_grad;
use super::rollout::Batch;
use super::trust_region::{TrustRegion, natural_step};
pub use super::trust_region::{conjugate_gradient, gaussian_kl};
use super::{UpdateContext, UpdateRule};
use crate::error::{Error, check_fields};
use crate::nn::adam::{Adam, AdamConfig};
use crate::run::Metrics;

/// TRPO settings (sb3-contrib's defaults).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrpoConfig {
    /// Learning rate of the value network (sb3-contrib: 1e-3).
    pub learning_rate: f64,
    /// Minibatch size of the value updates (sb3-contrib: 128).
    pub batch_size: usize,
    /// Passes of value updates per rollout (sb3-contrib: 10).
    pub n_critic_updates: usize,
    /// Trust region: the largest mean KL of a step (sb3-contrib: 0.01).
    pub target_kl: f64,
    /// Conjugate-gradient iterations (sb3-contrib: 15).
    pub cg_max_steps: usize,
    /// Added to the Fisher-vector product (sb3-contrib: 0.1).
    pub cg_damping: f64,
    /// Line-search shrink factor (sb3-contrib: 0.8).
    pub line_search_shrinking_factor: f64,
    /// Line-search tries (sb3-contrib: 10).
    pub line_search_max_iter: usize,
    /// Normalise advantages over the rollout (sb3-contrib: true).
    pub normalize_advantage: bool,
}

impl TrpoConfig {
    /// The trust-region step's settings.
    pub fn trust_region(&self) -> TrustRegion {
        TrustRegion {
            target_kl: self.target_kl,
            cg_max_steps: self.cg_max_steps,
            cg_damping: self.cg_damping,
            shrink: self.line_search_shrinking_factor,
            max_iter: self.line_search_max_iter,
        }
    }
}

impl Default for TrpoConfig {
    fn default() -> Self {
        Self {
            learning_rate: 1e-3,
            batch_size: 128,
            n_critic_updates: 10,
            target_kl: 0.01,
            cg_max_steps: 15,
            cg_damping: 0.1,
            line_search_shrinking_factor: 0.8,
            line_search_max_iter: 10,
            normalize_advantage: true,
        }
    }
}

/// TRPO's state: the value network's Adam.
#[derive(Debug)]
pub struct Trpo {
    policy: Vec<Tensor>,
    value: Vec<Tensor>,
    opt: Adam,
}

impl UpdateRule for Trpo {
    const ALGO: &'static str = super::TRPO;
    const SUMMARY: &'static str = super::TRPO_SUMMARY;
    // The natural step maximises the surrogate inside its trust region; a second objective has
    // no place in it.
    const HAS_BC_TERM: bool = false;
    type Config = TrpoConfig;

    fn validate(c: &TrpoConfig) -> Result<(), Error> {
        let checks = [
            ("batch_size", c.batch_size >= 1, "at least 1"),
            (
                "learning_rate",
                crate::error::rate_ok(c.learning_rate),
                crate::error::RATE_RANGE,
            ),
            (
                "target_kl",
                c.target_kl > 0.0 && c.target_kl.is_finite(),
                "a positive number",
            ),
            ("cg_max_steps", c.cg_max_steps >= 1, "at least 1"),
            ("cg_damping", c.cg_damping >= 0.0, "at least 0"),
            (
                "line_search_shrinking_factor",
                c.line_search_shrinking_factor > 0.0 && c.line_search_shrinking_factor < 1.0,
                "in 0..1 (exclusive)",
            ),
        ];
        check_fields("learner.update.", &checks)
    }

    fn new(cfg: &TrpoConfig, net: &ActorCritic) -> Self {
        let value = net.value_params();
        let opt = Adam::new_flat(
            &value,
            AdamConfig {
                lr: cfg.learning_rate,
                eps: 1e-5,
                ..AdamConfig::default()
            },
        );
        Self {
            policy: net.policy_params(),
            value,
            opt,
        }
    }

    fn update(
        &mut self,
        cfg: &TrpoConfig,
        net: &ActorCritic,
        batch: &Batch,
        rng: &mut ChaCha8Rng,
        ctx: &UpdateContext,
    ) -> Metrics {
        let adv = if cfg.normalize_advantage {
            Batch::normalised(&batch.advantages)
        } else {
            batch.advantages.shallow_clone()
        };
        let (old_mean, old_log_std) = tch::no_grad(|| (net.mean(&batch.obs), net.log_std().copy()));
        let surrogate = || {
            let (lp, _) = net.evaluate(&batch.obs, &batch.actions);
            ((&lp - &batch.log_probs).exp() * &adv).mean(Kind::Float)
        };
        let kl = || {
            gaussian_kl(
                &old_mean,
                &old_log_std,
                &net.mean(&batch.obs),
                net.log_std(),
            )
        };

        // A critic warm-up leaves the policy as it is (no natural step).
        let (l0, accepted, kl_after, gain, coef, tries) = if ctx.train_actor {
            let r = natural_step(&self.policy, &surrogate, &kl, &cfg.trust_region());
            (r.surrogate, r.accepted, r.kl, r.gain, r.coef, r.tries)
        } else {
            let l0 = tch::no_grad(|| surrogate().double_value(&[]));
            (l0, false, 0.0, 0.0, 0.0, 0)
        };

        // The value network, by minibatches.
        let mut order: Vec<i64> = (0..batch.n as i64).collect();
        let (mut v_sum, mut v_n) = (0.0, 0usize);
        for _ in 0..cfg.n_critic_updates {
            order.shuffle(rng);
            for chunk in order.chunks(cfg.batch_size) {
                let idx = Tensor::from_slice(chunk);
                let v = net.value(&batch.obs.index_select(0, &idx));
                let loss = (batch.returns.index_select(0, &idx) - v)
                    .square()
                    .mean(Kind::Float);
                zero_grad(&self.value);
                loss.backward();
                self.opt.step_flat(&self.value);
                v_sum += loss.double_value(&[]);
                v_n += 1;
            }
        }
        let entropy = tch::no_grad(|| {
            (net.log_std() + 0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln())
                .sum(Kind::Float)
                .double_value(&[])
        });
        vec![
            ("train/policy_loss".into(), -l0),
            ("train/surrogate_gain".into(), gain),
            ("train/value_loss".into(), v_sum / v_n.max(1) as f64),
            ("train/entropy".into(), entropy),
            ("train/approx_kl".into(), kl_after),
            (
                "train/step_accepted".into(),
                if accepted { 1.0 } else { 0.0 },
            ),
            ("train/step_coef".into(), if accepted { coef } else { 0.0 }),
            ("train/line_search_tries".into(), tries as f64),
        ]
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        self.opt.state_tensors()
    }

    fn restore(&mut self, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String> {
        self.opt.load_state(get)
    }
}
