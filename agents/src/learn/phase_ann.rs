//! `hrigym train phase-ann`: the ANN phase detector as a run (seed 000's baseline).
//!
//! Contract: the learner reads a reach (grasp or handover) or walking dataset, keeps the
//! training half of its participants (the same split `eval-predictors` uses, so the evaluation
//! half is never seen), holds out the last `validation_participants` of those for validation,
//! and runs one full-batch Adam step per iteration (`model.epochs` in all). Metrics:
//! `train/loss` (before the step), `train/accuracy` (homing labels right at the detector's
//! threshold, after the step) and, at evaluations, `val/loss` and `val/accuracy`. The state is
//! the network's weights, the Adam moments and the feature standardisation, so a resume is exact.
//! `eval-predictors --checkpoint RUN` scores the saved detector ([`load_detector`]).

use std::path::{Path, PathBuf};

use tch::Tensor;

use super::adam::Adam;
use super::{CliInputs, LearnError, Learner, Metrics};
use crate::eval::data::{Split, load_reach, load_walk};
use crate::eval::presets::{Benchmark, EvalRun};
use crate::predict::phase_ann::{PhaseAnn, PhaseAnnConfig, PhaseData};

/// Settings of a phase-detector run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhaseAnnRunConfig {
    /// Dataset folder made by `hrigym data generate` (`--dataset`); none by default, and a run
    /// needs one.
    pub dataset: Option<PathBuf>,
    /// Which benchmark the dataset is (`reach` or `walk`, `--task`).
    pub task: Benchmark,
    /// Training participants held out for validation (the last ones of the training half).
    pub validation_participants: usize,
    /// The detector (`model.seed` is set from the run's seed); left at the defaults with
    /// `task = "walk"`, `eval-predictors`' walking settings (features over samples 10 apart,
    /// labels by displacement) replace them.
    pub model: PhaseAnnConfig,
}

impl Default for PhaseAnnRunConfig {
    fn default() -> Self {
        Self {
            dataset: None,
            task: Benchmark::Reach,
            validation_participants: 1,
            model: EvalRun::for_task(Benchmark::Reach, 0).phase_ann,
        }
    }
}

/// The phase-detector learner.
#[derive(Debug)]
pub struct PhaseAnnLearner {
    model: PhaseAnn,
    data: PhaseData,
    val: Option<PhaseData>,
    params: Vec<Tensor>,
    opt: Adam,
}

fn split(cfg: &PhaseAnnRunConfig) -> Result<Split, LearnError> {
    let dir = cfg.dataset.as_ref().ok_or_else(|| {
        LearnError::bad(
            "learner.dataset",
            "phase-ann needs a dataset: pass --dataset DIR or set learner.dataset",
        )
    })?;
    Ok(match cfg.task {
        Benchmark::Reach => load_reach(dir)?,
        Benchmark::Walk => load_walk(dir)?,
    })
}

impl PhaseAnnLearner {
    /// The trained detector.
    pub fn detector(&self) -> &PhaseAnn {
        &self.model
    }

    /// The trained detector, by value.
    pub fn into_detector(self) -> PhaseAnn {
        self.model
    }
}

/// The detector saved in run folder `dir`, and the run's settings.
pub fn load_detector(dir: &Path) -> Result<(PhaseAnn, PhaseAnnRunConfig), LearnError> {
    let (file, learner, _) = super::run::load_run::<PhaseAnnLearner>(dir)?;
    Ok((learner.into_detector(), file.learner))
}

impl Learner for PhaseAnnLearner {
    const ALGO: &'static str = "phase-ann";
    const KEY_METRIC: &'static str = "train/loss";
    type Config = PhaseAnnRunConfig;

    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), LearnError> {
        super::merge_folder(
            "--dataset",
            "dataset",
            cli.dataset.as_deref(),
            &mut cfg.dataset,
        )?;
        if let Some(t) = &cli.task {
            let b = Benchmark::parse(t).ok_or_else(|| {
                LearnError::bad("--task", format!("'{t}': expected reach or walk"))
            })?;
            cfg.task = b;
        }
        Ok(())
    }

    fn resolve(cfg: &mut Self::Config, seed: u64) {
        let untouched = PhaseAnnConfig {
            seed: cfg.model.seed,
            ..Default::default()
        };
        if cfg.task == Benchmark::Walk && cfg.model == untouched {
            cfg.model = EvalRun::for_task(Benchmark::Walk, 0).phase_ann;
        }
        cfg.model.seed = seed as i64;
    }

    fn iterations(cfg: &Self::Config) -> usize {
        cfg.model.epochs
    }

    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, LearnError> {
        let split = split(cfg)?;
        let dim = split.goals[0].len();
        let (train, val) = super::hold_out(split.train, cfg.validation_participants)?;
        let mut model_cfg = cfg.model.clone();
        model_cfg.seed = seed as i64;
        let data = PhaseData::new(&train, &model_cfg)?;
        let val = if val.is_empty() {
            None
        } else {
            Some(PhaseData::standardised(
                &val, &model_cfg, data.mean, data.sd,
            )?)
        };
        let model = PhaseAnn::init(dim, model_cfg, data.mean, data.sd);
        let params = model.parameters();
        let opt = Adam::new(&params, model.adam_config());
        Ok(Self {
            model,
            data,
            val,
            params,
            opt,
        })
    }

    fn train_step(&mut self, _iteration: usize) -> Result<Metrics, LearnError> {
        let loss = self.model.fit_step(&self.data, &self.params, &mut self.opt);
        let acc = self.model.accuracy(&self.data.x, &self.data.y);
        Ok(vec![
            ("train/loss".into(), loss),
            ("train/accuracy".into(), acc),
        ])
    }

    fn evaluate(&mut self) -> Result<Metrics, LearnError> {
        let Some(v) = &self.val else {
            return Ok(Vec::new());
        };
        let loss = tch::no_grad(|| self.model.loss(&v.x, &v.y).double_value(&[]));
        Ok(vec![
            ("val/loss".into(), loss),
            ("val/accuracy".into(), self.model.accuracy(&v.x, &v.y)),
        ])
    }

    fn tensors(&self) -> Vec<(String, Tensor)> {
        let mut t: Vec<(String, Tensor)> = self
            .model
            .weights()
            .into_iter()
            .map(|(n, w)| (format!("model.{n}"), w))
            .collect();
        t.extend(self.opt.state_tensors());
        t
    }

    fn state(&self) -> serde_json::Value {
        let (mean, sd) = self.model.standardisation();
        serde_json::json!({ "dim": self.model.dim(), "mean": mean, "sd": sd })
    }

    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), LearnError> {
        let want = self.state();
        if *state != want {
            return Err(LearnError::bad(
                "checkpoint",
                format!(
                    "its feature standardisation {state} differs from the dataset's {want}: was the dataset changed?"
                ),
            ));
        }
        self.model
            .load_weights(&|n| tensor(&format!("model.{n}")))
            .map_err(|e| LearnError::bad("checkpoint", e))?;
        self.opt
            .load_state(tensor)
            .map_err(|e| LearnError::bad("checkpoint", e))
    }
}
