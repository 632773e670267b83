//! The line-up of `eval-predictors`: every predictor of one evaluation, in report order.
//!
//! Contract: [`lineup`] builds the baselines of a preset file ([`crate::eval::presets`]) and then,
//! in [`crate::algos::ALGOS`] order, the contribution of every algorithm with a
//! [`crate::eval::source::PredictorSource`] for the benchmark: loaded from the `--checkpoint`
//! run of that algorithm where one is given, trained here on the split's training half
//! otherwise. A checkpoint whose algorithm has no predictor, or none for this benchmark, is an
//! error that names the run. Last come the predictors fitted here with no run
//! ([`crate::algos::FITTED`]). The settings of everything that ran are the report's
//! `config.toml`; the notes say what each method is and what was loaded or trained here.

use std::path::{Path, PathBuf};

use crate::algos::{ALGOS, Algo, run_algo};
use crate::error::Error;
use crate::eval::EvalConfig;
use crate::eval::data::Split;
use crate::eval::presets::{Benchmark, PresetFile};
use crate::eval::source::{EvalInput, PredictorSource};
use crate::predict::Predictor;

/// Everything one evaluation runs.
pub struct Lineup {
    /// The harness's settings.
    pub eval: EvalConfig,
    /// The predictors, in report order.
    pub predictors: Vec<Box<dyn Predictor>>,
    /// The settings of everything that ran (the report's `config.toml`).
    pub config_toml: String,
    /// What the report says about the methods.
    pub notes: String,
}

impl Lineup {
    /// Every predictor of the line-up evaluated on `split`'s evaluation trials, in report order.
    pub fn evaluate(&mut self, split: &Split) -> Vec<crate::eval::MethodReport> {
        let cfg = &self.eval;
        self.predictors
            .iter_mut()
            .map(|p| crate::eval::evaluate(p.as_mut(), &split.eval, &split.goals, cfg))
            .collect()
    }
}

/// What the report says about every evaluation.
fn base_note(dataset: &Path, split: &Split, seed: u64) -> String {
    format!(
        "Dataset `{}`: {} evaluation trials of the second half of the participants ({} training trials of the first half: goal calibration for reaches, the learned predictors' training), {} goals (dimension {}); seed {seed}. Goal distributions: Gaussian scoring of the forecast stop point (linear, Kalman), the share of particles whose own stop point is nearest each goal (particle filter on reaches; on walks the goal-directed particles' weight on each destination), the nearest goal in the direction of movement once the homing phase is detected (phase ANN), or Gaussian scoring of the phase-1 position of a Bayesian interaction primitive learned from the training trials and conditioned by its EKF (bip).",
        dataset.display(),
        split.eval.len(),
        split.train.len(),
        split.goals.len(),
        split.goals[0].len(),
    )
}

/// The algorithms that predict, with their sources.
fn sources() -> impl Iterator<Item = (&'static Algo, &'static PredictorSource)> {
    ALGOS
        .iter()
        .filter_map(|a| a.predictors.as_ref().map(|s| (a, s)))
}

/// The predictors of one evaluation of `benchmark` on `split` (read from `dataset`), with the
/// runs in `checkpoints` scored instead of trained here and the baselines set by `presets`
/// (the caller refuses a `dataset` they were tuned on: [`PresetFile::check_unseen`]).
pub fn lineup(
    benchmark: Benchmark,
    dataset: &Path,
    split: &Split,
    seed: u64,
    checkpoints: &[PathBuf],
    presets: &PresetFile,
) -> Result<Lineup, Error> {
    let mut runs: Vec<(&'static str, &Path)> = Vec::new();
    for run in checkpoints {
        let algo = run_algo(run)?;
        let loads: Vec<&str> = sources()
            .filter(|(_, s)| s.loads_runs)
            .map(|(a, _)| a.name)
            .collect();
        match &algo.predictors {
            Some(s) if s.loads_runs && s.benchmarks.contains(&benchmark) => {
                runs.push((algo.name, run));
            }
            Some(s) if s.loads_runs => {
                return Err(Error::path(
                    run,
                    format!(
                        "a {} run predicts {}, not {}",
                        algo.name,
                        s.benchmarks
                            .iter()
                            .map(|b| b.name())
                            .collect::<Vec<_>>()
                            .join(" or "),
                        benchmark.name()
                    ),
                ));
            }
            _ => {
                return Err(Error::path(
                    run,
                    format!(
                        "a {} run has no predictor (expected {})",
                        algo.name,
                        loads.join(", ")
                    ),
                ));
            }
        }
    }
    let dim = split.goals[0].len();
    let baselines = presets.baselines(seed).with_goals(&split.goals);
    let eval = EvalConfig::for_benchmark(benchmark);
    let mut table = toml::Table::new();
    let mut put = |name: &str, v: Result<toml::Value, toml::ser::Error>| -> Result<(), Error> {
        let v = v.map_err(|e| Error::bad(name, format!("settings not serialisable: {e}")))?;
        table.insert(name.to_string(), v);
        Ok(())
    };
    put("eval", toml::Value::try_from(&eval))?;
    if let toml::Value::Table(t) = toml::Value::try_from(&baselines)
        .map_err(|e| Error::bad("baselines", format!("settings not serialisable: {e}")))?
    {
        for (k, v) in t {
            put(&k, Ok(v))?;
        }
    }
    let mut predictors = baselines.predictors(dim);
    let mut notes = base_note(dataset, split, seed);
    let input = EvalInput {
        benchmark,
        split,
        seed,
    };
    // Every run of an algorithm is scored (e.g. a method and its variants side by side); without
    // one, the source trains its default here. The fitted predictors come last.
    let mut calls: Vec<(&PredictorSource, Option<&Path>)> = Vec::new();
    for (algo, source) in sources().filter(|(_, s)| s.benchmarks.contains(&benchmark)) {
        let before = calls.len();
        calls.extend(
            runs.iter()
                .filter(|(n, _)| *n == algo.name)
                .map(|(_, r)| (source, Some(*r))),
        );
        if calls.len() == before {
            calls.push((source, None));
        }
    }
    calls.extend(
        crate::algos::FITTED
            .iter()
            .filter(|f| f.predictors.benchmarks.contains(&benchmark))
            .map(|f| (&f.predictors, None)),
    );
    for (source, run) in calls {
        let c = (source.build)(&input, run)?;
        for p in c.predictors {
            if predictors.iter().any(|q| q.name() == p.name()) {
                return Err(Error::bad(
                    "--checkpoint",
                    format!(
                        "two predictors are called {}: give runs of different variants (or one run)",
                        p.name()
                    ),
                ));
            }
            predictors.push(p);
        }
        if let Some((name, v)) = c.settings {
            put(name, Ok(v))?;
        }
        if !notes.contains(c.about) {
            notes.push_str(c.about);
        }
        notes.push_str(&c.note);
    }
    let config_toml = toml::to_string_pretty(&table)
        .map_err(|e| Error::bad("config", format!("settings not serialisable: {e}")))?;
    Ok(Lineup {
        eval,
        predictors,
        config_toml,
        notes,
    })
}
