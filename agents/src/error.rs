//! The crate's one error type and the checks every config shares.
//!
//! Contract: every fallible function of the crate returns [`Error`]; its variants name the file or
//! the setting that was wrong ([`Error::path`], [`Error::bad`]) or wrap the error of a layer below
//! (datasets, predictors, the simulation, libtorch). [`check_fields`] checks a config's fields in
//! one table, [`width_ok`], [`depth_ok`] and [`rate_ok`] are the ranges every network size and
//! learning rate must lie in (checked before anything is allocated), and [`merge_folder`] merges a
//! folder given on the command line into a config field.
//! This module imports no algorithm: it is the bottom of the crate.

use std::path::{Path, PathBuf};

use crate::grasp_data::DataError;
use crate::predict::PredictError;

/// Errors of the crate: learners, runs, policies, predictors and their files.
#[derive(Debug, thiserror::Error)]
pub enum Error {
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

impl Error {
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

/// Widest layer (units) a config may ask for: far above what these learners use, and a var
/// store of 10^9 units would abort inside libtorch instead of failing.
pub const MAX_WIDTH: i64 = 4096;
/// Most layers or blocks a config may stack.
pub const MAX_DEPTH: i64 = 64;
/// What [`width_ok`] expects, for messages.
pub const WIDTH_RANGE: &str = "a width in 1..=4096";
/// What [`depth_ok`] expects, for messages.
pub const DEPTH_RANGE: &str = "a count in 1..=64";
/// What [`rate_ok`] expects, for messages.
pub const RATE_RANGE: &str = "a finite learning rate in [0, 10]";

/// A layer width within 1..=[`MAX_WIDTH`].
pub fn width_ok(w: i64) -> bool {
    (1..=MAX_WIDTH).contains(&w)
}

/// A number of layers or blocks within 1..=[`MAX_DEPTH`].
pub fn depth_ok(n: i64) -> bool {
    (1..=MAX_DEPTH).contains(&n)
}

/// A learning rate: finite, at least 0 (0 freezes the weights), at most 10 (larger ones only
/// diverge).
pub fn rate_ok(lr: f64) -> bool {
    lr.is_finite() && (0.0..=10.0).contains(&lr)
}

/// Fails on the first `(field, ok, expected)` whose `ok` is false, naming `prefix` + field
/// and what was expected (learners' config checks).
pub fn check_fields(prefix: &str, checks: &[(&str, bool, &str)]) -> Result<(), Error> {
    match checks.iter().find(|(_, ok, _)| !ok) {
        Some((what, _, expected)) => Err(Error::bad(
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
) -> Result<(), Error> {
    let Some(d) = given else {
        return Ok(());
    };
    let abs = std::fs::canonicalize(d)
        .map_err(|e| Error::path(d, format!("cannot open the dataset: {e}")))?;
    match field {
        Some(f) if std::fs::canonicalize(&*f).ok().as_ref() != Some(&abs) => Err(Error::bad(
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
