//! Trust region policy optimisation's update (Schulman et al. 2015), as sb3-contrib's `TRPO`.
//!
//! Contract: [`TrpoConfig`] holds sb3-contrib's defaults. [`Trpo::update`] takes one natural
//! gradient step on the whole rollout: the surrogate `L = mean(r A)` (advantages normalised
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

use super::UpdateRule;
use super::actor_critic::ActorCritic;
use super::ppo::zero_grad;
use super::rollout::Batch;
use crate::learn::adam::{Adam, AdamConfig};
use crate::learn::{LearnError, Metrics, check_fields};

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

/// Mean KL(old || new) of diagonal Gaussians over a batch.
pub fn gaussian_kl(
    old_mean: &Tensor,
    old_log_std: &Tensor,
    mean: &Tensor,
    log_std: &Tensor,
) -> Tensor {
    let var_old = (old_log_std * 2.0).exp();
    let var_new = (log_std * 2.0).exp();
    let per =
        log_std - old_log_std + (var_old + (old_mean - mean).square()) / (var_new * 2.0) - 0.5;
    per.sum_dim_intlist(-1, false, Kind::Float)
        .mean(Kind::Float)
}

fn flat(ts: &[Tensor]) -> Tensor {
    Tensor::cat(&ts.iter().map(|t| t.reshape([-1])).collect::<Vec<_>>(), 0)
}

/// Writes the flat vector `v` into `params` (no gradient).
fn assign(params: &[Tensor], v: &Tensor) {
    tch::no_grad(|| {
        let mut at = 0i64;
        for p in params {
            let n = p.numel() as i64;
            let mut p = p.shallow_clone();
            p.copy_(&v.narrow(0, at, n).view_as(&p));
            at += n;
        }
    });
}

/// Solves `A x = b` by conjugate gradients with `steps` iterations, `A` given as a product.
pub fn conjugate_gradient(avp: &dyn Fn(&Tensor) -> Tensor, b: &Tensor, steps: usize) -> Tensor {
    let mut x = b.zeros_like();
    let mut r = b.copy();
    let mut p = b.copy();
    let mut rr = r.dot(&r).double_value(&[]);
    for _ in 0..steps {
        if rr < 1e-10 {
            break;
        }
        let ap = avp(&p);
        let alpha = rr / p.dot(&ap).double_value(&[]).max(1e-12);
        x = &x + &p * alpha;
        r = &r - &ap * alpha;
        let rr_new = r.dot(&r).double_value(&[]);
        p = &r + &p * (rr_new / rr);
        rr = rr_new;
    }
    x
}

/// TRPO's state: the value network's Adam.
#[derive(Debug)]
pub struct Trpo {
    policy: Vec<Tensor>,
    value: Vec<Tensor>,
    opt: Adam,
}

impl UpdateRule for Trpo {
    const ALGO: &'static str = "trpo";
    const SUMMARY: &'static str = "TRPO (natural gradient by conjugate gradients in a KL trust region, sb3-contrib's defaults) on the same rollouts as ppo";
    type Config = TrpoConfig;

    fn validate(c: &TrpoConfig) -> Result<(), LearnError> {
        let checks = [
            ("batch_size", c.batch_size >= 1, "at least 1"),
            (
                "learning_rate",
                c.learning_rate > 0.0 && c.learning_rate.is_finite(),
                "a positive number",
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
        let opt = Adam::new(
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
        _progress: f64,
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

        let l0 = surrogate();
        let g = flat(&Tensor::run_backward(&[&l0], &self.policy, false, false));
        let l0 = l0.double_value(&[]);
        let policy = &self.policy;
        let fvp = |v: &Tensor| -> Tensor {
            let k = kl();
            let grads = Tensor::run_backward(&[&k], policy, true, true);
            let gv = (flat(&grads) * v.detach()).sum(Kind::Float);
            let hv = Tensor::run_backward(&[&gv], policy, false, false);
            flat(&hv) + v * cfg.cg_damping
        };
        let x = conjugate_gradient(&fvp, &g, cfg.cg_max_steps);
        let xfx = x.dot(&fvp(&x)).double_value(&[]).max(1e-12);
        let step = &x * (2.0 * cfg.target_kl / xfx).sqrt();
        let old = tch::no_grad(|| flat(policy).copy());
        let mut coef = 1.0;
        let (mut accepted, mut kl_after, mut gain) = (false, 0.0, 0.0);
        for _ in 0..cfg.line_search_max_iter.max(1) {
            assign(policy, &(&old + &step * coef));
            let (l, k) = tch::no_grad(|| (surrogate().double_value(&[]), kl().double_value(&[])));
            if k <= cfg.target_kl && l - l0 > 0.0 {
                (accepted, kl_after, gain) = (true, k, l - l0);
                break;
            }
            coef *= cfg.line_search_shrinking_factor;
        }
        if !accepted {
            assign(policy, &old);
        }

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
                self.opt.step(&self.value);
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
        ]
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        self.opt.state_tensors()
    }

    fn restore(&mut self, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String> {
        self.opt.load_state(get)
    }
}
