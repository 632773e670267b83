//! State features per cell and goal ([target-pred]'s: distance, velocity, acceleration, jerk).
//!
//! Contract: [`Features::build`] computes, for every goal G and cell s, from the training
//! demonstrations of G only: (0) the distance of the cell's centre to G; (1-3) the mean speed,
//! acceleration magnitude and jerk magnitude of those demonstrations' samples near the cell,
//! weighted by a Gaussian kernel of `kernel_cells` cells (finite differences on the samples' own
//! timestamps), 0 where no demonstration passes; (4) the log of one plus the kernel weight (the
//! demonstrations' density near the cell, the support of features 1-3). Each feature is divided
//! by its largest value over all cells and goals, so all lie in [0, 1]. The unnormalised mean
//! speed is kept for the forecast's timing ([`Features::speed`]).

use super::IrlError;
use super::grid::Grid;
use crate::trial::Trial;

/// Number of features per cell and goal.
pub const N_FEATURES: usize = 5;

/// Feature names, in order.
pub const FEATURE_NAMES: [&str; N_FEATURES] =
    ["distance", "speed", "acceleration", "jerk", "density"];

/// Feature settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeatureConfig {
    /// Standard deviation of the Gaussian kernel that spreads each sample's kinematics over
    /// nearby cells (cells).
    pub kernel_cells: f64,
}

impl Default for FeatureConfig {
    fn default() -> Self {
        Self { kernel_cells: 1.0 }
    }
}

/// Features of every (goal, cell).
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    cells: usize,
    values: Vec<[f64; N_FEATURES]>,
    speed: Vec<f64>,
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
                v[4] = e[0].ln_1p();
                speed[g * n + s] = v[1];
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
            values,
            speed,
        })
    }

    /// Number of goals.
    pub fn goals(&self) -> usize {
        self.values.len() / self.cells.max(1)
    }

    /// The features of cell `s` for goal `g`.
    pub fn of(&self, g: usize, s: usize) -> &[f64; N_FEATURES] {
        &self.values[g * self.cells + s]
    }

    /// All cells' features for goal `g`, cell-major.
    pub fn goal_rows(&self, g: usize) -> &[[f64; N_FEATURES]] {
        &self.values[g * self.cells..(g + 1) * self.cells]
    }

    /// The demonstrations' mean speed near cell `s` toward goal `g` (m/s; 0 without support).
    pub fn speed(&self, g: usize, s: usize) -> f64 {
        self.speed[g * self.cells + s]
    }
}
