//! State features per cell and goal ([target-pred]'s: distance, velocity, acceleration, jerk).
//!
//! Contract: [`Features::build`] computes, for every goal G and cell s, from the training
//! demonstrations of G only: (0) the distance of the cell's centre to G; (1-3) the mean speed,
//! acceleration magnitude and jerk magnitude of those demonstrations' samples near the cell,
//! weighted by a Gaussian kernel of `kernel_cells` cells (finite differences on the samples' own
//! timestamps). The feature set decides the cells no demonstration passes and the width:
//! [`FeatureSet::Study`] (the study's four) gives such a cell the kinematics of its nearest
//! supported cell (multi-source breadth-first search over the 26-neighbourhood, ties to the
//! lower cell index), so the kinematics are a field over the whole workspace and say nothing
//! about where the demonstrations went; [`FeatureSet::Density`] (our variant, `-density`) sets
//! them to 0 there and adds (4) the log of one plus the kernel weight (the demonstrations'
//! density near the cell), which makes each goal's reward the corridor of its training reaches.
//! Each feature is divided by its largest value over all cells and goals, so all lie in [0, 1].
//! The unnormalised mean speed is kept for the forecast's timing ([`Features::speed`]).

use super::IrlError;
use super::grid::Grid;
use crate::trial::Trial;

/// Most features per cell and goal (the density set's width; the study's set uses the first 4).
pub const N_FEATURES: usize = 5;

/// Feature names, in order (the study's set is the first 4).
pub const FEATURE_NAMES: [&str; N_FEATURES] =
    ["distance", "speed", "acceleration", "jerk", "density"];

/// Which features the rewards see; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FeatureSet {
    /// [target-pred]'s four: distance, speed, acceleration, jerk, defined on every cell.
    Study,
    /// Ours: the four, 0 off the demonstrations' support, plus their density (`-density`).
    Density,
}

impl FeatureSet {
    /// Number of features.
    pub fn width(self) -> usize {
        match self {
            Self::Study => 4,
            Self::Density => 5,
        }
    }

    /// What a method's name gains with this set ("" for the study's).
    pub fn suffix(self) -> &'static str {
        match self {
            Self::Study => "",
            Self::Density => "-density",
        }
    }
}

/// Feature settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeatureConfig {
    /// Standard deviation of the Gaussian kernel that spreads each sample's kinematics over
    /// nearby cells (cells).
    pub kernel_cells: f64,
    /// Which features ([target-pred]'s four, or ours with the density).
    pub set: FeatureSet,
}

impl Default for FeatureConfig {
    fn default() -> Self {
        Self {
            kernel_cells: 1.0,
            set: FeatureSet::Study,
        }
    }
}

/// Features of every (goal, cell).
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    cells: usize,
    width: usize,
    values: Vec<[f64; N_FEATURES]>,
    speed: Vec<f64>,
}

/// For every cell, the nearest cell (in moves of the 26-neighbourhood) where `supported` holds,
/// by a breadth-first search from all supported cells at once (ties to the lower index: the
/// queue starts in index order); `None` everywhere when no cell is supported.
fn nearest_supported(grid: &Grid, supported: &[bool]) -> Vec<Option<usize>> {
    let mut from: Vec<Option<usize>> = (0..grid.len()).map(|s| supported[s].then_some(s)).collect();
    let mut queue: std::collections::VecDeque<usize> =
        (0..grid.len()).filter(|&s| supported[s]).collect();
    while let Some(s) = queue.pop_front() {
        for a in 0..super::grid::ACTIONS.len() {
            if let Some(to) = grid.next(s, a)
                && from[to].is_none()
            {
                from[to] = from[s];
                queue.push_back(to);
            }
        }
    }
    from
}

/// Speed, acceleration and jerk magnitudes of each sample (central differences on the samples'
/// own times; the ends repeat their neighbour's value).
pub fn kinematics(samples: &[(f64, Vec<f64>)]) -> Vec<[f64; 3]> {
    let n = samples.len();
    let diff = |x: &[Vec<f64>]| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                let dt = samples[b].0 - samples[a].0;
                if dt <= 0.0 {
                    return vec![0.0; x[i].len()];
                }
                x[b].iter().zip(&x[a]).map(|(p, q)| (p - q) / dt).collect()
            })
            .collect()
    };
    let pos: Vec<Vec<f64>> = samples.iter().map(|s| s.1.clone()).collect();
    let vel = diff(&pos);
    let acc = diff(&vel);
    let jerk = diff(&acc);
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    (0..n)
        .map(|i| [norm(&vel[i]), norm(&acc[i]), norm(&jerk[i])])
        .collect()
}

impl Features {
    /// Features of `goals` on `grid` from `trials` (each of a goal index below `goals.len()`).
    pub fn build(
        grid: &Grid,
        trials: &[Trial],
        goals: &[[f64; 3]],
        cfg: &FeatureConfig,
    ) -> Result<Self, IrlError> {
        if !(cfg.kernel_cells.is_finite() && cfg.kernel_cells > 0.0) {
            return Err(IrlError::bad(
                "features.kernel_cells",
                format!("{}: expected a positive width", cfg.kernel_cells),
            ));
        }
        let n = grid.len();
        let ng = goals.len();
        // Per (goal, cell): kernel weight and weighted sums of speed, acceleration and jerk.
        let mut sums = vec![[0.0f64; 4]; ng * n];
        let h = cfg.kernel_cells * grid.resolution();
        let reach = (3.0 * cfg.kernel_cells).ceil() as i64;
        let dims = grid.dims();
        for t in trials {
            if t.goal >= ng {
                return Err(IrlError::bad(
                    "trials",
                    format!("{}: goal {} of {ng}", t.id, t.goal),
                ));
            }
            let kin = kinematics(&t.samples);
            for ((_, p), k) in t.samples.iter().zip(&kin) {
                let c = grid.coords(grid.cell_of(p));
                for dz in -reach..=reach {
                    for dy in -reach..=reach {
                        for dx in -reach..=reach {
                            let q = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                            if (0..3).any(|j| q[j] < 0 || q[j] as usize >= dims[j]) {
                                continue;
                            }
                            let s = grid.index([q[0] as usize, q[1] as usize, q[2] as usize]);
                            let m = grid.centre(s);
                            let d2: f64 = (0..3).map(|j| (m[j] - p[j]).powi(2)).sum();
                            let w = (-d2 / (2.0 * h * h)).exp();
                            let e = &mut sums[t.goal * n + s];
                            e[0] += w;
                            e[1] += w * k[0];
                            e[2] += w * k[1];
                            e[3] += w * k[2];
                        }
                    }
                }
            }
        }
        let mut values = vec![[0.0; N_FEATURES]; ng * n];
        let mut speed = vec![0.0; ng * n];
        for g in 0..ng {
            for s in 0..n {
                let e = sums[g * n + s];
                let m = grid.centre(s);
                let v = &mut values[g * n + s];
                v[0] = (0..3)
                    .map(|j| (m[j] - goals[g][j]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if e[0] > 1e-9 {
                    v[1] = e[1] / e[0];
                    v[2] = e[2] / e[0];
                    v[3] = e[3] / e[0];
                }
                if cfg.set == FeatureSet::Density {
                    v[4] = e[0].ln_1p();
                }
            }
            if cfg.set == FeatureSet::Study {
                let supported: Vec<bool> = (0..n).map(|s| sums[g * n + s][0] > 1e-9).collect();
                let near = nearest_supported(grid, &supported);
                for s in 0..n {
                    if let Some(t) = near[s].filter(|&t| t != s) {
                        let k = values[g * n + t];
                        values[g * n + s][1..4].copy_from_slice(&k[1..4]);
                    }
                }
            }
            for s in 0..n {
                speed[g * n + s] = values[g * n + s][1];
            }
        }
        for f in 0..N_FEATURES {
            let max = values.iter().map(|v| v[f]).fold(0.0f64, f64::max);
            if max > 0.0 {
                values.iter_mut().for_each(|v| v[f] /= max);
            }
        }
        Ok(Self {
            cells: n,
            width: cfg.set.width(),
            values,
            speed,
        })
    }

    /// Number of goals.
    pub fn goals(&self) -> usize {
        self.values.len() / self.cells.max(1)
    }

    /// Features per cell (4 for the study's set, 5 with the density).
    pub fn width(&self) -> usize {
        self.width
    }

    /// The features of cell `s` for goal `g` ([`Features::width`] of them).
    pub fn of(&self, g: usize, s: usize) -> &[f64] {
        &self.values[g * self.cells + s][..self.width]
    }

    /// All cells' features for goal `g`, cell-major, each row [`Features::width`] long.
    pub fn goal_rows(&self, g: usize) -> impl Iterator<Item = &[f64]> {
        self.values[g * self.cells..(g + 1) * self.cells]
            .iter()
            .map(|v| &v[..self.width])
    }

    /// The demonstrations' mean speed near cell `s` toward goal `g` (m/s; 0 without support).
    pub fn speed(&self, g: usize, s: usize) -> f64 {
        self.speed[g * self.cells + s]
    }
}
