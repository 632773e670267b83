//! `hrigym train medirl`: MEDIRL's reward network as a run ([target-pred]'s Algorithm 2).
//!
//! Contract: the learner reads a reach dataset ([`crate::irl::runs::IrlSetup`]: training
//! participants only, the last held out for validation) and runs one [`medirl_step`] per
//! iteration. Metrics: `train/nll` (mean negative log-likelihood of a demonstration, before the
//! step), `train/svf_l1` (|mu_D - E\[mu\]|_1 per demonstration), `train/vi_sweeps`; at evaluations
//! the validation metrics of [`crate::irl::runs::validate`]. The run stops early once `train/nll`
//! changed by less than `convergence` (relative) over the last `patience` iterations. The state is
//! the network's weights, the Adam moments and the NLL history, so a resume is exact. At the end
//! `plots/reward_goal_G.png` and `plots/value_goal_G.png` map the learned reward and soft value on
//! the horizontal slice through each goal. [`load_model`] rebuilds the per-goal policies of a run
//! for `eval-predictors --checkpoint` and `render`.

use std::path::Path;
use std::sync::Arc;

use tch::Tensor;

use crate::error::Error;
use crate::eval::data::Split;
use crate::irl::IrlError;
use crate::irl::medirl::{MedirlConfig, RewardForm, RewardNet, feature_tensor, medirl_step};
use crate::irl::model::GoalModel;
use crate::irl::runs::{
    IrlData, IrlLearner, IrlSetup, apply_dataset, converged, evaluate_irl, load_irl, model_of,
};
use crate::irl::soft_vi::SoftViConfig;
use crate::nn::adam::Adam;
use crate::run::{CliInputs, Learner, Metrics};

/// Settings of a MEDIRL run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MedirlRunConfig {
    /// Data, MDP, features, inference and gaze prior.
    #[serde(flatten)]
    pub data: IrlData,
    /// Iterations (one gradient step each) at most.
    pub iterations: usize,
    /// Early stop: relative change of `train/nll` over `patience` iterations below this.
    pub convergence: f64,
    /// Iterations the convergence test looks back.
    pub patience: usize,
    /// The learner.
    pub medirl: MedirlConfig,
}

impl Default for MedirlRunConfig {
    fn default() -> Self {
        Self {
            data: IrlData::default(),
            iterations: 300,
            convergence: 1e-3,
            patience: 20,
            medirl: MedirlConfig::default(),
        }
    }
}

/// The MEDIRL learner.
#[derive(Debug)]
pub struct MedirlLearner {
    cfg: MedirlRunConfig,
    setup: IrlSetup,
    net: RewardNet,
    params: Vec<Tensor>,
    opt: Adam,
    inputs: Tensor,
    history: Vec<f64>,
}

impl MedirlLearner {
    /// A fresh learner on a split already read.
    pub fn from_split(cfg: &MedirlRunConfig, seed: u64, split: &Split) -> Result<Self, Error> {
        Self::with_setup(cfg, seed, IrlSetup::from_split(split, &cfg.data)?)
    }

    /// Every setting in its range, or an error naming the first that is not; checked before
    /// the data are read.
    fn check(cfg: &MedirlRunConfig) -> Result<(), Error> {
        crate::error::check_fields(
            "learner.",
            &[
                (
                    "iterations",
                    (1..=1_000_000).contains(&cfg.iterations),
                    "in 1..=1000000",
                ),
                (
                    "medirl.hidden",
                    cfg.medirl.hidden.iter().all(|w| crate::error::width_ok(*w))
                        && cfg.medirl.hidden.len() as i64 <= crate::error::MAX_DEPTH,
                    "at most 64 widths, each in 1..=4096",
                ),
                (
                    "medirl.cost_floor",
                    cfg.medirl.cost_floor.is_finite() && cfg.medirl.cost_floor > 0.0,
                    "a positive number",
                ),
                (
                    "medirl.soft_vi.gamma",
                    match cfg.medirl.reward {
                        RewardForm::Free => {
                            cfg.medirl.soft_vi.gamma > 0.0 && cfg.medirl.soft_vi.gamma < 1.0
                        }
                        RewardForm::Capped => {
                            cfg.medirl.soft_vi.gamma > 0.0 && cfg.medirl.soft_vi.gamma <= 1.0
                        }
                    },
                    "0 < gamma < 1 with medirl.reward = \"free\" (a free reward may be positive), 0 < gamma <= 1 with \"capped\"",
                ),
            ],
        )?;
        cfg.medirl.soft_vi.check("learner.medirl.soft_vi.")?;
        cfg.medirl.adam.check("learner.medirl.adam.")
    }

    fn with_setup(cfg: &MedirlRunConfig, seed: u64, setup: IrlSetup) -> Result<Self, Error> {
        Self::check(cfg)?;
        let net = RewardNet::new(&cfg.medirl, setup.demos.features.width(), seed);
        let params = net.parameters();
        let opt = Adam::new(&params, cfg.medirl.adam.clone());
        let inputs = feature_tensor(&setup.demos);
        Ok(Self {
            cfg: cfg.clone(),
            setup,
            net,
            params,
            opt,
            inputs,
            history: Vec::new(),
        })
    }

    /// The per-goal policies of the current reward.
    pub fn model(&self) -> Result<Arc<GoalModel>, Error> {
        model_of(self)
    }
}

impl IrlLearner for MedirlLearner {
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
        self.net.rewards(&self.setup.demos)
    }

    fn soft_vi(&self) -> &SoftViConfig {
        &self.cfg.medirl.soft_vi
    }

    fn setup(&self) -> &IrlSetup {
        &self.setup
    }

    fn variant(cfg: &Self::Config) -> String {
        format!(
            "{}{}{}",
            cfg.data.features.set.suffix(),
            cfg.medirl.reward.suffix(),
            cfg.data.inference.forecast.suffix()
        )
    }
}

/// The model of MEDIRL run folder `dir`, its settings and its setup.
pub fn load_model(dir: &Path) -> Result<(Arc<GoalModel>, MedirlRunConfig, IrlSetup), Error> {
    load_irl::<MedirlLearner>(dir)
}

impl Learner for MedirlLearner {
    const ALGO: &'static str = super::MEDIRL;
    const KEY_METRIC: &'static str = "train/nll";
    type Config = MedirlRunConfig;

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
        let r = medirl_step(
            &self.net,
            &self.params,
            &mut self.opt,
            (&self.setup.demos).into(),
            &self.inputs,
            &self.cfg.medirl.soft_vi,
        )?;
        self.history.push(r.nll);
        Ok(vec![
            ("train/nll".into(), r.nll),
            ("train/svf_l1".into(), r.svf_l1),
            ("train/vi_sweeps".into(), r.sweeps as f64),
        ])
    }

    fn evaluate(&mut self) -> Result<Metrics, Error> {
        evaluate_irl(self)
    }

    fn converged(&self) -> bool {
        converged(&self.history, self.cfg.patience, self.cfg.convergence)
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        let mut t: Vec<(String, Tensor)> = self
            .net
            .weights()
            .into_iter()
            .map(|(n, w)| (format!("net.{n}"), w))
            .collect();
        t.extend(self.opt.state_tensors());
        t
    }

    fn state(&self) -> serde_json::Value {
        serde_json::json!({ "nll_history": self.history })
    }

    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), Error> {
        self.net
            .load_weights(&|n| tensor(&format!("net.{n}")))
            .map_err(|e| Error::bad("checkpoint", e))?;
        self.opt
            .load_state(tensor)
            .map_err(|e| Error::bad("checkpoint", e))?;
        self.history = serde_json::from_value(state["nll_history"].clone())
            .map_err(|e| Error::bad("checkpoint", format!("nll_history: {e}")))?;
        Ok(())
    }

    fn artifacts(&self, dir: &Path) -> Result<(), Error> {
        crate::irl::maps::write_maps(&*self.model()?, &dir.join("plots"))
    }
}
