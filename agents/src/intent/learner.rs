//! `hrigym train intent`: an intent lookahead predictor (attention or LSTM) as a run.
//!
//! Contract: the learner reads a telemanip dataset (`--data`), trains on every `stride`-th
//! complete window of the training operators and validates on every window of the validation
//! operators (the test operators are never read here). One iteration is one epoch: the training
//! windows in an order drawn from the run's seed and the epoch (so a resume needs no generator
//! state), minibatches of `batch`, one Adam step each on the MSE of the normalised
//! displacements ([`crate::intent::model`]). Early stopping: after each epoch the validation
//! loss is measured; the best weights are kept, and the run stops `patience` epochs after the
//! last improvement. Metrics: `train/loss` (the epoch's mean minibatch loss), `val/loss`,
//! `val/mse_1` and `val/mse_m` (rad^2 at lookahead 1 and m), `val/best_epoch`. The state is
//! the current and the best weights, the Adam moments, the scale and the early-stopping
//! counters, so a resume is exact. [`load_model`] returns the best weights (or, with
//! `keep_best = false`, the last epoch's).

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};

use crate::error::Error;
use crate::intent::data::{IntentDataset, Split, Windows, load, windows};
use crate::intent::eval::model_mse;
use crate::intent::model::{IntentModel, ModelConfig, ModelKind};
use crate::intent::policy::PredictiveConfig;
use crate::nn::adam::{Adam, AdamConfig};
use crate::run::{CliInputs, Learner, Metrics};

/// Settings of an intent run (each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IntentRunConfig {
    /// Dataset folder from `hrigym data generate --kind telemanip` (`--data`); a run needs one.
    pub data: Option<PathBuf>,
    /// The network (`--model` sets `model.kind`); window and lookahead must fit the dataset's.
    pub model: ModelConfig,
    /// Adam ([glove-telemanip]: learning rate 1e-4).
    pub adam: AdamConfig,
    /// Minibatch size ([glove-telemanip]: 8 or 16).
    pub batch: usize,
    /// Most epochs ([glove-telemanip]: 200-500).
    pub epochs: usize,
    /// Epochs without a validation improvement before the run stops (0: never early).
    pub patience: usize,
    /// The model a run yields: its best validation weights (true), or its last epoch's (false:
    /// [glove-telemanip]'s fixed number of epochs).
    pub keep_best: bool,
    /// Train on every `stride`-th training window (1: all).
    pub stride: usize,
    /// Seed of the weights and the epochs' orders (set from the run's seed).
    pub seed: u64,
    /// The delay-compensating policy built from this run.
    pub policy: PredictiveConfig,
}

impl Default for IntentRunConfig {
    fn default() -> Self {
        Self {
            data: None,
            model: ModelConfig::default(),
            adam: AdamConfig {
                lr: 1e-4,
                ..AdamConfig::default()
            },
            batch: 16,
            epochs: 200,
            patience: 20,
            keep_best: true,
            stride: 1,
            seed: 0,
            policy: PredictiveConfig::default(),
        }
    }
}

/// Tensors of a set of windows, normalised.
#[derive(Debug)]
struct Batches {
    x: Tensor,
    y: Tensor,
    n: usize,
}

fn batches(model: &IntentModel, w: &Windows) -> Batches {
    let (x, last) = model.inputs(&w.inputs);
    Batches {
        y: model.targets(&w.targets, &last),
        x,
        n: w.n,
    }
}

/// The intent learner.
#[derive(Debug)]
pub struct IntentLearner {
    cfg: IntentRunConfig,
    model: IntentModel,
    params: Vec<Tensor>,
    opt: Adam,
    train: Batches,
    val: Batches,
    val_windows: Windows,
    best: Vec<(String, Tensor)>,
    best_loss: f64,
    best_epoch: usize,
    since_best: usize,
}

fn bad(e: (String, String)) -> Error {
    Error::bad(format!("learner.{}", e.0), e.1)
}

/// Loads the run's dataset and checks it fits the model.
fn dataset(cfg: &IntentRunConfig) -> Result<IntentDataset, Error> {
    let dir = cfg.data.as_ref().ok_or_else(|| {
        Error::bad(
            "learner.data",
            "intent needs a dataset: pass --data DIR (made by `hrigym data generate --kind telemanip`) or set learner.data",
        )
    })?;
    let ds = load(dir)?;
    if cfg.model.window + cfg.model.lookahead > ds.config.window + ds.config.lookahead {
        return Err(Error::bad(
            "learner.model.window",
            format!(
                "window {} + lookahead {}: the dataset's episodes guarantee only {} + {}",
                cfg.model.window, cfg.model.lookahead, ds.config.window, ds.config.lookahead
            ),
        ));
    }
    Ok(ds)
}

/// The split's windows in the model's shape, every `stride`-th.
fn split_windows(ds: &IntentDataset, split: Split, m: &ModelConfig, stride: usize) -> Windows {
    let all = windows(&ds.split(split), m.window, m.lookahead);
    if stride <= 1 {
        return all;
    }
    let mut w = Windows {
        window: all.window,
        lookahead: all.lookahead,
        ..Default::default()
    };
    for i in (0..all.n).step_by(stride) {
        w.inputs
            .extend_from_slice(&all.inputs[i * all.window..(i + 1) * all.window]);
        w.targets
            .extend_from_slice(&all.targets[i * all.lookahead..(i + 1) * all.lookahead]);
        w.age.push(all.age[i]);
        w.n += 1;
    }
    w
}

/// RMS of the training targets' displacement from each window's newest sample (rad), or of the
/// targets themselves when the model is not `relative`.
fn displacement_scale(w: &Windows, relative: bool) -> f64 {
    let mut s = 0.0;
    for (win, t) in w
        .inputs
        .chunks_exact(w.window)
        .zip(w.targets.chunks_exact(w.lookahead))
    {
        let last = if relative { win[w.window - 1] } else { 0.0 };
        s += t.iter().map(|v| (v - last).powi(2)).sum::<f64>();
    }
    (s / (w.n * w.lookahead).max(1) as f64).sqrt().max(1e-6)
}

impl IntentLearner {
    fn loss(&self, b: &Batches) -> f64 {
        tch::no_grad(|| {
            let mut sum = 0.0;
            let chunk = 4096;
            let mut start = 0;
            while start < b.n {
                let len = chunk.min(b.n - start);
                let x = b.x.narrow(0, start as i64, len as i64);
                let y = b.y.narrow(0, start as i64, len as i64);
                let e = (self.model.forward(&x) - y)
                    .square()
                    .sum(Kind::Double)
                    .double_value(&[]);
                sum += e;
                start += len;
            }
            sum / (b.n * self.cfg.model.lookahead).max(1) as f64
        })
    }

    /// The model the run yields: the best validation weights, or the last epoch's where
    /// `keep_best` is false.
    pub fn into_best(mut self) -> Result<IntentModel, Error> {
        let best = std::mem::take(&mut self.best);
        if !best.is_empty() && self.cfg.keep_best {
            self.model
                .load_weights(&|n| best.iter().find(|(k, _)| k == n).map(|(_, t)| t.copy()))
                .map_err(|e| Error::bad("checkpoint", e))?;
        }
        Ok(self.model)
    }
}

/// The model of run folder `dir` (see [`IntentLearner::into_best`]), and the run's settings.
pub fn load_model(dir: &Path) -> Result<(IntentModel, IntentRunConfig), Error> {
    let (file, learner, _) = crate::run::train::load_run::<IntentLearner>(dir)?;
    Ok((learner.into_best()?, file.learner))
}

impl Learner for IntentLearner {
    const ALGO: &'static str = super::ALGO;
    const KEY_METRIC: &'static str = "val/loss";
    type Config = IntentRunConfig;

    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), Error> {
        crate::error::merge_folder("--data", "data", cli.dataset.as_deref(), &mut cfg.data)?;
        if let Some(m) = &cli.model {
            cfg.model.kind = ModelKind::parse(m).ok_or_else(|| {
                Error::bad("--model", format!("'{m}': expected attention or lstm"))
            })?;
        }
        if let Some(m) = cli.lookahead {
            cfg.model.lookahead = m;
        }
        Ok(())
    }

    fn resolve(cfg: &mut Self::Config, seed: u64, _given: &toml::Table) {
        cfg.seed = seed;
    }

    fn iterations(cfg: &Self::Config) -> usize {
        cfg.epochs
    }

    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, Error> {
        if cfg.batch == 0 || cfg.stride == 0 {
            return Err(Error::bad(
                "learner.batch",
                "batch and stride must be at least 1",
            ));
        }
        cfg.model.validate().map_err(bad)?;
        cfg.adam.check("learner.adam.")?;
        let ds = dataset(cfg)?;
        let train_w = split_windows(&ds, Split::Train, &cfg.model, cfg.stride);
        let val_w = split_windows(&ds, Split::Validation, &cfg.model, 1);
        if train_w.n < cfg.batch || val_w.n == 0 {
            return Err(Error::path(
                &ds.dir,
                format!(
                    "{} training and {} validation windows: too few for batch {}",
                    train_w.n, val_w.n, cfg.batch
                ),
            ));
        }
        let scale = displacement_scale(&train_w, cfg.model.relative);
        let model = IntentModel::new(&cfg.model, scale, seed as i64).map_err(bad)?;
        let params = model.parameters();
        let opt = Adam::new(&params, cfg.adam.clone());
        Ok(Self {
            train: batches(&model, &train_w),
            val: batches(&model, &val_w),
            val_windows: val_w,
            cfg: cfg.clone(),
            model,
            params,
            opt,
            best: Vec::new(),
            best_loss: f64::INFINITY,
            best_epoch: 0,
            since_best: 0,
        })
    }

    fn train_step(&mut self, iteration: usize) -> Result<Metrics, Error> {
        let mut order: Vec<i64> = (0..self.train.n as i64).collect();
        let mut rng = ChaCha8Rng::seed_from_u64(self.cfg.seed);
        rng.set_stream(iteration as u64);
        order.shuffle(&mut rng);
        let (mut sum, mut count) = (0.0, 0usize);
        for chunk in order.chunks(self.cfg.batch) {
            let idx = Tensor::from_slice(chunk);
            let x = self.train.x.index_select(0, &idx);
            let y = self.train.y.index_select(0, &idx);
            let loss = (self.model.forward(&x) - y).square().mean(Kind::Float);
            self.opt.backward_step(&self.params, &loss);
            sum += loss.double_value(&[]);
            count += 1;
        }
        let val = self.loss(&self.val);
        if val < self.best_loss {
            self.best_loss = val;
            self.best_epoch = iteration;
            self.since_best = 0;
            self.best = self
                .model
                .weights()
                .into_iter()
                .map(|(n, t)| (n, t.detach().copy()))
                .collect();
        } else {
            self.since_best += 1;
        }
        Ok(vec![
            ("train/loss".into(), sum / count.max(1) as f64),
            ("val/loss".into(), val),
            ("val/best_epoch".into(), self.best_epoch as f64),
        ])
    }

    fn evaluate(&mut self) -> Result<Metrics, Error> {
        let mse = model_mse(&self.model, &self.val_windows);
        Ok(vec![
            ("val/mse_1".into(), mse[0]),
            ("val/mse_m".into(), *mse.last().expect("lookahead >= 1")),
        ])
    }

    fn converged(&self) -> bool {
        self.cfg.patience > 0 && self.since_best >= self.cfg.patience
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        let mut t: Vec<(String, Tensor)> = self
            .model
            .weights()
            .into_iter()
            .map(|(n, w)| (format!("model.{n}"), w))
            .collect();
        t.extend(
            self.best
                .iter()
                .map(|(n, w)| (format!("best.{n}"), w.shallow_clone())),
        );
        t.extend(self.opt.state_tensors());
        t
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({
            "scale": self.model.scale(),
            "parameters": self.model.parameter_count(),
            "best_loss": if self.best_loss.is_finite() { Some(self.best_loss) } else { None },
            "best_epoch": self.best_epoch,
            "since_best": self.since_best,
        })
    }

    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), Error> {
        let scale = state["scale"].as_f64().unwrap_or(f64::NAN);
        if scale != self.model.scale() {
            return Err(Error::bad(
                "checkpoint",
                format!(
                    "its scale {scale} differs from the dataset's {}: was the dataset changed?",
                    self.model.scale()
                ),
            ));
        }
        let ck = |e: String| Error::bad("checkpoint", e);
        self.model
            .load_weights(&|n| tensor(&format!("model.{n}")))
            .map_err(ck)?;
        self.opt.load_state(tensor).map_err(ck)?;
        self.best_loss = state["best_loss"].as_f64().unwrap_or(f64::INFINITY);
        self.best_epoch = state["best_epoch"].as_u64().unwrap_or(0) as usize;
        self.since_best = state["since_best"].as_u64().unwrap_or(0) as usize;
        self.best.clear();
        if self.best_epoch > 0 {
            for (n, _) in self.model.weights() {
                let t = tensor(&format!("best.{n}"))
                    .ok_or_else(|| ck(format!("no best.{n} though best_epoch is set")))?;
                self.best.push((n, t));
            }
        }
        Ok(())
    }
}
