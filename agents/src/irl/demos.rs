//! The training demonstrations as the MDP sees them.
//!
//! Contract: [`Demos::new`] builds the grid over every training sample and goal, finds each
//! goal's cell (two goals in one cell is an error naming the resolution), the features
//! ([`super::features`]) and each demonstration's cell path ([`super::grid::Grid::path`]),
//! extended one move at a time to its goal's cell and cut at its first arrival there.

use super::IrlError;
use super::features::{FeatureConfig, Features};
use super::grid::{Grid, GridConfig};
use super::soft_vi::until_goal;
use crate::trial::Trial;

/// Grid, goals, features and demonstration paths.
#[derive(Debug, Clone, PartialEq)]
pub struct Demos {
    /// The MDP's grid.
    pub grid: Grid,
    /// Goal positions (m).
    pub goals: Vec<[f64; 3]>,
    /// The cell of each goal.
    pub goal_cells: Vec<usize>,
    /// Features per goal and cell.
    pub features: Features,
    /// Cell paths of the demonstrations, per goal.
    pub paths: Vec<Vec<Vec<usize>>>,
}

/// A trial's cell path to `goal_cell` on `grid`.
pub fn trial_path(grid: &Grid, trial: &Trial, goal_cell: usize) -> Vec<usize> {
    let mut path = grid.path(trial.samples.iter().map(|s| s.1.as_slice()));
    grid.extend_path(&mut path, goal_cell);
    until_goal(&path, goal_cell).to_vec()
}

impl Demos {
    /// The demonstrations `trials` toward `goals` (3-D).
    pub fn new(
        trials: &[Trial],
        goals: &[Vec<f64>],
        grid_cfg: &GridConfig,
        feature_cfg: &FeatureConfig,
    ) -> Result<Self, IrlError> {
        if goals.is_empty() || goals.iter().any(|g| g.len() != 3) {
            return Err(IrlError::bad(
                "goals",
                "expected at least one 3-D goal (a reach dataset)",
            ));
        }
        if trials.is_empty() {
            return Err(IrlError::bad("trials", "no training demonstrations"));
        }
        let goals: Vec<[f64; 3]> = goals.iter().map(|g| [g[0], g[1], g[2]]).collect();
        let mut points: Vec<[f64; 3]> = goals.clone();
        for t in trials {
            for (_, p) in &t.samples {
                if p.len() != 3 {
                    return Err(IrlError::bad(
                        "trials",
                        format!("{}: {}-D samples, expected 3-D", t.id, p.len()),
                    ));
                }
                points.push([p[0], p[1], p[2]]);
            }
        }
        let grid = Grid::covering(&points, grid_cfg)?;
        let goal_cells: Vec<usize> = goals.iter().map(|g| grid.cell_of(g)).collect();
        for i in 0..goal_cells.len() {
            for j in 0..i {
                if goal_cells[i] == goal_cells[j] {
                    return Err(IrlError::bad(
                        "grid.resolution",
                        format!(
                            "{} m puts goals {j} and {i} in one cell; use a finer grid",
                            grid_cfg.resolution
                        ),
                    ));
                }
            }
        }
        let features = Features::build(&grid, trials, &goals, feature_cfg)?;
        let mut paths = vec![Vec::new(); goals.len()];
        for t in trials {
            paths[t.goal].push(trial_path(&grid, t, goal_cells[t.goal]));
        }
        if let Some(g) = paths.iter().position(|p| p.is_empty()) {
            return Err(IrlError::bad(
                "trials",
                format!("goal {g} has no training demonstration"),
            ));
        }
        Ok(Self {
            grid,
            goals,
            goal_cells,
            features,
            paths,
        })
    }

    /// Number of demonstrations.
    pub fn count(&self) -> usize {
        self.paths.iter().map(Vec::len).sum()
    }
}
