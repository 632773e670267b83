//! A run's best checkpoint, chosen by its evaluations (SB3's `EvalCallback` with
//! `best_model_save_path`).
//!
//! Contract: when a learner names selection metrics ([`Learner::SELECT_BY`]; the on-policy
//! learners: `eval/success_rate`, then `eval/return` to break ties) and `[run] keep_best` is on
//! (the default), every evaluation is compared with the best one so far, lexicographically, and
//! one that is strictly better replaces it: the earliest of equal evaluations is kept. The best
//! state lives in `RUN/best/`, a run folder of its own (the run's `config.toml` and
//! `checkpoint.safetensors`), so every loader takes it as it takes a run: `eval-controllers
//! --policy RUN/best`, `render --policy RUN/best`, `policies.make(..., run="RUN/best")`. Its
//! `selection.json` records `iteration`, `select_by` and `values`. The evaluations run on the
//! learner's evaluation seeds (5000.. for ppo and trpo), never on the test seeds, so choosing on
//! them is validation, not tuning on the test split.
//!
//! Writes: the checkpoint first, then `selection.json`, each through a temporary file and a
//! rename. A resume reads `selection.json` and goes on comparing, so an interrupted and resumed
//! run ends with the same best as an uninterrupted one: a crash between the two writes leaves a
//! checkpoint newer than the record, and the resumed run's replay of that evaluation, which
//! beats the record, writes both again. A `selection.json` whose `select_by` is not the
//! learner's is an error naming the file; so is resuming `RUN/best` itself (its run rewrites it).

use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::run::folder::{checkpoint_path, write_atomic};
use crate::run::{Learner, Metrics};

/// The record's file name in `RUN/best/`.
pub const SELECTION: &str = "selection.json";

/// The folder of run `dir`'s best checkpoint.
pub fn best_dir(dir: &Path) -> PathBuf {
    dir.join("best")
}

/// The best evaluation so far.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Best {
    /// Its iteration.
    pub iteration: usize,
    /// The selection metrics' names.
    pub select_by: Vec<String>,
    /// Their values at that iteration.
    pub values: Vec<f64>,
}

/// The values of `keys` in `metrics`, or `None` if one is missing or not a number (that
/// evaluation cannot be ranked).
fn values(metrics: &Metrics, keys: &[&str]) -> Option<Vec<f64>> {
    keys.iter()
        .map(|k| {
            metrics
                .iter()
                .find(|(n, _)| n == k)
                .map(|(_, v)| *v)
                .filter(|v| v.is_finite())
        })
        .collect()
}

/// `a` is lexicographically greater than `b`.
fn better(a: &[f64], b: &[f64]) -> bool {
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return true;
        }
        if x < y {
            return false;
        }
    }
    false
}

/// Reads run `dir`'s record of its best evaluation (none yet: `None`).
pub fn read_best(dir: &Path, select_by: &[&str]) -> Result<Option<Best>, Error> {
    let path = best_dir(dir).join(SELECTION);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::path(&path, format!("cannot read: {e}"))),
    };
    let best: Best = serde_json::from_str(&text)
        .map_err(|e| Error::path(&path, format!("not a selection record: {e}")))?;
    if best.select_by != select_by || best.values.len() != select_by.len() {
        return Err(Error::path(
            &path,
            format!(
                "select_by = {:?} with {} values, but this learner selects by {select_by:?}",
                best.select_by,
                best.values.len()
            ),
        ));
    }
    Ok(Some(best))
}

/// Offers iteration `iteration`'s evaluation `metrics` to run `dir`'s best: if it ranks above
/// `best`, writes the learner's state to `RUN/best/` and updates `best`; returns whether it did.
pub fn offer<L: Learner>(
    dir: &Path,
    learner: &L,
    iteration: usize,
    metrics: &Metrics,
    best: &mut Option<Best>,
) -> Result<bool, Error> {
    let Some(v) = values(metrics, L::SELECT_BY) else {
        return Ok(false);
    };
    if best.as_ref().is_some_and(|b| !better(&v, &b.values)) {
        return Ok(false);
    }
    let folder = best_dir(dir);
    // The run's config never changes, so the copy is written once, with the first best.
    if !folder.join("config.toml").is_file() {
        std::fs::create_dir_all(&folder).map_err(|e| Error::path(&folder, e.to_string()))?;
        let config = dir.join("config.toml");
        let text = std::fs::read_to_string(&config)
            .map_err(|e| Error::path(&config, format!("cannot read: {e}")))?;
        write_atomic(&folder.join("config.toml"), &text)?;
    }
    crate::run::checkpoint::write_checkpoint(&checkpoint_path(&folder), learner, iteration)?;
    let record = Best {
        iteration,
        select_by: L::SELECT_BY.iter().map(|s| s.to_string()).collect(),
        values: v,
    };
    let json = serde_json::to_string_pretty(&record)
        .map_err(|e| Error::bad("selection", e.to_string()))?;
    write_atomic(&folder.join(SELECTION), &json)?;
    *best = Some(record);
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranking_is_lexicographic_and_strict() {
        assert!(better(&[0.2, -5.0], &[0.1, 9.0]));
        assert!(!better(&[0.1, 9.0], &[0.2, -5.0]));
        assert!(better(&[0.2, 3.0], &[0.2, 2.0]));
        assert!(!better(&[0.2, 2.0], &[0.2, 2.0]));
    }

    #[test]
    fn unrankable_evaluations_are_skipped() {
        let m: Metrics = vec![("eval/success_rate".into(), 0.5)];
        assert_eq!(values(&m, &["eval/success_rate"]), Some(vec![0.5]));
        assert_eq!(values(&m, &["eval/success_rate", "eval/return"]), None);
        let nan: Metrics = vec![("eval/success_rate".into(), f64::NAN)];
        assert_eq!(values(&nan, &["eval/success_rate"]), None);
    }
}
