//! Rollouts on the native vector env, and generalised advantage estimation.
//!
//! Contract: a [`Collector`] owns a [`VecEnv`] and steps it `n_steps` times per
//! [`Collector::collect`] with actions sampled from an [`ActorCritic`] on each env's input, the
//! newest observations of its episode normalised ([`FrameStack`]: one observation by default,
//! the robot's part of several and the ground truth once with an asymmetric critic), with
//! independent or step-to-step correlated noise ([`correlated_noise`]), clipped to [-1, 1] and
//! scaled ([`env_actions`]) for the env. With [`Collector::teachers`] given, each env's
//! privileged teacher labels every recorded state (its action, [`EnvTrace::teacher`]), for a
//! behaviour-cloning term in the update. The vector env autoresets on the step after an episode
//! ends ("next step" mode): that step's action is ignored and its reward is not a transition, so it
//! is left out of the rollout (one env step in each episode, counted in the env-step total). Every
//! episode's seed comes from [`episode_seed`] (run seed, env index, episode count), set with
//! [`VecEnv::set_autoreset_seed`], and the actions applied since each env's last reset are kept, so
//! [`Collector::restore`] rebuilds the envs, their frames and their teachers exactly after a
//! resume ([`VecEnv::replay_visiting`]: a teacher is shown the states it labelled, in order). Episode
//! ends: a success or failure is terminal (no bootstrap); a time limit is a truncation,
//! bootstrapped with the value of the final observation; a divergence is treated as terminal,
//! because the final observation of a diverged simulation is not a state to bootstrap from; the
//! rollout's end cuts the running episodes, bootstrapped with the value of the current observation.
//! The input's statistics learn from the observations each step returns, or, where the frames are
//! [`Encoding::Differences`], from the inputs those observations make.
//! [`gae`] computes advantages and returns per env from those markers.

use std::collections::VecDeque;
use std::time::Instant;

use hrigym_sim::task::Failure;
use hrigym_sim::task::controllers::Controller;
use hrigym_sim::vec_env::VecEnv;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use tch::Tensor;

use super::actor_critic::ActorCritic;
use super::frames::{Encoding, FrameStack};
use super::mlp_policy::env_actions;
use super::normalize::{RewardScaler, RunningMeanStd};
use crate::error::Error;

/// The seed of env `env`'s `k`-th episode in a run seeded `seed`.
pub fn episode_seed(seed: u64, env: usize, k: u64) -> u64 {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(env as u64);
    r.set_word_pos(u128::from(k) * 2);
    r.next_u64()
}

/// How a transition ends its chain of advantages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// The episode goes on with the next transition.
    Continue,
    /// Success, failure or divergence: nothing after it.
    Terminal,
    /// Truncated (time limit, or the rollout's end): bootstrapped with this value.
    Cut(f32),
}

/// One env's transitions, in order.
#[derive(Debug, Clone, Default)]
pub struct EnvTrace {
    /// Normalised inputs (the [`FrameStack`]'s), the input's length each.
    pub obs: Vec<f32>,
    /// The teacher's action at each recorded state, `action_len` each (empty without
    /// teachers).
    pub teacher: Vec<f32>,
    /// Unclipped actions, `action_len` each.
    pub actions: Vec<f32>,
    /// Log-probabilities of the actions when sampled.
    pub log_probs: Vec<f32>,
    /// Values when sampled.
    pub values: Vec<f32>,
    /// Scaled rewards.
    pub rewards: Vec<f32>,
    /// How each transition ends.
    pub ends: Vec<End>,
}

/// A finished episode's summary.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeStat {
    /// Sum of the raw rewards.
    pub ret: f64,
    /// Steps.
    pub len: usize,
    /// Succeeded.
    pub success: bool,
    /// Failure class (`contact`, `drop`, `timeout`, `diverged`), if any.
    pub failure: Option<Failure>,
    /// Closest the cube came to the receiver's grip (m; handover tasks).
    #[serde(default)]
    pub closest_handover: Option<f64>,
}

/// A rollout's transitions and what happened in it.
#[derive(Debug, Clone, Default)]
pub struct Rollout {
    /// Per env.
    pub traces: Vec<EnvTrace>,
    /// Episodes that ended during it.
    pub episodes: Vec<EpisodeStat>,
    /// Env steps taken (including autoreset steps).
    pub env_steps: usize,
}

/// Advantages and returns (`advantage + value`) of one env's trace ([`crate::rl::gae`]).
pub fn gae(trace: &EnvTrace, gamma: f32, lambda: f32) -> (Vec<f32>, Vec<f32>) {
    let next = |t: usize| match trace.ends[t] {
        End::Terminal => (0.0, 0.0),
        End::Cut(b) => (b, 0.0),
        End::Continue => match trace.values.get(t + 1) {
            Some(v) => (*v, 1.0),
            None => (0.0, 0.0),
        },
    };
    crate::rl::gae::gae_with(&trace.rewards, &trace.values, next, gamma, lambda)
}

/// A rollout flattened for an update, with advantages and returns.
#[derive(Debug)]
pub struct Batch {
    /// `[n, obs]` normalised observations.
    pub obs: Tensor,
    /// `[n, act]` (unclipped).
    pub actions: Tensor,
    /// `[n]` log-probabilities at sampling.
    pub log_probs: Tensor,
    /// `[n]` values at sampling.
    pub values: Tensor,
    /// `[n]` GAE advantages.
    pub advantages: Tensor,
    /// `[n]` (advantage + value).
    pub returns: Tensor,
    /// `[n, act]` the teacher's actions at the states (none without teachers).
    pub teacher: Option<Tensor>,
    /// Transitions.
    pub n: usize,
}

impl Batch {
    /// Every env's transitions back to back, with [`gae`]'s advantages and returns.
    pub fn from_rollout(r: &Rollout, gamma: f32, lambda: f32) -> Self {
        let (mut obs, mut act, mut lp, mut val, mut adv, mut ret) =
            (vec![], vec![], vec![], vec![], vec![], vec![]);
        let mut teacher = vec![];
        for tr in &r.traces {
            let (a, rt) = gae(tr, gamma, lambda);
            obs.extend_from_slice(&tr.obs);
            teacher.extend_from_slice(&tr.teacher);
            act.extend_from_slice(&tr.actions);
            lp.extend_from_slice(&tr.log_probs);
            val.extend_from_slice(&tr.values);
            adv.extend(a);
            ret.extend(rt);
        }
        let n = lp.len();
        Self {
            obs: Tensor::from_slice(&obs).view([n as i64, -1]),
            actions: Tensor::from_slice(&act).view([n as i64, -1]),
            log_probs: Tensor::from_slice(&lp),
            values: Tensor::from_slice(&val),
            advantages: Tensor::from_slice(&adv),
            returns: Tensor::from_slice(&ret),
            teacher: (!teacher.is_empty() && n > 0)
                .then(|| Tensor::from_slice(&teacher).view([n as i64, -1])),
            n,
        }
    }

    /// `1 - Var(R - V) / Var(R)` of the values at sampling (NaN when the returns are constant).
    pub fn explained_variance(&self) -> f64 {
        let var_r = self.returns.var(false).double_value(&[]);
        if var_r == 0.0 {
            return f64::NAN;
        }
        1.0 - (&self.returns - &self.values).var(false).double_value(&[]) / var_r
    }

    /// Advantages normalised to zero mean and unit standard deviation.
    pub fn normalised(adv: &Tensor) -> Tensor {
        if adv.size()[0] < 2 {
            return adv.shallow_clone();
        }
        (adv - adv.mean(tch::Kind::Float)) / (adv.std(true) + 1e-8)
    }
}

/// Per-env episode bookkeeping that survives iterations (and checkpoints).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnvBook {
    /// Episodes started (the current one is number `episodes - 1`).
    pub episodes: u64,
    /// The current episode's seed.
    pub seed: u64,
    /// Actions applied in the current episode (clipped, then scaled).
    pub actions: Vec<f64>,
    /// Raw return so far.
    pub ret: f64,
    /// The action noise's state in the current episode with correlated noise
    /// ([`Collector::noise_correlation`]; empty: none yet, the next draw starts it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub noise: Vec<f32>,
}

/// Steps a vector env for a learner; see the module docs.
pub struct Collector {
    /// The environments.
    pub vec: VecEnv,
    /// Bookkeeping per env.
    pub books: Vec<EnvBook>,
    /// The newest raw observations of each env's episode.
    pub frames: Vec<FrameStack>,
    /// One privileged teacher per env that labels every recorded state (empty: none).
    pub teachers: Vec<Box<dyn Controller>>,
    /// Seed of the run (episode seeds).
    pub seed: u64,
    /// Clip of normalised observations.
    pub clip_obs: f64,
    /// Scale of each clipped action element ([`env_actions`]; empty: none).
    pub action_scale: Vec<f64>,
    /// Correlation `rho` of each action element's noise from one step to the next, per element
    /// (empty: independent draws, SB3's default): the noise follows
    /// `e' = rho e + sqrt(1 - rho^2) z` with standard normal `z`, starting from `z` in every
    /// episode, so each step's noise is still standard normal and the log-probabilities stay
    /// the Gaussian policy's ([`correlated_noise`]).
    pub noise_correlation: Vec<f32>,
    /// Last finished episodes (at most 100), for the running metrics.
    pub recent: VecDeque<EpisodeStat>,
    /// Wall time of the rollouts so far, by part (not state: a resumed run starts at zero).
    pub times: CollectTimes,
}

/// Wall time of [`Collector::collect`] calls, by part (s, summed over calls).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CollectTimes {
    /// The policy and value network (sampling actions, values of cut episodes).
    pub policy_s: f64,
    /// The vector env's steps.
    pub envs_s: f64,
    /// The teachers' labels (privileged controllers, when a BC term is on).
    pub teachers_s: f64,
    /// The whole of the calls (the rest is bookkeeping: inputs, noise, traces, statistics).
    pub total_s: f64,
    /// Env steps taken.
    pub env_steps: u64,
}

impl std::fmt::Debug for Collector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let teachers: Vec<&str> = self.teachers.iter().map(|t| t.name()).collect();
        f.debug_struct("Collector")
            .field("envs", &self.vec.len())
            .field("books", &self.books)
            .field("teachers", &teachers)
            .finish_non_exhaustive()
    }
}

/// One step of AR(1) noise with standard normal marginals: element `i` of `state` becomes
/// `rho[i] state[i] + sqrt(1 - rho[i]^2) z[i]`, or `state` becomes `z` itself when it holds
/// no state yet (an episode's first step).
pub fn correlated_noise(state: &mut Vec<f32>, z: &[f32], rho: &[f32]) {
    if state.len() == z.len() {
        for ((e, z), r) in state.iter_mut().zip(z).zip(rho) {
            *e = r * *e + (1.0 - r * r).sqrt() * z;
        }
    } else {
        *state = z.to_vec();
    }
}

/// How many finished episodes the running metrics average.
pub const RECENT: usize = 100;

impl Collector {
    /// Starts every env on its first episode; each env's input is a copy of `frames` (empty).
    pub fn new(
        mut vec: VecEnv,
        seed: u64,
        clip_obs: f64,
        frames: &FrameStack,
    ) -> Result<Self, Error> {
        let n = vec.len();
        let seeds: Vec<u64> = (0..n).map(|i| episode_seed(seed, i, 0)).collect();
        let frames = vec
            .reset_each(&seeds)?
            .iter()
            .map(|o| {
                let mut f = frames.clone();
                f.clear();
                f.push(o);
                f
            })
            .collect();
        let books = seeds
            .iter()
            .map(|s| EnvBook {
                episodes: 1,
                seed: *s,
                ..Default::default()
            })
            .collect();
        let mut c = Self {
            vec,
            books,
            frames,
            teachers: Vec::new(),
            seed,
            clip_obs,
            action_scale: Vec::new(),
            noise_correlation: Vec::new(),
            recent: VecDeque::new(),
            times: CollectTimes::default(),
        };
        c.arm_autoresets()?;
        Ok(c)
    }

    fn arm_autoresets(&mut self) -> Result<(), Error> {
        for (i, b) in self.books.iter().enumerate() {
            self.vec
                .set_autoreset_seed(i, episode_seed(self.seed, i, b.episodes))?;
        }
        Ok(())
    }

    /// Rebuilds the envs from saved bookkeeping (replaying each current episode).
    pub fn restore(&mut self, books: Vec<EnvBook>) -> Result<(), Error> {
        if books.len() != self.books.len() {
            return Err(Error::bad(
                "checkpoint",
                format!(
                    "{} envs saved, {} configured",
                    books.len(),
                    self.books.len()
                ),
            ));
        }
        let a = self.vec.envs()[0].action_len();
        let mut label = vec![0.0; a];
        for (i, b) in books.iter().enumerate() {
            let frames = &mut self.frames[i];
            frames.clear();
            let mut teacher = self.teachers.get_mut(i);
            self.vec
                .replay_visiting(i, b.seed, &b.actions, &mut |env, obs, acted| {
                    frames.push(obs);
                    if let (Some(t), true) = (teacher.as_mut(), acted) {
                        let p = env.task().privileged(env.world());
                        t.act(env.world(), &p, &mut label);
                    }
                })?;
        }
        self.books = books;
        self.arm_autoresets()
    }

    /// The next step's standard normal action noise of every env (`a` each, back to back):
    /// `n * a` fresh draws from `rng`, carried through each env's noise state when
    /// [`Self::noise_correlation`] is given.
    fn noise(&mut self, n: usize, a: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
        let z: Vec<f32> = (0..n * a).map(|_| rng.sample(StandardNormal)).collect();
        let rho = &self.noise_correlation;
        if rho.is_empty() {
            return z;
        }
        let mut out = Vec::with_capacity(n * a);
        for (b, z) in self.books.iter_mut().zip(z.chunks(a)) {
            correlated_noise(&mut b.noise, z, rho);
            out.extend_from_slice(&b.noise);
        }
        out
    }

    /// Every env's normalised input, back to back.
    fn inputs(&self, stats: &RunningMeanStd) -> Vec<f32> {
        let mut out = Vec::new();
        for f in &self.frames {
            f.input_into(stats, self.clip_obs, &mut out);
        }
        out
    }

    /// The teachers' actions at every env's current state, `a` each (zeros for the envs in
    /// `skip` and without teachers: an autoreset step records nothing).
    fn labels(&mut self, a: usize, skip: &[bool]) -> Vec<f32> {
        if self.teachers.is_empty() {
            return Vec::new();
        }
        let mut out = vec![0.0; skip.len() * a];
        let mut label = vec![0.0; a];
        for (i, t) in self.teachers.iter_mut().enumerate() {
            if skip[i] {
                continue;
            }
            let env = &self.vec.envs()[i];
            let p = env.task().privileged(env.world());
            t.act(env.world(), &p, &mut label);
            for (o, l) in out[i * a..(i + 1) * a].iter_mut().zip(&label) {
                *o = *l as f32;
            }
        }
        out
    }

    /// One rollout of `n_steps` vector steps; see the module docs. `learn_stats` false keeps
    /// `obs_stats` as they are; `rewards` none keeps the raw rewards.
    pub fn collect(
        &mut self,
        net: &ActorCritic,
        obs_stats: &mut RunningMeanStd,
        learn_stats: bool,
        mut rewards: Option<&mut RewardScaler>,
        n_steps: usize,
        rng: &mut ChaCha8Rng,
    ) -> Result<Rollout, Error> {
        let n = self.vec.len();
        if !self.teachers.is_empty() && self.teachers.len() != n {
            return Err(Error::bad(
                "teachers",
                format!("{} teachers for {n} envs", self.teachers.len()),
            ));
        }
        let d = self.frames[0].input_len(self.vec.envs()[0].observation_len());
        let encoding = self.frames[0].encoding();
        let a = net.action_len();
        let start = Instant::now();
        let mut out = Rollout {
            traces: vec![EnvTrace::default(); n],
            ..Default::default()
        };
        for _ in 0..n_steps {
            let x = self.inputs(obs_stats);
            let noise = self.noise(n, a, rng);
            let t = Instant::now();
            let (act, lp, val) = net.sample_with(&x, n, &noise);
            self.times.policy_s += t.elapsed().as_secs_f64();
            let mut clipped = vec![0.0; act.len()];
            env_actions(&act, &self.action_scale, &mut clipped);
            let resetting: Vec<bool> = (0..n).map(|i| self.vec.needs_reset(i)).collect();
            let t = Instant::now();
            let labels = self.labels(a, &resetting);
            self.times.teachers_s += t.elapsed().as_secs_f64();
            let t = Instant::now();
            let steps = self.vec.step(&clipped)?;
            self.times.envs_s += t.elapsed().as_secs_f64();
            self.times.env_steps += n as u64;
            out.env_steps += n;
            let mut raw = vec![0.0; n];
            let mut ended = vec![false; n];
            let active: Vec<bool> = resetting.iter().map(|r| !r).collect();
            for (i, s) in steps.iter().enumerate() {
                if resetting[i] {
                    let b = &mut self.books[i];
                    b.seed = episode_seed(self.seed, i, b.episodes);
                    b.episodes += 1;
                    b.actions.clear();
                    b.noise.clear();
                    b.ret = 0.0;
                    continue;
                }
                let tr = &mut out.traces[i];
                tr.obs.extend_from_slice(&x[i * d..(i + 1) * d]);
                if !labels.is_empty() {
                    tr.teacher.extend_from_slice(&labels[i * a..(i + 1) * a]);
                }
                tr.actions.extend_from_slice(&act[i * a..(i + 1) * a]);
                tr.log_probs.push(lp[i]);
                tr.values.push(val[i]);
                raw[i] = s.reward;
                let b = &mut self.books[i];
                b.actions.extend_from_slice(&clipped[i * a..(i + 1) * a]);
                b.ret += s.reward;
                let done = s.terminated || s.truncated;
                ended[i] = done;
                tr.ends.push(End::Continue);
                if done {
                    // The next episode's seed, for the autoreset of the next step.
                    self.vec
                        .set_autoreset_seed(i, episode_seed(self.seed, i, b.episodes))?;
                    out.episodes.push(EpisodeStat {
                        ret: b.ret,
                        len: b.actions.len() / a,
                        success: s.info.metrics.success,
                        failure: s.info.metrics.failure.or(s.info.failure),
                        closest_handover: s.info.metrics.closest_handover,
                    });
                }
            }
            // Statistics see the observations the step returned (SB3's VecNormalize order);
            // inputs of differences, the inputs those observations make (below).
            if learn_stats && encoding == Encoding::Stack {
                let fresh: Vec<f64> = steps.iter().flat_map(|s| s.obs.iter().copied()).collect();
                obs_stats.update(&fresh);
            }
            let scaled = match rewards.as_deref_mut() {
                Some(r) => r.scale(&raw, &active, &ended),
                None => raw,
            };
            for ((f, s), reset) in self.frames.iter_mut().zip(&steps).zip(&resetting) {
                if *reset {
                    f.clear();
                }
                f.push(&s.obs);
            }
            if learn_stats && encoding == Encoding::Differences {
                let mut fresh = Vec::with_capacity(n * obs_stats.mean.len());
                for f in &self.frames {
                    f.raw_into(&mut fresh);
                }
                obs_stats.update(&fresh);
            }
            for (i, s) in steps.into_iter().enumerate() {
                if !resetting[i] {
                    let tr = &mut out.traces[i];
                    tr.rewards.push(scaled[i] as f32);
                    if s.terminated || s.info.diverged.is_some() {
                        *tr.ends.last_mut().expect("pushed above") = End::Terminal;
                    } else if s.truncated {
                        // The final observation's input: the episode's frames up to it.
                        let mut y = Vec::with_capacity(d);
                        self.frames[i].input_into(obs_stats, self.clip_obs, &mut y);
                        let t = Instant::now();
                        let v = net.values(&y, 1)[0];
                        self.times.policy_s += t.elapsed().as_secs_f64();
                        *tr.ends.last_mut().expect("pushed above") = End::Cut(v);
                    }
                }
            }
        }
        // The rollout's end cuts the running episodes.
        let x = self.inputs(obs_stats);
        let t = Instant::now();
        let v = net.values(&x, n);
        self.times.policy_s += t.elapsed().as_secs_f64();
        for (i, tr) in out.traces.iter_mut().enumerate() {
            if let Some(e) = tr.ends.last_mut()
                && *e == End::Continue
            {
                *e = End::Cut(v[i]);
            }
        }
        for e in &out.episodes {
            if self.recent.len() == RECENT {
                self.recent.pop_front();
            }
            self.recent.push_back(*e);
        }
        self.times.total_s += start.elapsed().as_secs_f64();
        Ok(out)
    }
}
