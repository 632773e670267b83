//! `hrigym train infogail`: InfoGAIL with TRPO on the preprocessed grasp study ([infogail-thesis],
//! sections 3.2, 4.4), as a run.
//!
//! Contract: the learner reads `<data>/<dataset>_<features>_train.npz` (never the test split).
//! Iterations `1..=bc_folds` are behaviour cloning ([infogail-thesis], table 4.5): the training
//! trajectories are dealt into `bc_folds` folds by a seeded shuffle; iteration k trains a
//! freshly initialised generator for `bc_epochs` epochs (Adam `bc_lr`, minibatches of
//! `bc_batch`, MSE of the mean action against the expert's, both divided by the action
//! standard deviation) on the other folds and validates on fold k; after the last fold the
//! weights of the fold with the lowest final validation MSE (`bc/chosen_fold`) become the
//! generator. The remaining `episodes` iterations are InfoGAIL episodes; each:
//! 1. draws generated trajectories ([`crate::infogail::generate`]: a training trajectory, one of
//!    its five starts and a code, uniformly) until they hold `pairs_per_episode` pairs;
//! 2. updates the discriminator (BCE: generated 1, expert 0, on as many uniformly drawn expert
//!    pairs; or the WGAN critic, `discriminator = "wgan"`, weights clipped to `wgan_clip`),
//!    `d_epochs` passes of minibatches of `minibatch`;
//! 3. updates the posterior Q on the generated pairs but `code_sample` held-out ones (CE against
//!    the code that generated them; our reading of [infogail-thesis]'s "latent code sample"), then
//!    `qt <- polyak q + (1 - polyak) qt`, and measures the target's loss on the held-out pairs;
//! 4. rewards every pair with `-log sigmoid(D) + info_weight * sum_j c_j log Qt_j + reward_bonus`
//!    (WGAN: `-D` for the first term; `reward_bonus` is the reward augmentation, 0 by default),
//!    GAE(`gamma`, `lambda`) per trajectory with the value `V(s, c)` (a trajectory's end is
//!    terminal), advantages standardised;
//! 5. takes one TRPO step on the generator ([`crate::rl::trust_region::natural_step`], KL bound
//!    `max_kl`, `cg_iters`, `cg_damping`, halving line search) and `v_epochs` passes of value
//!    updates on the returns.
//!
//! Every draw comes from a generator seeded by the run's seed and the iteration, and the whole
//! state (weights, the four optimisers' moments, the BC folds' results) checkpoints, so a
//! resumed run continues bit for bit. Metrics (TensorBoard): `bc/train_loss`, `bc/val_loss`,
//! `train/d_loss`, `train/d_expert` and `train/d_generated` (mean sigmoid(D)), `train/q_loss`,
//! `val/q_target_loss`, `val/q_target_accuracy`, `train/v_loss`, `train/surrogate_reward` (the
//! mean over trajectories of their summed rewards, [infogail-thesis]'s Figure 5.5), `train/trpo_loss`,
//! `train/kl`, `train/line_search_tries`, `train/step_accepted`; evaluation: the target
//! posterior's accuracy on the training expert pairs and the mean action RMSE of the generator
//! (mean actions, true code) from the 40 % starts. [`load`] rebuilds the trained networks.

use std::path::Path;

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use crate::error::Error;
use crate::infogail::bc::{FoldResult, chosen_fold};
use crate::infogail::config::{DiscriminatorKind, InfoGailConfig};
use crate::infogail::data::{DatasetId, FeatureSet, GraspSet, Normaliser};
use crate::infogail::generate::{PairTensors, Rollouts, Spec, generate};
use crate::infogail::nets::{Nets, one_hot};
use crate::nn::adam::{Adam, AdamConfig};
use crate::rl::gae::gae_episodes;
use crate::rl::trust_region::{gaussian_kl, natural_step};
use crate::run::{CliInputs, Learner, Metrics};

/// The InfoGAIL learner.
#[derive(Debug)]
pub struct InfoGailLearner {
    cfg: InfoGailConfig,
    set: GraspSet,
    norm: Normaliser,
    nets: Nets,
    d_opt: Adam,
    q_opt: Adam,
    v_opt: Adam,
    folds: Vec<FoldResult>,
    best_pi: Vec<(String, Tensor)>,
    expert_s: Tensor,
    expert_a: Tensor,
    expert_c: Vec<i64>,
}

fn adam(params: &[Tensor], lr: f64, beta1: f64) -> Adam {
    Adam::new(
        params,
        AdamConfig {
            lr,
            beta1,
            ..AdamConfig::default()
        },
    )
}

fn f32s(v: &[f64]) -> Vec<f32> {
    v.iter().map(|x| *x as f32).collect()
}

fn rows(v: &[f64], width: usize) -> Tensor {
    Tensor::from_slice(&f32s(v)).view([(v.len() / width.max(1)) as i64, width as i64])
}

fn select(t: &Tensor, idx: &[i64]) -> Tensor {
    t.index_select(0, &Tensor::from_slice(idx))
}

/// Mean squared error of the generator's mean action, in action standard deviations.
fn bc_loss(nets: &Nets, s: &Tensor, c: &Tensor, a: &Tensor, std: &Tensor) -> Tensor {
    ((nets.mean(s, c) - a) / std).square().mean(Kind::Float)
}

impl InfoGailLearner {
    fn rng(&self, iteration: usize) -> ChaCha8Rng {
        let mut r = ChaCha8Rng::seed_from_u64(self.cfg.seed);
        r.set_stream(iteration as u64);
        r
    }

    fn action_std(&self) -> Tensor {
        Tensor::from_slice(&f32s(&self.norm.action_std))
    }

    /// Trajectory indices of each BC fold.
    fn fold_members(&self) -> Vec<Vec<usize>> {
        let mut idx: Vec<usize> = (0..self.set.experts.len()).collect();
        let mut r = ChaCha8Rng::seed_from_u64(self.cfg.seed ^ 0x00bc_f01d);
        idx.shuffle(&mut r);
        let k = self.cfg.bc_folds.max(1);
        (0..k)
            .map(|f| idx.iter().copied().skip(f).step_by(k).collect())
            .collect()
    }

    fn pairs_of(&self, which: &[usize]) -> (Tensor, Tensor, Tensor) {
        let (s, a, c) = self.set.flat_pairs(which);
        (
            rows(&s, self.set.state_len()),
            rows(&a, self.set.dims),
            one_hot(&c, self.set.classes),
        )
    }

    fn bc_fold(&mut self, fold: usize, iteration: usize) -> Result<Metrics, Error> {
        let members = self.fold_members();
        let val_idx = members[fold - 1].clone();
        let train_idx: Vec<usize> = members
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != fold - 1)
            .flat_map(|(_, m)| m.iter().copied())
            .collect();
        // A fresh generator for this fold, its weights from a seed of the fold.
        tch::manual_seed(
            (self.cfg.seed as i64)
                .wrapping_mul(1000)
                .wrapping_add(fold as i64),
        );
        let fresh = Nets::new(
            &self.cfg.nets,
            &self.norm,
            self.set.window,
            self.set.classes,
            self.cfg.action_std,
        );
        let pi = self.nets.params("pi");
        tch::no_grad(|| {
            for (mut p, f) in pi.iter().map(|p| p.shallow_clone()).zip(fresh.params("pi")) {
                p.copy_(&f);
            }
        });
        let mut opt = adam(&pi, self.cfg.bc_lr, 0.9);
        let (ts, ta, tc) = self.pairs_of(&train_idx);
        let (vs, va, vc) = self.pairs_of(&val_idx);
        let std = self.action_std();
        let n = ts.size()[0];
        let mut rng = self.rng(iteration);
        let mut result = FoldResult {
            fold,
            train: Vec::new(),
            val: Vec::new(),
        };
        let mut order: Vec<i64> = (0..n).collect();
        for _ in 0..self.cfg.bc_epochs {
            order.shuffle(&mut rng);
            let (mut sum, mut count) = (0.0, 0usize);
            for chunk in order.chunks(self.cfg.bc_batch) {
                let loss = bc_loss(
                    &self.nets,
                    &select(&ts, chunk),
                    &select(&tc, chunk),
                    &select(&ta, chunk),
                    &std,
                );
                opt.backward_step(&pi, &loss);
                sum += loss.double_value(&[]) * chunk.len() as f64;
                count += chunk.len();
            }
            result.train.push(sum / count.max(1) as f64);
            let v = tch::no_grad(|| bc_loss(&self.nets, &vs, &vc, &va, &std).double_value(&[]));
            result.val.push(v);
        }
        let (tr, va_loss) = (
            *result.train.last().unwrap_or(&f64::NAN),
            *result.val.last().unwrap_or(&f64::NAN),
        );
        let best = self
            .folds
            .iter()
            .map(|f| *f.val.last().unwrap_or(&f64::INFINITY))
            .fold(f64::INFINITY, f64::min);
        if va_loss < best || self.best_pi.is_empty() {
            self.best_pi = self
                .nets
                .named()
                .into_iter()
                .filter(|(k, _)| k.starts_with("pi."))
                .map(|(k, t)| (k, t.detach().copy()))
                .collect();
        }
        self.folds.push(result);
        if fold == self.cfg.bc_folds {
            self.load_best_pi();
        }
        Ok(vec![
            ("bc/train_loss".into(), tr),
            ("bc/val_loss".into(), va_loss),
            ("bc/chosen_fold".into(), self.chosen_fold() as f64),
        ])
    }

    fn load_best_pi(&self) {
        let named = self.nets.named();
        tch::no_grad(|| {
            for (k, t) in &self.best_pi {
                if let Some((_, p)) = named.iter().find(|(n, _)| n == k) {
                    p.shallow_clone().copy_(t);
                }
            }
        });
    }

    /// The BC fold with the lowest final validation MSE (0 before any).
    pub fn chosen_fold(&self) -> usize {
        chosen_fold(&self.folds)
    }

    /// The BC folds' results.
    pub fn folds(&self) -> &[FoldResult] {
        &self.folds
    }

    /// The networks.
    pub fn nets(&self) -> &Nets {
        &self.nets
    }

    /// The training split.
    pub fn set(&self) -> &GraspSet {
        &self.set
    }

    /// The settings.
    pub fn config(&self) -> &InfoGailConfig {
        &self.cfg
    }

    fn draw_specs(&self, rng: &mut ChaCha8Rng) -> Vec<Spec> {
        let mut specs = Vec::new();
        let mut total = 0usize;
        while total < self.cfg.pairs_per_episode {
            let expert = rng.random_range(0..self.set.experts.len());
            let e = &self.set.experts[expert];
            let start = e.starts[rng.random_range(0..e.starts.len())];
            let code = rng.random_range(0..self.set.classes);
            total += e.len - start;
            specs.push(Spec {
                expert,
                start,
                code,
            });
        }
        specs
    }

    fn d_step(&mut self, pairs: &PairTensors, rng: &mut ChaCha8Rng) -> (f64, f64, f64) {
        let n = pairs.codes.size()[0] as usize;
        let (gs, ga) = (&pairs.s, &pairs.a);
        let total = self.expert_c.len() as i64;
        let ex: Vec<i64> = (0..n).map(|_| rng.random_range(0..total)).collect();
        let (es, ea) = (select(&self.expert_s, &ex), select(&self.expert_a, &ex));
        let params = self.nets.params("d");
        let mut order: Vec<i64> = (0..n as i64).collect();
        let (mut sum, mut count) = (0.0, 0usize);
        for _ in 0..self.cfg.d_epochs {
            order.shuffle(rng);
            for chunk in order.chunks(self.cfg.minibatch) {
                let lg = self.nets.d_logit(&select(gs, chunk), &select(ga, chunk));
                let le = self.nets.d_logit(&select(&es, chunk), &select(&ea, chunk));
                let loss = match self.cfg.discriminator {
                    DiscriminatorKind::Bce => {
                        (lg.binary_cross_entropy_with_logits::<Tensor>(
                            &lg.ones_like(),
                            None,
                            None,
                            tch::Reduction::Mean,
                        ) + le.binary_cross_entropy_with_logits::<Tensor>(
                            &le.zeros_like(),
                            None,
                            None,
                            tch::Reduction::Mean,
                        )) * 0.5
                    }
                    DiscriminatorKind::Wgan => le.mean(Kind::Float) - lg.mean(Kind::Float),
                };
                self.d_opt.backward_step(&params, &loss);
                if self.cfg.discriminator == DiscriminatorKind::Wgan {
                    let c = self.cfg.wgan_clip;
                    tch::no_grad(|| {
                        for p in &params {
                            let _ = p.shallow_clone().clamp_(-c, c);
                        }
                    });
                }
                sum += loss.double_value(&[]);
                count += 1;
            }
        }
        let (dg, de) = tch::no_grad(|| {
            (
                self.nets
                    .d_logit(gs, ga)
                    .sigmoid()
                    .mean(Kind::Float)
                    .double_value(&[]),
                self.nets
                    .d_logit(&es, &ea)
                    .sigmoid()
                    .mean(Kind::Float)
                    .double_value(&[]),
            )
        });
        (sum / count.max(1) as f64, de, dg)
    }

    fn q_step(&mut self, pairs: &PairTensors, rng: &mut ChaCha8Rng) -> (f64, f64, f64) {
        let n = pairs.codes.size()[0] as usize;
        let (gs, ga, codes) = (&pairs.s, &pairs.a, &pairs.codes);
        let mut idx: Vec<i64> = (0..n as i64).collect();
        idx.shuffle(rng);
        let hold = self.cfg.code_sample.min(n.saturating_sub(1));
        let (val, train) = idx.split_at(hold);
        let mut train = train.to_vec();
        let params = self.nets.params("q");
        let (mut sum, mut count) = (0.0, 0usize);
        for _ in 0..self.cfg.q_epochs {
            train.shuffle(rng);
            for chunk in train.chunks(self.cfg.minibatch) {
                let lq = self
                    .nets
                    .q_log_probs(&select(gs, chunk), &select(ga, chunk), false);
                let loss = lq.nll_loss(&select(codes, chunk));
                self.q_opt.backward_step(&params, &loss);
                sum += loss.double_value(&[]);
                count += 1;
            }
        }
        self.nets.polyak(self.cfg.polyak);
        let (vl, va) = tch::no_grad(|| {
            if val.is_empty() {
                return (f64::NAN, f64::NAN);
            }
            let lq = self
                .nets
                .q_log_probs(&select(gs, val), &select(ga, val), true);
            let c = select(codes, val);
            let acc = lq
                .argmax(-1, false)
                .eq_tensor(&c)
                .to_kind(Kind::Float)
                .mean(Kind::Float)
                .double_value(&[]);
            (lq.nll_loss(&c).double_value(&[]), acc)
        });
        (sum / count.max(1) as f64, vl, va)
    }

    /// Per-pair surrogate rewards of generated pairs.
    pub fn rewards(&self, roll: &Rollouts) -> Vec<f64> {
        self.rewards_of(&roll.tensors(self.set.classes))
    }

    fn rewards_of(&self, pairs: &PairTensors) -> Vec<f64> {
        tch::no_grad(|| {
            let (s, a) = (&pairs.s, &pairs.a);
            let d = self.nets.d_logit(s, a);
            let first = match self.cfg.discriminator {
                DiscriminatorKind::Bce => -d.sigmoid().clamp(1e-8, 1.0).log(),
                DiscriminatorKind::Wgan => -d,
            };
            let info = (self.nets.q_log_probs(s, a, true) * &pairs.one_hot).sum_dim_intlist(
                -1,
                false,
                Kind::Float,
            );
            let r = first + info * self.cfg.info_weight + self.cfg.reward_bonus;
            Vec::<f64>::try_from(&r.to_kind(Kind::Double)).unwrap_or_default()
        })
    }

    fn episode(&mut self, iteration: usize) -> Result<Metrics, Error> {
        let mut rng = self.rng(iteration);
        let specs = self.draw_specs(&mut rng);
        let roll = generate(&self.nets, &self.set, &specs, Some(&mut rng));
        let pairs = roll.tensors(self.set.classes);
        let (d_loss, d_expert, d_gen) = self.d_step(&pairs, &mut rng);
        let (q_loss, qt_loss, qt_acc) = self.q_step(&pairs, &mut rng);
        let rewards = self.rewards_of(&pairs);
        let (s, a, c) = (&pairs.s, &pairs.a, &pairs.one_hot);
        let values: Vec<f64> = tch::no_grad(|| {
            Vec::<f64>::try_from(&self.nets.value(s, c).to_kind(Kind::Double)).unwrap_or_default()
        });
        let (adv, ret) = gae_episodes(
            &rewards,
            &values,
            &roll.offsets,
            self.cfg.gamma,
            self.cfg.lambda,
        );
        let adv_t = Tensor::from_slice(&f32s(&adv));
        let adv_t = (&adv_t - adv_t.mean(Kind::Float)) / (adv_t.std(true) + 1e-8);
        let (old_lp, old_mean) = tch::no_grad(|| {
            let m = self.nets.mean(s, c);
            (
                crate::rl::actor_critic::gaussian_log_prob(a, &m, self.nets.log_std()),
                m,
            )
        });
        let nets = &self.nets;
        let surrogate = || ((nets.log_prob(s, c, a) - &old_lp).exp() * &adv_t).mean(Kind::Float);
        let kl = || gaussian_kl(&old_mean, nets.log_std(), &nets.mean(s, c), nets.log_std());
        let report = natural_step(
            &self.nets.params("pi"),
            &surrogate,
            &kl,
            &self.cfg.trust_region(),
        );
        // The value network on the returns.
        let ret_t = Tensor::from_slice(&f32s(&ret));
        let vparams = self.nets.params("v");
        let mut order: Vec<i64> = (0..roll.len() as i64).collect();
        let (mut vsum, mut vcount) = (0.0, 0usize);
        for _ in 0..self.cfg.v_epochs {
            order.shuffle(&mut rng);
            for chunk in order.chunks(self.cfg.minibatch) {
                let v = self.nets.value(&select(s, chunk), &select(c, chunk));
                let loss = (v - select(&ret_t, chunk)).square().mean(Kind::Float);
                self.v_opt.backward_step(&vparams, &loss);
                vsum += loss.double_value(&[]);
                vcount += 1;
            }
        }
        let traj_reward = roll
            .offsets
            .windows(2)
            .map(|w| rewards[w[0]..w[1]].iter().sum::<f64>())
            .sum::<f64>()
            / specs.len().max(1) as f64;
        Ok(vec![
            ("train/d_loss".into(), d_loss),
            ("train/d_expert".into(), d_expert),
            ("train/d_generated".into(), d_gen),
            ("train/q_loss".into(), q_loss),
            ("val/q_target_loss".into(), qt_loss),
            ("val/q_target_accuracy".into(), qt_acc),
            ("train/v_loss".into(), vsum / vcount.max(1) as f64),
            ("train/surrogate_reward".into(), traj_reward),
            ("train/trpo_loss".into(), -report.surrogate),
            ("train/kl".into(), report.kl),
            ("train/line_search_tries".into(), report.tries as f64),
            (
                "train/step_accepted".into(),
                if report.accepted { 1.0 } else { 0.0 },
            ),
            ("train/pairs".into(), roll.len() as f64),
        ])
    }

    /// The target posterior's accuracy on pairs `(s, a)` with classes `c`.
    pub fn posterior_accuracy(&self, s: &Tensor, a: &Tensor, c: &[i64]) -> f64 {
        tch::no_grad(|| {
            self.nets
                .q_log_probs(s, a, true)
                .argmax(-1, false)
                .eq_tensor(&Tensor::from_slice(c))
                .to_kind(Kind::Float)
                .mean(Kind::Float)
                .double_value(&[])
        })
    }
}

fn dataset(cfg: &InfoGailConfig) -> Result<GraspSet, Error> {
    let dir = cfg.data.as_ref().ok_or_else(|| {
        Error::bad(
            "learner.data",
            "infogail needs the preprocessed grasp study: pass --data DIR (made by `hrigym data preprocess`) or set learner.data",
        )
    })?;
    Ok(GraspSet::load(dir, cfg.dataset, cfg.features, "train")?)
}

/// The networks and settings of InfoGAIL run folder `dir` (as last checkpointed).
pub fn load(dir: &Path) -> Result<InfoGailLearner, Error> {
    let (_, learner, _) = crate::run::train::load_run::<InfoGailLearner>(dir)?;
    Ok(learner)
}

impl Learner for InfoGailLearner {
    const ALGO: &'static str = super::ALGO;
    const KEY_METRIC: &'static str = "val/q_target_loss";
    type Config = InfoGailConfig;

    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), Error> {
        crate::error::merge_folder("--data", "data", cli.dataset.as_deref(), &mut cfg.data)?;
        if let Some(v) = &cli.variant {
            cfg.dataset = DatasetId::parse(v)
                .ok_or_else(|| Error::bad("--dataset", format!("'{v}': expected A or B")))?;
        }
        if let Some(f) = &cli.features {
            cfg.features = FeatureSet::parse(f).ok_or_else(|| {
                Error::bad("--features", format!("'{f}': expected all or aperture"))
            })?;
        }
        if let Some(e) = cli.episodes {
            cfg.episodes = e;
        }
        Ok(())
    }

    fn resolve(cfg: &mut Self::Config, seed: u64, _given: &toml::Table) {
        cfg.seed = seed;
    }

    fn iterations(cfg: &Self::Config) -> usize {
        cfg.bc_folds + cfg.episodes
    }

    fn steps_per_iteration(cfg: &Self::Config) -> Option<usize> {
        Some(cfg.pairs_per_episode)
    }

    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        let set = dataset(cfg)?;
        if cfg.bc_folds > set.experts.len() {
            return Err(Error::bad(
                "learner.bc_folds",
                format!(
                    "{} folds but only {} training trajectories",
                    cfg.bc_folds,
                    set.experts.len()
                ),
            ));
        }
        let norm = Normaliser::fit(&set);
        tch::manual_seed(seed as i64);
        let nets = Nets::new(&cfg.nets, &norm, set.window, set.classes, cfg.action_std);
        let beta1 = match cfg.discriminator {
            DiscriminatorKind::Bce => 0.9,
            // RMSprop-like for the critic (InfoGAIL's code: RMSprop): no first moment.
            DiscriminatorKind::Wgan => 0.0,
        };
        let d_opt = adam(&nets.params("d"), cfg.d_lr, beta1);
        let q_opt = adam(&nets.params("q"), cfg.q_lr, 0.9);
        let v_opt = adam(&nets.params("v"), cfg.v_lr, 0.9);
        let all: Vec<usize> = (0..set.experts.len()).collect();
        let (s, a, c) = set.flat_pairs(&all);
        Ok(Self {
            expert_s: rows(&s, set.state_len()),
            expert_a: rows(&a, set.dims),
            expert_c: c,
            cfg: cfg.clone(),
            set,
            norm,
            nets,
            d_opt,
            q_opt,
            v_opt,
            folds: Vec::new(),
            best_pi: Vec::new(),
        })
    }

    fn train_step(&mut self, iteration: usize) -> Result<Metrics, Error> {
        if iteration <= self.cfg.bc_folds {
            self.bc_fold(iteration, iteration)
        } else {
            self.episode(iteration)
        }
    }

    fn evaluate(&mut self) -> Result<Metrics, Error> {
        let acc = self.posterior_accuracy(&self.expert_s, &self.expert_a, &self.expert_c);
        let specs: Vec<Spec> = self
            .set
            .experts
            .iter()
            .enumerate()
            .map(|(i, e)| Spec {
                expert: i,
                start: e.starts[2.min(e.starts.len() - 1)],
                code: e.class,
            })
            .collect();
        let roll = generate(&self.nets, &self.set, &specs, None);
        let mut sq = 0.0;
        let mut n = 0usize;
        for (spec, w) in specs.iter().zip(roll.offsets.windows(2)) {
            let e = &self.set.experts[spec.expert];
            let d = self.set.dims;
            for (k, t) in (w[0]..w[1]).enumerate() {
                for j in 0..d {
                    let x = roll.actions[t * d + j] as f64 - e.actions[(spec.start + k) * d + j];
                    sq += x * x;
                    n += 1;
                }
            }
        }
        Ok(vec![
            ("eval/posterior_accuracy_expert_train".into(), acc),
            ("eval/action_rmse_40".into(), (sq / n.max(1) as f64).sqrt()),
        ])
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        let mut t: Vec<(String, Tensor)> = self
            .nets
            .named()
            .into_iter()
            .map(|(n, w)| (format!("net.{n}"), w))
            .collect();
        for (p, o) in [
            ("d_opt", &self.d_opt),
            ("q_opt", &self.q_opt),
            ("v_opt", &self.v_opt),
        ] {
            t.extend(
                o.state_tensors()
                    .into_iter()
                    .map(|(n, w)| (format!("{p}.{n}"), w)),
            );
        }
        t.extend(
            self.best_pi
                .iter()
                .map(|(n, w)| (format!("bc_best.{n}"), w.shallow_clone())),
        );
        t
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "normaliser": self.norm,
            "folds": self.folds,
            "chosen_fold": self.chosen_fold(),
            "has_bc_best": !self.best_pi.is_empty(),
        })
    }

    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), Error> {
        let ck = |e: String| Error::bad("checkpoint", e);
        let norm: Normaliser = serde_json::from_value(state["normaliser"].clone())
            .map_err(|e| ck(format!("normaliser: {e}")))?;
        if norm != self.norm {
            return Err(ck(
                "its input statistics differ from the dataset's: was the dataset changed?".into(),
            ));
        }
        for (n, mut w) in self.nets.named() {
            let t = tensor(&format!("net.{n}")).ok_or_else(|| ck(format!("no net.{n}")))?;
            if t.size() != w.size() {
                return Err(ck(format!(
                    "net.{n} has shape {:?}, expected {:?}",
                    t.size(),
                    w.size()
                )));
            }
            tch::no_grad(|| w.copy_(&t));
        }
        for (p, o) in [
            ("d_opt", &mut self.d_opt),
            ("q_opt", &mut self.q_opt),
            ("v_opt", &mut self.v_opt),
        ] {
            o.load_state(&|n| tensor(&format!("{p}.{n}")))
                .map_err(|e| ck(format!("{p}: {e}")))?;
        }
        self.folds = serde_json::from_value(state["folds"].clone())
            .map_err(|e| ck(format!("folds: {e}")))?;
        self.best_pi.clear();
        if state["has_bc_best"].as_bool().unwrap_or(false) {
            for (n, _) in self
                .nets
                .named()
                .into_iter()
                .filter(|(n, _)| n.starts_with("pi."))
            {
                let t =
                    tensor(&format!("bc_best.{n}")).ok_or_else(|| ck(format!("no bc_best.{n}")))?;
                self.best_pi.push((n, t));
            }
        }
        Ok(())
    }

    fn artifacts(&self, dir: &Path) -> Result<(), Error> {
        crate::infogail::plots::training_figures(&self.folds, dir)
    }
}
