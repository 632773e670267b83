//! What an algorithm contributes to a prediction evaluation (`eval-predictors`).
//!
//! Contract: an algorithm that predicts goals declares a [`PredictorSource`] in
//! [`crate::algos::ALGOS`]: the benchmarks it predicts and a builder that, given the
//! evaluation ([`EvalInput`]: benchmark, the dataset's split, the seed), returns its predictors
//! ([`Contribution`]) either loaded from a run folder (`--checkpoint RUN`) or trained here on the
//! split's training half with its default settings. The builder never sees the evaluation half
//! but through [`EvalInput::split`]'s `goals`; the harness scores it on `split.eval`.

use std::path::Path;

use crate::error::Error;
use crate::eval::data::Split;
use crate::eval::presets::Benchmark;
use crate::predict::Predictor;

/// One evaluation, as a predictor source sees it.
#[derive(Debug, Clone, Copy)]
pub struct EvalInput<'a> {
    /// The benchmark.
    pub benchmark: Benchmark,
    /// The dataset: training trials (first half of the participants), evaluation trials, goals.
    pub split: &'a Split,
    /// The evaluation's seed (`--seed`).
    pub seed: u64,
}

impl EvalInput<'_> {
    /// Dimension of the positions (3 for reaches, 2 for walks).
    pub fn dim(&self) -> usize {
        self.split.goals[0].len()
    }
}

/// What a source adds to the evaluation.
pub struct Contribution {
    /// Its predictors, in report order.
    pub predictors: Vec<Box<dyn Predictor>>,
    /// Its settings under a name, for the report's `config.toml` (none: nothing to record).
    pub settings: Option<(&'static str, toml::Value)>,
    /// What the report says about this contribution (may be empty).
    pub note: String,
    /// What the report says about the method, once however many runs contribute (may be empty).
    pub about: &'static str,
}

/// Builds a source's contribution, from run folder `run` where one is given.
pub type BuildPredictors = fn(&EvalInput, Option<&Path>) -> Result<Contribution, Error>;

/// How an algorithm takes part in `eval-predictors`.
#[derive(Debug, Clone, Copy)]
pub struct PredictorSource {
    /// The benchmarks it predicts.
    pub benchmarks: &'static [Benchmark],
    /// Whether a run folder of the algorithm can be scored (`--checkpoint RUN`).
    pub loads_runs: bool,
    /// Builds its contribution.
    pub build: BuildPredictors,
}

/// A source's settings as a TOML value (the report's `config.toml`).
pub fn settings<T: serde::Serialize>(
    name: &'static str,
    cfg: &T,
) -> Result<(&'static str, toml::Value), Error> {
    toml::Value::try_from(cfg)
        .map(|v| (name, v))
        .map_err(|e| Error::bad(name, format!("settings not serialisable: {e}")))
}
