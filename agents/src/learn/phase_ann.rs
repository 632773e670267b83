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
#[serde(try_from = "RawRunConfig")]
pub struct PhaseAnnRunConfig {
    /// Dataset folder made by `hrigym data generate` (`--dataset`); none by default, and a run
    /// needs one.
    pub dataset: Option<PathBuf>,
    /// Which benchmark the dataset is (`reach` or `walk`, `--task`).
    pub task: Benchmark,
    /// Training participants held out for validation (the last ones of the training half).
    pub validation_participants: usize,
    /// The detector (`model.seed` is set from the run's seed). Its defaults are the task's:
    /// with `task = "walk"` every field a config file leaves out takes `eval-predictors`'
    /// walking setting (features over samples 10 apart, labels by displacement).
    pub model: PhaseAnnConfig,
    /// The `model` fields a config file set (filled when one is read, not saved; `None` for a
    /// config built in code, where a `model` equal to the reach defaults counts as unset).
    #[serde(skip)]
    pub model_given: Option<Vec<String>>,
}

impl Default for PhaseAnnRunConfig {
    fn default() -> Self {
        Self {
            dataset: None,
            task: Benchmark::Reach,
            validation_participants: 1,
            model: EvalRun::for_task(Benchmark::Reach, 0).phase_ann,
            model_given: None,
        }
    }
}

/// [`PhaseAnnRunConfig`] as a file has it: `model` kept as a table until its keys are recorded
/// (serde's derive cannot say which fields a file set, and the task's defaults need to know).
#[derive(serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
struct RawRunConfig {
    dataset: Option<PathBuf>,
    task: Benchmark,
    validation_participants: usize,
    model: Option<toml::Table>,
}

impl Default for RawRunConfig {
    fn default() -> Self {
        let d = PhaseAnnRunConfig::default();
        Self {
            dataset: d.dataset,
            task: d.task,
            validation_participants: d.validation_participants,
            model: None,
        }
    }
}

impl TryFrom<RawRunConfig> for PhaseAnnRunConfig {
    type Error = String;

    fn try_from(raw: RawRunConfig) -> Result<Self, String> {
        let mut cfg = Self {
            dataset: raw.dataset,
            task: raw.task,
            validation_participants: raw.validation_participants,
            ..Default::default()
        };
        if let Some(table) = raw.model {
            cfg.model_given = Some(table.keys().cloned().collect());
            cfg.model = toml::Value::Table(table)
                .try_into()
                .map_err(|e| format!("learner.model: {e}"))?;
        }
        Ok(cfg)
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
        if cfg.task == Benchmark::Walk {
            let walk = EvalRun::for_task(Benchmark::Walk, seed).phase_ann;
            let untouched = PhaseAnnConfig {
                seed: cfg.model.seed,
                ..Default::default()
            };
            let unset = |field: &str| match &cfg.model_given {
                Some(given) => !given.iter().any(|g| g == field),
                None => cfg.model == untouched,
            };
            // The fields whose walking setting differs from the reach one.
            let (span, homing_by) = (unset("span"), unset("homing_by"));
            if span {
                cfg.model.span = walk.span;
            }
            if homing_by {
                cfg.model.homing_by = walk.homing_by;
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predict::phase_ann::Progress;

    fn resolved(text: &str) -> Result<PhaseAnnRunConfig, toml::de::Error> {
        let mut cfg: PhaseAnnRunConfig = toml::from_str(text)?;
        PhaseAnnLearner::resolve(&mut cfg, 4);
        Ok(cfg)
    }

    #[test]
    fn walking_defaults_fill_the_fields_a_file_leaves_out() {
        let cfg = resolved("task = \"walk\"\n[model]\nepochs = 40\n").unwrap();
        assert_eq!(
            (cfg.model.span, cfg.model.homing_by, cfg.model.epochs),
            (10, Progress::Displacement, 40)
        );
        assert_eq!(cfg.model.seed, 4);
        let cfg = resolved("task = \"walk\"\n[model]\nspan = 3\n").unwrap();
        assert_eq!(
            (cfg.model.span, cfg.model.homing_by),
            (3, Progress::Displacement)
        );
        let cfg = resolved("task = \"walk\"\n[model]\nhoming_by = \"arc\"\n").unwrap();
        assert_eq!((cfg.model.span, cfg.model.homing_by), (10, Progress::Arc));
        let cfg = resolved("task = \"walk\"\n").unwrap();
        let walk = EvalRun::for_task(Benchmark::Walk, 4).phase_ann;
        assert_eq!(cfg.model, walk);
        // Reaches keep the reach defaults, and so does a walk whose file sets both fields.
        let cfg = resolved("[model]\nepochs = 40\n").unwrap();
        assert_eq!((cfg.model.span, cfg.model.homing_by), (1, Progress::Arc));
        let cfg = resolved("task = \"walk\"\n[model]\nspan = 1\nhoming_by = \"arc\"\n").unwrap();
        assert_eq!((cfg.model.span, cfg.model.homing_by), (1, Progress::Arc));
    }

    #[test]
    fn a_config_built_in_code_counts_reach_defaults_as_unset() {
        let mut cfg = PhaseAnnRunConfig {
            task: Benchmark::Walk,
            ..Default::default()
        };
        PhaseAnnLearner::resolve(&mut cfg, 2);
        assert_eq!(cfg.model, EvalRun::for_task(Benchmark::Walk, 2).phase_ann);
        let mut cfg = PhaseAnnRunConfig {
            task: Benchmark::Walk,
            ..Default::default()
        };
        cfg.model.span = 4;
        PhaseAnnLearner::resolve(&mut cfg, 2);
        assert_eq!((cfg.model.span, cfg.model.homing_by), (4, Progress::Arc));
    }

    #[test]
    fn the_presets_differ_only_in_the_fields_resolve_fills() {
        let (reach, walk) = (
            EvalRun::for_task(Benchmark::Reach, 0).phase_ann,
            EvalRun::for_task(Benchmark::Walk, 0).phase_ann,
        );
        assert_ne!((reach.span, reach.homing_by), (walk.span, walk.homing_by));
        let patched = PhaseAnnConfig {
            span: walk.span,
            homing_by: walk.homing_by,
            ..reach
        };
        assert_eq!(patched, walk);
    }

    #[test]
    fn bad_model_fields_are_named() {
        let e = resolved("[model]\nspna = 3\n").unwrap_err().to_string();
        assert!(e.contains("learner.model") && e.contains("spna"), "{e}");
        let e = resolved("[model]\nepochs = -5\n").unwrap_err().to_string();
        assert!(e.contains("epochs"), "{e}");
        let e = resolved("dataset_dir = \"x\"\n").unwrap_err().to_string();
        assert!(e.contains("dataset_dir"), "{e}");
    }
}
