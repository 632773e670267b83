//! The preprocessed grasp study as InfoGAIL's environment data: expert trajectories, their
//! state-action pairs and initial states, read from the `.npz` arrays `hrigym data preprocess`
//! writes.
//!
//! Contract: [`GraspSet::load`] reads `<dir>/<dataset>_<features>_<split>.npz` (dataset `A` or
//! `B`, features `all` or `aperture`, split `train` or `test`), taking the per-trajectory
//! feature rows (`features`, `offsets`) and class codes (`labels`), and the code count from
//! `codes`; every array is checked (names, shapes, finite values, offsets increasing) and a
//! problem names the file and the array. Pairs and initial states are rebuilt from the rows
//! with [`crate::grasp_data::mdp`] (the same code that wrote them), so a start is known as
//! (trajectory, pair index) and a generated trajectory can run as long as the expert's rest.
//! [`Normaliser`] holds the per-feature mean and standard deviation of the training rows and
//! the per-dimension standard deviation and largest magnitude of the training actions: the
//! networks see standardised inputs, the policy's mean is `tanh(.) * bound` in data units.

use std::fs::File;
use std::path::{Path, PathBuf};

use ndarray::{Array1, Array2};
use ndarray_npy::NpzReader;

use crate::grasp_data::DataError;
use crate::grasp_data::mdp::{pairs, start_indices};

/// Which of the study's datasets ([infogail-thesis], section 4.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum DatasetId {
    /// Small, medium and large cubes.
    A,
    /// Small and large cubes.
    B,
}

impl DatasetId {
    /// `A` or `B` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_uppercase().as_str() {
            "A" => Some(Self::A),
            "B" => Some(Self::B),
            _ => None,
        }
    }

    /// The file prefix.
    pub fn name(self) -> &'static str {
        match self {
            Self::A => "A",
            Self::B => "B",
        }
    }

    /// The class names, in code order.
    pub fn class_names(self) -> &'static [&'static str] {
        match self {
            Self::A => &["Small", "Medium", "Large"],
            Self::B => &["Small", "Large"],
        }
    }
}

/// Which features ([infogail-thesis]: "All" or "Aper.").
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeatureSet {
    /// Wrist x, wrist y and aperture.
    All,
    /// The aperture alone.
    Aperture,
}

impl FeatureSet {
    /// `all` or `aperture`.
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "all" => Some(Self::All),
            "aperture" | "aper" => Some(Self::Aperture),
            _ => None,
        }
    }

    /// The file infix.
    pub fn name(self) -> &'static str {
        match self {
            Self::All => "all",
            Self::Aperture => "aperture",
        }
    }
}

/// One expert trajectory (scaled features, as preprocessed).
#[derive(Debug, Clone, PartialEq)]
pub struct Expert {
    /// Feature rows, one per frame.
    pub rows: Vec<Vec<f64>>,
    /// Class code (index into the dataset's classes).
    pub class: usize,
    /// Flattened states, `window * dims` per pair.
    pub states: Vec<f64>,
    /// Flattened actions, `dims` per pair.
    pub actions: Vec<f64>,
    /// Pairs.
    pub len: usize,
    /// Pair indices of the 0/20/40/60/80 % starts.
    pub starts: Vec<usize>,
}

/// A split of one dataset and feature set.
#[derive(Debug, Clone)]
pub struct GraspSet {
    /// The file read.
    pub file: PathBuf,
    /// Features per frame.
    pub dims: usize,
    /// Frames per state.
    pub window: usize,
    /// Classes (codes).
    pub classes: usize,
    /// The trajectories with at least one pair.
    pub experts: Vec<Expert>,
}

fn bad(file: &Path, msg: impl std::fmt::Display) -> DataError {
    DataError::path(file, msg.to_string())
}

fn read2<T: ndarray_npy::ReadableElement>(
    npz: &mut NpzReader<File>,
    file: &Path,
    name: &str,
) -> Result<Array2<T>, DataError> {
    npz.by_name(name)
        .map_err(|e| bad(file, format!("array '{name}' (2-D): {e}")))
}

fn read1(npz: &mut NpzReader<File>, file: &Path, name: &str) -> Result<Array1<i64>, DataError> {
    npz.by_name(name)
        .map_err(|e| bad(file, format!("array '{name}' (1-D int64): {e}")))
}

impl GraspSet {
    /// The file of `dataset`, `features` and `split` under `dir`.
    pub fn path(dir: &Path, dataset: DatasetId, features: FeatureSet, split: &str) -> PathBuf {
        dir.join(format!(
            "{}_{}_{split}.npz",
            dataset.name(),
            features.name()
        ))
    }

    /// Reads a split; see the module docs. `window` is the state's frames (the preprocessing's
    /// `window`, 5 by default; checked against the file's `states`).
    pub fn load(
        dir: &Path,
        dataset: DatasetId,
        features: FeatureSet,
        split: &str,
    ) -> Result<Self, DataError> {
        let file = Self::path(dir, dataset, features, split);
        let f = File::open(&file).map_err(|e| {
            bad(
                &file,
                format!("cannot open ({e}); make it with `hrigym data preprocess`"),
            )
        })?;
        let mut npz = NpzReader::new(f).map_err(|e| bad(&file, format!("not an .npz: {e}")))?;
        let feats: Array2<f64> = read2(&mut npz, &file, "features")?;
        let codes: Array2<f64> = read2(&mut npz, &file, "codes")?;
        let states: Array2<f64> = read2(&mut npz, &file, "states")?;
        let offsets = read1(&mut npz, &file, "offsets")?;
        let labels = read1(&mut npz, &file, "labels")?;
        let dims = feats.ncols();
        if dims == 0 || !states.ncols().is_multiple_of(dims) {
            return Err(bad(
                &file,
                format!(
                    "'states' has {} columns, not a multiple of the {dims} features",
                    states.ncols()
                ),
            ));
        }
        let window = states.ncols() / dims;
        let classes = codes.ncols();
        let expected_classes = dataset.class_names().len();
        if classes != expected_classes {
            return Err(bad(
                &file,
                format!(
                    "'codes' has {classes} columns; dataset {} has {expected_classes} classes",
                    dataset.name()
                ),
            ));
        }
        if offsets.len() != labels.len() + 1 || offsets.first() != Some(&0) {
            return Err(bad(
                &file,
                format!(
                    "'offsets' must start at 0 and have one more entry than 'labels' ({} vs {})",
                    offsets.len(),
                    labels.len()
                ),
            ));
        }
        if let Some(v) = feats.iter().find(|v| !v.is_finite()) {
            return Err(bad(&file, format!("'features' holds {v}")));
        }
        let mut experts = Vec::new();
        for (t, w) in offsets.as_slice().unwrap_or(&[]).windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            if a > b || b as usize > feats.nrows() {
                return Err(bad(
                    &file,
                    format!(
                        "'offsets' [{t}..{}] = {a}..{b} is not increasing within {} rows",
                        t + 1,
                        feats.nrows()
                    ),
                ));
            }
            let class = labels[t];
            if class < 0 || class as usize >= classes {
                return Err(bad(
                    &file,
                    format!("'labels'[{t}] = {class}, expected 0..{classes}"),
                ));
            }
            let rows: Vec<Vec<f64>> = (a as usize..b as usize)
                .map(|r| feats.row(r).to_vec())
                .collect();
            let p = pairs(&rows, window);
            if p.len == 0 {
                continue;
            }
            experts.push(Expert {
                starts: start_indices(p.len),
                rows,
                class: class as usize,
                states: p.states,
                actions: p.actions,
                len: p.len,
            });
        }
        if experts.is_empty() {
            return Err(bad(&file, "no trajectory has a state-action pair"));
        }
        Ok(Self {
            file,
            dims,
            window,
            classes,
            experts,
        })
    }

    /// State width (`window * dims`).
    pub fn state_len(&self) -> usize {
        self.window * self.dims
    }

    /// Pairs over every trajectory.
    pub fn pairs(&self) -> usize {
        self.experts.iter().map(|e| e.len).sum()
    }

    /// Every pair as (states, actions, class) rows, trajectory by trajectory.
    pub fn flat_pairs(&self, which: &[usize]) -> (Vec<f64>, Vec<f64>, Vec<i64>) {
        let (mut s, mut a, mut c) = (Vec::new(), Vec::new(), Vec::new());
        for &i in which {
            let e = &self.experts[i];
            s.extend_from_slice(&e.states);
            a.extend_from_slice(&e.actions);
            c.extend(std::iter::repeat_n(e.class as i64, e.len));
        }
        (s, a, c)
    }
}

/// Input statistics of a training split; see the module docs.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Normaliser {
    /// Mean per feature.
    pub feature_mean: Vec<f64>,
    /// Standard deviation per feature (at least 1e-6).
    pub feature_std: Vec<f64>,
    /// Standard deviation per action dimension (at least 1e-6).
    pub action_std: Vec<f64>,
    /// Largest action magnitude per dimension, times 1.5 (the policy's mean bound).
    pub action_bound: Vec<f64>,
}

impl Normaliser {
    /// Fits the statistics on `set`.
    pub fn fit(set: &GraspSet) -> Self {
        let d = set.dims;
        let mut fs = vec![(0.0, 0.0, 0usize); d];
        let mut acts = vec![(0.0, 0.0, 0usize, 0.0f64); d];
        for e in &set.experts {
            for r in &e.rows {
                for (k, v) in r.iter().enumerate() {
                    fs[k].0 += v;
                    fs[k].1 += v * v;
                    fs[k].2 += 1;
                }
            }
            for a in e.actions.chunks_exact(d) {
                for (k, v) in a.iter().enumerate() {
                    acts[k].0 += v;
                    acts[k].1 += v * v;
                    acts[k].2 += 1;
                    acts[k].3 = acts[k].3.max(v.abs());
                }
            }
        }
        let stat = |(s, ss, n): (f64, f64, usize)| {
            let n = n.max(1) as f64;
            let m = s / n;
            (m, (ss / n - m * m).max(0.0).sqrt().max(1e-6))
        };
        Self {
            feature_mean: fs.iter().map(|&f| stat(f).0).collect(),
            feature_std: fs.iter().map(|&f| stat(f).1).collect(),
            action_std: acts.iter().map(|a| stat((a.0, a.1, a.2)).1).collect(),
            action_bound: acts.iter().map(|a| (a.3 * 1.5).max(1e-6)).collect(),
        }
    }
}
