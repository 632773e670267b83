//! What the MEDIRL and SMEIRL runs share: their data, their validation and the predictors a run
//! yields.
//!
//! Contract: [`IrlSetup`] reads a reach dataset ([`crate::eval::data::load_reach`]: training
//! participants only; the evaluation half is never read into a model), holds out the last
//! `validation_participants` of them for the runs' validation metrics, and builds the MDP and the
//! demonstrations from the rest ([`crate::irl::demos::Demos`]). The gaze calibration uses every
//! training participant. [`validate`] scores a [`GoalModel`] on the held-out participants:
//! `val/nll` (mean negative log-likelihood of their paths under their own goal) and
//! `val/accuracy_P` (goal inference right with a uniform prior after P % of the samples, P in 30,
//! 50, 70). [`irl_predictors`] turns a model into the `eval-predictors` methods: the method
//! with a uniform prior and, where the dataset has gaze, the method with the gaze prior
//! (`<name>-gaze`).

use std::path::PathBuf;
use std::sync::Arc;

use crate::error::Error;
use crate::eval::data::{Split, load_reach};
use crate::irl::IrlError;
use crate::irl::demos::{Demos, trial_path};
use crate::irl::features::FeatureConfig;
use crate::irl::gaze_prior::{GazeCalibration, GazePrior, GazePriorConfig};
use crate::irl::grid::GridConfig;
use crate::irl::model::GoalModel;
use crate::irl::predictor::{InferenceConfig, IrlPredictor};
use crate::irl::soft_vi::SoftViConfig;
use crate::predict::Predictor;
use crate::run::{CliInputs, Learner, Metrics};
use crate::trial::Trial;

impl From<IrlError> for Error {
    fn from(e: IrlError) -> Self {
        Error::bad("irl", e.to_string())
    }
}

/// Settings both IRL runs share (flattened into each run's `[learner]` section).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IrlData {
    /// Reach dataset (grasp or handover) made by `hrigym data generate` (`--dataset`).
    pub dataset: Option<PathBuf>,
    /// Training participants held out for validation (the last ones of the training half).
    pub validation_participants: usize,
    /// The MDP's grid.
    pub grid: GridConfig,
    /// The state features.
    pub features: FeatureConfig,
    /// Goal inference and forecasting.
    pub inference: InferenceConfig,
    /// The gaze prior of `<method>-gaze`.
    pub gaze: GazePriorConfig,
}

impl Default for IrlData {
    fn default() -> Self {
        Self {
            dataset: None,
            validation_participants: 1,
            grid: GridConfig::default(),
            features: FeatureConfig::default(),
            inference: InferenceConfig::default(),
            gaze: GazePriorConfig::default(),
        }
    }
}

/// Demonstrations, held-out trials and the training trials.
#[derive(Debug, Clone)]
pub struct IrlSetup {
    /// The MDP and the demonstrations (training participants minus the held-out ones).
    pub demos: Demos,
    /// The held-out training participants' trials.
    pub val: Vec<Trial>,
    /// Every training participant's trials (gaze calibration).
    pub train: Vec<Trial>,
}

impl IrlSetup {
    /// Reads the configured dataset.
    pub fn load(algo: &str, cfg: &IrlData) -> Result<Self, Error> {
        let dir = cfg.dataset.as_ref().ok_or_else(|| {
            Error::bad(
                "learner.dataset",
                format!("{algo} needs a reach dataset: pass --dataset DIR or set learner.dataset"),
            )
        })?;
        Self::from_split(&load_reach(dir)?, cfg)
    }

    /// From a split already read.
    pub fn from_split(split: &Split, cfg: &IrlData) -> Result<Self, Error> {
        let (fit, val) =
            crate::eval::data::hold_out(split.train.clone(), cfg.validation_participants)?;
        let demos = Demos::new(&fit, &split.goals, &cfg.grid, &cfg.features)?;
        Ok(Self {
            demos,
            val,
            train: split.train.clone(),
        })
    }
}

/// Validation metrics of `model` on `val`; see the module docs.
pub fn validate(model: &Arc<GoalModel>, val: &[Trial], inference: &InferenceConfig) -> Metrics {
    if val.is_empty() {
        return Vec::new();
    }
    let grid = &model.demos.grid;
    let nll: f64 = val
        .iter()
        .map(|t| {
            let p = trial_path(grid, t, model.demos.goal_cells[t.goal]);
            -model.log_likelihood(t.goal, &p)
        })
        .sum::<f64>()
        / val.len() as f64;
    let goals: Vec<Vec<f64>> = model.demos.goals.iter().map(|g| g.to_vec()).collect();
    let mut out = vec![("val/nll".to_string(), nll)];
    for pct in [30, 50, 70] {
        let mut right = 0usize;
        for t in val {
            let mut p = IrlPredictor::new("v", model.clone(), inference.clone(), None);
            let n = ((pct as f64 / 100.0 * t.samples.len() as f64).ceil() as usize).max(1);
            for (ts, z) in &t.samples[..n] {
                let _ = p.observe(*ts, z);
            }
            right += usize::from(p.predict(&goals).is_some_and(|q| q.best() == t.goal));
        }
        out.push((
            format!("val/accuracy_{pct}"),
            right as f64 / val.len() as f64,
        ));
    }
    out
}

/// The `eval-predictors` methods of a model called `name`; see the module docs.
pub fn irl_predictors(
    name: &str,
    model: Arc<GoalModel>,
    cfg: &IrlData,
    train: &[Trial],
    with_gaze: bool,
) -> Result<Vec<Box<dyn Predictor>>, Error> {
    let mut out: Vec<Box<dyn Predictor>> = vec![Box::new(IrlPredictor::new(
        name,
        model.clone(),
        cfg.inference.clone(),
        None,
    ))];
    if with_gaze && train.iter().any(|t| !t.gaze.is_empty()) {
        let cal = GazeCalibration::fit(train, model.goals())?;
        out.push(Box::new(IrlPredictor::new(
            &format!("{name}-gaze"),
            model,
            cfg.inference.clone(),
            Some(GazePrior::new(cal, cfg.gaze.clone())),
        )));
    }
    Ok(out)
}

/// What MEDIRL's and SMEIRL's learners share, so their model, loading, validation and maps are
/// written once.
pub trait IrlLearner: Learner {
    /// The shared settings inside a run config.
    fn data(cfg: &Self::Config) -> &IrlData;
    /// The same, mutable.
    fn data_mut(cfg: &mut Self::Config) -> &mut IrlData;
    /// The run's settings.
    fn config(&self) -> &Self::Config;
    /// The current reward of every goal and cell.
    fn rewards(&self) -> Result<Vec<Vec<f64>>, IrlError>;
    /// The soft value iteration the reward goes through.
    fn soft_vi(&self) -> &SoftViConfig;
    /// The data the learner trains on.
    fn setup(&self) -> &IrlSetup;
    /// What the method's name gains from the variants `cfg` picks ("" for the study's
    /// definition; e.g. `-density-capped-mix`).
    fn variant(cfg: &Self::Config) -> String;
}

/// The per-goal policies of `learner`'s current reward.
pub fn model_of<L: IrlLearner>(learner: &L) -> Result<Arc<GoalModel>, Error> {
    Ok(Arc::new(GoalModel::new(
        learner.setup().demos.clone(),
        learner.rewards()?,
        learner.soft_vi(),
    )?))
}

/// The model of run folder `dir` of learner `L`, the run's settings and its setup.
pub fn load_irl<L: IrlLearner>(
    dir: &std::path::Path,
) -> Result<(Arc<GoalModel>, L::Config, IrlSetup), Error> {
    let (file, learner, _) = crate::run::train::load_run::<L>(dir)?;
    let model = model_of(&learner)?;
    Ok((model, file.learner, learner.setup().clone()))
}

/// `--dataset DIR` into an IRL run's config.
pub fn apply_dataset<L: IrlLearner>(cfg: &mut L::Config, cli: &CliInputs) -> Result<(), Error> {
    crate::error::merge_folder(
        "--dataset",
        "dataset",
        cli.dataset.as_deref(),
        &mut L::data_mut(cfg).dataset,
    )
}

/// An IRL learner's evaluation: [`validate`] on its held-out participants.
pub fn evaluate_irl<L: IrlLearner>(learner: &L) -> Result<Metrics, Error> {
    let cfg = &L::data(learner.config()).inference;
    Ok(validate(&model_of(learner)?, &learner.setup().val, cfg))
}

/// Whether `history`'s relative change over the last `patience` values is below `tol`.
pub fn converged(history: &[f64], patience: usize, tol: f64) -> bool {
    let n = history.len();
    if patience == 0 || n <= patience {
        return false;
    }
    let (a, b) = (history[n - 1 - patience], history[n - 1]);
    ((a - b) / a.abs().max(1e-12)).abs() < tol
}
