//! Proximal policy optimisation's update (Schulman et al. 2017), as Stable-Baselines3 does it.
//!
//! Contract: [`PpoConfig`] holds SB3's `PPO` defaults (documented per field). [`Ppo::update`]
//! runs `n_epochs` passes over the rollout in minibatches of `batch_size`, in an order drawn
//! from the caller's generator: the clipped surrogate `-min(r A, clip(r, 1 - eps, 1 + eps) A)`
//! with advantages normalised per minibatch, the value loss `(R - V)^2` (optionally clipped
//! around the old value by `clip_range_vf`), the entropy bonus, one Adam step (eps 1e-5, as
//! SB3) on `pg + vf_coef * v + ent_coef * (-H)` after scaling the gradients of all parameters
//! to a global norm of at most `max_grad_norm`. With `target_kl` set, the update stops once a
//! minibatch's approximate KL (`mean((r - 1) - log r)`, SB3's estimator) exceeds 1.5 x the
//! target, before its step. `anneal_lr` decays the learning rate linearly to 0 over the run.
//! The [`UpdateContext`] may add a behaviour-cloning term `bc_weight * mean (mu(s) -
//! a_teacher)^2` on the batch's teacher actions (an optional regulariser toward a privileged
//! teacher) or freeze the policy (a critic warm-up: the loss is the value term alone, so the
//! policy's parameters get zero gradients and Adam, whose moments are then zero, leaves them
//! exactly as they are).

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use super::actor_critic::ActorCritic;
use super::rollout::Batch;
use super::{UpdateContext, UpdateRule};
use crate::error::{Error, check_fields};
use crate::nn::adam::{Adam, AdamConfig};
use crate::run::Metrics;

/// PPO settings (Stable-Baselines3's defaults).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Minibatch size (SB3: 64).
    pub batch_size: usize,
    /// Passes over each rollout (SB3: 10).
    pub n_epochs: usize,
    /// Learning rate (SB3: 3e-4).
    pub learning_rate: f64,
    /// Anneal the learning rate linearly to 0 over the run (SB3: constant; off).
    pub anneal_lr: bool,
    /// Surrogate clip (SB3: 0.2).
    pub clip_range: f64,
    /// Value clip around the old value (SB3: none).
    pub clip_range_vf: Option<f64>,
    /// Normalise advantages per minibatch (SB3: true).
    pub normalize_advantage: bool,
    /// Entropy coefficient (SB3: 0).
    pub ent_coef: f64,
    /// Value loss coefficient (SB3: 0.5).
    pub vf_coef: f64,
    /// Global gradient norm limit (SB3: 0.5).
    pub max_grad_norm: f64,
    /// Stop the update past 1.5 x this approximate KL (SB3: none).
    pub target_kl: Option<f64>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            batch_size: 64,
            n_epochs: 10,
            learning_rate: 3e-4,
            anneal_lr: false,
            clip_range: 0.2,
            clip_range_vf: None,
            normalize_advantage: true,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            target_kl: None,
        }
    }
}

pub use crate::nn::adam::clip_grad_norm;

/// Zeroes the gradients of `params`.
pub fn zero_grad(params: &[Tensor]) {
    for p in params {
        let mut g = p.grad();
        if g.defined() {
            let _ = g.detach_().zero_();
        }
    }
}

/// PPO's optimiser state.
#[derive(Debug)]
pub struct Ppo {
    params: Vec<Tensor>,
    opt: Adam,
}

impl UpdateRule for Ppo {
    const ALGO: &'static str = super::PPO;
    const SUMMARY: &'static str = super::PPO_SUMMARY;
    const HAS_BC_TERM: bool = true;
    type Config = PpoConfig;

    fn validate(c: &PpoConfig) -> Result<(), Error> {
        let checks = [
            (
                "batch_size",
                c.batch_size >= 1 && c.n_epochs >= 1,
                "batch_size and n_epochs at least 1",
            ),
            (
                "learning_rate",
                crate::error::rate_ok(c.learning_rate),
                crate::error::RATE_RANGE,
            ),
            (
                "clip_range",
                c.clip_range > 0.0 && c.max_grad_norm > 0.0,
                "clip_range and max_grad_norm above 0",
            ),
            (
                "ent_coef",
                c.ent_coef >= 0.0 && c.vf_coef >= 0.0,
                "ent_coef and vf_coef at least 0",
            ),
        ];
        check_fields("learner.update.", &checks)
    }

    fn new(cfg: &PpoConfig, net: &ActorCritic) -> Self {
        // Creation order (policy, value, log std): the gradient norm sums in this order.
        let params = net.vs.trainable_variables();
        let opt = Adam::new_flat(
            &params,
            AdamConfig {
                lr: cfg.learning_rate,
                eps: 1e-5,
                ..AdamConfig::default()
            },
        );
        Self { params, opt }
    }

    fn update(
        &mut self,
        cfg: &PpoConfig,
        net: &ActorCritic,
        batch: &Batch,
        rng: &mut ChaCha8Rng,
        ctx: &UpdateContext,
    ) -> Metrics {
        self.opt.cfg.lr = if cfg.anneal_lr {
            cfg.learning_rate * (1.0 - ctx.progress)
        } else {
            cfg.learning_rate
        };
        // Every per-minibatch figure stays a tensor until the end (one read instead of five
        // per minibatch), unless the KL must stop the update (`target_kl`).
        let (mut pg_t, mut v_t, mut h_t, mut clip_t, mut bc_t) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut kl_t: Vec<Tensor> = Vec::new();
        let mut steps = 0usize;
        let teacher = batch
            .teacher
            .as_ref()
            .filter(|_| ctx.bc_weight > 0.0 && ctx.train_actor);
        // The four per-sample figures as rows of one matrix, so one gather per minibatch
        // takes them all and each is a contiguous row (reductions over a strided view would sum
        // in another order, and the update would no longer be the per-tensor one bit for bit).
        let figures = Tensor::stack(
            &[
                &batch.log_probs,
                &batch.values,
                &batch.returns,
                &batch.advantages,
            ],
            0,
        );
        let mut order: Vec<i64> = (0..batch.n as i64).collect();
        'epochs: for _ in 0..cfg.n_epochs {
            order.shuffle(rng);
            kl_t.clear();
            for chunk in order.chunks(cfg.batch_size) {
                let idx = Tensor::from_slice(chunk);
                let obs = batch.obs.index_select(0, &idx);
                let act = batch.actions.index_select(0, &idx);
                let f = figures.index_select(1, &idx);
                let (old_lp, old_v, ret) = (f.get(0), f.get(1), f.get(2));
                let mut adv = f.get(3);
                if cfg.normalize_advantage {
                    adv = Batch::normalised(&adv);
                }
                let (lp, entropy) = net.evaluate(&obs, &act);
                let log_ratio = &lp - &old_lp;
                let ratio = log_ratio.exp();
                let s1 = &ratio * &adv;
                let s2 = ratio.clamp(1.0 - cfg.clip_range, 1.0 + cfg.clip_range) * &adv;
                let pg = -s1.minimum(&s2).mean(Kind::Float);
                let v = net.value(&obs);
                let v = match cfg.clip_range_vf {
                    Some(c) => &old_v + (&v - &old_v).clamp(-c, c),
                    None => v,
                };
                let vloss = (&ret - &v).square().mean(Kind::Float);
                let h = entropy.mean(Kind::Float);
                let mut loss = if ctx.train_actor {
                    &pg + &vloss * cfg.vf_coef - &h * cfg.ent_coef
                } else {
                    &vloss * cfg.vf_coef
                };
                if let Some(t) = teacher {
                    let t = t.index_select(0, &idx);
                    let bc = (net.mean(&obs) - t).square().mean(Kind::Float);
                    bc_t.push(bc.detach());
                    loss += bc * ctx.bc_weight;
                }
                let (kl, clipped) = tch::no_grad(|| {
                    let kl = ((&ratio - 1.0) - &log_ratio).mean(Kind::Float);
                    let c = (&ratio - 1.0)
                        .abs()
                        .gt(cfg.clip_range)
                        .to_kind(Kind::Float)
                        .mean(Kind::Float);
                    (kl, c)
                });
                pg_t.push(pg.detach());
                v_t.push(vloss.detach());
                h_t.push(h.detach());
                clip_t.push(clipped);
                let stop = ctx.train_actor
                    && cfg
                        .target_kl
                        .is_some_and(|t| kl.double_value(&[]) > 1.5 * t);
                kl_t.push(kl);
                if stop {
                    break 'epochs;
                }
                zero_grad(&self.params);
                loss.backward();
                self.opt.clip_and_step(&self.params, cfg.max_grad_norm);
                steps += 1;
            }
        }
        // Sums in f64 in minibatch order, as each figure would have been read one by one.
        let sum = |v: &[Tensor]| -> f64 {
            if v.is_empty() {
                return 0.0;
            }
            Vec::<f32>::try_from(&Tensor::stack(v, 0))
                .unwrap_or_default()
                .iter()
                .map(|x| f64::from(*x))
                .sum()
        };
        let count = pg_t.len();
        let (pg_sum, v_sum, h_sum, clip_sum, bc_sum) =
            (sum(&pg_t), sum(&v_t), sum(&h_t), sum(&clip_t), sum(&bc_t));
        let (kl_sum, kl_n) = (sum(&kl_t), kl_t.len());
        let c = count.max(1) as f64;
        let mut m: Metrics = vec![
            ("train/policy_loss".into(), pg_sum / c),
            ("train/value_loss".into(), v_sum / c),
            ("train/entropy".into(), h_sum / c),
            ("train/approx_kl".into(), kl_sum / kl_n.max(1) as f64),
            ("train/clip_fraction".into(), clip_sum / c),
            ("train/learning_rate".into(), self.opt.cfg.lr),
            ("train/gradient_steps".into(), steps as f64),
        ];
        if teacher.is_some() {
            m.push(("train/bc_loss".into(), bc_sum / c));
            m.push(("train/bc_weight".into(), ctx.bc_weight));
        }
        m
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        self.opt.state_tensors()
    }

    fn restore(&mut self, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String> {
        self.opt.load_state(get)
    }
}
