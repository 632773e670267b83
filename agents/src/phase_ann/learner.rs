//! `hrigym train phase-ann`: the ANN phase detector as a run ([target-pred]'s baseline).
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

use crate::error::Error;
use crate::eval::data::{Split, load_reach, load_walk};
use crate::eval::presets::Benchmark;
use crate::nn::adam::Adam;
use crate::phase_ann::model::{PhaseAnn, PhaseAnnConfig, PhaseData};
use crate::run::{CliInputs, Learner, Metrics};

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
    /// The detector (`model.seed` is set from the run's seed). Its defaults are the data's:
    /// with `task = "walk"`, or reaches of a 3-D detector (a dataset with `detections/`), every
    /// field the config file leaves out takes `eval-predictors`' setting for that data
    /// ([`PhaseAnnConfig::for_data`]).
    pub model: PhaseAnnConfig,
}

impl Default for PhaseAnnRunConfig {
    fn default() -> Self {
        Self {
            dataset: None,
            task: Benchmark::Reach,
            validation_participants: 1,
            model: PhaseAnnConfig::for_benchmark(Benchmark::Reach, 0),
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

fn split(cfg: &PhaseAnnRunConfig) -> Result<Split, Error> {
    let dir = cfg.dataset.as_ref().ok_or_else(|| {
        Error::bad(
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
pub fn load_detector(dir: &Path) -> Result<(PhaseAnn, PhaseAnnRunConfig), Error> {
    let (file, learner, _) = crate::run::train::load_run::<PhaseAnnLearner>(dir)?;
    Ok((learner.into_detector(), file.learner))
}

impl Learner for PhaseAnnLearner {
    const ALGO: &'static str = super::ALGO;
    const KEY_METRIC: &'static str = "train/loss";
    type Config = PhaseAnnRunConfig;

    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), Error> {
        crate::error::merge_folder(
            "--dataset",
            "dataset",
            cli.dataset.as_deref(),
            &mut cfg.dataset,
        )?;
        if let Some(t) = &cli.task {
            let b = Benchmark::parse(t)
                .ok_or_else(|| Error::bad("--task", format!("'{t}': expected reach or walk")))?;
            cfg.task = b;
        }
        Ok(())
    }

    fn resolve(cfg: &mut Self::Config, seed: u64, given: &toml::Table) {
        // Reaches of a 3-D detector (the dataset's `detections/`) take its settings, as
        // `eval-predictors` does.
        let detections = cfg.task == Benchmark::Reach
            && cfg
                .dataset
                .as_ref()
                .is_some_and(|d| d.join("detections").is_dir());
        if cfg.task == Benchmark::Walk || detections {
            let preset = PhaseAnnConfig::for_data(cfg.task, detections, seed);
            let model = given.get("model").and_then(|m| m.as_table());
            let unset = |field: &str| !model.is_some_and(|m| m.contains_key(field));
            // The fields whose setting differs from the truth-reach one.
            if unset("span") {
                cfg.model.span = preset.span;
            }
            if unset("homing_by") {
                cfg.model.homing_by = preset.homing_by;
            }
        }
        cfg.model.seed = seed as i64;
    }

    fn iterations(cfg: &Self::Config) -> usize {
        cfg.model.epochs
    }

    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, Error> {
        cfg.model.check("learner.model.")?;
        let split = split(cfg)?;
        let dim = split.goals[0].len();
        let (train, val) = crate::eval::data::hold_out(split.train, cfg.validation_participants)?;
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

    fn train_step(&mut self, _iteration: usize) -> Result<Metrics, Error> {
        let loss = self.model.fit_step(&self.data, &self.params, &mut self.opt);
        let acc = self.model.accuracy(&self.data.x, &self.data.y);
        Ok(vec![
            ("train/loss".into(), loss),
            ("train/accuracy".into(), acc),
        ])
    }

    fn evaluate(&mut self) -> Result<Metrics, Error> {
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
    ) -> Result<(), Error> {
        let want = self.state();
        if *state != want {
            return Err(Error::bad(
                "checkpoint",
                format!(
                    "its feature standardisation {state} differs from the dataset's {want}: was the dataset changed?"
                ),
            ));
        }
        self.model
            .load_weights(&|n| tensor(&format!("model.{n}")))
            .map_err(|e| Error::bad("checkpoint", e))?;
        self.opt
            .load_state(tensor)
            .map_err(|e| Error::bad("checkpoint", e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phase_ann::model::Progress;

    /// `text` as the `[learner]` section of a config file, resolved as `train` does.
    fn resolved(text: &str) -> PhaseAnnRunConfig {
        let given: toml::Table = toml::from_str(text).unwrap();
        let mut cfg: PhaseAnnRunConfig = toml::from_str(text).unwrap();
        PhaseAnnLearner::resolve(&mut cfg, 4, &given);
        cfg
    }

    #[test]
    fn walking_defaults_fill_the_fields_a_file_leaves_out() {
        let cfg = resolved("task = \"walk\"\n[model]\nepochs = 40\n");
        assert_eq!(
            (cfg.model.span, cfg.model.homing_by, cfg.model.epochs),
            (10, Progress::Displacement, 40)
        );
        assert_eq!(cfg.model.seed, 4);
        let cfg = resolved("task = \"walk\"\n[model]\nspan = 3\n");
        assert_eq!(
            (cfg.model.span, cfg.model.homing_by),
            (3, Progress::Displacement)
        );
        let cfg = resolved("task = \"walk\"\n[model]\nhoming_by = \"arc\"\n");
        assert_eq!((cfg.model.span, cfg.model.homing_by), (10, Progress::Arc));
        let cfg = resolved("task = \"walk\"\n");
        let walk = PhaseAnnConfig::for_benchmark(Benchmark::Walk, 4);
        assert_eq!(cfg.model, walk);
        // Reaches keep the reach defaults, and so does a walk whose file sets both fields.
        let cfg = resolved("[model]\nepochs = 40\n");
        assert_eq!((cfg.model.span, cfg.model.homing_by), (1, Progress::Arc));
        let cfg = resolved("task = \"walk\"\n[model]\nspan = 1\nhoming_by = \"arc\"\n");
        assert_eq!((cfg.model.span, cfg.model.homing_by), (1, Progress::Arc));
    }

    #[test]
    fn without_a_file_a_walk_takes_the_walking_settings() {
        let mut cfg = PhaseAnnRunConfig {
            task: Benchmark::Walk,
            ..Default::default()
        };
        PhaseAnnLearner::resolve(&mut cfg, 2, &toml::Table::new());
        assert_eq!(cfg.model, PhaseAnnConfig::for_benchmark(Benchmark::Walk, 2));
    }

    #[test]
    fn a_reach_dataset_of_the_3d_detector_takes_the_detector_settings() {
        let tmp = tempfile::tempdir().unwrap();
        let data = tmp.path().join("grasp");
        std::fs::create_dir_all(data.join("detections")).unwrap();
        let text = format!(
            "dataset = {:?}\n[model]\nepochs = 40\n",
            data.to_str().unwrap()
        );
        let cfg = resolved(&text);
        let detected = PhaseAnnConfig::for_data(Benchmark::Reach, true, 4);
        assert_eq!(
            (cfg.model.span, cfg.model.homing_by),
            (detected.span, detected.homing_by)
        );
        assert_eq!(
            (detected.span, detected.homing_by),
            (5, Progress::Displacement)
        );
        // A field the file sets wins; without detections/ the truth settings stay.
        let cfg = resolved(&format!("{text}span = 2\n"));
        assert_eq!(
            (cfg.model.span, cfg.model.homing_by),
            (2, Progress::Displacement)
        );
        std::fs::remove_dir(data.join("detections")).unwrap();
        let cfg = resolved(&text);
        assert_eq!((cfg.model.span, cfg.model.homing_by), (1, Progress::Arc));
    }

    #[test]
    fn the_presets_differ_only_in_the_fields_resolve_fills() {
        let (reach, walk) = (
            PhaseAnnConfig::for_benchmark(Benchmark::Reach, 0),
            PhaseAnnConfig::for_benchmark(Benchmark::Walk, 0),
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
    fn bad_model_fields_are_named_with_their_line() {
        let e = toml::from_str::<PhaseAnnRunConfig>("[model]\nspna = 3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("spna"), "{e}");
        let e = toml::from_str::<PhaseAnnRunConfig>("[model]\nepochs = -5\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("epochs"), "{e}");
    }
}
