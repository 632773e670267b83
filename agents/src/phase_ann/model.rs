//! The ANN phase detector ([target-pred]'s baseline): a small network that says, from the angle,
//! speed and acceleration of the latest movement step, whether a movement is in its homing
//! (final) phase; when it is, the prediction is the nearest goal in the direction of movement.
//!
//! Contract: [`PhaseAnn::train`] fits a tanh MLP (3 -> 16 -> 16 -> 1, sigmoid output, binary
//! cross-entropy, full-batch Adam, [`crate::nn::adam`]) on training trials, labelling each sample homing when the path already
//! travelled is at least `homing_fraction` of the trial's whole path length (`homing_by =
//! "arc"`, the paper's) or the distance from the start that share of the start-to-end distance
//! (`"displacement"`); features come from the latest sample and those `span` and `2 span`
//! before it (1: consecutive samples) and are standardised with the training statistics. Before the detector fires the method makes no
//! prediction (availability < 1). "In the direction of movement": among goals within
//! `cone_deg` of the current heading, the nearest; the distribution puts `confidence` on it and
//! spreads the rest evenly. Training is seeded (`tch::manual_seed`) and single-threaded.

use tch::nn;
use tch::{Device, Tensor};

use crate::eval::presets::Benchmark;
use crate::nn::adam::{Adam, AdamConfig};
use crate::nn::mlp::Mlp;
use crate::predict::{PredictError, Prediction, Predictor, check_obs, distance};
use crate::trial::Trial;

/// Settings of [`PhaseAnn`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhaseAnnConfig {
    /// Share of the path after which a sample counts as homing.
    pub homing_fraction: f64,
    /// How that share is measured on a training trial: along the path (`arc`, the paper's) or
    /// as the straight-line distance from the start over the start-to-end distance
    /// (`displacement`), which a noisy detector's jitter and gross errors do not inflate.
    pub homing_by: Progress,
    /// Samples between the three points the step features (and the heading) are taken from:
    /// 1 uses consecutive samples (the paper's 60 Hz keypoints); more averages a noisy
    /// detector's jitter out of the speed, acceleration and turn.
    pub span: usize,
    /// Hidden width.
    pub hidden: i64,
    /// Training epochs (full batch).
    pub epochs: usize,
    /// Adam learning rate.
    pub lr: f64,
    /// Detector threshold on p(homing).
    pub threshold: f64,
    /// Half-angle of the direction cone (degrees).
    pub cone_deg: f64,
    /// Probability put on the chosen goal.
    pub confidence: f64,
    /// Seed of the weights.
    pub seed: i64,
}

impl Default for PhaseAnnConfig {
    fn default() -> Self {
        Self {
            homing_fraction: 0.75,
            homing_by: Progress::Arc,
            span: 1,
            hidden: 16,
            epochs: 400,
            lr: 1e-2,
            threshold: 0.5,
            cone_deg: 30.0,
            confidence: 0.9,
            seed: 0,
        }
    }
}

/// How a training trial's progress is measured for the homing labels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Progress {
    /// Path length travelled over the whole path length.
    Arc,
    /// Distance from the start over the distance from start to end.
    Displacement,
}

/// The trained detector and its online state.
#[derive(Debug)]
pub struct PhaseAnn {
    cfg: PhaseAnnConfig,
    dim: usize,
    vs: nn::VarStore,
    net: Mlp,
    mean: [f64; 3],
    sd: [f64; 3],
    hist: Vec<(f64, Vec<f64>)>,
    homing: bool,
}

/// Angle change (rad), speed and acceleration of the step ending at the last sample, from the
/// samples `span`, `2 span` before it.
fn step_features(s: &[(f64, Vec<f64>)], span: usize) -> Option<[f64; 3]> {
    let n = s.len();
    let span = span.max(1);
    if n < 2 * span + 1 {
        return None;
    }
    let (a, b, c) = (&s[n - 1 - 2 * span], &s[n - 1 - span], &s[n - 1]);
    let d1: Vec<f64> = b.1.iter().zip(&a.1).map(|(x, y)| x - y).collect();
    let d2: Vec<f64> = c.1.iter().zip(&b.1).map(|(x, y)| x - y).collect();
    let n1 = d1.iter().map(|v| v * v).sum::<f64>().sqrt();
    let n2 = d2.iter().map(|v| v * v).sum::<f64>().sqrt();
    let (v1, v2) = (n1 / (b.0 - a.0), n2 / (c.0 - b.0));
    let cos = if n1 * n2 > 0.0 {
        d1.iter().zip(&d2).map(|(x, y)| x * y).sum::<f64>() / (n1 * n2)
    } else {
        1.0
    };
    Some([cos.clamp(-1.0, 1.0).acos(), v2, (v2 - v1) / (c.0 - b.0)])
}

/// The detector's training set: standardised features, labels and the standardisation.
#[derive(Debug)]
pub struct PhaseData {
    /// Features, `[n, 3]`.
    pub x: Tensor,
    /// Labels (1 homing), `[n, 1]`.
    pub y: Tensor,
    /// Feature means.
    pub mean: [f64; 3],
    /// Feature standard deviations.
    pub sd: [f64; 3],
}

/// Step features and homing labels of every step of `trials`.
fn raw_features(trials: &[Trial], cfg: &PhaseAnnConfig) -> (Vec<[f64; 3]>, Vec<f64>) {
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    for t in trials {
        let s = &t.samples;
        // Each sample's progress: path length so far, or distance from the start.
        let so_far: Vec<f64> = match cfg.homing_by {
            Progress::Arc => std::iter::once(0.0)
                .chain(s.windows(2).scan(0.0, |arc, w| {
                    *arc += distance(&w[1].1, &w[0].1);
                    Some(*arc)
                }))
                .collect(),
            Progress::Displacement => s.iter().map(|(_, z)| distance(z, &s[0].1)).collect(),
        };
        let total = so_far.last().copied().unwrap_or(0.0).max(1e-9);
        let progress: Vec<f64> = so_far.iter().map(|d| d / total).collect();
        for k in 3..=s.len() {
            if let Some(f) = step_features(&s[..k], cfg.span) {
                xs.push(f);
                ys.push(f64::from(u8::from(progress[k - 1] >= cfg.homing_fraction)));
            }
        }
    }
    (xs, ys)
}

impl PhaseData {
    /// Features and labels of every step of `trials`, standardised with their own statistics.
    pub fn new(trials: &[Trial], cfg: &PhaseAnnConfig) -> Result<Self, PredictError> {
        let (xs, ys) = raw_features(trials, cfg);
        if xs.is_empty() {
            return Err(PredictError::Bad(
                "no training samples for the phase detector".into(),
            ));
        }
        let n = xs.len() as f64;
        let mut mean = [0.0; 3];
        let mut sd = [0.0; 3];
        for j in 0..3 {
            mean[j] = xs.iter().map(|x| x[j]).sum::<f64>() / n;
            sd[j] = (xs.iter().map(|x| (x[j] - mean[j]).powi(2)).sum::<f64>() / n)
                .sqrt()
                .max(1e-9);
        }
        Ok(Self::from_features(&xs, &ys, mean, sd))
    }

    /// Features and labels of `trials` standardised with the given statistics (validation
    /// data takes the training set's).
    pub fn standardised(
        trials: &[Trial],
        cfg: &PhaseAnnConfig,
        mean: [f64; 3],
        sd: [f64; 3],
    ) -> Result<Self, PredictError> {
        let (xs, ys) = raw_features(trials, cfg);
        if xs.is_empty() {
            return Err(PredictError::Bad(
                "no samples for the phase detector".into(),
            ));
        }
        Ok(Self::from_features(&xs, &ys, mean, sd))
    }

    fn from_features(xs: &[[f64; 3]], ys: &[f64], mean: [f64; 3], sd: [f64; 3]) -> Self {
        let flat: Vec<f32> = xs
            .iter()
            .flat_map(|x| (0..3).map(move |j| ((x[j] - mean[j]) / sd[j]) as f32))
            .collect();
        let x = Tensor::from_slice(&flat).reshape([xs.len() as i64, 3]);
        let y = Tensor::from_slice(&ys.iter().map(|v| *v as f32).collect::<Vec<f32>>())
            .reshape([ys.len() as i64, 1]);
        Self { x, y, mean, sd }
    }
}

impl PhaseAnn {
    /// An untrained detector (weights from `cfg.seed`) with the given standardisation.
    pub fn init(dim: usize, cfg: PhaseAnnConfig, mean: [f64; 3], sd: [f64; 3]) -> Self {
        tch::manual_seed(cfg.seed);
        let vs = nn::VarStore::new(Device::Cpu);
        let net = Mlp::new(&vs.root(), &[3, cfg.hidden, cfg.hidden, 1]);
        Self {
            cfg,
            dim,
            vs,
            net,
            mean,
            sd,
            hist: Vec::new(),
            homing: false,
        }
    }

    /// Trains the detector on `trials` (positions of dimension `dim`): `cfg.epochs` full-batch
    /// Adam steps.
    pub fn train(dim: usize, trials: &[Trial], cfg: PhaseAnnConfig) -> Result<Self, PredictError> {
        cfg.check("phase_ann.")
            .map_err(|e| PredictError::Config(e.to_string()))?;
        let data = PhaseData::new(trials, &cfg)?;
        let model = Self::init(dim, cfg, data.mean, data.sd);
        let params = model.parameters();
        let mut opt = Adam::new(&params, model.adam_config());
        for _ in 0..model.cfg.epochs {
            model.fit_step(&data, &params, &mut opt);
        }
        Ok(model)
    }

    /// The optimiser settings of the detector's training.
    pub fn adam_config(&self) -> AdamConfig {
        AdamConfig {
            lr: self.cfg.lr,
            ..Default::default()
        }
    }

    /// The trainable parameters, in creation order.
    pub fn parameters(&self) -> Vec<Tensor> {
        self.vs.trainable_variables()
    }

    /// Named weights (`l0.weight`, ...), sorted by name.
    pub fn weights(&self) -> Vec<(String, Tensor)> {
        let mut v: Vec<_> = self.vs.variables().into_iter().collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    /// Copies in weights saved by [`PhaseAnn::weights`]; names what is missing or misshapen.
    pub fn load_weights(&mut self, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String> {
        for (name, mut dst) in self.vs.variables() {
            let t = get(&name).ok_or_else(|| format!("no weight '{name}'"))?;
            if t.size() != dst.size() || t.kind() != dst.kind() {
                return Err(format!(
                    "weight '{name}' is {:?} {:?}, expected {:?} {:?}",
                    t.kind(),
                    t.size(),
                    dst.kind(),
                    dst.size()
                ));
            }
            tch::no_grad(|| dst.copy_(&t));
        }
        Ok(())
    }

    /// Settings.
    pub fn config(&self) -> &PhaseAnnConfig {
        &self.cfg
    }

    /// Position dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Feature standardisation (means, standard deviations).
    pub fn standardisation(&self) -> ([f64; 3], [f64; 3]) {
        (self.mean, self.sd)
    }

    /// Binary cross-entropy on standardised features `x` and labels `y`.
    pub fn loss(&self, x: &Tensor, y: &Tensor) -> Tensor {
        self.net
            .forward(x)
            .binary_cross_entropy_with_logits::<Tensor>(y, None, None, tch::Reduction::Mean)
    }

    /// Share of samples whose homing label the detector gets right at its threshold.
    pub fn accuracy(&self, x: &Tensor, y: &Tensor) -> f64 {
        tch::no_grad(|| {
            let pred = self.net.forward(x).sigmoid().ge(self.cfg.threshold);
            pred.eq_tensor(&y.ge(0.5))
                .to_kind(tch::Kind::Float)
                .mean(tch::Kind::Float)
                .double_value(&[])
        })
    }

    /// One full-batch training step; returns the loss before it.
    pub fn fit_step(&self, data: &PhaseData, params: &[Tensor], opt: &mut Adam) -> f64 {
        let loss = self.loss(&data.x, &data.y);
        opt.backward_step(params, &loss);
        loss.double_value(&[])
    }

    /// Probability that the latest step is in the homing phase.
    pub fn p_homing(&self) -> Option<f64> {
        let f = step_features(&self.hist, self.cfg.span)?;
        let z: Vec<f32> = (0..3)
            .map(|j| ((f[j] - self.mean[j]) / self.sd[j]) as f32)
            .collect();
        let out = tch::no_grad(|| {
            self.net
                .forward(&Tensor::from_slice(&z).reshape([1, 3]))
                .sigmoid()
        });
        Some(out.double_value(&[0, 0]))
    }
}

impl Predictor for PhaseAnn {
    fn name(&self) -> &str {
        "phase-ann"
    }

    fn reset(&mut self) {
        self.hist.clear();
        self.homing = false;
    }

    fn observe(&mut self, t: f64, z: &[f64]) -> Result<(), PredictError> {
        check_obs(self.dim, self.hist.last().map(|h| h.0), t, z)?;
        self.hist.push((t, z.to_vec()));
        // Once homing, a reach stays homing.
        if !self.homing {
            self.homing = self.p_homing().is_some_and(|p| p >= self.cfg.threshold);
        }
        Ok(())
    }

    fn predict(&self, goals: &[Vec<f64>]) -> Option<Prediction> {
        let n = self.hist.len();
        let span = self.cfg.span.max(1).min(n.saturating_sub(1));
        if !self.homing || goals.is_empty() || n < 2 {
            return None;
        }
        let (b, c) = (&self.hist[n - 1 - span].1, &self.hist[n - 1].1);
        let heading: Vec<f64> = c.iter().zip(b).map(|(x, y)| x - y).collect();
        let hn = heading.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-12);
        let cone = self.cfg.cone_deg.to_radians().cos();
        let scored: Vec<(usize, f64, f64)> = goals
            .iter()
            .enumerate()
            .map(|(i, g)| {
                let to: Vec<f64> = g.iter().zip(c).map(|(x, y)| x - y).collect();
                let d = to.iter().map(|v| v * v).sum::<f64>().sqrt();
                let cos = if d > 0.0 {
                    to.iter().zip(&heading).map(|(x, y)| x * y).sum::<f64>() / (d * hn)
                } else {
                    1.0
                };
                (i, d, cos)
            })
            .collect();
        let in_cone = scored
            .iter()
            .filter(|s| s.2 >= cone)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let best = in_cone
            .or_else(|| scored.iter().max_by(|a, b| a.2.total_cmp(&b.2)))?
            .0;
        let k = goals.len() as f64;
        let rest = if goals.len() > 1 {
            (1.0 - self.cfg.confidence) / (k - 1.0)
        } else {
            0.0
        };
        let probs = (0..goals.len())
            .map(|i| {
                if i == best {
                    if goals.len() > 1 {
                        self.cfg.confidence
                    } else {
                        1.0
                    }
                } else {
                    rest
                }
            })
            .collect();
        Some(Prediction {
            endpoint: goals[best].clone(),
            goals: probs,
        })
    }

    fn forecast(&self, h: f64) -> Option<Vec<f64>> {
        // The detector forecasts a straight continuation of the latest step.
        let n = self.hist.len();
        if n < 2 {
            return None;
        }
        let (a, b) = (&self.hist[n - 2], &self.hist[n - 1]);
        let dt = b.0 - a.0;
        Some(
            b.1.iter()
                .zip(&a.1)
                .map(|(x, y)| x + (x - y) / dt * h)
                .collect(),
        )
    }
}

impl PhaseAnnConfig {
    /// Every field in its range, or an error naming the first that is not (`prefix` + field).
    pub fn check(&self, prefix: &str) -> Result<(), crate::error::Error> {
        use crate::error::{RATE_RANGE, WIDTH_RANGE, check_fields, rate_ok, width_ok};
        let unit = |x: f64| x > 0.0 && x < 1.0;
        check_fields(
            prefix,
            &[
                ("homing_fraction", unit(self.homing_fraction), "in (0, 1)"),
                ("span", (1..=1000).contains(&self.span), "in 1..=1000"),
                ("hidden", width_ok(self.hidden), WIDTH_RANGE),
                (
                    "epochs",
                    (1..=1_000_000).contains(&self.epochs),
                    "in 1..=1000000",
                ),
                ("lr", rate_ok(self.lr), RATE_RANGE),
                ("threshold", unit(self.threshold), "in (0, 1)"),
                (
                    "cone_deg",
                    self.cone_deg > 0.0 && self.cone_deg <= 180.0,
                    "in (0, 180]",
                ),
                (
                    "confidence",
                    self.confidence > 0.0 && self.confidence <= 1.0,
                    "in (0, 1]",
                ),
            ],
        )
    }
}

impl PhaseAnnConfig {
    /// The detector's settings on `task`, seeded by `seed`. On walks a person detector's jitter
    /// at 7.5 Hz and its gross errors drown consecutive-sample features and arc-length labels:
    /// features over samples 10 apart (1.3 s) and homing labels by displacement
    /// (`reports/2026-12-01-walking-predictors.md`).
    pub fn for_benchmark(task: Benchmark, seed: u64) -> Self {
        Self::for_data(task, false, seed)
    }

    /// [`Self::for_benchmark`] for data whose reaches are a 3-D pose detector's wrist
    /// (`detections`): its 13 mm jitter and gross errors drown the paper's consecutive-sample
    /// features at 30 Hz as a person detector's do on walks, so features over samples 5 apart
    /// (167 ms) and labels by displacement (`reports/2026-12-24-phase-ann-detector.md`; chosen
    /// on a study dataset of seed 111, no evaluation seed).
    pub fn for_data(task: Benchmark, detections: bool, seed: u64) -> Self {
        match (task, detections) {
            (Benchmark::Walk, _) => Self {
                seed: seed as i64,
                homing_by: Progress::Displacement,
                span: 10,
                ..Default::default()
            },
            (Benchmark::Reach, true) => Self {
                seed: seed as i64,
                homing_by: Progress::Displacement,
                span: 5,
                ..Default::default()
            },
            (Benchmark::Reach, false) => Self {
                seed: seed as i64,
                ..Default::default()
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight walk along x at 0.6 m/s, 7.5 Hz, with `lateral(i)` added to y.
    fn walk(n: usize, lateral: impl Fn(usize) -> f64) -> Vec<(f64, Vec<f64>)> {
        (0..n)
            .map(|i| {
                let t = i as f64 / 7.5;
                (t, vec![0.6 * t, lateral(i)])
            })
            .collect()
    }

    #[test]
    fn features_over_a_span_average_the_detectors_jitter_out() {
        // 4 cm of jitter alternating side to side, as a detector's at 7.5 Hz can be.
        let s = walk(20, |i| if i % 2 == 0 { 0.04 } else { -0.04 });
        let [turn1, speed1, _] = step_features(&s, 1).unwrap();
        let [turn5, speed5, _] = step_features(&s, 5).unwrap();
        assert!(
            turn1 > 1.0 && (speed1 - 0.6).abs() > 0.2,
            "span 1: {turn1} rad, {speed1} m/s"
        );
        assert!(
            turn5 < 0.5 && (speed5 - 0.6).abs() < 0.05,
            "span 5: {turn5} rad, {speed5} m/s"
        );
        // Too few samples for the span: no features.
        assert_eq!(step_features(&s[..10], 5), None);
    }

    #[test]
    fn displacement_labels_ignore_a_gross_error_that_arc_labels_count() {
        let trial = |samples| Trial {
            id: "w".into(),
            participant: 0,
            goal: 0,
            samples,
            gaze: Vec::new(),
        };
        let clean = [trial(walk(40, |_| 0.0))];
        // One detection 1 m to the side (a gross error) a quarter of the way.
        let gross = [trial(walk(40, |i| if i == 10 { 1.0 } else { 0.0 }))];
        let labels = |trials: &[Trial], homing_by| {
            let cfg = PhaseAnnConfig {
                homing_by,
                ..Default::default()
            };
            raw_features(trials, &cfg).1
        };
        let truth = labels(&clean, Progress::Displacement);
        assert_eq!(truth, labels(&clean, Progress::Arc));
        assert_eq!(labels(&gross, Progress::Displacement), truth);
        let arc = labels(&gross, Progress::Arc);
        let count = |l: &[f64]| l.iter().filter(|y| **y > 0.5).count();
        // The 2 m the error adds to the path count as progress: homing labelled from 60 %
        // of the walk on.
        assert!(
            count(&arc) > count(&truth) + 5,
            "arc {} vs {}",
            count(&arc),
            count(&truth)
        );
    }
}
