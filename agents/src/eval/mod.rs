//! The prediction evaluation harness ([target-pred]'s criteria; definitions in
//! `../shared/notes/algorithms.md`).
//!
//! Contract: [`evaluate`] runs one predictor over trials, feeding samples one at a time (and
//! before each, the trial's eye-tracker samples up to its time) and
//! recording, at every fraction tau of each trial's samples (a grid for sensitivity, plus the
//! report fractions), the prediction the method makes then. From those it computes, per tau:
//! availability (share of trials with a prediction), accuracy overall (correct / trials) and among
//! predictions made, negative log-likelihood and Brier score of the goal distribution (over
//! predictions made), forecast RMSE at a horizon, and a confusion matrix; per method: sensitivity
//! (tau* = the smallest grid fraction from which every later prediction is available and
//! correct; its mean and median, the share of trials with tau* <= 0.7, and the time left before
//! the end at tau*) and the wall-clock latency of one update (observe + predict: mean, p95, max).

pub mod bootstrap;
pub mod data;
pub mod handover_error;
pub mod plots;
pub mod presets;
pub mod report;
#[cfg(feature = "torch")]
pub mod source;

use std::time::Instant;

use crate::predict::Predictor;
pub use crate::trial::Trial;

/// Harness settings.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalConfig {
    /// Fractions reported in the tables (the paper's 50 / 70 / 90 %).
    pub fractions: Vec<f64>,
    /// Grid step of the sensitivity analysis.
    pub grid_step: f64,
    /// Forecast horizons of the RMSE (s).
    pub rmse_horizons: Vec<f64>,
}

impl Default for EvalConfig {
    fn default() -> Self {
        Self {
            fractions: vec![0.5, 0.7, 0.9],
            grid_step: 0.05,
            rmse_horizons: vec![1.0],
        }
    }
}

/// Metrics at one observed fraction.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AtFraction {
    /// Observed fraction tau.
    pub fraction: f64,
    /// Share of trials with a prediction.
    pub availability: f64,
    /// Correct predictions / all trials.
    pub accuracy: f64,
    /// Correct predictions / predictions made (NaN if none).
    pub accuracy_made: f64,
    /// Mean -ln p(true goal) over predictions made.
    pub nll: f64,
    /// Mean Brier score over predictions made.
    pub brier: f64,
    /// Forecast RMSE (m) at each horizon, over trials where the horizon stays inside the trial.
    pub rmse: Vec<f64>,
    /// `confusion[true][predicted]`, last column: no prediction.
    pub confusion: Vec<Vec<usize>>,
}

/// Everything measured for one method.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MethodReport {
    /// Method name.
    pub method: String,
    /// Trials evaluated.
    pub trials: usize,
    /// Metrics at the report fractions.
    pub at: Vec<AtFraction>,
    /// Accuracy on the sensitivity grid: (tau, accuracy).
    pub curve: Vec<(f64, f64)>,
    /// Mean tau* over trials that become and stay correct.
    pub tau_star_mean: f64,
    /// Median tau*.
    pub tau_star_median: f64,
    /// Share of all trials with tau* <= 0.7.
    pub share_correct_by_70: f64,
    /// Mean time left before the end of the trial at tau* (s).
    pub time_left_mean: f64,
    /// Update latency (us): mean, p95, max.
    pub latency_us: [f64; 3],
    /// Per report fraction, per trial (in the trials' order): whether the prediction then was
    /// correct; what confidence intervals resample ([`bootstrap`]). Not in the JSON output.
    #[serde(skip)]
    pub correct: Vec<Vec<bool>>,
}

fn interp(samples: &[(f64, Vec<f64>)], t: f64) -> Option<Vec<f64>> {
    let i = samples.iter().position(|s| s.0 >= t)?;
    if i == 0 {
        return Some(samples[0].1.clone());
    }
    let (a, b) = (&samples[i - 1], &samples[i]);
    let w = (t - a.0) / (b.0 - a.0);
    Some(a.1.iter().zip(&b.1).map(|(x, y)| x + w * (y - x)).collect())
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[k]
}

/// Evaluates `predictor` on `trials` with candidate `goals`; see the module docs.
pub fn evaluate(
    predictor: &mut dyn Predictor,
    trials: &[Trial],
    goals: &[Vec<f64>],
    cfg: &EvalConfig,
) -> MethodReport {
    let step = cfg.grid_step.clamp(0.01, 0.5);
    // Grid points snapped to 9 decimals: 14 x 0.05 is 0.7000000000000001, whose ceil(tau n)
    // took one sample more than the report's 0.7 and put the curve off the table's point.
    let grid: Vec<f64> = (1..)
        .map(|i| (i as f64 * step * 1e9).round() / 1e9)
        .take_while(|t| *t <= 1.0 + 1e-9)
        .collect();
    let ng = goals.len();
    let mut latencies = Vec::new();
    // Per trial: prediction at each grid point and at each report fraction.
    let mut grid_correct = vec![vec![false; grid.len()]; trials.len()];
    let mut at_preds = vec![vec![None; cfg.fractions.len()]; trials.len()];
    let nh = cfg.rmse_horizons.len();
    let mut at_rmse = vec![vec![vec![None; nh]; cfg.fractions.len()]; trials.len()];
    for (ti, trial) in trials.iter().enumerate() {
        predictor.reset();
        let n = trial.samples.len();
        let count = |tau: f64| ((tau * n as f64).ceil() as usize).clamp(1, n);
        let mut gaze = trial.gaze.iter().peekable();
        for (i, (t, z)) in trial.samples.iter().enumerate() {
            let t0 = Instant::now();
            while let Some(g) = gaze.next_if(|g| g.t <= *t) {
                predictor.observe_gaze(g);
            }
            let ok = predictor.observe(*t, z).is_ok();
            let pred = if ok { predictor.predict(goals) } else { None };
            latencies.push(t0.elapsed().as_secs_f64() * 1e6);
            let k = i + 1;
            for (g, tau) in grid.iter().enumerate() {
                if count(*tau) == k {
                    grid_correct[ti][g] = pred.as_ref().is_some_and(|p| p.best() == trial.goal);
                }
            }
            for (f, tau) in cfg.fractions.iter().enumerate() {
                if count(*tau) == k {
                    at_preds[ti][f] = pred.clone();
                    for (hi, h) in cfg.rmse_horizons.iter().enumerate() {
                        let future = *t + h;
                        let inside = future <= trial.samples[n - 1].0;
                        if let (true, Some(fc), Some(truth)) = (
                            inside,
                            predictor.forecast(*h),
                            interp(&trial.samples, future),
                        ) {
                            at_rmse[ti][f][hi] = Some(
                                fc.iter()
                                    .zip(&truth)
                                    .map(|(a, b)| (a - b).powi(2))
                                    .sum::<f64>(),
                            );
                        }
                    }
                }
            }
        }
    }
    let nt = trials.len().max(1) as f64;
    let at = cfg
        .fractions
        .iter()
        .enumerate()
        .map(|(f, &fraction)| {
            let mut confusion = vec![vec![0usize; ng + 1]; ng];
            let (mut made, mut correct, mut nll, mut brier) = (0usize, 0usize, 0.0, 0.0);
            for (ti, trial) in trials.iter().enumerate() {
                match &at_preds[ti][f] {
                    Some(p) => {
                        made += 1;
                        let b = p.best();
                        correct += usize::from(b == trial.goal);
                        confusion[trial.goal.min(ng - 1)][b] += 1;
                        nll -= p.goals[trial.goal].max(1e-12).ln();
                        brier += p
                            .goals
                            .iter()
                            .enumerate()
                            .map(|(g, q)| (q - f64::from(u8::from(g == trial.goal))).powi(2))
                            .sum::<f64>();
                    }
                    None => confusion[trial.goal.min(ng - 1)][ng] += 1,
                }
            }
            let rmse = (0..nh)
                .map(|hi| {
                    let sq: Vec<f64> = at_rmse.iter().filter_map(|r| r[f][hi]).collect();
                    if sq.is_empty() {
                        f64::NAN
                    } else {
                        (sq.iter().sum::<f64>() / sq.len() as f64).sqrt()
                    }
                })
                .collect();
            let md = made.max(1) as f64;
            AtFraction {
                fraction,
                availability: made as f64 / nt,
                accuracy: correct as f64 / nt,
                accuracy_made: if made == 0 {
                    f64::NAN
                } else {
                    correct as f64 / md
                },
                nll: if made == 0 { f64::NAN } else { nll / md },
                brier: if made == 0 { f64::NAN } else { brier / md },
                rmse,
                confusion,
            }
        })
        .collect();
    let curve = grid
        .iter()
        .enumerate()
        .map(|(g, &tau)| {
            (
                tau,
                grid_correct.iter().filter(|c| c[g]).count() as f64 / nt,
            )
        })
        .collect();
    let mut stars = Vec::new();
    let mut left = Vec::new();
    for (ti, c) in grid_correct.iter().enumerate() {
        // Smallest grid index from which all are correct.
        let mut first = None;
        for g in (0..grid.len()).rev() {
            if c[g] {
                first = Some(g);
            } else {
                break;
            }
        }
        if let Some(g) = first {
            stars.push(grid[g]);
            let s = &trials[ti].samples;
            let dur = s[s.len() - 1].0 - s[0].0;
            left.push((1.0 - grid[g]) * dur);
        }
    }
    let mut sorted = stars.clone();
    sorted.sort_by(f64::total_cmp);
    latencies.sort_by(f64::total_cmp);
    let mean = |v: &[f64]| {
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let correct = (0..cfg.fractions.len())
        .map(|f| {
            trials
                .iter()
                .zip(&at_preds)
                .map(|(t, p)| p[f].as_ref().is_some_and(|p| p.best() == t.goal))
                .collect()
        })
        .collect();
    MethodReport {
        correct,
        method: predictor.name().to_string(),
        trials: trials.len(),
        at,
        curve,
        tau_star_mean: mean(&stars),
        tau_star_median: percentile(&sorted, 0.5),
        share_correct_by_70: stars.iter().filter(|s| **s <= 0.7 + 1e-9).count() as f64 / nt,
        time_left_mean: mean(&left),
        latency_us: [
            mean(&latencies),
            percentile(&latencies, 0.95),
            latencies.last().copied().unwrap_or(f64::NAN),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predict::{PredictError, Prediction};

    /// Predicts goal 0 with p = 0.8 from the second sample on.
    struct Fixed(usize);
    impl Predictor for Fixed {
        fn name(&self) -> &str {
            "fixed"
        }
        fn reset(&mut self) {
            self.0 = 0;
        }
        fn observe(&mut self, _t: f64, _z: &[f64]) -> Result<(), PredictError> {
            self.0 += 1;
            Ok(())
        }
        fn predict(&self, _g: &[Vec<f64>]) -> Option<Prediction> {
            (self.0 >= 2).then(|| Prediction {
                endpoint: vec![0.0],
                goals: vec![0.8, 0.2],
            })
        }
        fn forecast(&self, _h: f64) -> Option<Vec<f64>> {
            Some(vec![0.0])
        }
    }

    #[test]
    fn metrics_by_hand_on_a_tiny_example() {
        // Two trials of 4 samples, true goals 0 and 1; the method always says goal 0 from sample 2.
        let samples: Vec<(f64, Vec<f64>)> = (0..4).map(|i| (i as f64, vec![i as f64])).collect();
        let trials = vec![
            Trial {
                id: "a".into(),
                participant: 0,
                goal: 0,
                samples: samples.clone(),
                gaze: Vec::new(),
            },
            Trial {
                id: "b".into(),
                participant: 1,
                goal: 1,
                samples,
                gaze: Vec::new(),
            },
        ];
        let cfg = EvalConfig {
            fractions: vec![0.25, 0.5],
            grid_step: 0.25,
            rmse_horizons: vec![1.0],
        };
        let r = evaluate(&mut Fixed(0), &trials, &[vec![0.0], vec![1.0]], &cfg);
        // tau = 0.25 -> 1 sample: no prediction.
        assert_eq!(r.at[0].availability, 0.0);
        assert_eq!(r.at[0].confusion, vec![vec![0, 0, 1], vec![0, 0, 1]]);
        // tau = 0.5 -> 2 samples: both predict goal 0; one correct.
        let a = &r.at[1];
        assert_eq!(
            (a.availability, a.accuracy, a.accuracy_made),
            (1.0, 0.5, 0.5)
        );
        assert!((a.nll - 0.5 * (-(0.8f64.ln()) - 0.2f64.ln())).abs() < 1e-12);
        assert!(
            (a.brier
                - 0.5 * ((0.2f64.powi(2) + 0.2f64.powi(2)) + (0.8f64.powi(2) + 0.8f64.powi(2))))
            .abs()
                < 1e-12
        );
        // Forecast 0 against truth at t + 1: trial positions are t, observed at t = 1 -> truth 2.
        assert!((a.rmse[0] - 2.0).abs() < 1e-12);
        assert_eq!(a.confusion, vec![vec![1, 0, 0], vec![1, 0, 0]]);
        // Sensitivity: trial a is correct from tau = 0.5 on; trial b never.
        assert_eq!(r.correct, vec![vec![false, false], vec![true, false]]);
        assert_eq!(r.tau_star_mean, 0.5);
        assert_eq!(r.share_correct_by_70, 0.5);
        assert_eq!(r.time_left_mean, 1.5);
        assert_eq!(
            r.curve,
            vec![(0.25, 0.0), (0.5, 0.5), (0.75, 0.5), (1.0, 0.5)]
        );
    }
}
