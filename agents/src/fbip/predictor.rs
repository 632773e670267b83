//! FBIP as a goal and trajectory predictor for the reach and walk benchmarks.
//!
//! Contract: [`FbipPredictor::train`] fits a [`FeaturePrimitive`] to the training trials, each
//! from its detected onset (the position has moved `onset_distance` from its first sample) to
//! its last sample, displacements from the first sample. At run time the same onset detector
//! starts the filters (one [`WeightEkf`] per prior component); every sample after the onset adds
//! its features (those whose history is there), applied in chunks of `chunk` samples and once
//! at `min_observations`, before which there is no prediction. The forecast at horizon h is the
//! primitive's displacement at (time since onset + h) under the weights of the most probable
//! component, added to the first sample; the endpoint is the forecast at the support's end T.
//! Goals ([target-pred]'s predGoal): Gaussian scoring of the endpoint (scale `goal_scale`) under
//! the pooled prior; under the per-goal prior, each goal's posterior (the component's weight
//! times the likelihood of the observations), zero for goals no demonstration reached.

use std::collections::VecDeque;

use super::ekf::WeightEkf;
use super::features::FeatureObs;
use super::primitive::{FeaturePrimitive, PrimitiveConfig, Prior, Reach};
use crate::eval::presets::Benchmark;
use crate::predict::{
    GoalScoring, PredictError, Prediction, Predictor, distance, score_goals, softmax,
};
use crate::trial::Trial;

/// Settings of the FBIP predictor.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FbipConfig {
    /// The primitive (basis, features, prior).
    pub primitive: PrimitiveConfig,
    /// Samples per filter update (the reference's chunks of ~8).
    pub chunk: usize,
    /// Movement from the first sample that marks the onset (m).
    pub onset_distance: f64,
    /// Samples after the onset before predicting.
    pub min_observations: usize,
    /// Goal scoring scale of the pooled prior's endpoint (m).
    pub goal_scale: f64,
}

impl Default for FbipConfig {
    fn default() -> Self {
        Self {
            primitive: PrimitiveConfig::default(),
            chunk: 8,
            onset_distance: 0.01,
            min_observations: 3,
            goal_scale: 0.04,
        }
    }
}

impl FbipConfig {
    /// The predictor's settings on `task`: on walks the onset after 10 cm, destinations scored
    /// at a 0.5 m scale and 16 bases (a walk's metres and seconds against a reach's).
    pub fn for_benchmark(task: Benchmark) -> Self {
        match task {
            Benchmark::Walk => Self {
                onset_distance: 0.1,
                goal_scale: 0.5,
                primitive: PrimitiveConfig {
                    bases: 16,
                    ..Default::default()
                },
                ..Default::default()
            },
            Benchmark::Reach => Self::default(),
        }
    }

    /// Checks ranges; errors name the field.
    pub fn validate(&self) -> Result<(), PredictError> {
        self.primitive.validate()?;
        let field = |f: &str, v: String| PredictError::Config(format!("fbip.{f}: {v}"));
        if self.chunk == 0 {
            return Err(field("chunk", "0: expected >= 1".into()));
        }
        if !(self.onset_distance >= 0.0 && self.onset_distance.is_finite()) {
            return Err(field(
                "onset_distance",
                format!("{}: expected >= 0", self.onset_distance),
            ));
        }
        if self.min_observations == 0 {
            return Err(field("min_observations", "0: expected >= 1".into()));
        }
        if !(self.goal_scale > 0.0 && self.goal_scale.is_finite()) {
            return Err(field(
                "goal_scale",
                format!("{}: expected > 0", self.goal_scale),
            ));
        }
        Ok(())
    }
}

/// The predictor.
#[derive(Debug, Clone)]
pub struct FbipPredictor {
    cfg: FbipConfig,
    name: String,
    prim: FeaturePrimitive,
    filters: Vec<WeightEkf>,
    first: Option<Vec<f64>>,
    onset: Option<f64>,
    history: VecDeque<(f64, Vec<f64>)>,
    pending: Vec<FeatureObs>,
    pending_samples: usize,
    seen: usize,
    last: Option<Vec<f64>>,
    last_t: Option<f64>,
}

/// `trial`'s demonstration: from its onset, displacements from its first sample.
fn demo(trial: &Trial, onset_distance: f64) -> Option<Reach> {
    let first = &trial.samples.first()?.1;
    let k = trial
        .samples
        .iter()
        .position(|(_, z)| distance(z, first) > onset_distance)?;
    let t0 = trial.samples[k].0;
    let mut r = Reach {
        times: Vec::new(),
        disp: Vec::new(),
        goal: trial.goal,
    };
    for (t, z) in &trial.samples[k..] {
        let tau = t - t0;
        if r.times.last().is_none_or(|l| tau > *l) {
            r.times.push(tau);
            r.disp
                .push(z.iter().zip(first).map(|(a, b)| a - b).collect());
        }
    }
    (r.times.len() >= 4).then_some(r)
}

impl FbipPredictor {
    /// Fits the primitive to `train` (`dim`-dimensional positions), named `name` in reports.
    pub fn train(
        name: &str,
        dim: usize,
        train: &[Trial],
        cfg: FbipConfig,
    ) -> Result<Self, PredictError> {
        cfg.validate()?;
        let demos: Vec<Reach> = train
            .iter()
            .filter(|t| t.samples.iter().all(|(_, z)| z.len() == dim))
            .filter_map(|t| demo(t, cfg.onset_distance))
            .collect();
        let prim = FeaturePrimitive::fit(&demos, &cfg.primitive)?;
        let filters = prim.components.iter().map(WeightEkf::new).collect();
        Ok(Self {
            cfg,
            name: name.to_string(),
            prim,
            filters,
            first: None,
            onset: None,
            history: VecDeque::new(),
            pending: Vec::new(),
            pending_samples: 0,
            seen: 0,
            last: None,
            last_t: None,
        })
    }

    /// The primitive.
    pub fn primitive(&self) -> &FeaturePrimitive {
        &self.prim
    }

    /// ln (component weight x likelihood) of every component.
    fn log_posterior(&self) -> Vec<f64> {
        self.prim
            .components
            .iter()
            .zip(&self.filters)
            .map(|(c, f)| c.log_weight + f.log_likelihood())
            .collect()
    }

    fn best(&self) -> usize {
        let lp = self.log_posterior();
        (0..lp.len())
            .max_by(|a, b| lp[*a].total_cmp(&lp[*b]))
            .unwrap_or(0)
    }

    fn ready(&self) -> bool {
        self.onset.is_some() && self.seen >= self.cfg.min_observations
    }

    fn position_at(&self, tau: f64) -> Option<Vec<f64>> {
        let first = self.first.as_ref()?;
        let d = self
            .prim
            .displacement(self.filters[self.best()].weights(), tau);
        Some(first.iter().zip(d).map(|(a, b)| a + b).collect())
    }

    fn flush(&mut self) -> Result<(), PredictError> {
        let obs = std::mem::take(&mut self.pending);
        self.pending_samples = 0;
        for f in &mut self.filters {
            f.update(&self.prim, &obs)?;
        }
        Ok(())
    }
}

impl Predictor for FbipPredictor {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self) {
        self.filters = self.prim.components.iter().map(WeightEkf::new).collect();
        self.first = None;
        self.onset = None;
        self.history.clear();
        self.pending.clear();
        self.pending_samples = 0;
        self.seen = 0;
        self.last = None;
        self.last_t = None;
    }

    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError> {
        crate::predict::check_obs(self.prim.dim, self.last_t, t, z)?;
        self.last_t = Some(t);
        self.last = Some(z.to_vec());
        let first = self.first.get_or_insert_with(|| z.to_vec());
        if self.onset.is_none() && distance(z, first) > self.cfg.onset_distance {
            self.onset = Some(t);
        }
        let Some(t0) = self.onset else {
            return Ok(());
        };
        let disp: Vec<f64> = z.iter().zip(first.iter()).map(|(a, b)| a - b).collect();
        self.history.push_front((t - t0, disp));
        self.history.truncate(4);
        let window = self.history.make_contiguous();
        for &f in &self.prim.features {
            if window.len() > f.order() {
                self.pending.push(FeatureObs::observe(f, window));
            }
        }
        self.seen += 1;
        self.pending_samples += 1;
        if self.pending_samples >= self.cfg.chunk || self.seen == self.cfg.min_observations {
            self.flush()?;
        }
        Ok(())
    }

    fn predict(&self, goals: &[Vec<f64>]) -> Option<Prediction> {
        if !self.ready() {
            return None;
        }
        let endpoint = self.position_at(self.prim.basis.support())?;
        let goals = match self.cfg.primitive.prior {
            Prior::Pooled => {
                let from = self.last.clone().unwrap_or_else(|| endpoint.clone());
                score_goals(
                    GoalScoring::Endpoint,
                    &from,
                    &endpoint,
                    goals,
                    self.cfg.goal_scale,
                )
            }
            Prior::PerGoal => {
                let post = softmax(&self.log_posterior());
                let mut p = vec![0.0; goals.len()];
                for (c, w) in self.prim.components.iter().zip(post) {
                    if let Some(g) = c.goal.filter(|g| *g < p.len()) {
                        p[g] += w;
                    }
                }
                let s: f64 = p.iter().sum();
                if s > 0.0 {
                    p.iter_mut().for_each(|v| *v /= s);
                }
                p
            }
        };
        Some(Prediction { endpoint, goals })
    }

    fn forecast(&self, h: f64) -> Option<Vec<f64>> {
        if !self.ready() {
            return None;
        }
        let now = self.history.front()?.0;
        self.position_at(now + h)
    }
}

#[cfg(feature = "torch")]
/// FBIP's part in `eval-predictors`: primitives fitted in closed form on the evaluation's
/// training half (no run folder), under [target-pred]'s pooled prior with the study's four
/// features (`fbip`), under a per-goal prior (`fbip-goals`, ours) and with the displacement
/// alone (`fbip-distance`, the ablation of the kinematic features).
pub const SOURCE: crate::eval::source::PredictorSource = crate::eval::source::PredictorSource {
    benchmarks: &[Benchmark::Reach, Benchmark::Walk],
    loads_runs: false,
    build: |input, _run| {
        let cfg = FbipConfig::for_benchmark(input.benchmark);
        let goals = FbipConfig {
            primitive: PrimitiveConfig {
                prior: Prior::PerGoal,
                ..cfg.primitive.clone()
            },
            ..cfg.clone()
        };
        let dist = FbipConfig {
            primitive: PrimitiveConfig {
                features: vec![super::features::Feature::Distance],
                ..cfg.primitive.clone()
            },
            ..cfg.clone()
        };
        let (dim, train) = (input.dim(), &input.split.train);
        let predictors: Vec<Box<dyn Predictor>> = vec![
            Box::new(FbipPredictor::train("fbip", dim, train, cfg.clone())?),
            Box::new(FbipPredictor::train("fbip-goals", dim, train, goals)?),
            Box::new(FbipPredictor::train("fbip-distance", dim, train, dist)?),
        ];
        Ok(crate::eval::source::Contribution {
            predictors,
            settings: Some(crate::eval::source::settings("fbip", &cfg)?),
            note: String::new(),
            about: " FBIP ([target-pred]'s feature-based BIP): Gaussian bases of time since the onset fitted to the training reaches' displacements, an EKF over their weights conditioned on the study's features (displacement, speed, acceleration, jerk) of each observed sample, the goal nearest the forecast endpoint (fbip); fbip-goals filters one prior per goal and scores each goal's posterior; fbip-distance observes the displacement alone.",
        })
    },
};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fbip::primitive::tests::toy_reaches;

    /// The toy reaches as trials: 0.2 s at rest, then the reach from (0.1, 0.1).
    fn trials() -> Vec<Trial> {
        toy_reaches()
            .into_iter()
            .enumerate()
            .map(|(i, r)| {
                let mut samples: Vec<(f64, Vec<f64>)> =
                    (0..10).map(|k| (k as f64 * 0.02, vec![0.1, 0.1])).collect();
                for (t, d) in r.times.iter().zip(&r.disp).skip(1) {
                    samples.push((0.18 + t, vec![0.1 + d[0], 0.1 + d[1]]));
                }
                Trial {
                    id: format!("t{i}"),
                    participant: i % 4,
                    goal: r.goal,
                    samples,
                    gaze: Vec::new(),
                }
            })
            .collect()
    }

    fn goals() -> Vec<Vec<f64>> {
        vec![vec![0.4, 0.1], vec![0.3, 0.3], vec![0.1, 0.4]]
    }

    #[test]
    fn held_out_reaches_are_named_and_nothing_is_said_before_the_onset() {
        let all = trials();
        let (train, held): (Vec<_>, Vec<_>) = all.into_iter().partition(|t| t.participant != 1);
        for prior in [Prior::Pooled, Prior::PerGoal] {
            let cfg = FbipConfig {
                primitive: PrimitiveConfig {
                    prior,
                    ..Default::default()
                },
                ..Default::default()
            };
            let mut p = FbipPredictor::train("fbip", 2, &train, cfg).unwrap();
            for t in &held {
                p.reset();
                let half = t.samples.len() / 2;
                for (k, (time, z)) in t.samples.iter().enumerate() {
                    p.observe(*time, z).unwrap();
                    if k < 10 {
                        assert!(p.predict(&goals()).is_none(), "prediction at rest");
                        assert!(p.forecast(0.1).is_none());
                    }
                    if k == half {
                        let pred = p.predict(&goals()).unwrap();
                        assert_eq!(pred.best(), t.goal, "{prior:?} {}: {pred:?}", t.id);
                        assert!((pred.goals.iter().sum::<f64>() - 1.0).abs() < 1e-9);
                    }
                }
                let end = p.predict(&goals()).unwrap().endpoint;
                let last = &t.samples.last().unwrap().1;
                assert!(
                    distance(&end, last) < 0.03,
                    "{prior:?}: {end:?} vs {last:?}"
                );
            }
        }
    }

    #[test]
    fn bad_observations_and_settings_are_named() {
        let mut p = FbipPredictor::train("fbip", 2, &trials(), FbipConfig::default()).unwrap();
        assert!(matches!(
            p.observe(0.0, &[1.0]),
            Err(PredictError::Dimension {
                expected: 2,
                got: 1
            })
        ));
        p.observe(0.5, &[0.0, 0.0]).unwrap();
        let e = p.observe(0.4, &[0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("does not follow"), "{e}");
        assert!(p.observe(0.6, &[f64::NAN, 0.0]).is_err());
        let e = FbipPredictor::train(
            "fbip",
            2,
            &trials(),
            FbipConfig {
                chunk: 0,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("fbip.chunk"), "{e}");
    }
}
