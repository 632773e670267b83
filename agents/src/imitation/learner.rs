//! `hrigym train bc|dagger`: the imitation learner as a run; see [`crate::imitation`].
//!
//! Contract: iteration `i` collects `episodes` episodes on seeds
//! [`crate::rl::rollout::episode_seed`]`(seed, i, k)` with the teacher's share
//! `schedule.beta(i)` ([`super::collect`]), merges their observations into the running
//! statistics, appends their rows to the dataset and trains the student `epochs` epochs over
//! the whole dataset (minibatch order from the run's seed, stream `i`). Metrics: `rollout/*` of
//! the iteration's episodes (the mixture's, the student's alone once beta is 0), `train/beta`,
//! `train/loss` (the last epoch's mean squared error per action element, plus the smoothness
//! term with `smoothness` above 0), `train/loss_first`
//! (the first epoch's), `data/rows`, `data/student_rows` (the dataset's states the student's
//! action led to), `time/env_steps`, and at evaluations `eval/*` of the student alone on seeds
//! `eval_seed..` ([`crate::rl::learner::evaluate_mean_policy`]). Teacher labels equal dataset
//! rows: each recorded state is labelled once.

use std::path::Path;
use std::sync::Arc;

use hrigym_sim::env::{Env, EnvConfig};
use hrigym_sim::handles::SceneHandles;
use hrigym_sim::scene::load_model_with;
use hrigym_sim::task::controllers::Controller;
use hrigym_sim::vec_env::VecEnv;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use super::collect::{collect, teachers_for};
use super::config::{BcSchedule, DaggerSchedule, ImitationConfig, Schedule};
use super::dataset::Dataset;
use crate::error::Error;
use crate::nn::adam::{Adam, AdamConfig};
use crate::rl::actor_critic::ActorCritic;
use crate::rl::frames::{Encoding, FrameStack, differences_into, rows_back};
use crate::rl::learner::{episode_metrics, evaluate_mean_policy, load_net};
use crate::rl::normalize::RunningMeanStd;
use crate::rl::rollout::{EpisodeStat, episode_seed};
use crate::run::{CliInputs, Learner, Metrics};

/// An imitation learner with schedule `S`.
pub struct ImitationLearner<S: Schedule> {
    cfg: ImitationConfig<S>,
    net: ActorCritic,
    opt: Adam,
    stats: RunningMeanStd,
    data: Dataset,
    vec: VecEnv,
    teachers: Vec<Box<dyn Controller>>,
    eval_env: Env,
    env_steps: usize,
}

impl<S: Schedule> std::fmt::Debug for ImitationLearner<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ImitationLearner")
            .field("algo", &S::ALGO)
            .field("rows", &self.data.len())
            .finish_non_exhaustive()
    }
}

/// `hrigym train bc`.
pub type BcLearner = ImitationLearner<BcSchedule>;
/// `hrigym train dagger`.
pub type DaggerLearner = ImitationLearner<DaggerSchedule>;

/// For each row of `data`, the rows of the `history` frames its input holds (newest first).
fn frame_rows(data: &Dataset, history: usize) -> Vec<Vec<usize>> {
    let episode: Vec<(u32, u64)> = data
        .iteration
        .iter()
        .zip(&data.episode_seed)
        .map(|(i, s)| (*i, *s))
        .collect();
    rows_back(&episode, &data.step, history)
}

/// Calls `each` with every row's input before normalisation under `frames`' encoding: the
/// row's observations of its frames, newest first (stacked), or [`differences_into`]'s.
fn for_each_raw(data: &Dataset, frames: &FrameStack, mut each: impl FnMut(&[f64])) {
    let d = data.obs_len;
    let h = frames.history();
    let mut x = Vec::with_capacity(d * h);
    let mut raw = Vec::with_capacity(d * h);
    for rows in frame_rows(data, h) {
        x.clear();
        for j in rows {
            x.extend(data.obs_row(j).iter().map(|v| f64::from(*v)));
        }
        match frames.encoding() {
            Encoding::Stack => each(&x),
            Encoding::Differences => {
                raw.clear();
                differences_into(x.chunks_exact(d), &mut raw);
                each(&raw);
            }
        }
    }
}

/// The student's normalised inputs of every row of `data`, built by `frames`' rule
/// ([`crate::rl::frames`]: its history and encoding) from the rows before it in its episode.
pub fn inputs(stats: &RunningMeanStd, clip: f64, data: &Dataset, frames: &FrameStack) -> Vec<f32> {
    let mut out = Vec::with_capacity(data.len() * frames.input_len(data.obs_len));
    // Stacked frames are normalised one by one with the observation's statistics, which
    // normalise_into does to consecutive chunks of the observation's length.
    for_each_raw(data, frames, |x| stats.normalize_into(x, clip, &mut out));
    out
}

/// The rows that `frames`' statistics take in from fresh `data`: its observations (stacked
/// frames) or every row's input before normalisation (differences).
pub fn stats_rows(data: &Dataset, frames: &FrameStack) -> Vec<f64> {
    match frames.encoding() {
        Encoding::Stack => data.obs.iter().map(|v| f64::from(*v)).collect(),
        Encoding::Differences => {
            let mut out = Vec::with_capacity(data.len() * frames.input_len(data.obs_len));
            for_each_raw(data, frames, |x| out.extend_from_slice(x));
            out
        }
    }
}

impl<S: Schedule> ImitationLearner<S> {
    /// The aggregated dataset so far.
    pub fn dataset(&self) -> &Dataset {
        &self.data
    }

    /// `epochs` epochs over the dataset ([`fit`]); returns the first and last epoch's mean loss.
    fn fit(&mut self, iteration: usize) -> (f64, f64) {
        let frames = self.cfg.frame_stack();
        let (d, a) = (frames.input_len(self.data.obs_len), self.data.act_len);
        let n = self.data.len() as i64;
        let x = inputs(&self.stats, self.cfg.clip_obs, &self.data, &frames);
        let x = Tensor::from_slice(&x).view([n, d as i64]);
        let y = Tensor::from_slice(&self.data.labels).view([n, a as i64]);
        let mut rng = ChaCha8Rng::seed_from_u64(self.cfg.seed);
        rng.set_stream(iteration as u64);
        let smooth = (self.cfg.smoothness > 0.0).then(|| {
            let prev: Vec<i64> = frame_rows(&self.data, 2)
                .iter()
                .map(|r| r[1] as i64)
                .collect();
            (Tensor::from_slice(&prev), self.cfg.smoothness)
        });
        fit(
            &self.net,
            &mut self.opt,
            (&x, &y),
            smooth.as_ref().map(|(p, w)| (p, *w)),
            (self.cfg.epochs, self.cfg.batch_size),
            &mut rng,
        )
    }
}

/// Trains `net`'s mean toward targets `y` (`[n, act]`) from inputs `x` (`[n, obs]`, already
/// normalised): `epochs` passes in a fresh order from `rng` each, one Adam step per minibatch
/// of `batch` rows on the mean squared error, plus with `smooth = (prev, w)` the smoothness
/// term `w * mean |mu(x_i) - mu(x_prev[i])|^2` (`prev`: each row's row one step before, itself
/// at an episode's start). Returns the first and the last epoch's mean loss, the whole
/// objective (NaN without an epoch).
pub fn fit(
    net: &ActorCritic,
    opt: &mut Adam,
    (x, y): (&Tensor, &Tensor),
    smooth: Option<(&Tensor, f64)>,
    (epochs, batch): (usize, usize),
    rng: &mut ChaCha8Rng,
) -> (f64, f64) {
    let params = net.policy_params();
    let mut order: Vec<i64> = (0..x.size()[0]).collect();
    let (mut first, mut last) = (f64::NAN, f64::NAN);
    for epoch in 0..epochs {
        order.shuffle(rng);
        let (mut sum, mut batches) = (0.0, 0usize);
        for chunk in order.chunks(batch.max(1)) {
            let idx = Tensor::from_slice(chunk);
            let xb = x.index_select(0, &idx);
            let yb = y.index_select(0, &idx);
            let mu = net.mean(&xb);
            let fit = (&mu - yb).square().mean(Kind::Float);
            let loss = match smooth {
                Some((prev, w)) => {
                    let xp = x.index_select(0, &prev.index_select(0, &idx));
                    fit + (mu - net.mean(&xp)).square().mean(Kind::Float) * w
                }
                None => fit,
            };
            opt.backward_step(&params, &loss);
            sum += loss.double_value(&[]);
            batches += 1;
        }
        let mean = sum / batches.max(1) as f64;
        if epoch == 0 {
            first = mean;
        }
        last = mean;
    }
    (first, last)
}

impl<S: Schedule> Learner for ImitationLearner<S> {
    const ALGO: &'static str = S::ALGO;
    const KEY_METRIC: &'static str = "rollout/success_rate";
    const SELECT_BY: &'static [&'static str] = &["eval/success_rate", "eval/return"];
    type Config = ImitationConfig<S>;

    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), Error> {
        if let Some(t) = &cli.task {
            match &cfg.task {
                Some(f) if f != t => {
                    return Err(Error::bad(
                        "--task",
                        format!("{t} contradicts learner.task = {f} in the config file"),
                    ));
                }
                _ => cfg.task = Some(t.clone()),
            }
        }
        if let Some(e) = cli.episodes {
            cfg.episodes = e;
        }
        if let Some(t) = &cli.teacher {
            let default = ImitationConfig::<S>::default().teacher;
            if cfg.teacher != default && &cfg.teacher != t {
                return Err(Error::bad(
                    "--teacher",
                    format!(
                        "{t} contradicts learner.teacher = {} in the config file",
                        cfg.teacher
                    ),
                ));
            }
            cfg.teacher = t.clone();
        }
        if cli.dataset.is_some() || cli.model.is_some() {
            return Err(Error::bad(
                S::ALGO,
                "collects its own demonstrations from the teacher: --dataset and --model do not apply",
            ));
        }
        Ok(())
    }

    fn resolve(cfg: &mut Self::Config, seed: u64, _given: &toml::Table) {
        cfg.seed = seed;
    }

    fn iterations(cfg: &Self::Config) -> usize {
        cfg.iterations
    }

    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, Error> {
        cfg.validate()?;
        let task = cfg.task_name()?;
        let tcfg = cfg.env_task_config()?;
        let model = Arc::new(load_model_with(
            Path::new(hrigym_sim::DEFAULT_SCENE),
            tcfg.settings().physics(),
        )?);
        let handles = Arc::new(SceneHandles::resolve(&model)?);
        let vec = VecEnv::new(
            model.clone(),
            handles.clone(),
            task,
            &tcfg,
            &EnvConfig::default(),
            cfg.n_envs,
            cfg.threads,
        )?;
        let teachers = teachers_for(&vec, task, &cfg.teacher, "learner.teacher")?;
        let eval_env = Env::new(model, handles, task, tcfg, EnvConfig::default())?;
        let (obs, act) = (eval_env.observation_len(), eval_env.action_len());
        tch::manual_seed(seed as i64);
        let frames = cfg.frame_stack();
        let net = ActorCritic::new(frames.input_len(obs), act, &cfg.hidden, 0.0);
        let opt = Adam::new(
            &net.policy_params(),
            AdamConfig {
                lr: cfg.lr,
                ..AdamConfig::default()
            },
        );
        Ok(Self {
            cfg: cfg.clone(),
            net,
            opt,
            stats: RunningMeanStd::new(frames.stats_len(obs)),
            data: Dataset::new(obs, act),
            vec,
            teachers,
            eval_env,
            env_steps: 0,
        })
    }

    fn steps_per_iteration(_cfg: &Self::Config) -> Option<usize> {
        None
    }

    fn train_step(&mut self, iteration: usize) -> Result<Metrics, Error> {
        let beta = self.cfg.schedule.beta(iteration);
        let seeds: Vec<u64> = (0..self.cfg.episodes as u64)
            .map(|k| episode_seed(self.cfg.seed, iteration, k))
            .collect();
        let (net, stats, clip) = (&self.net, &self.stats, self.cfg.clip_obs);
        let frames = self.cfg.frame_stack();
        let d = frames.input_len(self.data.obs_len);
        let mut student = |stacks: &[FrameStack]| {
            let mut x = Vec::with_capacity(stacks.len() * d);
            for f in stacks {
                f.input_into(stats, clip, &mut x);
            }
            tch::no_grad(|| {
                let t = Tensor::from_slice(&x).view([stacks.len() as i64, -1]);
                crate::rl::actor_critic::to_vec(&net.mean(&t))
            })
        };
        let got = collect(
            &mut self.vec,
            &mut self.teachers,
            &seeds,
            beta,
            iteration as u32,
            (&frames, self.cfg.action_filter),
            &mut student,
        )?;
        self.env_steps += got.env_steps;
        self.stats.update(&stats_rows(&got.rows, &frames));
        self.data.append(&got.rows);
        let (first, last) = self.fit(iteration);
        let eps: Vec<&EpisodeStat> = got.episodes.iter().collect();
        let mut m = episode_metrics("rollout", &eps);
        m.extend([
            ("train/beta".into(), beta),
            ("train/loss".into(), last),
            ("train/loss_first".into(), first),
            ("data/rows".into(), self.data.len() as f64),
            (
                "data/student_rows".into(),
                self.data.by_student.iter().filter(|b| **b).count() as f64,
            ),
            ("time/env_steps".into(), self.env_steps as f64),
        ]);
        Ok(m)
    }

    fn evaluate(&mut self) -> Result<Metrics, Error> {
        evaluate_mean_policy(
            &mut self.eval_env,
            &self.net,
            &self.stats,
            self.cfg.clip_obs,
            (&[], self.cfg.action_filter),
            &self.cfg.frame_stack(),
            self.cfg.eval_seed,
            self.cfg.eval_episodes,
        )
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        let mut t: Vec<(String, Tensor)> = self
            .net
            .named()
            .into_iter()
            .map(|(n, w)| (format!("net.{n}"), w))
            .collect();
        t.extend(self.opt.state_tensors());
        let (n, d, a) = (
            self.data.len() as i64,
            self.data.obs_len as i64,
            self.data.act_len as i64,
        );
        let meta: Vec<i64> = (0..self.data.len())
            .flat_map(|i| {
                [
                    i64::from(self.data.iteration[i]),
                    // The seed's bits, read back with `as u64`.
                    self.data.episode_seed[i] as i64,
                    i64::from(self.data.step[i]),
                    i64::from(self.data.by_student[i]),
                ]
            })
            .collect();
        t.extend([
            (
                "data.obs".to_string(),
                Tensor::from_slice(&self.data.obs).view([n, d]),
            ),
            (
                "data.labels".to_string(),
                Tensor::from_slice(&self.data.labels).view([n, a]),
            ),
            (
                "data.executed".to_string(),
                Tensor::from_slice(&self.data.executed).view([n, a]),
            ),
            (
                "data.meta".to_string(),
                Tensor::from_slice(&meta).view([n, 4]),
            ),
        ]);
        t
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "obs_stats": self.stats.to_json(),
            "env_steps": self.env_steps,
        })
    }

    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), Error> {
        let ck = |e: String| Error::bad("checkpoint", e);
        load_net(&self.net, tensor).map_err(ck)?;
        self.opt.load_state(tensor).map_err(ck)?;
        self.stats
            .from_json(&state["obs_stats"])
            .map_err(|e| ck(format!("obs_stats: {e}")))?;
        self.env_steps = state["env_steps"].as_u64().unwrap_or(0) as usize;
        let get = |name: &str| tensor(name).ok_or_else(|| ck(format!("no {name}")));
        let f32s = |t: Tensor| -> Vec<f32> {
            Vec::<f32>::try_from(&t.to_kind(Kind::Float).contiguous().view([-1]))
                .unwrap_or_default()
        };
        let mut data = Dataset::new(self.data.obs_len, self.data.act_len);
        data.obs = f32s(get("data.obs")?);
        data.labels = f32s(get("data.labels")?);
        data.executed = f32s(get("data.executed")?);
        let meta = get("data.meta")?;
        let meta = Vec::<i64>::try_from(&meta.to_kind(Kind::Int64).contiguous().view([-1]))
            .map_err(|e| ck(format!("data.meta: {e}")))?;
        if meta.len() % 4 != 0 {
            return Err(ck(format!(
                "data.meta has {} values, not rows of 4",
                meta.len()
            )));
        }
        for r in meta.chunks_exact(4) {
            data.iteration.push(r[0] as u32);
            data.episode_seed.push(r[1] as u64);
            data.step.push(r[2] as u32);
            data.by_student.push(r[3] != 0);
        }
        data.check().map_err(ck)?;
        self.data = data;
        Ok(())
    }
}
