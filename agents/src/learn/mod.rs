//! Learners and the runs that train them.
//!
//! Contract: every learner follows one shape, [`Learner`]: a typed config (TOML, every field
//! documented and defaulted), a constructor from that config and the run's seed, one training
//! iteration at a time returning named scalar metrics, a periodic evaluation, and its whole
//! state as named tensors plus JSON (weights, optimiser moments, RNG streams) so that a resumed
//! run continues bit-identically. [`run::train`] drives any learner through a run folder
//! (resolved config, `metrics.jsonl`, TensorBoard events, atomic checkpoints, plots, progress
//! bar, Ctrl-C). [`ALGOS`] lists the algorithms `hrigym train` knows.
//!
//! Randomness: learners draw from generators seeded by the run's seed and saved in their state;
//! libtorch's global generator is used only to initialise weights (then the weights are saved),
//! so a resume never depends on it.

#[cfg(feature = "torch")]
pub mod adam;
#[cfg(feature = "torch")]
pub mod best;
pub mod checkpoint;
pub mod fbip;
#[cfg(feature = "torch")]
pub mod host;
#[cfg(feature = "torch")]
pub mod infogail;
#[cfg(feature = "torch")]
pub mod intent;
#[cfg(feature = "torch")]
pub mod irl_maps;
#[cfg(feature = "torch")]
pub mod irl_runs;
#[cfg(feature = "torch")]
pub mod medirl;
#[cfg(feature = "torch")]
pub mod on_policy;
#[cfg(feature = "torch")]
pub mod phase_ann;
pub mod plots;
#[cfg(feature = "torch")]
pub mod run;
pub mod run_folder;
#[cfg(feature = "torch")]
pub mod smeirl;

use std::path::{Path, PathBuf};

#[cfg(feature = "torch")]
use tch::Tensor;

use crate::grasp_data::DataError;
use crate::predict::PredictError;

/// Errors of learners and runs.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// A problem with a file or folder (config, run folder, checkpoint).
    #[error("{}: {message}", path.display())]
    Path {
        /// The file or folder.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A setting or argument is wrong.
    #[error("{what}: {message}")]
    Bad {
        /// Which setting.
        what: String,
        /// What is wrong.
        message: String,
    },
    /// Reading a dataset failed.
    #[error(transparent)]
    Data(#[from] DataError),
    /// A predictor refused its input.
    #[error(transparent)]
    Predict(#[from] PredictError),
    /// The simulation failed.
    #[error(transparent)]
    Sim(#[from] hrigym_sim::SimError),
    /// libtorch failed.
    #[cfg(feature = "torch")]
    #[error("libtorch: {0}")]
    Torch(#[from] tch::TchError),
}

impl LearnError {
    /// A problem with `path`.
    pub fn path(path: &Path, message: impl Into<String>) -> Self {
        Self::Path {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }

    /// A bad setting.
    pub fn bad(what: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Bad {
            what: what.into(),
            message: message.into(),
        }
    }
}

/// Fails on the first `(field, ok, expected)` whose `ok` is false, naming `prefix` + field
/// and what was expected (learners' config checks).
pub fn check_fields(prefix: &str, checks: &[(&str, bool, &str)]) -> Result<(), LearnError> {
    match checks.iter().find(|(_, ok, _)| !ok) {
        Some((what, _, expected)) => Err(LearnError::bad(
            format!("{prefix}{what}"),
            format!("expected {expected}"),
        )),
        None => Ok(()),
    }
}

/// Merges a folder given on the command line (`flag`) into the config's `field` (named
/// `learner.NAME` in errors): the folder must exist; one the file already names must be the
/// same folder.
pub fn merge_folder(
    flag: &str,
    name: &str,
    given: Option<&Path>,
    field: &mut Option<PathBuf>,
) -> Result<(), LearnError> {
    let Some(d) = given else {
        return Ok(());
    };
    let abs = std::fs::canonicalize(d)
        .map_err(|e| LearnError::path(d, format!("cannot open the dataset: {e}")))?;
    match field {
        Some(f) if std::fs::canonicalize(&*f).ok().as_ref() != Some(&abs) => Err(LearnError::bad(
            flag,
            format!(
                "{} contradicts learner.{name} = {} in the config file",
                d.display(),
                f.display()
            ),
        )),
        _ => {
            *field = Some(abs);
            Ok(())
        }
    }
}

/// Splits `trials` (a training half) by participant: the last `k` participants are held out
/// for validation. Returns (fit, held out); `k` must leave at least one participant to fit.
pub fn hold_out(
    trials: Vec<crate::trial::Trial>,
    k: usize,
) -> Result<(Vec<crate::trial::Trial>, Vec<crate::trial::Trial>), LearnError> {
    let mut participants: Vec<usize> = trials.iter().map(|t| t.participant).collect();
    participants.sort_unstable();
    participants.dedup();
    if k >= participants.len() {
        return Err(LearnError::bad(
            "learner.validation_participants",
            format!(
                "{k}: the training half has only {} participants",
                participants.len()
            ),
        ));
    }
    let held = &participants[participants.len() - k..];
    let (val, fit): (Vec<_>, Vec<_>) = trials
        .into_iter()
        .partition(|t| held.contains(&t.participant));
    Ok((fit, val))
}

/// Named scalar metrics of one iteration, in a fixed order (TensorBoard tags: `train/loss`, ...).
pub type Metrics = Vec<(String, f64)>;

/// Inputs the command line may give a learner besides its config file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CliInputs {
    /// `--dataset DIR`.
    pub dataset: Option<PathBuf>,
    /// `--task NAME`.
    pub task: Option<String>,
    /// `--episodes N`.
    pub episodes: Option<usize>,
    /// `--model NAME`.
    pub model: Option<String>,
    /// `--dataset NAME` where it names a dataset rather than a folder (infogail: A or B).
    pub variant: Option<String>,
    /// `--features NAME` (infogail: all or aperture).
    pub features: Option<String>,
}

#[cfg(feature = "torch")]
/// The shape every learner follows; see the module docs.
pub trait Learner: Sized {
    /// Registry name (`phase-ann`).
    const ALGO: &'static str;
    /// The metric the progress bar shows.
    const KEY_METRIC: &'static str;
    /// Evaluation metrics that rank a run's checkpoints, most important first, higher better
    /// (`RUN/best/`, [`best`]); none by default (no best checkpoint is kept).
    const SELECT_BY: &'static [&'static str] = &[];
    /// Settings (the `[learner]` section of a run's config).
    type Config: serde::Serialize + serde::de::DeserializeOwned + Default + Clone + std::fmt::Debug;

    /// Applies command-line inputs to `cfg`: sets what the file left unset; a value that
    /// contradicts the file is an error.
    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), LearnError>;
    /// Writes into `cfg` what the run's seed decides, so the saved config says what ran.
    /// `given` is the `[learner]` table of the config file as written (empty without a file),
    /// for defaults that depend on which fields the file set.
    fn resolve(_cfg: &mut Self::Config, _seed: u64, _given: &toml::Table) {}
    /// Iterations of a whole run.
    fn iterations(cfg: &Self::Config) -> usize;
    /// A fresh learner (weights initialised from `seed`).
    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, LearnError>;
    /// Training iteration `iteration` (1-based).
    fn train_step(&mut self, iteration: usize) -> Result<Metrics, LearnError>;
    /// Evaluation metrics (on held-out data of the training participants, never the test split).
    fn evaluate(&mut self) -> Result<Metrics, LearnError>;
    /// Env steps one iteration takes (learners that step envs), for the `perf/env_steps_per_s`
    /// TensorBoard rate; none by default.
    fn steps_per_iteration(_cfg: &Self::Config) -> Option<usize> {
        None
    }
    /// Training has converged (early stopping): the run ends before [`Learner::iterations`];
    /// never by default.
    fn converged(&self) -> bool {
        false
    }
    /// The whole state as named tensors.
    fn tensors(&self) -> Vec<(String, Tensor)>;
    /// The rest of the state as JSON.
    fn state(&self) -> serde_json::Value;
    /// Restores a state saved by [`Learner::tensors`] and [`Learner::state`].
    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        state: &serde_json::Value,
    ) -> Result<(), LearnError>;
    /// Writes the learner's own files into run folder `dir` at the end of an invocation
    /// (nothing by default).
    fn artifacts(&self, _dir: &Path) -> Result<(), LearnError> {
        Ok(())
    }
}

#[cfg(feature = "torch")]
/// What a run's product is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Product {
    /// A predictor (`eval-predictors --checkpoint`).
    Predictor,
    /// A policy (`eval-controllers --policy`, `render --policy`).
    Policy,
}

#[cfg(feature = "torch")]
/// Builds the policy a run folder trained, for an env.
pub type PolicyLoader =
    fn(&Path, &hrigym_sim::env::Env) -> Result<Box<dyn hrigym_sim::policy::Policy>, LearnError>;

#[cfg(feature = "torch")]
/// One algorithm `hrigym train` knows.
#[derive(Debug, Clone, Copy)]
pub struct Algo {
    /// Name.
    pub name: &'static str,
    /// One line on what it learns.
    pub summary: &'static str,
    /// What it produces.
    pub product: Product,
    /// How `--policy RUN` loads its policy (algorithms that produce policies).
    pub load_policy: Option<PolicyLoader>,
}

#[cfg(feature = "torch")]
/// Every algorithm.
pub const ALGOS: &[Algo] = &[
    Algo {
        name: phase_ann::PhaseAnnLearner::ALGO,
        summary: "ANN phase detector (seed 000): homing-phase classifier on reach or walk data",
        product: Product::Predictor,
        load_policy: None,
    },
    Algo {
        name: fbip::FbipLearner::ALGO,
        summary: "Bayesian interaction primitives (seed 000's FBIP) from oracle handovers: the fbip and ebip policies",
        product: Product::Policy,
        load_policy: Some(load_fbip),
    },
    Algo {
        name: intent::IntentLearner::ALGO,
        summary: "telemanipulation intent lookahead (seed 002): attention or LSTM predictor of the next m intent samples; the predictive-attention and predictive-lstm policies",
        product: Product::Policy,
        load_policy: Some(load_intent),
    },
    Algo {
        name: <crate::rl::ppo::Ppo as crate::rl::UpdateRule>::ALGO,
        summary: <crate::rl::ppo::Ppo as crate::rl::UpdateRule>::SUMMARY,
        product: Product::Policy,
        load_policy: Some(load_on_policy::<crate::rl::ppo::Ppo>),
    },
    Algo {
        name: <crate::rl::trpo::Trpo as crate::rl::UpdateRule>::ALGO,
        summary: <crate::rl::trpo::Trpo as crate::rl::UpdateRule>::SUMMARY,
        product: Product::Policy,
        load_policy: Some(load_on_policy::<crate::rl::trpo::Trpo>),
    },
    Algo {
        name: infogail::InfoGailLearner::ALGO,
        summary: "InfoGAIL with TRPO (seed 001) on the preprocessed grasp study: a generator of reaches per object size and a posterior that recovers the size; eval-infogail scores it",
        product: Product::Predictor,
        load_policy: None,
    },
    Algo {
        name: medirl::MedirlLearner::ALGO,
        summary: "MEDIRL (seed 000): a reward network on a 3-D grid of the reach workspace from the training participants' reaches; goal inference (uniform or gaze prior) and forecasts for eval-predictors",
        product: Product::Predictor,
        load_policy: None,
    },
    Algo {
        name: smeirl::SmeirlLearner::ALGO,
        summary: "SMEIRL (seed 000): a linear reward from sampled trajectories on the same grid; goal inference and forecasts for eval-predictors",
        product: Product::Predictor,
        load_policy: None,
    },
];

#[cfg(feature = "torch")]
fn load_intent(
    dir: &Path,
    env: &hrigym_sim::env::Env,
) -> Result<Box<dyn hrigym_sim::policy::Policy>, LearnError> {
    crate::policies::predictive_intent::load(dir, env, None)
}

#[cfg(feature = "torch")]
fn load_fbip(
    dir: &Path,
    env: &hrigym_sim::env::Env,
) -> Result<Box<dyn hrigym_sim::policy::Policy>, LearnError> {
    crate::policies::bip_handover::load(dir, env, crate::policies::bip_handover::Variant::Ekf)
}

#[cfg(feature = "torch")]
fn load_on_policy<U: crate::rl::UpdateRule>(
    dir: &Path,
    env: &hrigym_sim::env::Env,
) -> Result<Box<dyn hrigym_sim::policy::Policy>, LearnError> {
    crate::policies::rl_policy::load(dir, env, U::ALGO)
}

/// The name of run folder `dir`'s algorithm (its `config.toml`'s `algo`), without checking that
/// this build knows it.
pub fn run_algo_name(dir: &Path) -> Result<String, LearnError> {
    let file = dir.join("config.toml");
    let text = std::fs::read_to_string(&file)
        .map_err(|_| LearnError::path(dir, "is not a run folder (no config.toml)"))?;
    let table: toml::Table =
        toml::from_str(&text).map_err(|e| LearnError::path(&file, e.to_string()))?;
    table
        .get("algo")
        .and_then(|v| v.as_str())
        .map(str::to_string)
        .ok_or_else(|| LearnError::path(dir, "is not a run folder (its config.toml names no algo)"))
}

#[cfg(feature = "torch")]
/// The algorithm of run folder `dir` (its `config.toml`'s `algo`).
pub fn run_algo(dir: &Path) -> Result<&'static Algo, LearnError> {
    algo(&run_algo_name(dir)?)
}

#[cfg(feature = "torch")]
/// The algorithm called `name`, or an error listing the valid ones.
pub fn algo(name: &str) -> Result<&'static Algo, LearnError> {
    ALGOS.iter().find(|a| a.name == name).ok_or_else(|| {
        LearnError::bad(
            "algorithm",
            format!(
                "unknown algorithm '{name}'; valid: {}",
                ALGOS.iter().map(|a| a.name).collect::<Vec<_>>().join(", ")
            ),
        )
    })
}

#[cfg(feature = "torch")]
/// Trains algorithm `name` through a run folder; see [`run::train`].
pub fn train_algo(name: &str, opts: &run::TrainOptions) -> Result<run::RunOutcome, LearnError> {
    match algo(name)?.name {
        phase_ann::PhaseAnnLearner::ALGO => run::train::<phase_ann::PhaseAnnLearner>(opts),
        fbip::FbipLearner::ALGO => run::train::<fbip::FbipLearner>(opts),
        intent::IntentLearner::ALGO => run::train::<intent::IntentLearner>(opts),
        on_policy::PpoLearner::ALGO => run::train::<on_policy::PpoLearner>(opts),
        on_policy::TrpoLearner::ALGO => run::train::<on_policy::TrpoLearner>(opts),
        infogail::InfoGailLearner::ALGO => run::train::<infogail::InfoGailLearner>(opts),
        medirl::MedirlLearner::ALGO => run::train::<medirl::MedirlLearner>(opts),
        smeirl::SmeirlLearner::ALGO => run::train::<smeirl::SmeirlLearner>(opts),
        other => Err(LearnError::bad(
            "algorithm",
            format!("'{other}' has no trainer"),
        )),
    }
}
