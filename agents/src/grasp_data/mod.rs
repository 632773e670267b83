//! The grasp study's preprocessing ([infogail-thesis], sections 4.2-4.3), from raw OpenPose CSVs to the
//! arrays InfoGAIL trains on.
//!
//! Contract: [`preprocess_dir`] reads a dataset folder (`manifest.csv` + movement CSVs, the
//! layout [`io`] documents; synthetic or real), computes the features ([`features`]), drops the
//! trajectories whose apertures are all NaN, fills and interpolates the rest, splits each size
//! class 80/20 with a seeded shuffle, builds Dataset A (S/M/L) and Dataset B (S/L), fits the
//! scaling on the training split (wrist x, y min-max to [-1, 1]; aperture minus its minimum),
//! and writes, for each dataset, feature set ("all": x, y, aperture; "aperture") and split, a
//! `.npz` of the MDP arrays ([`mdp`]) plus `summary.json` and `scaling.json`, and the config as
//! `config.toml`. The output folder appears only when everything succeeded.

pub mod features;
pub mod io;
pub mod mdp;

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

use ndarray::{Array1, Array2};
use ndarray_npy::NpzWriter;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

use features::{Features, fill_ends, frame_features, interpolate, nan_share, trim};
pub use io::DataError;
use io::{read_manifest, read_movement};

/// Preprocessing settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PreprocessConfig {
    /// Thumb and index points under this confidence are removed (0.6 in the study).
    pub min_confidence: f64,
    /// The study's pixel rule: the smaller of the thumb-index x and y distances must be at most
    /// this many pixels for the aperture to count (10 px).
    pub max_pixel_distance: f64,
    /// Frames before the movement starts (the study starts at the 10th frame: 9).
    pub still_frames: usize,
    /// Share of each class that goes to the training split.
    pub train_fraction: f64,
    /// Frames per state window.
    pub window: usize,
    /// Seed of the split and of the end fills.
    pub seed: u64,
}

impl Default for PreprocessConfig {
    fn default() -> Self {
        Self {
            min_confidence: 0.6,
            max_pixel_distance: 10.0,
            still_frames: 9,
            train_fraction: 0.8,
            window: 5,
            seed: 0,
        }
    }
}

/// One trajectory after feature extraction, filling and interpolation (unscaled, pixels).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Movement file.
    pub file: String,
    /// Participant id.
    pub participant: String,
    /// Size class index (0 S, 1 M, 2 L; sizes sorted ascending).
    pub class: usize,
    /// Features per frame.
    pub features: Vec<Features>,
    /// Share of NaN apertures before filling.
    pub nan_share: f64,
}

/// Scaling fitted on a training split.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Scaling {
    /// Minimum and maximum wrist x (px).
    pub x: [f64; 2],
    /// Minimum and maximum wrist y (px).
    pub y: [f64; 2],
    /// Minimum aperture (px), subtracted.
    pub aperture_min: f64,
}

impl Scaling {
    /// Fits the scaling to trajectories.
    pub fn fit<'a>(trajs: impl IntoIterator<Item = &'a Trajectory>) -> Self {
        let mut s = Scaling {
            x: [f64::INFINITY, f64::NEG_INFINITY],
            y: [f64::INFINITY, f64::NEG_INFINITY],
            aperture_min: f64::INFINITY,
        };
        for t in trajs {
            for f in &t.features {
                s.x = [s.x[0].min(f[0]), s.x[1].max(f[0])];
                s.y = [s.y[0].min(f[1]), s.y[1].max(f[1])];
                s.aperture_min = s.aperture_min.min(f[2]);
            }
        }
        s
    }

    /// Scales one frame.
    pub fn apply(&self, f: &Features) -> Features {
        let mm = |v: f64, r: [f64; 2]| {
            if r[1] > r[0] {
                2.0 * (v - r[0]) / (r[1] - r[0]) - 1.0
            } else {
                0.0
            }
        };
        [mm(f[0], self.x), mm(f[1], self.y), f[2] - self.aperture_min]
    }
}

/// What [`preprocess_dir`] did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PreprocessSummary {
    /// Trajectories kept.
    pub kept: usize,
    /// Trajectories dropped because every aperture was NaN.
    pub dropped_all_nan: usize,
    /// Dropped files.
    pub dropped_files: Vec<String>,
    /// Object sizes (m) of the classes S, M, L.
    pub sizes: Vec<f64>,
    /// NaN aperture share (before filling) over all kept frames, and per class.
    pub nan_share: f64,
    /// NaN aperture share per class.
    pub nan_share_per_class: Vec<f64>,
    /// Per dataset ("A", "B") and split ("train", "test"): trajectories and pairs per class.
    pub counts: BTreeMap<String, BTreeMap<String, SplitCounts>>,
    /// Scaling per dataset, fitted on its training split.
    pub scaling: BTreeMap<String, Scaling>,
}

/// Counts of one split.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SplitCounts {
    /// Trajectories per class.
    pub trajectories: Vec<usize>,
    /// Frames per class.
    pub frames: Vec<usize>,
    /// State-action pairs per class.
    pub pairs: Vec<usize>,
}

/// Kept trajectories, the files dropped as all-NaN, and the sorted object sizes.
pub type Loaded = (Vec<Trajectory>, Vec<String>, Vec<f64>);

/// Reads, filters, fills and interpolates every trajectory of a dataset folder.
pub fn load_trajectories(dir: &Path, cfg: &PreprocessConfig) -> Result<Loaded, DataError> {
    let manifest = read_manifest(dir)?;
    let mut sizes: Vec<f64> = Vec::new();
    for e in &manifest {
        if !sizes.iter().any(|s| (s - e.object_size).abs() < 1e-9) {
            sizes.push(e.object_size);
        }
    }
    sizes.sort_by(f64::total_cmp);
    let class_of = |size: f64| {
        sizes
            .iter()
            .position(|s| (s - size).abs() < 1e-9)
            .expect("size listed")
    };
    let mut trajs = Vec::new();
    let mut dropped = Vec::new();
    for e in &manifest {
        let path = dir.join(&e.file);
        if !path.is_file() {
            return Err(DataError::path(
                &dir.join("manifest.csv"),
                format!("lists '{}', which does not exist", e.file),
            ));
        }
        let frames = read_movement(&path)?;
        let raw: Vec<Features> = frames
            .iter()
            .map(|f| frame_features(f, cfg.min_confidence, cfg.max_pixel_distance))
            .collect();
        let features = trim(&raw, cfg.still_frames);
        if features.is_empty() || features.iter().all(|f| f[2].is_nan()) {
            dropped.push(e.file.clone());
            continue;
        }
        trajs.push(Trajectory {
            file: e.file.clone(),
            participant: e.participant.clone(),
            class: class_of(e.object_size),
            nan_share: nan_share(&features),
            features,
        });
    }
    // Pools of the real starting and ending apertures per (participant, class), and per-class
    // means over all participants as the fallback ([infogail-thesis], Figure 4.9).
    let nclass = sizes.len();
    let mut pools: [BTreeMap<(String, usize), Vec<f64>>; 2] = [BTreeMap::new(), BTreeMap::new()];
    for t in &trajs {
        let ends = [t.features[0][2], t.features[t.features.len() - 1][2]];
        for (pool, v) in pools.iter_mut().zip(ends) {
            if !v.is_nan() {
                pool.entry((t.participant.clone(), t.class))
                    .or_default()
                    .push(v);
            }
        }
    }
    let means: Vec<[f64; 2]> = (0..nclass)
        .map(|c| {
            [0, 1].map(|e| {
                let all: Vec<f64> = pools[e]
                    .iter()
                    .filter(|((_, k), _)| *k == c)
                    .flat_map(|(_, v)| v.iter().copied())
                    .collect();
                if all.is_empty() {
                    f64::NAN
                } else {
                    all.iter().sum::<f64>() / all.len() as f64
                }
            })
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    for t in &mut trajs {
        let key = (t.participant.clone(), t.class);
        let start = pools[0].get(&key).cloned().unwrap_or_default();
        let end = pools[1].get(&key).cloned().unwrap_or_default();
        fill_ends(&mut t.features, &start, &end, means[t.class], &mut rng);
        interpolate(&mut t.features);
        if t.features.iter().any(|f| f[2].is_nan()) {
            return Err(DataError::path(
                &dir.join(&t.file),
                "no real starting or ending aperture exists for its size in any participant, so its NaN end cannot be filled",
            ));
        }
    }
    Ok((trajs, dropped, sizes))
}

/// Seeded stratified split: per class, a shuffle, then the first `fraction` (rounded) to train.
pub fn split(
    trajs: &[Trajectory],
    classes: &[usize],
    fraction: f64,
    seed: u64,
) -> (Vec<usize>, Vec<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0005_9717);
    let (mut train, mut test) = (Vec::new(), Vec::new());
    for &c in classes {
        let mut idx: Vec<usize> = (0..trajs.len()).filter(|&i| trajs[i].class == c).collect();
        idx.shuffle(&mut rng);
        let k = (fraction * idx.len() as f64).round() as usize;
        train.extend_from_slice(&idx[..k]);
        test.extend_from_slice(&idx[k..]);
    }
    (train, test)
}

fn npz_err(path: &Path, e: impl std::fmt::Display) -> DataError {
    DataError::path(path, e)
}

fn write_npz(
    path: &Path,
    trajs: &[&Trajectory],
    classes: &[usize],
    scaling: &Scaling,
    dims: &[usize],
    window: usize,
) -> Result<SplitCounts, DataError> {
    let d = dims.len();
    let c = classes.len();
    let code_of = |class: usize| {
        classes
            .iter()
            .position(|&k| k == class)
            .expect("class in dataset")
    };
    let (mut states, mut actions, mut codes, mut traj_of) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut init_states, mut init_codes, mut init_traj) = (Vec::new(), Vec::new(), Vec::new());
    let (mut feats, mut offsets, mut labels) = (Vec::new(), vec![0i64], Vec::new());
    let mut counts = SplitCounts {
        trajectories: vec![0; c],
        frames: vec![0; c],
        pairs: vec![0; c],
    };
    for (ti, t) in trajs.iter().enumerate() {
        let code = code_of(t.class);
        let rows: Vec<Vec<f64>> = t
            .features
            .iter()
            .map(|f| {
                let s = scaling.apply(f);
                dims.iter().map(|&k| s[k]).collect()
            })
            .collect();
        for r in &rows {
            feats.extend_from_slice(r);
        }
        offsets.push(feats.len() as i64 / d as i64);
        labels.push(code as i64);
        let p = mdp::pairs(&rows, window);
        counts.trajectories[code] += 1;
        counts.frames[code] += rows.len();
        counts.pairs[code] += p.len;
        for k in 0..p.len {
            states.extend_from_slice(&p.states[k * window * d..(k + 1) * window * d]);
            actions.extend_from_slice(&p.actions[k * d..(k + 1) * d]);
            codes.extend((0..c).map(|j| if j == code { 1.0 } else { 0.0 }));
            traj_of.push(ti as i64);
        }
        for k in mdp::start_indices(p.len) {
            init_states.extend_from_slice(&p.states[k * window * d..(k + 1) * window * d]);
            init_codes.extend((0..c).map(|j| if j == code { 1.0 } else { 0.0 }));
            init_traj.push(ti as i64);
        }
    }
    let arr2 = |v: Vec<f64>, w: usize| {
        Array2::from_shape_vec((v.len() / w.max(1), w), v).expect("rectangular")
    };
    let file = fs::File::create(path).map_err(|e| npz_err(path, e))?;
    let mut npz = NpzWriter::new(file);
    let n_states = states.len() / (window * d).max(1);
    let n_init = init_states.len() / (window * d).max(1);
    let res: Result<(), ndarray_npy::WriteNpzError> = (|| {
        npz.add_array("states", &arr2(states, window * d))?;
        npz.add_array("actions", &arr2(actions, d))?;
        npz.add_array(
            "codes",
            &Array2::from_shape_vec((n_states, c), codes).expect("rectangular"),
        )?;
        npz.add_array("traj", &Array1::from(traj_of))?;
        npz.add_array("init_states", &arr2(init_states, window * d))?;
        npz.add_array(
            "init_codes",
            &Array2::from_shape_vec((n_init, c), init_codes).expect("rectangular"),
        )?;
        npz.add_array("init_traj", &Array1::from(init_traj))?;
        npz.add_array("features", &arr2(feats, d))?;
        npz.add_array("offsets", &Array1::from(offsets))?;
        npz.add_array("labels", &Array1::from(labels))?;
        npz.finish()?;
        Ok(())
    })();
    res.map_err(|e| npz_err(path, e))?;
    Ok(counts)
}

/// Runs the whole preprocessing; see the module docs.
pub fn preprocess_dir(
    dir: &Path,
    out: &Path,
    cfg: &PreprocessConfig,
) -> Result<PreprocessSummary, DataError> {
    // publish_dir checks this too; checking first fails fast, before the dataset is read.
    if out.exists()
        && fs::read_dir(out)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
    {
        return Err(DataError::path(
            out,
            "exists and is not empty; choose a new folder",
        ));
    }
    let (trajs, dropped, sizes) = load_trajectories(dir, cfg)?;
    if trajs.is_empty() {
        return Err(DataError::path(dir, "no trajectory has a usable aperture"));
    }
    hrigym_sim::publish::publish_dir(out, DataError::path, |tmp| {
        write_all(tmp, &trajs, &dropped, &sizes, cfg)
    })
}

fn write_all(
    tmp: &Path,
    trajs: &[Trajectory],
    dropped: &[String],
    sizes: &[f64],
    cfg: &PreprocessConfig,
) -> Result<PreprocessSummary, DataError> {
    let nclass = sizes.len();
    let all_classes: Vec<usize> = (0..nclass).collect();
    let mut datasets: Vec<(&str, Vec<usize>)> = vec![("A", all_classes.clone())];
    if nclass >= 3 {
        datasets.push(("B", vec![0, nclass - 1]));
    }
    let frames_nan: f64 = trajs
        .iter()
        .map(|t| t.nan_share * t.features.len() as f64)
        .sum();
    let frames: usize = trajs.iter().map(|t| t.features.len()).sum();
    let mut summary = PreprocessSummary {
        kept: trajs.len(),
        dropped_all_nan: dropped.len(),
        dropped_files: dropped.to_vec(),
        sizes: sizes.to_vec(),
        nan_share: frames_nan / frames.max(1) as f64,
        nan_share_per_class: all_classes
            .iter()
            .map(|&c| {
                let (n, f) =
                    trajs
                        .iter()
                        .filter(|t| t.class == c)
                        .fold((0.0, 0usize), |(n, f), t| {
                            (
                                n + t.nan_share * t.features.len() as f64,
                                f + t.features.len(),
                            )
                        });
                n / f.max(1) as f64
            })
            .collect(),
        counts: BTreeMap::new(),
        scaling: BTreeMap::new(),
    };
    for (name, classes) in &datasets {
        let (train, test) = split(trajs, classes, cfg.train_fraction, cfg.seed);
        let scaling = Scaling::fit(train.iter().map(|&i| &trajs[i]));
        summary.scaling.insert(name.to_string(), scaling);
        let mut per_split = BTreeMap::new();
        for (split_name, idx) in [("train", &train), ("test", &test)] {
            let set: Vec<&Trajectory> = idx.iter().map(|&i| &trajs[i]).collect();
            for (variant, dims) in [("all", vec![0usize, 1, 2]), ("aperture", vec![2usize])] {
                let path = tmp.join(format!("{name}_{variant}_{split_name}.npz"));
                let counts = write_npz(&path, &set, classes, &scaling, &dims, cfg.window)?;
                if variant == "all" {
                    per_split.insert(split_name.to_string(), counts);
                }
            }
        }
        summary.counts.insert(name.to_string(), per_split);
    }
    let write = |name: &str, text: String| {
        fs::write(tmp.join(name), text).map_err(|e| DataError::path(&tmp.join(name), e))
    };
    write(
        "summary.json",
        serde_json::to_string_pretty(&summary).map_err(|e| DataError::path(tmp, e))?,
    )?;
    write(
        "scaling.json",
        serde_json::to_string_pretty(&summary.scaling).map_err(|e| DataError::path(tmp, e))?,
    )?;
    write(
        "config.toml",
        toml::to_string_pretty(cfg).map_err(|e| DataError::path(tmp, e))?,
    )?;
    Ok(summary)
}
