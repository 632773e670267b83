//! The phase detector in `eval-predictors`: loaded from a run, or trained on the evaluation's
//! training half with the benchmark's settings.
//!
//! Contract: [`SOURCE`] predicts both benchmarks; a run given with `--checkpoint` must have been
//! trained for the same benchmark and dimension (an error names both otherwise).

use std::path::Path;

use crate::error::Error;
use crate::eval::presets::Benchmark;
use crate::eval::source::{Contribution, EvalInput, PredictorSource, settings};
use crate::phase_ann::learner::load_detector;
use crate::phase_ann::model::{PhaseAnn, PhaseAnnConfig};
use crate::predict::Predictor;

/// The phase detector's part in `eval-predictors`.
pub const SOURCE: PredictorSource = PredictorSource {
    benchmarks: &[Benchmark::Reach, Benchmark::Walk],
    loads_runs: true,
    build,
};

fn build(input: &EvalInput, run: Option<&Path>) -> Result<Contribution, Error> {
    let dim = input.dim();
    let (model, note) = match run {
        Some(run) => {
            let (model, run_cfg) = load_detector(run)?;
            if run_cfg.task != input.benchmark || model.dim() != dim {
                return Err(Error::path(
                    run,
                    format!(
                        "the detector was trained for the {:?} benchmark ({}-D), not {:?} ({dim}-D)",
                        run_cfg.task,
                        model.dim(),
                        input.benchmark
                    ),
                ));
            }
            let note = format!(
                " The phase detector was loaded from run `{}` instead of trained here.",
                run.display()
            );
            (model, note)
        }
        None => {
            let cfg = PhaseAnnConfig::for_data(input.benchmark, input.split.detections, input.seed);
            (
                PhaseAnn::train(dim, &input.split.train, cfg)?,
                String::new(),
            )
        }
    };
    Ok(Contribution {
        settings: Some(settings("phase_ann", model.config())?),
        predictors: vec![Box::new(model) as Box<dyn Predictor>],
        note,
        about: "",
    })
}
