//! `hrigym train smeirl`: SMEIRL's linear reward as a run ([target-pred]'s first IRL method).
//!
//! Contract: the learner reads a reach dataset like MEDIRL's ([`crate::irl::runs::IrlSetup`]),
//! draws the proposal samples (from each demonstration's start) once from a generator seeded by
//! the run's seed (so a resume draws the same ones) and takes one Adam step on -L(w) per iteration ([`crate::irl::smeirl`]).
//! Metrics: `train/loss` (-L before the step), `train/grad_norm` (|dL/dw|), `train/w_<feature>`;
//! at evaluations the validation metrics of [`crate::irl::runs::validate`]. Early stop as MEDIRL's.
//! The state is w and the Adam moments (and the loss history). At the end the maps of
//! [`crate::irl::maps`] go into `plots/`. [`load_model`] rebuilds a run's per-goal policies.

use std::path::Path;
use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tch::Tensor;

use crate::error::Error;
use crate::eval::data::Split;
use crate::irl::IrlError;
use crate::irl::features::FEATURE_NAMES;
use crate::irl::model::GoalModel;
use crate::irl::runs::{
    IrlData, IrlLearner, IrlSetup, apply_dataset, converged, evaluate_irl, load_irl, model_of,
};
use crate::irl::smeirl::{Smeirl, SmeirlConfig, SmeirlData};
use crate::irl::soft_vi::SoftViConfig;
use crate::nn::adam::Adam;
use crate::run::{CliInputs, Learner, Metrics};

/// Settings of a SMEIRL run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmeirlRunConfig {
    /// Data, MDP, features, inference and gaze prior.
    #[serde(flatten)]
    pub data: IrlData,
    /// Iterations (one Adam step each) at most.
    pub iterations: usize,
    /// Early stop: relative change of `train/loss` over `patience` iterations below this.
    pub convergence: f64,
    /// Iterations the convergence test looks back.
    pub patience: usize,
    /// The learner.
    pub smeirl: SmeirlConfig,
}

impl Default for SmeirlRunConfig {
    fn default() -> Self {
        Self {
            data: IrlData::default(),
            iterations: 400,
            convergence: 1e-5,
            patience: 20,
            smeirl: SmeirlConfig::default(),
        }
    }
}

/// The SMEIRL learner.
#[derive(Debug)]
pub struct SmeirlLearner {
    cfg: SmeirlRunConfig,
    setup: IrlSetup,
    model: Smeirl,
    data: SmeirlData,
    opt: Adam,
    history: Vec<f64>,
}

impl SmeirlLearner {
    /// A fresh learner on a split already read.
    pub fn from_split(cfg: &SmeirlRunConfig, seed: u64, split: &Split) -> Result<Self, Error> {
        Self::with_setup(cfg, seed, IrlSetup::from_split(split, &cfg.data)?)
    }

    /// Every setting in its range, or an error naming the first that is not; checked before
    /// the data are read.
    fn check(cfg: &SmeirlRunConfig) -> Result<(), Error> {
        let s = &cfg.smeirl;
        crate::error::check_fields(
            "learner.",
            &[
                ("iterations", cfg.iterations >= 1, "at least 1"),
                (
                    "smeirl.samples_per_demo",
                    (1..=100_000).contains(&s.samples_per_demo),
                    "in 1..=100000",
                ),
                (
                    "smeirl.proposal_sharpness",
                    s.proposal_sharpness.is_finite() && s.proposal_sharpness >= 0.0,
                    "a finite number >= 0",
                ),
                (
                    "smeirl.max_length_factor",
                    s.max_length_factor.is_finite() && s.max_length_factor >= 1.0,
                    "at least 1",
                ),
                (
                    "smeirl.l2",
                    s.l2.is_finite() && s.l2 >= 0.0,
                    "a finite number >= 0",
                ),
                (
                    "smeirl.soft_vi.gamma",
                    s.soft_vi.gamma > 0.0 && s.soft_vi.gamma < 1.0,
                    "0 < gamma < 1 (a linear reward may be positive)",
                ),
            ],
        )?;
        s.soft_vi.check("learner.smeirl.soft_vi.")?;
        s.adam.check("learner.smeirl.adam.")
    }

    fn with_setup(cfg: &SmeirlRunConfig, seed: u64, setup: IrlSetup) -> Result<Self, Error> {
        Self::check(cfg)?;
        let s = &cfg.smeirl;
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5e_1e1f);
        let data = SmeirlData::new(&setup.demos, s, &mut rng)?;
        let model = Smeirl::new(data.width);
        let opt = Adam::new(std::slice::from_ref(&model.w), s.adam.clone());
        Ok(Self {
            cfg: cfg.clone(),
            setup,
            model,
            data,
            opt,
            history: Vec::new(),
        })
    }

    /// The per-goal policies of the current reward.
    pub fn model(&self) -> Result<Arc<GoalModel>, Error> {
        model_of(self)
    }
}

impl IrlLearner for SmeirlLearner {
    fn data(cfg: &Self::Config) -> &IrlData {
        &cfg.data
    }

    fn data_mut(cfg: &mut Self::Config) -> &mut IrlData {
        &mut cfg.data
    }

    fn config(&self) -> &Self::Config {
        &self.cfg
    }

    fn rewards(&self) -> Result<Vec<Vec<f64>>, IrlError> {
        self.model.rewards(&self.setup.demos)
    }

    fn soft_vi(&self) -> &SoftViConfig {
        &self.cfg.smeirl.soft_vi
    }

    fn setup(&self) -> &IrlSetup {
        &self.setup
    }

    fn variant(cfg: &Self::Config) -> String {
        format!(
            "{}{}{}",
            cfg.data.features.set.suffix(),
            if cfg.smeirl.demo_in_samples {
                "-demo-samples"
            } else {
                ""
            },
            cfg.data.inference.forecast.suffix()
        )
    }
}

/// The model of SMEIRL run folder `dir`, its settings and its setup.
pub fn load_model(dir: &Path) -> Result<(Arc<GoalModel>, SmeirlRunConfig, IrlSetup), Error> {
    load_irl::<SmeirlLearner>(dir)
}

impl Learner for SmeirlLearner {
    const ALGO: &'static str = super::SMEIRL;
    const KEY_METRIC: &'static str = "train/loss";
    type Config = SmeirlRunConfig;

    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), Error> {
        apply_dataset::<Self>(cfg, cli)
    }

    fn iterations(cfg: &Self::Config) -> usize {
        cfg.iterations
    }

    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, Error> {
        Self::check(cfg)?;
        Self::with_setup(cfg, seed, IrlSetup::load(Self::ALGO, &cfg.data)?)
    }

    fn train_step(&mut self, _iteration: usize) -> Result<Metrics, Error> {
        let params = [self.model.w.shallow_clone()];
        for p in &params {
            let mut g = p.grad();
            if g.defined() {
                let _ = g.detach_().zero_();
            }
        }
        let loss = self.model.loss(&self.data, self.cfg.smeirl.l2);
        let value = loss.double_value(&[]);
        loss.backward();
        let grad_norm = self.model.w.grad().norm().double_value(&[]);
        self.opt.step(&params);
        self.history.push(value);
        let mut m = vec![
            ("train/loss".to_string(), value),
            ("train/grad_norm".to_string(), grad_norm),
        ];
        let w = self.model.weights()?;
        let width = self.data.width - 1;
        for (k, name) in FEATURE_NAMES.iter().take(width).enumerate() {
            m.push((format!("train/w_{name}"), w[k]));
        }
        m.push(("train/w_move".to_string(), w[width]));
        Ok(m)
    }

    fn evaluate(&mut self) -> Result<Metrics, Error> {
        evaluate_irl(self)
    }

    fn converged(&self) -> bool {
        converged(&self.history, self.cfg.patience, self.cfg.convergence)
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        let mut t = vec![("smeirl.w".to_string(), self.model.w.detach().copy())];
        t.extend(self.opt.state_tensors());
        t
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({ "loss_history": self.history })
    }

    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), Error> {
        let w = tensor("smeirl.w").ok_or_else(|| Error::bad("checkpoint", "no smeirl.w"))?;
        if w.size() != self.model.w.size() {
            return Err(Error::bad(
                "checkpoint",
                format!(
                    "smeirl.w has shape {:?}, expected {:?}",
                    w.size(),
                    self.model.w.size()
                ),
            ));
        }
        tch::no_grad(|| self.model.w.copy_(&w));
        self.opt
            .load_state(tensor)
            .map_err(|e| Error::bad("checkpoint", e))?;
        self.history = serde_json::from_value(state["loss_history"].clone())
            .map_err(|e| Error::bad("checkpoint", format!("loss_history: {e}")))?;
        Ok(())
    }

    fn artifacts(&self, dir: &Path) -> Result<(), Error> {
        crate::irl::maps::write_maps(&*self.model()?, &dir.join("plots"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_demonstration_sampling_option_is_named_in_the_method() {
        let mut cfg = SmeirlRunConfig::default();
        assert_eq!(SmeirlLearner::variant(&cfg), "");
        cfg.smeirl.demo_in_samples = true;
        assert_eq!(SmeirlLearner::variant(&cfg), "-demo-samples");
    }
}
