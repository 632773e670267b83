//! BIP as a goal and trajectory predictor for the reach and walk benchmarks.
//!
//! Contract: [`BipPredictor::train`] learns a primitive of the position's dimensions (all
//! observed) from the training trials, each from its detected onset (the position has moved
//! `onset_distance` from its first sample) to its last sample (reaches end just before contact,
//! walks at the destination). At run time the same onset detector starts an EKF
//! ([`crate::bip::BipEkf`], chunked updates of `filter.chunk` samples); before the onset and
//! before `min_observations` samples there is no prediction. The prediction's endpoint is the
//! primitive's position at phase 1 under the posterior weights, its goal distribution the
//! Gaussian scoring of that endpoint ([`crate::predict::score_goals`], scale `goal_scale`); the forecast
//! at horizon h is the position at phase min(1, p + v h).

use nalgebra::DVector;

use crate::bip::{BasisConfig, BipEkf, Demo, FilterConfig, PhaseFilter, Primitive, Sample};
use crate::eval::presets::Benchmark;
use crate::predict::{GoalScoring, PredictError, Prediction, Predictor, distance, score_goals};
use crate::trial::Trial;

/// Settings of the BIP predictor.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BipPredictorConfig {
    /// Basis functions of phase.
    pub basis: BasisConfig,
    /// The filter.
    pub filter: FilterConfig,
    /// Movement from the first sample that marks the onset (m).
    pub onset_distance: f64,
    /// Samples after the onset before predicting.
    pub min_observations: usize,
    /// Goal scoring scale (m).
    pub goal_scale: f64,
}

impl Default for BipPredictorConfig {
    fn default() -> Self {
        Self {
            basis: BasisConfig::default(),
            filter: FilterConfig::default(),
            onset_distance: 0.01,
            min_observations: 3,
            goal_scale: 0.04,
        }
    }
}

/// The predictor.
#[derive(Debug, Clone)]
pub struct BipPredictor {
    cfg: BipPredictorConfig,
    ekf: BipEkf,
    first: Option<Vec<f64>>,
    started: bool,
    seen: usize,
    chunk: Vec<Sample>,
    last: Option<Vec<f64>>,
}

fn bad(e: crate::bip::BipError) -> PredictError {
    PredictError::Bad(e.to_string())
}

impl BipPredictor {
    /// Learns the primitive from `train` (`dim`-dimensional positions).
    pub fn train(
        dim: usize,
        train: &[Trial],
        cfg: BipPredictorConfig,
    ) -> Result<Self, PredictError> {
        let mut demos = Vec::new();
        for t in train {
            let Some(first) = t.samples.first() else {
                continue;
            };
            let Some(k) = t
                .samples
                .iter()
                .position(|(_, z)| distance(z, &first.1) > cfg.onset_distance)
            else {
                continue;
            };
            let mut d = Demo {
                times: Vec::new(),
                values: Vec::new(),
            };
            for (time, z) in &t.samples[k..] {
                if d.times.last().is_none_or(|l| time > l) {
                    d.times.push(*time);
                    d.values.push(z.clone());
                }
            }
            if d.times.len() >= 3 {
                demos.push(d);
            }
        }
        let prim = Primitive::fit(
            &demos,
            (0..dim).map(|i| format!("x{i}")).collect(),
            (0..dim).collect(),
            &cfg.basis,
            &cfg.filter,
        )
        .map_err(bad)?;
        let ekf = BipEkf::new(prim, cfg.filter).map_err(bad)?;
        Ok(Self {
            cfg,
            ekf,
            first: None,
            started: false,
            seen: 0,
            chunk: Vec::new(),
            last: None,
        })
    }

    fn weights(&self) -> DVector<f64> {
        self.ekf.weights()
    }
}

impl Predictor for BipPredictor {
    fn name(&self) -> &str {
        "bip"
    }

    fn reset(&mut self) {
        self.ekf.reset(0.0);
        self.first = None;
        self.started = false;
        self.seen = 0;
        self.chunk.clear();
        self.last = None;
    }

    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError> {
        let dim = self.ekf.primitive().dofs.len();
        if z.len() != dim {
            return Err(PredictError::Dimension {
                expected: dim,
                got: z.len(),
            });
        }
        if !t.is_finite() || z.iter().any(|v| !v.is_finite()) {
            return Err(PredictError::Bad(format!("t {t}, z {z:?}")));
        }
        self.last = Some(z.to_vec());
        let first = self.first.get_or_insert_with(|| z.to_vec());
        if !self.started && distance(z, first) > self.cfg.onset_distance {
            self.started = true;
            self.ekf.reset(t);
        }
        if self.started {
            self.seen += 1;
            self.chunk.push(Sample { t, y: z.to_vec() });
            if self.chunk.len() >= self.cfg.filter.chunk || self.seen == self.cfg.min_observations {
                let c = std::mem::take(&mut self.chunk);
                self.ekf.update(&c).map_err(bad)?;
            } else {
                self.ekf.advance(t);
            }
        }
        Ok(())
    }

    fn predict(&self, goals: &[Vec<f64>]) -> Option<Prediction> {
        if !self.started || self.seen < self.cfg.min_observations {
            return None;
        }
        let endpoint = self.ekf.primitive().values(&self.weights(), 1.0);
        let from = self.last.clone().unwrap_or_else(|| endpoint.clone());
        Some(Prediction {
            goals: score_goals(
                GoalScoring::Endpoint,
                &from,
                &endpoint,
                goals,
                self.cfg.goal_scale,
            ),
            endpoint,
        })
    }

    fn forecast(&self, h: f64) -> Option<Vec<f64>> {
        if !self.started || self.seen < self.cfg.min_observations {
            return None;
        }
        let (p, v) = self.ekf.phase();
        Some(
            self.ekf
                .primitive()
                .values(&self.weights(), (p + v * h).clamp(0.0, 1.0)),
        )
    }
}

impl BipPredictorConfig {
    /// The predictor's settings on `task`: on walks the onset after 10 cm and destinations
    /// scored at a 0.5 m scale (a walk's metres against a reach's centimetres).
    pub fn for_benchmark(task: Benchmark) -> Self {
        match task {
            Benchmark::Walk => Self {
                onset_distance: 0.1,
                goal_scale: 0.5,
                ..Default::default()
            },
            Benchmark::Reach => Self::default(),
        }
    }
}

#[cfg(feature = "torch")]
/// BIP's part in `eval-predictors`: a primitive of the position learned from the evaluation's
/// training half (no run folder: the bip runs learn handovers, not reaches).
pub const SOURCE: crate::eval::source::PredictorSource = crate::eval::source::PredictorSource {
    benchmarks: &[Benchmark::Reach, Benchmark::Walk],
    loads_runs: false,
    build: |input, _run| {
        let cfg = BipPredictorConfig::for_benchmark(input.benchmark);
        let p = BipPredictor::train(input.dim(), &input.split.train, cfg.clone())?;
        Ok(crate::eval::source::Contribution {
            predictors: vec![Box::new(p)],
            settings: Some(crate::eval::source::settings("bip", &cfg)?),
            note: String::new(),
            about: "",
        })
    },
};
