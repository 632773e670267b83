//! Errors of the simulation layer.
//!
//! Contract: every failure that bad input or a diverging simulation can cause is a [`SimError`]
//! value naming what was wrong (file, name, expected shape); nothing in `hrigym-sim` panics on
//! user input.

use std::path::PathBuf;

/// What went wrong in the simulation layer.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A model file could not be read or compiled; carries MuJoCo's own message.
    #[error("cannot load MJCF '{path}': {message}")]
    Load {
        /// The file that failed.
        path: PathBuf,
        /// MuJoCo's message (or the I/O error).
        message: String,
    },
    /// A scene mount declaration (`hrigym:mount:*` custom text) is malformed.
    #[error("scene '{path}': mount '{name}': {message}")]
    Mount {
        /// The scene file.
        path: PathBuf,
        /// The custom text element's name.
        name: String,
        /// What is wrong with it.
        message: String,
    },
    /// A name that the world needs is missing from the model.
    #[error("model has no {kind} named '{name}' (needed for {needed_by})")]
    MissingName {
        /// Object kind (joint, site, body, actuator, camera, keyframe, ...).
        kind: &'static str,
        /// The missing name.
        name: String,
        /// Which handle needed it.
        needed_by: &'static str,
    },
    /// An unknown camera name; lists the valid ones.
    #[error("unknown camera '{name}'; the model's cameras are: {}", valid.join(", "))]
    UnknownCamera {
        /// The requested name.
        name: String,
        /// Every camera the model has.
        valid: Vec<String>,
    },
    /// An unknown keyframe name; lists the valid ones.
    #[error("unknown keyframe '{name}'; the model's keyframes are: {}", valid.join(", "))]
    UnknownKeyframe {
        /// The requested name.
        name: String,
        /// Every keyframe the model has.
        valid: Vec<String>,
    },
    /// A vector of the wrong length or with non-finite values.
    #[error("{what}: {message}")]
    BadInput {
        /// Which argument.
        what: &'static str,
        /// Expected versus got.
        message: String,
    },
    /// The simulation diverged (NaN/inf or exploding state, or a MuJoCo instability warning).
    #[error("simulation diverged at t = {time:.4} s: {reason}")]
    Diverged {
        /// Simulation time of detection.
        time: f64,
        /// What was detected.
        reason: String,
    },
    /// Rendering failed (EGL context, framebuffer size, ...).
    #[error("rendering failed: {0}")]
    Render(String),
    /// Writing a video failed.
    #[error("video '{path}': {message}")]
    Video {
        /// The output file.
        path: PathBuf,
        /// What failed.
        message: String,
    },
}

impl SimError {
    /// A [`SimError::BadInput`]: `what` names the argument or config field, `message` says what
    /// was expected and what came.
    pub fn bad(what: &'static str, message: impl Into<String>) -> Self {
        Self::BadInput {
            what,
            message: message.into(),
        }
    }
}

/// `Err(SimError::bad(what, message))`, for validation code that returns at the first problem.
pub fn bad_input<T>(what: &'static str, message: impl Into<String>) -> SimResult<T> {
    Err(SimError::bad(what, message))
}

/// Result alias of the simulation layer.
pub type SimResult<T> = Result<T, SimError>;
