//! A generated reach in the camera's pixels, for playing it on the human hand in the scene.
//!
//! Contract: [`generated_reach`] takes a trained run's networks, a test trajectory of the run's
//! dataset (by default the first of the code's class), a start fraction (0, 0.2, ..., 0.8) and a
//! code; it returns the frames of the reach as the camera saw them, in pixels (wrist x, wrist y,
//! thumb-index aperture): the expert's frames up to the start state's newest frame, then the
//! generator's (mean actions) to the end, each mapped back through the preprocessing's scaling
//! (`scaling.json` of the data folder: min-max of x and y, aperture minus its minimum). Runs on
//! the aperture alone have no wrist path and are refused.

use std::path::Path;

use super::data::{FeatureSet, GraspSet};
use super::generate::{Spec, generate};
use crate::error::Error;
use crate::grasp_data::Scaling;
use crate::grasp_data::mdp::START_FRACTIONS;
use crate::infogail::learner::InfoGailLearner;

/// A reach in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct PixelReach {
    /// Frames of (wrist x, wrist y, aperture), px.
    pub frames: Vec<[f64; 3]>,
    /// Index of the first generated frame.
    pub first_generated: usize,
    /// The test trajectory used.
    pub trajectory: usize,
    /// Its true class.
    pub class: usize,
}

/// Builds the reach; see the module docs.
pub fn generated_reach(
    l: &InfoGailLearner,
    data: &Path,
    code: usize,
    start: f64,
    trajectory: Option<usize>,
) -> Result<PixelReach, Error> {
    let cfg = l.config();
    if cfg.features != FeatureSet::All {
        return Err(Error::bad(
            "--infogail",
            "the run was trained on the aperture alone: it has no wrist path to play",
        ));
    }
    let test = GraspSet::load(data, cfg.dataset, cfg.features, "test")?;
    if code >= test.classes {
        return Err(Error::bad(
            "--code",
            format!(
                "dataset {} has the codes {}",
                cfg.dataset.name(),
                cfg.dataset.class_names().join(", ")
            ),
        ));
    }
    let j = START_FRACTIONS
        .iter()
        .position(|f| (f - start).abs() < 1e-9)
        .ok_or_else(|| {
            Error::bad(
                "--start",
                format!("{start}: expected 0, 0.2, 0.4, 0.6 or 0.8"),
            )
        })?;
    let i = match trajectory {
        Some(i) if i < test.experts.len() => i,
        Some(i) => {
            return Err(Error::bad(
                "--trajectory",
                format!(
                    "{i}: the test split has {} trajectories",
                    test.experts.len()
                ),
            ));
        }
        None => test
            .experts
            .iter()
            .position(|e| e.class == code)
            .unwrap_or(0),
    };
    let file = data.join("scaling.json");
    let text = std::fs::read_to_string(&file)
        .map_err(|e| Error::path(&file, format!("cannot read the scaling: {e}")))?;
    let all: std::collections::BTreeMap<String, Scaling> = serde_json::from_str(&text)
        .map_err(|e| Error::path(&file, format!("not a scaling file: {e}")))?;
    let sc = all.get(cfg.dataset.name()).ok_or_else(|| {
        Error::path(
            &file,
            format!("no scaling of dataset {}", cfg.dataset.name()),
        )
    })?;
    let unscale = |f: &[f64]| -> [f64; 3] {
        let back = |v: f64, r: [f64; 2]| (v + 1.0) * 0.5 * (r[1] - r[0]) + r[0];
        [back(f[0], sc.x), back(f[1], sc.y), f[2] + sc.aperture_min]
    };
    let e = &test.experts[i];
    let s0 = e.starts[j.min(e.starts.len() - 1)];
    let roll = generate(
        l.nets(),
        &test,
        &[Spec {
            expert: i,
            start: s0,
            code,
        }],
        None,
    );
    let (d, sl) = (test.dims, test.state_len());
    // Pair s0's state ends with frame s0 + window - 1.
    let mut frames: Vec<[f64; 3]> = e.rows[..s0 + test.window]
        .iter()
        .map(|r| unscale(r))
        .collect();
    let first_generated = frames.len();
    let mut newest: Vec<f64> = e.rows[s0 + test.window - 1].clone();
    for p in 0..roll.len() {
        debug_assert_eq!(roll.states.len(), roll.len() * sl);
        for (k, v) in newest.iter_mut().enumerate() {
            *v += roll.actions[p * d + k] as f64;
        }
        frames.push(unscale(&newest));
    }
    Ok(PixelReach {
        frames,
        first_generated,
        trajectory: i,
        class: e.class,
    })
}
