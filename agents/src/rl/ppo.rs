//! Proximal policy optimisation's update (Schulman et al. 2017), as Stable-Baselines3 does it.
//!
//! Contract: [`PpoConfig`] holds SB3's `PPO` defaults (documented per field). [`update`] takes
//! a rollout's flattened transitions with their advantages and returns, and runs `n_epochs`
//! passes of minibatches of `batch_size` in an order drawn from the caller's generator: the
//! clipped surrogate `-min(r A, clip(r, 1 - eps, 1 + eps) A)` with advantages normalised per
//! minibatch, the value loss `(R - V)^2` (optionally clipped around the old value by
//! `clip_range_vf`), the entropy bonus, one Adam step on `pg + vf_coef * v + ent_coef * (-H)`
//! after scaling the gradients to a global norm of at most `max_grad_norm`. With `target_kl`
//! set, an epoch's remaining minibatches are skipped once the approximate KL
//! (`mean((r - 1) - log r)`, SB3's estimator) exceeds 1.5 x the target. Returns SB3's logged
//! statistics.

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use super::actor_critic::ActorCritic;
use crate::learn::adam::Adam;

/// PPO settings (Stable-Baselines3's defaults).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Vector steps per rollout (each steps every env; SB3's n_steps 2048 on one env is 256 on 8).
    pub n_steps: usize,
    /// Minibatch size (SB3: 64).
    pub batch_size: usize,
    /// Passes over each rollout (SB3: 10).
    pub n_epochs: usize,
    /// Learning rate (SB3: 3e-4).
    pub learning_rate: f64,
    /// Anneal the learning rate linearly to 0 over the run (SB3: constant; off).
    pub anneal_lr: bool,
    /// Discount (SB3: 0.99).
    pub gamma: f64,
    /// GAE lambda (SB3: 0.95).
    pub gae_lambda: f64,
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
    /// Stop an epoch early past 1.5 x this approximate KL (SB3: none).
    pub target_kl: Option<f64>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            n_steps: 256,
            batch_size: 64,
            n_epochs: 10,
            learning_rate: 3e-4,
            anneal_lr: false,
            gamma: 0.99,
            gae_lambda: 0.95,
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

/// A rollout flattened for the update.
#[derive(Debug)]
pub struct Batch {
    /// `[n, obs]`.
    pub obs: Tensor,
    /// `[n, act]` (unclipped).
    pub actions: Tensor,
    /// `[n]`.
    pub log_probs: Tensor,
    /// `[n]` values at sampling.
    pub values: Tensor,
    /// `[n]`.
    pub advantages: Tensor,
    /// `[n]` (advantage + value).
    pub returns: Tensor,
    /// Transitions.
    pub n: usize,
}

/// What an update logs (SB3's names).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpdateStats {
    /// Mean clipped-surrogate loss.
    pub policy_loss: f64,
    /// Mean value loss.
    pub value_loss: f64,
    /// Mean entropy.
    pub entropy: f64,
    /// Mean approximate KL of the last epoch.
    pub approx_kl: f64,
    /// Share of samples whose ratio was clipped.
    pub clip_fraction: f64,
    /// `1 - Var(R - V) / Var(R)` of the values at sampling.
    pub explained_variance: f64,
    /// Minibatch steps taken.
    pub steps: usize,
}

/// Scales the gradients of `params` to a global 2-norm of at most `max` (tch's optimiser has
/// this, but ours is the checkpointable [`Adam`]); returns the norm before.
pub fn clip_grad_norm(params: &[Tensor], max: f64) -> f64 {
    tch::no_grad(|| {
        let mut sq = 0.0;
        for p in params {
            let g = p.grad();
            if g.defined() {
                sq += g.square().sum(Kind::Double).double_value(&[]);
            }
        }
        let norm = sq.sqrt();
        let coef = max / (norm + 1e-6);
        if coef < 1.0 {
            for p in params {
                let mut g = p.grad();
                if g.defined() {
                    let _ = g.g_mul_scalar_(coef);
                }
            }
        }
        norm
    })
}

fn explained_variance(values: &Tensor, returns: &Tensor) -> f64 {
    let var_r = returns.var(false).double_value(&[]);
    if var_r == 0.0 {
        return f64::NAN;
    }
    1.0 - (returns - values).var(false).double_value(&[]) / var_r
}

/// One PPO update; see the module docs.
pub fn update(
    cfg: &PpoConfig,
    net: &ActorCritic,
    params: &[Tensor],
    opt: &mut Adam,
    batch: &Batch,
    rng: &mut ChaCha8Rng,
) -> UpdateStats {
    let mut st = UpdateStats {
        explained_variance: explained_variance(&batch.values, &batch.returns),
        ..Default::default()
    };
    let (mut pg_sum, mut v_sum, mut h_sum, mut clip_sum, mut count) = (0.0, 0.0, 0.0, 0.0, 0usize);
    let mut order: Vec<i64> = (0..batch.n as i64).collect();
    for _ in 0..cfg.n_epochs {
        order.shuffle(rng);
        let mut kls = Vec::new();
        let mut stop = false;
        for chunk in order.chunks(cfg.batch_size) {
            let idx = Tensor::from_slice(chunk);
            let obs = batch.obs.index_select(0, &idx);
            let act = batch.actions.index_select(0, &idx);
            let old_lp = batch.log_probs.index_select(0, &idx);
            let old_v = batch.values.index_select(0, &idx);
            let ret = batch.returns.index_select(0, &idx);
            let mut adv = batch.advantages.index_select(0, &idx);
            if cfg.normalize_advantage && chunk.len() > 1 {
                adv = (&adv - adv.mean(Kind::Float)) / (adv.std(true) + 1e-8);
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
            let loss = &pg + &vloss * cfg.vf_coef - &h * cfg.ent_coef;
            let (kl, clipped) = tch::no_grad(|| {
                let kl = ((&ratio - 1.0) - &log_ratio)
                    .mean(Kind::Float)
                    .double_value(&[]);
                let c = (&ratio - 1.0)
                    .abs()
                    .gt(cfg.clip_range)
                    .to_kind(Kind::Float)
                    .mean(Kind::Float)
                    .double_value(&[]);
                (kl, c)
            });
            pg_sum += pg.double_value(&[]);
            v_sum += vloss.double_value(&[]);
            h_sum += h.double_value(&[]);
            clip_sum += clipped;
            count += 1;
            kls.push(kl);
            if cfg.target_kl.is_some_and(|t| kl > 1.5 * t) {
                stop = true;
                break;
            }
            for p in params {
                let mut g = p.grad();
                if g.defined() {
                    let _ = g.detach_().zero_();
                }
            }
            loss.backward();
            clip_grad_norm(params, cfg.max_grad_norm);
            opt.step(params);
            st.steps += 1;
        }
        st.approx_kl = kls.iter().sum::<f64>() / kls.len().max(1) as f64;
        if stop {
            break;
        }
    }
    let c = count.max(1) as f64;
    st.policy_loss = pg_sum / c;
    st.value_loss = v_sum / c;
    st.entropy = h_sum / c;
    st.clip_fraction = clip_sum / c;
    st
}
