//! The guards of `run::train`, on a toy learner: a run whose state becomes non-finite stops with
//! an error naming the iteration and the tensor and keeps its last finite checkpoint; `[run]`
//! settings out of range are refused before a run folder is made; one writer per run folder; a
//! resume refuses a checkpoint past the run's end and a cut `best/` checkpoint.

use std::path::Path;

use hrigym_agents::error::Error;
use hrigym_agents::run::checkpoint::RawCheckpoint;
use hrigym_agents::run::folder::checkpoint_path;
use hrigym_agents::run::train::{TrainOptions, train};
use hrigym_agents::run::{CliInputs, Learner, Metrics};
use tch::Tensor;

/// A toy learner: one weight that grows by one each iteration and turns NaN at `nan_at`.
#[derive(Debug)]
struct Toy {
    w: Tensor,
    nan_at: usize,
}

#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
struct ToyConfig {
    /// Iteration whose step makes the weight NaN (0: never).
    nan_at: usize,
}

impl Learner for Toy {
    const ALGO: &'static str = "toy";
    const KEY_METRIC: &'static str = "train/w";
    const SELECT_BY: &'static [&'static str] = &["eval/w"];
    type Config = ToyConfig;

    fn apply_cli(_cfg: &mut ToyConfig, _cli: &CliInputs) -> Result<(), Error> {
        Ok(())
    }
    fn iterations(_cfg: &ToyConfig) -> usize {
        6
    }
    fn new(cfg: &ToyConfig, _seed: u64) -> Result<Self, Error> {
        Ok(Self {
            w: Tensor::from_slice(&[0.0f64]),
            nan_at: cfg.nan_at,
        })
    }
    fn train_step(&mut self, iteration: usize) -> Result<Metrics, Error> {
        let v = if iteration == self.nan_at {
            f64::NAN
        } else {
            iteration as f64
        };
        self.w = Tensor::from_slice(&[v]);
        Ok(vec![("train/w".into(), v)])
    }
    fn evaluate(&mut self) -> Result<Metrics, Error> {
        Ok(vec![("eval/w".into(), self.w.double_value(&[0]))])
    }
    fn tensors(&self) -> Vec<(String, Tensor)> {
        vec![("w".into(), self.w.shallow_clone())]
    }
    fn state(&self) -> serde_json::Value {
        serde_json::json!({})
    }
    fn restore(
        &mut self,
        tensor: &dyn Fn(&str) -> Option<Tensor>,
        _state: &serde_json::Value,
    ) -> Result<(), Error> {
        self.w = tensor("w").ok_or_else(|| Error::bad("checkpoint", "no w"))?;
        Ok(())
    }
}

fn run(dir: &Path, config: &str) -> Result<hrigym_agents::run::train::RunOutcome, Error> {
    let cfg = dir.join("toy.toml");
    std::fs::write(&cfg, config).unwrap();
    train::<Toy>(&TrainOptions {
        config: Some(cfg),
        out: Some(dir.join("run")),
        ..Default::default()
    })
}

#[test]
fn a_nan_stops_the_run_and_keeps_the_last_finite_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let err = run(
        tmp.path(),
        "[run]\ncheckpoint_every = 2\neval_every = 0\n[learner]\nnan_at = 5\n",
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("iteration 5") && err.contains("w is not finite"),
        "{err}"
    );
    assert!(err.contains("checkpoint of iteration 4"), "{err}");
    let ck = RawCheckpoint::load(&checkpoint_path(&tmp.path().join("run")), "toy").unwrap();
    assert_eq!(ck.iteration, 4, "the last finite checkpoint stays");
    // A run that stays finite finishes: the guard is not a false alarm.
    let ok = tempfile::tempdir().unwrap();
    let out = run(ok.path(), "[run]\neval_every = 0\n").unwrap();
    assert_eq!(out.iteration, 6);
}

#[test]
fn run_settings_out_of_range_are_refused_before_a_folder_is_made() {
    for (text, field) in [
        ("[run]\ntorch_threads = 5000\n", "run.torch_threads"),
        ("[run]\ntorch_threads = 0\n", "run.torch_threads"),
        ("[run]\ncheckpoint_every = 0\n", "run.checkpoint_every"),
    ] {
        let tmp = tempfile::tempdir().unwrap();
        let err = run(tmp.path(), text).unwrap_err().to_string();
        assert!(err.contains(field), "{text}: {err}");
        assert!(
            !tmp.path().join("run").exists(),
            "{text}: a folder was left"
        );
    }
}

#[test]
fn one_writer_per_run_folder() {
    use hrigym_agents::run::lock::RunLock;
    let tmp = tempfile::tempdir().unwrap();
    run(tmp.path(), "[run]\neval_every = 0\n").unwrap();
    let dir = tmp.path().join("run");
    // Another writer holds the folder: a resume, and a new run forced into it, are refused.
    let held = RunLock::take(&dir).unwrap();
    let resume = train::<Toy>(&TrainOptions {
        resume: Some(dir.clone()),
        ..Default::default()
    })
    .unwrap_err()
    .to_string();
    assert!(
        resume.contains("another hrigym process")
            && resume.contains(&std::process::id().to_string()),
        "{resume}"
    );
    let cfg = tmp.path().join("again.toml");
    std::fs::write(&cfg, "[run]\neval_every = 0\n").unwrap();
    let forced = train::<Toy>(&TrainOptions {
        config: Some(cfg.clone()),
        out: Some(dir.clone()),
        force: true,
        ..Default::default()
    })
    .unwrap_err()
    .to_string();
    assert!(forced.contains("another hrigym process"), "{forced}");
    assert!(
        dir.join("checkpoint.safetensors").is_file(),
        "the held run was left alone"
    );
    // Released, the folder can be written again.
    drop(held);
    train::<Toy>(&TrainOptions {
        config: Some(cfg),
        out: Some(dir),
        force: true,
        ..Default::default()
    })
    .unwrap();
}

#[test]
fn a_resume_refuses_a_checkpoint_past_the_end_and_a_cut_best_checkpoint() {
    use hrigym_agents::run::best::best_dir;
    use hrigym_agents::run::checkpoint::Checkpoint;
    let resume = |dir: &Path| {
        train::<Toy>(&TrainOptions {
            resume: Some(dir.to_path_buf()),
            ..Default::default()
        })
        .map(|o| o.iteration)
        .map_err(|e| e.to_string())
    };
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("toy.toml");
    std::fs::write(&cfg, "[run]\neval_every = 1\n").unwrap();
    let dir = tmp.path().join("run");
    train::<Toy>(&TrainOptions {
        config: Some(cfg),
        out: Some(dir.clone()),
        stop_after: Some(3),
        ..Default::default()
    })
    .unwrap();
    let best = checkpoint_path(&best_dir(&dir));
    assert!(best.is_file(), "the toy keeps a best checkpoint");
    // A best checkpoint cut short (a crash mid-copy, a full disk) is named on resume.
    let whole = std::fs::read(&best).unwrap();
    std::fs::write(&best, &whole[..whole.len() / 2]).unwrap();
    let err = resume(&dir).unwrap_err();
    assert!(
        err.contains("best") && err.contains("checkpoint.safetensors"),
        "{err}"
    );
    std::fs::write(&best, &whole).unwrap();
    // A checkpoint whose iteration is past the run's 6 is refused, not "finished at 100/6".
    let path = checkpoint_path(&dir);
    let mut ck = Checkpoint::load(&path, "toy").unwrap();
    let three = std::fs::read(&path).unwrap();
    ck.iteration = 100;
    ck.save(&path).unwrap();
    let err = resume(&dir).unwrap_err();
    assert!(
        err.contains("iteration 100") && err.contains("only 6"),
        "{err}"
    );
    // Mended, the same run resumes and finishes.
    std::fs::write(&path, &three).unwrap();
    assert_eq!(resume(&dir).unwrap(), 6);
}
