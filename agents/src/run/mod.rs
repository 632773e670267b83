//! The generic run machinery: the shape every learner follows and the run folder that trains it.
//!
//! Contract: every learner follows one shape, [`Learner`]: a typed config (TOML, every field
//! documented and defaulted), a constructor from that config and the run's seed, one training
//! iteration at a time returning named scalar metrics, a periodic evaluation, and its whole
//! state as named tensors plus JSON (weights, optimiser moments, RNG streams) so that a resumed
//! run continues bit-identically. [`train::train`] drives any learner through a run folder
//! (resolved config, `metrics.jsonl`, TensorBoard events, atomic checkpoints, plots, progress
//! bar, Ctrl-C); [`folder`] and [`checkpoint`] read a run folder without libtorch; [`best`] keeps
//! the best evaluation; [`host`] records the machine of each invocation. Nothing here imports an
//! algorithm: the table of algorithms is [`crate::algos`].
//!
//! Randomness: learners draw from generators seeded by the run's seed and saved in their state;
//! libtorch's global generator is used only to initialise weights (then the weights are saved),
//! so a resume never depends on it.

#[cfg(feature = "torch")]
pub mod best;
pub mod checkpoint;
pub mod folder;
#[cfg(feature = "torch")]
pub mod host;
pub mod lock;
pub mod plots;
#[cfg(feature = "torch")]
pub mod train;

use std::path::PathBuf;

#[cfg(feature = "torch")]
use std::path::Path;
#[cfg(feature = "torch")]
use tch::Tensor;

#[cfg(feature = "torch")]
use crate::error::Error;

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
    /// `--lookahead M` (intent: the network's output width).
    pub lookahead: Option<usize>,
    /// `--init RUN` (ppo, trpo: the run whose policy starts this one).
    pub init: Option<PathBuf>,
    /// `--teacher NAME` (bc, dagger: the privileged controller that labels every state).
    pub teacher: Option<String>,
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
    fn apply_cli(cfg: &mut Self::Config, cli: &CliInputs) -> Result<(), Error>;
    /// Writes into `cfg` what the run's seed decides, so the saved config says what ran.
    /// `given` is the `[learner]` table of the config file as written (empty without a file),
    /// for defaults that depend on which fields the file set.
    fn resolve(_cfg: &mut Self::Config, _seed: u64, _given: &toml::Table) {}
    /// Iterations of a whole run.
    fn iterations(cfg: &Self::Config) -> usize;
    /// A fresh learner (weights initialised from `seed`).
    fn new(cfg: &Self::Config, seed: u64) -> Result<Self, Error>;
    /// Training iteration `iteration` (1-based).
    fn train_step(&mut self, iteration: usize) -> Result<Metrics, Error>;
    /// Evaluation metrics (on held-out data of the training participants, never the test split).
    fn evaluate(&mut self) -> Result<Metrics, Error>;
    /// Where the learner's wall time went so far (`perf/share_*` shares, `perf/rate_*` env
    /// steps per second; none by default): written to TensorBoard, never to `metrics.jsonl`
    /// (timings differ between runs, metrics do not).
    fn perf(&self) -> Metrics {
        Vec::new()
    }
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
    ) -> Result<(), Error>;
    /// Writes the learner's own files into run folder `dir` at the end of an invocation
    /// (nothing by default).
    fn artifacts(&self, _dir: &Path) -> Result<(), Error> {
        Ok(())
    }
}
