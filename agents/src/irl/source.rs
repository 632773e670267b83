//! SMEIRL and MEDIRL in `eval-predictors` (reaches only): a run's reward loaded from
//! `--checkpoint`, or trained here on the evaluation's training half with the default settings.
//!
//! Contract: a loaded run must have been trained on a dataset with the evaluation's goals. A
//! reward trained here runs its default iterations or stops early where it converges, and the
//! report's note says how many ran. SMEIRL contributes `smeirl`; MEDIRL contributes `medirl` and,
//! where the dataset has gaze, `medirl-gaze` (the gaze prior).

use std::path::Path;
use std::sync::Arc;

use crate::error::Error;
use crate::eval::presets::Benchmark;
use crate::eval::source::{Contribution, EvalInput, PredictorSource};
use crate::irl::medirl_run::{MedirlLearner, MedirlRunConfig};
use crate::irl::model::GoalModel;
use crate::irl::runs::{IrlLearner, irl_predictors, load_irl, model_of};
use crate::irl::smeirl_run::{SmeirlLearner, SmeirlRunConfig};

/// What the report says about both IRL methods.
const NOTE: &str = " SMEIRL and MEDIRL [target-pred]: a reward on a 3-D grid of the workspace learned from the training participants' reaches (all but the last training participant; that one validates), goal inference p(G | psi) proportional to p(psi | G) p(G) with p(psi | G) the path's probability under each goal's maximum-entropy policy, a uniform prior or, for medirl-gaze, the eye tracker's p(G | gaze so far); forecasts roll the predicted goal's policy forward, timed by the demonstrations' speeds. Variants (ours, not the study's) carry suffixes: -density (a density feature, kinematics 0 off the training reaches), -capped (MEDIRL's reward capped below -ln 27, gamma 1), -mix (forecasts mixed over goals by the posterior).";

/// SMEIRL's part in `eval-predictors`.
pub const SMEIRL_SOURCE: PredictorSource = PredictorSource {
    benchmarks: &[Benchmark::Reach],
    loads_runs: true,
    build: |input, run| {
        let fresh =
            || SmeirlLearner::from_split(&SmeirlRunConfig::default(), input.seed, input.split);
        contribution(input, run, crate::irl::SMEIRL, "SMEIRL", false, fresh)
    },
};

/// MEDIRL's part in `eval-predictors`.
pub const MEDIRL_SOURCE: PredictorSource = PredictorSource {
    benchmarks: &[Benchmark::Reach],
    loads_runs: true,
    build: |input, run| {
        let fresh =
            || MedirlLearner::from_split(&MedirlRunConfig::default(), input.seed, input.split);
        contribution(input, run, crate::irl::MEDIRL, "MEDIRL", true, fresh)
    },
};

/// The predictors of learner `L` (method `name`, `label` in notes): from run `run`, or from a
/// learner `fresh` makes, trained here; with the gaze variant where `with_gaze`.
fn contribution<L: IrlLearner>(
    input: &EvalInput,
    run: Option<&Path>,
    name: &str,
    label: &str,
    with_gaze: bool,
    fresh: impl Fn() -> Result<L, Error>,
) -> Result<Contribution, Error> {
    let (model, cfg, note) = match run {
        Some(run) => loaded::<L>(run, input, &format!("{label} reward"))?,
        None => trained_here(fresh()?, label, input.seed)?,
    };
    let name = format!("{name}{}", L::variant(&cfg));
    Ok(Contribution {
        predictors: irl_predictors(&name, model, L::data(&cfg), &input.split.train, with_gaze)?,
        settings: None,
        note,
        about: NOTE,
    })
}

/// IRL run `run` of learner `L`: its model and settings, checked against the evaluation's goals.
fn loaded<L: IrlLearner>(
    run: &Path,
    input: &EvalInput,
    what: &str,
) -> Result<(Arc<GoalModel>, L::Config, String), Error> {
    let (model, cfg, _) = load_irl::<L>(run)?;
    let goals = &input.split.goals;
    let same = model.demos.goals.len() == goals.len()
        && model
            .demos
            .goals
            .iter()
            .zip(goals)
            .all(|(a, b)| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9));
    if !same {
        return Err(Error::path(
            run,
            "the run was trained on a dataset with other goals than the evaluation's",
        ));
    }
    let note = format!(
        " The {what} was loaded from run `{}` instead of trained here.",
        run.display()
    );
    Ok((model, cfg, note))
}

/// Trains `learner` until it converges or runs its iterations; returns its model, settings and
/// the note that says what ran.
fn trained_here<L: IrlLearner>(
    mut learner: L,
    label: &str,
    seed: u64,
) -> Result<(Arc<GoalModel>, L::Config, String), Error> {
    let total = L::iterations(learner.config());
    let mut its = total;
    for it in 1..=total {
        learner.train_step(it)?;
        if learner.converged() {
            its = it;
            break;
        }
    }
    let note = format!(
        " {label} was trained here ({its} iterations of the default settings, seed {seed})."
    );
    Ok((model_of(&learner)?, learner.config().clone(), note))
}
