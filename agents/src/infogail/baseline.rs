//! The supervised reference a user would try first: multinomial logistic regression
//! (`linfa-logistic`, L-BFGS) from one state-action pair to the object size.
//!
//! Contract: [`Baseline::fit`] standardises each pair's state and action (the statistics of
//! the training pairs) and fits the regression on every training expert pair with its class;
//! [`Baseline::probabilities`] gives the class probabilities of pairs. A trajectory is
//! classified like InfoGAIL's generated ones: the argmax of the mean probability over its pairs.

use linfa::prelude::*;
use linfa_logistic::{MultiFittedLogisticRegression, MultiLogisticRegression};
use ndarray::{Array1, Array2};

use super::data::GraspSet;

/// Settings of the regression.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BaselineConfig {
    /// L2 penalty (linfa's `alpha`).
    pub alpha: f64,
    /// L-BFGS iterations.
    pub max_iterations: u64,
}

impl Default for BaselineConfig {
    fn default() -> Self {
        Self {
            alpha: 1e-3,
            max_iterations: 200,
        }
    }
}

/// A fitted regression and its input statistics.
#[derive(Debug)]
pub struct Baseline {
    model: MultiFittedLogisticRegression<f64, usize>,
    mean: Vec<f64>,
    std: Vec<f64>,
    classes: usize,
}

fn features(states: &[f64], actions: &[f64], sl: usize, d: usize) -> Array2<f64> {
    let n = actions.len() / d.max(1);
    let mut x = Array2::zeros((n, sl + d));
    for i in 0..n {
        for k in 0..sl {
            x[[i, k]] = states[i * sl + k];
        }
        for k in 0..d {
            x[[i, sl + k]] = actions[i * d + k];
        }
    }
    x
}

impl Baseline {
    /// Fits on every pair of `train`.
    pub fn fit(train: &GraspSet, cfg: &BaselineConfig) -> Result<Self, String> {
        let all: Vec<usize> = (0..train.experts.len()).collect();
        let (s, a, c) = train.flat_pairs(&all);
        let mut x = features(&s, &a, train.state_len(), train.dims);
        let n = x.nrows() as f64;
        let cols = x.ncols();
        let mean: Vec<f64> = (0..cols).map(|k| x.column(k).sum() / n).collect();
        let std: Vec<f64> = (0..cols)
            .map(|k| {
                let v = x
                    .column(k)
                    .iter()
                    .map(|v| (v - mean[k]).powi(2))
                    .sum::<f64>()
                    / n;
                v.sqrt().max(1e-9)
            })
            .collect();
        for mut row in x.rows_mut() {
            for k in 0..cols {
                row[k] = (row[k] - mean[k]) / std[k];
            }
        }
        let y = Array1::from(c.iter().map(|v| *v as usize).collect::<Vec<_>>());
        let model = MultiLogisticRegression::default()
            .alpha(cfg.alpha)
            .max_iterations(cfg.max_iterations)
            .fit(&Dataset::new(x, y))
            .map_err(|e| format!("logistic regression: {e}"))?;
        Ok(Self {
            model,
            mean,
            std,
            classes: train.classes,
        })
    }

    /// Class probabilities `[n][classes]` of pairs (flattened states and actions).
    pub fn probabilities(
        &self,
        states: &[f64],
        actions: &[f64],
        sl: usize,
        d: usize,
    ) -> Vec<Vec<f64>> {
        let mut x = features(states, actions, sl, d);
        for mut row in x.rows_mut() {
            for k in 0..row.len() {
                row[k] = (row[k] - self.mean[k]) / self.std[k];
            }
        }
        let p = self.model.predict_probabilities(&x);
        // linfa orders the columns by its sorted class labels.
        let labels = self.model.classes().to_vec();
        p.rows()
            .into_iter()
            .map(|r| {
                let mut out = vec![0.0; self.classes];
                for (j, l) in labels.iter().enumerate() {
                    if *l < self.classes {
                        out[*l] = r[j];
                    }
                }
                out
            })
            .collect()
    }
}
