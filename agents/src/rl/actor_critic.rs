//! The Gaussian MLP policy and its separate value network.
//!
//! Contract: [`ActorCritic`] holds, in one `VarStore`, a policy MLP `obs -> hidden (tanh) ->
//! mean` with a state-independent log standard deviation per action (initialised to
//! `log_std_init`), and a value MLP `obs -> hidden (tanh) -> 1`; Stable-Baselines3's
//! `MlpPolicy` layout (separate `pi` and `vf` networks of 64, 64) and its orthogonal
//! initialisation (gain sqrt 2 in hidden layers, 0.01 on the mean, 1 on the value, zero biases).
//! Inputs are normalised observations `[batch, obs]` (f32). Sampling draws its standard normals
//! from the caller's generator, never libtorch's, so rollouts are reproducible and need no
//! libtorch generator state. Actions are Gaussian and unbounded; the env receives them clipped
//! to [-1, 1] (SB3's behaviour for a Box action space without squashing), and the log-probability
//! is that of the unclipped sample. With an asymmetric critic ([`ActorCritic::asymmetric`]) the
//! inputs are the observation followed by the task's privileged ground truth: the policy reads
//! only the observation part, the value network everything (the critic is used in training
//! only, so a deployed policy never needs what a robot cannot see).

use rand::Rng;
use rand_distr::StandardNormal;
use tch::nn::{self, Module};
use tch::{Kind, Tensor};

/// `log N(x; mean, exp(log_std))` summed over the last axis.
pub fn gaussian_log_prob(x: &Tensor, mean: &Tensor, log_std: &Tensor) -> Tensor {
    let z = (x - mean) / log_std.exp();
    let per = z.square() * -0.5 - log_std - 0.5 * (2.0 * std::f64::consts::PI).ln();
    per.sum_dim_intlist(-1, false, Kind::Float)
}

/// Entropy of the diagonal Gaussian, per sample (`[batch]`).
pub fn gaussian_entropy(log_std: &Tensor, batch: i64) -> Tensor {
    let h = (log_std + 0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln()).sum(Kind::Float);
    h.expand([batch], false)
}

fn layers(path: &nn::Path, widths: &[i64], out_gain: f64) -> nn::Sequential {
    let mut seq = nn::seq();
    let last = widths.len() - 2;
    for (i, w) in widths.windows(2).enumerate() {
        let gain = if i == last { out_gain } else { 2f64.sqrt() };
        let cfg = nn::LinearConfig {
            ws_init: nn::Init::Orthogonal { gain },
            bs_init: Some(nn::Init::Const(0.0)),
            bias: true,
        };
        seq = seq.add(nn::linear(path / format!("l{i}"), w[0], w[1], cfg));
        if i < last {
            seq = seq.add_fn(|x| x.tanh());
        }
    }
    seq
}

/// Policy and value networks.
#[derive(Debug)]
pub struct ActorCritic {
    /// Every parameter (policy, log std, value).
    pub vs: nn::VarStore,
    pi: nn::Sequential,
    vf: nn::Sequential,
    log_std: Tensor,
    act: usize,
    /// The policy reads the first this many inputs (an asymmetric critic reads them all).
    actor_inputs: Option<i64>,
}

impl ActorCritic {
    /// Networks for `obs` inputs and `act` actions with `hidden` layer widths; weights from
    /// libtorch's generator (seed it first).
    pub fn new(obs: usize, act: usize, hidden: &[usize], log_std_init: f64) -> Self {
        Self::asymmetric(obs, obs, act, hidden, log_std_init)
    }

    /// As [`Self::new`] with an asymmetric critic: inputs are `obs` values, of which the policy
    /// reads only the first `actor_obs` (the robot's observation) and the value network all
    /// (the observation and the privileged ground truth after it). `actor_obs == obs` is
    /// [`Self::new`].
    pub fn asymmetric(
        obs: usize,
        actor_obs: usize,
        act: usize,
        hidden: &[usize],
        log_std_init: f64,
    ) -> Self {
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let mut pw = vec![actor_obs.min(obs) as i64];
        pw.extend(hidden.iter().map(|h| *h as i64));
        pw.push(act as i64);
        let mut vw = vec![obs as i64];
        vw.extend(hidden.iter().map(|h| *h as i64));
        vw.push(1);
        let root = vs.root();
        let pi = layers(&(&root / "pi"), &pw, 0.01);
        let vf = layers(&(&root / "vf"), &vw, 1.0);
        let log_std = root.var("log_std", &[act as i64], nn::Init::Const(log_std_init));
        Self {
            vs,
            pi,
            vf,
            log_std,
            act,
            actor_inputs: (actor_obs < obs).then_some(actor_obs as i64),
        }
    }

    /// How many of the inputs the policy reads (all but the privileged tail with an
    /// asymmetric critic).
    pub fn actor_inputs(&self, obs: usize) -> usize {
        self.actor_inputs.map_or(obs, |n| n as usize)
    }

    /// Every variable by name (`pi.l0.weight`, `log_std`, `vf.l1.bias`, ...), sorted by name.
    pub fn named(&self) -> Vec<(String, Tensor)> {
        let mut v: Vec<(String, Tensor)> = self.vs.variables().into_iter().collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    /// The policy's parameters (mean network and log std), in [`ActorCritic::named`] order.
    pub fn policy_params(&self) -> Vec<Tensor> {
        self.named()
            .into_iter()
            .filter(|(n, _)| n.starts_with("pi.") || n == "log_std")
            .map(|(_, t)| t)
            .collect()
    }

    /// The value network's parameters, in [`ActorCritic::named`] order.
    pub fn value_params(&self) -> Vec<Tensor> {
        self.named()
            .into_iter()
            .filter(|(n, _)| n.starts_with("vf."))
            .map(|(_, t)| t)
            .collect()
    }

    /// Actions per sample.
    pub fn action_len(&self) -> usize {
        self.act
    }

    /// The policy's mean `[batch, act]`.
    pub fn mean(&self, obs: &Tensor) -> Tensor {
        match self.actor_inputs {
            Some(n) => self.pi.forward(&obs.narrow(-1, 0, n)),
            None => self.pi.forward(obs),
        }
    }

    /// The value `[batch]`.
    pub fn value(&self, obs: &Tensor) -> Tensor {
        self.vf.forward(obs).squeeze_dim(-1)
    }

    /// The log standard deviations `[act]`.
    pub fn log_std(&self) -> &Tensor {
        &self.log_std
    }

    /// Log-probabilities `[batch]` of `actions` and the entropy `[batch]`, with gradients.
    pub fn evaluate(&self, obs: &Tensor, actions: &Tensor) -> (Tensor, Tensor) {
        let mean = self.mean(obs);
        let lp = gaussian_log_prob(actions, &mean, &self.log_std);
        let n = obs.size()[0];
        (lp, gaussian_entropy(&self.log_std, n))
    }

    /// Samples actions for a batch of observations (`n` rows of `obs_len`): returns the
    /// unclipped actions, their log-probabilities and the values, without gradients.
    pub fn sample(
        &self,
        obs: &[f32],
        n: usize,
        rng: &mut impl Rng,
    ) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        let noise: Vec<f32> = (0..n * self.act)
            .map(|_| rng.sample::<f32, _>(StandardNormal))
            .collect();
        self.sample_with(obs, n, &noise)
    }

    /// [`Self::sample`] with the standard normal noise given (`n` rows of `action_len`): the
    /// actions are `mean + std * noise`, their log-probabilities those of the Gaussian policy.
    pub fn sample_with(
        &self,
        obs: &[f32],
        n: usize,
        noise: &[f32],
    ) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
        tch::no_grad(|| {
            let x = Tensor::from_slice(obs).view([n as i64, -1]);
            let mean = self.mean(&x);
            let eps = Tensor::from_slice(noise).view([n as i64, self.act as i64]);
            let a = &mean + self.log_std.exp() * eps;
            let lp = gaussian_log_prob(&a, &mean, &self.log_std);
            let v = self.value(&x);
            (to_vec(&a), to_vec(&lp), to_vec(&v))
        })
    }

    /// Values of `n` observations, without gradients.
    pub fn values(&self, obs: &[f32], n: usize) -> Vec<f32> {
        tch::no_grad(|| to_vec(&self.value(&Tensor::from_slice(obs).view([n as i64, -1]))))
    }

    /// The deterministic action (the mean) of one observation.
    pub fn act_mean(&self, obs: &[f32]) -> Vec<f32> {
        tch::no_grad(|| to_vec(&self.mean(&Tensor::from_slice(obs).view([1, -1]))))
    }
}

/// A float tensor's values.
pub fn to_vec(t: &Tensor) -> Vec<f32> {
    let t = t.to_kind(Kind::Float).contiguous().view([-1]);
    Vec::<f32>::try_from(&t).unwrap_or_default()
}
