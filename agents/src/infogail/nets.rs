//! InfoGAIL's networks ([infogail-thesis], Figure 4.13): generator, discriminator, posterior with its
//! target copy, and value, tanh everywhere.
//!
//! Contract: [`Nets`] holds in one `VarStore`
//! - the generator (policy) `pi(a | s, c)`: the standardised state and the one-hot code each
//!   through their own hidden layer (`pi.s`, `pi.c`), concatenated, one joint hidden layer, and
//!   an output `tanh(.) * bound` (the mean action in data units); the Gaussian's standard
//!   deviation is fixed (`action_std`, [infogail-thesis]'s 0.008), not learned;
//! - the discriminator `D(s, a)` (`d`), a logit of "generated" (label 1 for generated pairs,
//!   0 for the expert's), on the concatenated standardised state and action;
//! - the posterior `Q(c | s, a)` (`q`) with softmax outputs, and its target copy (`qt`), which
//!   starts equal to it and follows `qt <- 0.5 q + 0.5 qt` ([`Nets::polyak`]);
//! - the value `V(s, c)` (`v`) on the concatenated state and code.
//!
//! Every input is standardised by a [`Normaliser`] fitted on the training split. Parameters of
//! one network come from [`Nets::params`] in name order, so optimiser states and flat vectors
//! have a fixed layout.

use tch::nn::{self, Module};
use tch::{Kind, Tensor};

use super::data::Normaliser;
use crate::nn::mlp::Mlp;
use crate::rl::actor_critic::gaussian_log_prob;

/// Network sizes.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetConfig {
    /// Width of every hidden layer (64).
    pub hidden: usize,
    /// Hidden layers of the discriminator, posterior and value networks (2).
    pub layers: usize,
}

impl Default for NetConfig {
    fn default() -> Self {
        Self {
            hidden: 64,
            layers: 2,
        }
    }
}

/// The five networks; see the module docs.
#[derive(Debug)]
pub struct Nets {
    /// Every variable.
    pub vs: nn::VarStore,
    pi_s: nn::Linear,
    pi_c: nn::Linear,
    pi_h: nn::Linear,
    pi_out: nn::Linear,
    d: Mlp,
    q: Mlp,
    qt: Mlp,
    v: Mlp,
    state_mean: Tensor,
    state_std: Tensor,
    action_std: Tensor,
    bound: Tensor,
    log_std: Tensor,
    /// Features per frame (action width).
    pub dims: usize,
    /// State width.
    pub state_len: usize,
    /// Codes.
    pub codes: usize,
}

fn widths(input: usize, cfg: &NetConfig, out: usize) -> Vec<i64> {
    let mut w = vec![input as i64];
    w.extend(std::iter::repeat_n(cfg.hidden as i64, cfg.layers.max(1)));
    w.push(out as i64);
    w
}

fn f32s(v: &[f64]) -> Tensor {
    Tensor::from_slice(&v.iter().map(|x| *x as f32).collect::<Vec<_>>())
}

impl Nets {
    /// Fresh networks (weights from libtorch's generator: seed it first) for states of
    /// `window` frames of `norm`'s features, `codes` codes and Gaussian std `action_std`.
    pub fn new(cfg: &NetConfig, norm: &Normaliser, window: usize, codes: usize, std: f64) -> Self {
        let dims = norm.feature_mean.len();
        let state_len = window * dims;
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let root = vs.root();
        let h = cfg.hidden as i64;
        let pi = &root / "pi";
        let lin = |p: &str, i: i64, o: i64| nn::linear(&pi / p, i, o, Default::default());
        let pi_s = lin("s", state_len as i64, h);
        let pi_c = lin("c", codes as i64, h);
        let pi_h = lin("h", 2 * h, h);
        let pi_out = lin("out", h, dims as i64);
        let d = Mlp::new(&(&root / "d"), &widths(state_len + dims, cfg, 1));
        let q = Mlp::new(&(&root / "q"), &widths(state_len + dims, cfg, codes));
        let qt = Mlp::new(&(&root / "qt"), &widths(state_len + dims, cfg, codes));
        let v = Mlp::new(&(&root / "v"), &widths(state_len + codes, cfg, 1));
        let tile = |x: &[f64]| -> Vec<f64> { (0..window).flat_map(|_| x.to_vec()).collect() };
        let nets = Self {
            pi_s,
            pi_c,
            pi_h,
            pi_out,
            d,
            q,
            qt,
            v,
            state_mean: f32s(&tile(&norm.feature_mean)),
            state_std: f32s(&tile(&norm.feature_std)),
            action_std: f32s(&norm.action_std),
            bound: f32s(&norm.action_bound),
            log_std: f32s(&vec![std.ln(); dims]),
            dims,
            state_len,
            codes,
            vs,
        };
        nets.copy_target();
        nets
    }

    /// Every variable by name, sorted.
    pub fn named(&self) -> Vec<(String, Tensor)> {
        let mut v: Vec<(String, Tensor)> = self.vs.variables().into_iter().collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    /// The parameters whose names start with `prefix.` (`pi`, `d`, `q`, `qt`, `v`), by name.
    pub fn params(&self, prefix: &str) -> Vec<Tensor> {
        let p = format!("{prefix}.");
        self.named()
            .into_iter()
            .filter(|(n, _)| n.starts_with(&p))
            .map(|(_, t)| t)
            .collect()
    }

    /// Copies the posterior into its target.
    pub fn copy_target(&self) {
        tch::no_grad(|| {
            for (mut t, q) in self.params("qt").into_iter().zip(self.params("q")) {
                t.copy_(&q);
            }
        });
    }

    /// `qt <- tau q + (1 - tau) qt`.
    pub fn polyak(&self, tau: f64) {
        tch::no_grad(|| {
            for (mut t, q) in self.params("qt").into_iter().zip(self.params("q")) {
                let mixed = &q * tau + &t * (1.0 - tau);
                t.copy_(&mixed);
            }
        });
    }

    fn norm_state(&self, s: &Tensor) -> Tensor {
        (s - &self.state_mean) / &self.state_std
    }

    fn sa(&self, s: &Tensor, a: &Tensor) -> Tensor {
        Tensor::cat(&[self.norm_state(s), a / &self.action_std], 1)
    }

    /// The generator's mean action `[n, dims]` for states `[n, state_len]` and codes `[n, codes]`.
    pub fn mean(&self, s: &Tensor, c: &Tensor) -> Tensor {
        let hs = self.pi_s.forward(&self.norm_state(s)).tanh();
        let hc = self.pi_c.forward(c).tanh();
        let h = self.pi_h.forward(&Tensor::cat(&[hs, hc], 1)).tanh();
        self.pi_out.forward(&h).tanh() * &self.bound
    }

    /// The fixed log standard deviation `[dims]`.
    pub fn log_std(&self) -> &Tensor {
        &self.log_std
    }

    /// Log-probabilities `[n]` of actions under the generator.
    pub fn log_prob(&self, s: &Tensor, c: &Tensor, a: &Tensor) -> Tensor {
        gaussian_log_prob(a, &self.mean(s, c), &self.log_std)
    }

    /// The discriminator's logits `[n]` (of "generated").
    pub fn d_logit(&self, s: &Tensor, a: &Tensor) -> Tensor {
        self.d.forward(&self.sa(s, a)).squeeze_dim(-1)
    }

    /// The posterior's log-probabilities `[n, codes]` (`target`: the target copy).
    pub fn q_log_probs(&self, s: &Tensor, a: &Tensor, target: bool) -> Tensor {
        let net = if target { &self.qt } else { &self.q };
        net.forward(&self.sa(s, a)).log_softmax(-1, Kind::Float)
    }

    /// The value `[n]`.
    pub fn value(&self, s: &Tensor, c: &Tensor) -> Tensor {
        self.v
            .forward(&Tensor::cat(&[self.norm_state(s), c.shallow_clone()], 1))
            .squeeze_dim(-1)
    }
}

/// One-hot codes `[n, codes]` of class indices.
pub fn one_hot(classes: &[i64], codes: usize) -> Tensor {
    Tensor::from_slice(classes)
        .one_hot(codes as i64)
        .to_kind(Kind::Float)
}
