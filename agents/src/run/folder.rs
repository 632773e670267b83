//! Run folders as files: the config every run saves and how a finished run is read back.
//!
//! Contract: a run folder holds `config.toml` ([`RunFile`]: `algo`, `[run]`, `[learner]`) and
//! `checkpoint.safetensors` ([`checkpoint_path`]). [`read_run_raw`] reads both for a run of a
//! named algorithm, refusing another folder (no `config.toml`, another algorithm, a foreign or
//! truncated checkpoint) with an error naming the file; it needs no libtorch, so the policies
//! that load from runs work in the extension's build. [`write_atomic`] writes a run's small
//! files through a temporary file and a rename.

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::run::checkpoint::RawCheckpoint;

/// Settings every run has (the `[run]` section).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// Seed of everything random in the run.
    pub seed: u64,
    /// Iterations between checkpoints (the last iteration always writes one).
    pub checkpoint_every: usize,
    /// Iterations between evaluations (0: only after the last iteration).
    pub eval_every: usize,
    /// libtorch intra-op threads (1: parallelism comes from environments).
    pub torch_threads: i32,
    /// Keep the best evaluation's checkpoint in `best/` (learners that rank evaluations:
    /// ppo, trpo; see [`crate::run::best`]).
    pub keep_best: bool,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            checkpoint_every: 100,
            eval_every: 50,
            torch_threads: 1,
            keep_best: true,
        }
    }
}

impl RunConfig {
    /// Every field in its range, or an error naming the first that is not (`run.` + field):
    /// checked before any thread is made.
    pub fn check(&self) -> Result<(), Error> {
        crate::error::check_fields(
            "run.",
            &[
                ("checkpoint_every", self.checkpoint_every >= 1, "at least 1"),
                (
                    "torch_threads",
                    (1..=256).contains(&self.torch_threads),
                    "in 1..=256",
                ),
            ],
        )
    }
}

/// A run's config file.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunFile<C> {
    /// The algorithm (checked against the one being trained).
    #[serde(default)]
    pub algo: Option<String>,
    /// Run settings.
    #[serde(default)]
    pub run: RunConfig,
    /// The learner's settings.
    #[serde(default)]
    pub learner: C,
}

/// The checkpoint file of run folder `dir`.
pub fn checkpoint_path(dir: &Path) -> PathBuf {
    dir.join("checkpoint.safetensors")
}

/// Reads a run folder's config file; errors name the file, line and field.
pub fn read_run_file<C: serde::de::DeserializeOwned + Default>(
    path: &Path,
    algo: &str,
) -> Result<(RunFile<C>, toml::Table), Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::path(path, format!("cannot read: {e}")))?;
    let file: RunFile<C> = toml::from_str(&text).map_err(|e| Error::path(path, e.to_string()))?;
    let table: toml::Table = toml::from_str(&text).map_err(|e| Error::path(path, e.to_string()))?;
    if let Some(a) = &file.algo
        && a != algo
    {
        return Err(Error::path(
            path,
            format!("algo = '{a}', but this is a '{algo}' run"),
        ));
    }
    Ok((file, table))
}

/// Reads the config and checkpoint of run folder `dir`, which must be a run of `algo`,
/// without building its learner (what a policy loader needs); the tensors stay as stored.
pub fn read_run_raw<C: serde::de::DeserializeOwned + Default>(
    dir: &Path,
    algo: &str,
) -> Result<(RunFile<C>, RawCheckpoint), Error> {
    let cfg_path = dir.join("config.toml");
    if !cfg_path.is_file() {
        return Err(Error::path(dir, "is not a run folder (no config.toml)"));
    }
    // A saved run's config names its algorithm; another folder's config.toml (a dataset's)
    // is refused as not a run before its fields are read.
    let found = crate::run::folder::run_algo_name(dir)?;
    if found != algo {
        return Err(Error::path(
            dir,
            format!("is a '{found}' run, not a '{algo}' run"),
        ));
    }
    let (file, _) = read_run_file::<C>(&cfg_path, algo)?;
    let ckpt = RawCheckpoint::load(&checkpoint_path(dir), algo)?;
    Ok((file, ckpt))
}

/// As [`read_run_raw`], with the tensors as libtorch tensors.
#[cfg(feature = "torch")]
pub fn read_run<C: serde::de::DeserializeOwned + Default>(
    dir: &Path,
    algo: &str,
) -> Result<(RunFile<C>, crate::run::checkpoint::Checkpoint), Error> {
    let (file, raw) = read_run_raw::<C>(dir, algo)?;
    Ok((file, raw.into_tensors(&checkpoint_path(dir))?))
}

/// Writes `text` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), Error> {
    let tmp = crate::run::checkpoint::tmp_path(path);
    let r = std::fs::write(&tmp, text).and_then(|_| std::fs::rename(&tmp, path));
    r.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::path(path, format!("cannot write: {e}"))
    })
}

/// The name of run folder `dir`'s algorithm (its `config.toml`'s `algo`), without checking that
/// this build knows it.
pub fn run_algo_name(dir: &Path) -> Result<String, Error> {
    run_config(dir)?
        .get("algo")
        .and_then(|v| v.as_str())
        .map(str::to_string)
        .ok_or_else(|| Error::path(dir, "is not a run folder (its config.toml names no algo)"))
}

/// The task a run trained on (`learner.task` of its `config.toml`), where it names one.
pub fn run_task_name(dir: &Path) -> Result<Option<String>, Error> {
    Ok(run_config(dir)?
        .get("learner")
        .and_then(|l| l.get("task"))
        .and_then(|v| v.as_str())
        .map(str::to_string))
}

/// A run folder's `config.toml`, parsed.
fn run_config(dir: &Path) -> Result<toml::Table, Error> {
    let file = dir.join("config.toml");
    let text = std::fs::read_to_string(&file)
        .map_err(|_| Error::path(dir, "is not a run folder (no config.toml)"))?;
    toml::from_str(&text).map_err(|e| Error::path(&file, e.to_string()))
}
