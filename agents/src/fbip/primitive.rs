//! The feature-based primitive: the displacement of a movement as Gaussian basis functions of
//! time with weights, learned from the expert dataset.
//!
//! Contract: [`FeaturePrimitive::fit`] takes [`Reach`]es (times since the detected onset,
//! displacement from the first sample, the goal reached) and fits per demonstration the
//! weights of every dimension by ridge least squares on the support [0, T], T
//! `support_margin` x the longest demonstration, each demonstration held at its last position
//! to T (the hand rests where it stopped). The prior over the stacked weights is the Gaussian
//! of the demonstrations' weights ([`Prior::Pooled`], one primitive of the whole dataset as
//! [target-pred] writes it) or one Gaussian per goal reached ([`Prior::PerGoal`], a mixture
//! weighted by each goal's share of the demonstrations, each covariance optionally shrunk
//! toward the pooled one by `shrinkage`). The observation noise of each feature is the mean
//! squared residual of that feature over every demonstration's samples under its own fitted
//! weights. Weights are DoF-major: weight k of dimension a is element `a * bases + k`.

use nalgebra::{DMatrix, DVector};

use super::basis::TimeBasis;
use super::features::{Feature, FeatureObs};
use crate::predict::PredictError;

/// One demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct Reach {
    /// Times since the onset (s), increasing, the first 0.
    pub times: Vec<f64>,
    /// Displacement from the trajectory's first sample at each time.
    pub disp: Vec<Vec<f64>>,
    /// The goal reached (index into the benchmark's goals).
    pub goal: usize,
}

impl Reach {
    /// The observation of `feature` at sample `k`, or `None` before the feature's history.
    pub fn feature_at(&self, k: usize, feature: Feature) -> Option<FeatureObs> {
        let order = feature.order();
        (k >= order && k < self.times.len()).then(|| {
            let window: Vec<(f64, Vec<f64>)> = (0..=order)
                .map(|m| (self.times[k - m], self.disp[k - m].clone()))
                .collect();
            FeatureObs::observe(feature, &window)
        })
    }
}

/// The weights' prior.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Prior {
    /// One Gaussian over every demonstration ([target-pred]).
    #[default]
    Pooled,
    /// One Gaussian per goal, a mixture filtered component by component (ours).
    PerGoal,
}

/// Settings of the primitive.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PrimitiveConfig {
    /// Basis functions per dimension.
    pub bases: usize,
    /// Width of every basis function in centre spacings.
    pub width: f64,
    /// Ridge of the least-squares fit, per sample (keeps overlapping bases solvable).
    pub ridge: f64,
    /// The features the filter observes (the study's four by default).
    pub features: Vec<Feature>,
    /// The weights' prior.
    pub prior: Prior,
    /// Weight of the pooled covariance in each goal's (per-goal prior), in [0, 1]; 0: each
    /// goal's own sample covariance (chosen on a development dataset:
    /// `reports/2026-12-25-fbip.md`).
    pub shrinkage: f64,
    /// The support's end T as a multiple (>= 1) of the longest demonstration: a slower
    /// movement than any demonstrated stays inside it (beyond T the primitive rests).
    pub support_margin: f64,
}

impl Default for PrimitiveConfig {
    fn default() -> Self {
        Self {
            bases: 12,
            width: 1.0,
            ridge: 1e-6,
            features: Feature::ALL.to_vec(),
            prior: Prior::Pooled,
            shrinkage: 0.0,
            support_margin: 1.5,
        }
    }
}

fn bad(field: &str, msg: impl std::fmt::Display) -> PredictError {
    PredictError::Config(format!("fbip.{field}: {msg}"))
}

impl PrimitiveConfig {
    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), PredictError> {
        if !(4..=64).contains(&self.bases) {
            return Err(bad("bases", format!("{}: expected 4..=64", self.bases)));
        }
        if !(self.width > 0.0 && self.width.is_finite()) {
            return Err(bad("width", format!("{}: expected > 0", self.width)));
        }
        if !(self.ridge >= 0.0 && self.ridge.is_finite()) {
            return Err(bad(
                "ridge",
                format!("{}: expected a finite value >= 0", self.ridge),
            ));
        }
        if self.features.is_empty() || !self.features.contains(&Feature::Distance) {
            return Err(bad(
                "features",
                format!(
                    "{:?}: expected a list that includes distance (the forecast is the displacement)",
                    self.features
                ),
            ));
        }
        if !(0.0..=1.0).contains(&self.shrinkage) {
            return Err(bad(
                "shrinkage",
                format!("{}: expected [0, 1]", self.shrinkage),
            ));
        }
        if !(self.support_margin >= 1.0 && self.support_margin.is_finite()) {
            return Err(bad(
                "support_margin",
                format!("{}: expected a finite value >= 1", self.support_margin),
            ));
        }
        Ok(())
    }
}

/// One Gaussian of the prior.
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// The goal its demonstrations reached (`None`: the pooled prior).
    pub goal: Option<usize>,
    /// ln of its mixture weight.
    pub log_weight: f64,
    /// Mean of the weights.
    pub mean: DVector<f64>,
    /// Covariance of the weights.
    pub cov: DMatrix<f64>,
}

/// The learned primitive.
#[derive(Debug, Clone, PartialEq)]
pub struct FeaturePrimitive {
    /// The basis of time.
    pub basis: TimeBasis,
    /// Dimensions of the displacement.
    pub dim: usize,
    /// The observed features, in config order.
    pub features: Vec<Feature>,
    /// Observation noise variance of each of `features`.
    pub noise: Vec<f64>,
    /// The prior's components (one for the pooled prior).
    pub components: Vec<Component>,
    /// Each demonstration's fitted weights.
    pub demo_weights: Vec<DVector<f64>>,
}

/// Variance floor of a feature's noise (a demonstration set without noise stays filterable).
const NOISE_FLOOR: f64 = 1e-12;
/// Jitter on every prior covariance's diagonal (positive definite with few demonstrations).
const COV_JITTER: f64 = 1e-10;

impl FeaturePrimitive {
    /// Fits the primitive of `demos` (at least two, each of at least four samples).
    pub fn fit(demos: &[Reach], cfg: &PrimitiveConfig) -> Result<Self, PredictError> {
        cfg.validate()?;
        if demos.len() < 2 {
            return Err(bad(
                "demonstrations",
                format!("{} usable: expected at least 2", demos.len()),
            ));
        }
        let dim = demos[0].disp.first().map_or(0, |d| d.len());
        for (i, d) in demos.iter().enumerate() {
            let ok_len = d.times.len() >= 4 && d.times.len() == d.disp.len();
            let ok_time = d.times.windows(2).all(|w| w[1] > w[0]) && d.times[0] == 0.0;
            let ok_dim = d
                .disp
                .iter()
                .all(|v| v.len() == dim && v.iter().all(|x| x.is_finite()));
            if !(ok_len && ok_time && ok_dim) || dim == 0 {
                return Err(bad(
                    &format!("demonstrations[{i}]"),
                    format!(
                        "expected >= 4 samples of {dim} finite values at increasing times from 0"
                    ),
                ));
            }
        }
        let support = demos
            .iter()
            .map(|d| *d.times.last().unwrap_or(&0.0))
            .fold(0.0, f64::max)
            * cfg.support_margin;
        let basis = TimeBasis::new(cfg.bases, support, cfg.width);
        let nb = basis.len();
        let mut weights = Vec::with_capacity(demos.len());
        let mut phi_row = vec![0.0; nb];
        for (i, d) in demos.iter().enumerate() {
            let (times, disp) = held_to(d, support);
            let n = times.len();
            let mut phi = DMatrix::zeros(n, nb);
            for (s, t) in times.iter().enumerate() {
                basis.eval(*t, &mut phi_row);
                for k in 0..nb {
                    phi[(s, k)] = phi_row[k];
                }
            }
            let mut a = phi.transpose() * &phi;
            for k in 0..nb {
                a[(k, k)] += cfg.ridge * n as f64 + 1e-12;
            }
            let chol = a.cholesky().ok_or_else(|| {
                bad(
                    &format!("demonstrations[{i}]"),
                    "the least-squares system is singular: raise fbip.ridge",
                )
            })?;
            let mut w = DVector::zeros(dim * nb);
            for ax in 0..dim {
                let y = DVector::from_iterator(n, disp.iter().map(|r| r[ax]));
                w.rows_mut(ax * nb, nb)
                    .copy_from(&chol.solve(&(phi.transpose() * y)));
            }
            weights.push(w);
        }
        let noise = residual_noise(demos, &weights, &basis, &cfg.features, dim);
        let (mean, pooled) = gaussian(&weights);
        let components = match cfg.prior {
            Prior::Pooled => vec![Component {
                goal: None,
                log_weight: 0.0,
                mean,
                cov: pooled,
            }],
            Prior::PerGoal => {
                let mut goals: Vec<usize> = demos.iter().map(|d| d.goal).collect();
                goals.sort_unstable();
                goals.dedup();
                goals
                    .into_iter()
                    .map(|g| {
                        let mine: Vec<DVector<f64>> = demos
                            .iter()
                            .zip(&weights)
                            .filter(|(d, _)| d.goal == g)
                            .map(|(_, w)| w.clone())
                            .collect();
                        let (m, c) = gaussian(&mine);
                        Component {
                            goal: Some(g),
                            log_weight: (mine.len() as f64 / demos.len() as f64).ln(),
                            mean: m,
                            cov: c * (1.0 - cfg.shrinkage) + &pooled * cfg.shrinkage,
                        }
                    })
                    .collect()
            }
        };
        Ok(Self {
            basis,
            dim,
            features: cfg.features.clone(),
            noise,
            components,
            demo_weights: weights,
        })
    }

    /// Displacement at time `t` (since the onset) under weights `w`.
    pub fn displacement(&self, w: &DVector<f64>, t: f64) -> Vec<f64> {
        let nb = self.basis.len();
        let mut phi = vec![0.0; nb];
        self.basis.eval(t, &mut phi);
        (0..self.dim)
            .map(|a| (0..nb).map(|k| phi[k] * w[a * nb + k]).sum())
            .collect()
    }

    /// The noise variance of `feature`.
    pub fn noise_of(&self, feature: Feature) -> f64 {
        self.features
            .iter()
            .position(|f| *f == feature)
            .map_or(f64::INFINITY, |i| self.noise[i])
    }
}

/// `d`'s samples, then its last position held to `support` at its median sample spacing.
fn held_to(d: &Reach, support: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut gaps: Vec<f64> = d.times.windows(2).map(|w| w[1] - w[0]).collect();
    gaps.sort_by(f64::total_cmp);
    let dt = gaps[gaps.len() / 2];
    let (mut times, mut disp) = (d.times.clone(), d.disp.clone());
    let last = disp[disp.len() - 1].clone();
    let mut t = times[times.len() - 1] + dt;
    while t <= support + 1e-9 {
        times.push(t);
        disp.push(last.clone());
        t += dt;
    }
    if times[times.len() - 1] < support {
        times.push(support);
        disp.push(last);
    }
    (times, disp)
}

/// Mean squared residual of each feature over every demonstration's own samples.
fn residual_noise(
    demos: &[Reach],
    weights: &[DVector<f64>],
    basis: &TimeBasis,
    features: &[Feature],
    dim: usize,
) -> Vec<f64> {
    features
        .iter()
        .map(|&f| {
            let (mut sq, mut n) = (0.0, 0usize);
            for (d, w) in demos.iter().zip(weights) {
                for obs in (0..d.times.len()).filter_map(|k| d.feature_at(k, f)) {
                    let (h, _) = obs.model(basis, w.as_slice(), dim);
                    sq += obs
                        .y
                        .iter()
                        .zip(&h)
                        .map(|(y, h)| (y - h).powi(2))
                        .sum::<f64>();
                    n += obs.y.len();
                }
            }
            (sq / n.max(1) as f64).max(NOISE_FLOOR)
        })
        .collect()
}

/// Mean and (unbiased, jittered) covariance of `ws` (at least one).
fn gaussian(ws: &[DVector<f64>]) -> (DVector<f64>, DMatrix<f64>) {
    let n = ws[0].len();
    let mean = ws.iter().fold(DVector::zeros(n), |a, w| a + w) / ws.len() as f64;
    let mut cov = DMatrix::zeros(n, n);
    for w in ws {
        let c = w - &mean;
        cov += &c * c.transpose();
    }
    cov /= (ws.len().max(2) - 1) as f64;
    for i in 0..n {
        cov[(i, i)] += COV_JITTER;
    }
    (mean, cov)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// Minimum-jerk reaches in 2-D from the origin to three goals, durations 0.8-1.2 s at 50 Hz.
    pub(crate) fn toy_reaches() -> Vec<Reach> {
        let goals = [[0.3, 0.0], [0.2, 0.2], [0.0, 0.3]];
        let mut out = Vec::new();
        for (g, goal) in goals.iter().enumerate() {
            for (j, dur) in [0.8, 0.95, 1.05, 1.2].iter().enumerate() {
                let scale = 1.0 + 0.03 * j as f64;
                let n = (dur / 0.02) as usize;
                let times: Vec<f64> = (0..=n).map(|s| s as f64 * 0.02).collect();
                let disp = times
                    .iter()
                    .map(|t| {
                        let u: f64 = (t / dur).min(1.0);
                        let s = 10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5);
                        vec![goal[0] * s * scale, goal[1] * s * scale]
                    })
                    .collect();
                out.push(Reach {
                    times,
                    disp,
                    goal: g,
                });
            }
        }
        out
    }

    #[test]
    fn the_basis_reproduces_the_demonstrations_it_was_fitted_on() {
        let demos = toy_reaches();
        let p = FeaturePrimitive::fit(&demos, &PrimitiveConfig::default()).unwrap();
        for (d, w) in demos.iter().zip(&p.demo_weights) {
            for (t, x) in d.times.iter().zip(&d.disp) {
                let v = p.displacement(w, *t);
                for a in 0..2 {
                    assert!((v[a] - x[a]).abs() < 2e-3, "t {t}: {v:?} vs {x:?}");
                }
            }
            // Held at the end: the primitive rests where the demonstration stopped.
            let end = p.displacement(w, 10.0);
            let last = d.disp.last().unwrap();
            assert!(
                (end[0] - last[0]).abs() < 2e-3 && (end[1] - last[1]).abs() < 2e-3,
                "{end:?} vs {last:?}"
            );
        }
        assert_eq!(p.noise.len(), 4);
        assert!(p.noise.iter().all(|v| v.is_finite() && *v > 0.0));
    }

    #[test]
    fn per_goal_prior_has_one_component_a_goal_and_bad_settings_are_named() {
        let demos = toy_reaches();
        let cfg = PrimitiveConfig {
            prior: Prior::PerGoal,
            ..Default::default()
        };
        let p = FeaturePrimitive::fit(&demos, &cfg).unwrap();
        assert_eq!(p.components.len(), 3);
        let total: f64 = p.components.iter().map(|c| c.log_weight.exp()).sum();
        assert!((total - 1.0).abs() < 1e-12);
        let e = FeaturePrimitive::fit(
            &demos,
            &PrimitiveConfig {
                features: vec![Feature::Velocity],
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("fbip.features"), "{e}");
        let e = FeaturePrimitive::fit(&demos[..1], &PrimitiveConfig::default()).unwrap_err();
        assert!(e.to_string().contains("at least 2"), "{e}");
    }
}
