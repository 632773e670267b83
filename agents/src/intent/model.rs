//! An intent predictor: either network, with the window normalisation both share.
//!
//! Contract: [`IntentModel`] predicts the next `lookahead` values of the robot-side intent
//! estimate from its last `window` values. Both networks see the window relative to its newest
//! sample, divided by a fixed `scale` (the RMS of the training targets' displacements), and
//! predict displacements from the newest sample in the same units, so a flat window predicts no
//! motion at initialisation and neither model has to learn the absolute angle (`relative =
//! false` feeds and predicts absolute angles instead, for the ablation). [`IntentModel::predict`]
//! returns absolute angles (rad). Weights live in one `VarStore`, initialised from libtorch's
//! generator seeded with `seed` (callers serialise access to that global generator); their names
//! and order are stable, so a checkpoint restores them exactly.

use tch::nn::{self, Module};
use tch::{Device, Kind, Tensor};

use super::attention::AttentionNet;
pub use super::config::{ModelConfig, ModelKind};
use super::lstm::LstmNet;

/// A predictor and its normalisation; see the module docs.
#[derive(Debug)]
pub struct IntentModel {
    cfg: ModelConfig,
    scale: f64,
    vs: nn::VarStore,
    net: Box<dyn Module>,
}

impl IntentModel {
    /// A fresh network of shape `cfg` with normalisation `scale` (rad), weights from `seed`.
    pub fn new(cfg: &ModelConfig, scale: f64, seed: i64) -> Result<Self, (String, String)> {
        cfg.validate()?;
        if !(scale.is_finite() && scale > 0.0) {
            return Err((
                "scale".into(),
                format!("{scale}: expected a positive number"),
            ));
        }
        tch::manual_seed(seed);
        let vs = nn::VarStore::new(Device::Cpu);
        let root = vs.root();
        let (w, m) = (cfg.window as i64, cfg.lookahead as i64);
        let net: Box<dyn Module> = match cfg.kind {
            ModelKind::Attention => Box::new(AttentionNet::new(&root, &cfg.attention, w, m)),
            ModelKind::Lstm => Box::new(LstmNet::new(&root, &cfg.lstm, m)),
        };
        Ok(Self {
            cfg: cfg.clone(),
            scale,
            vs,
            net,
        })
    }

    /// The shape.
    pub fn config(&self) -> &ModelConfig {
        &self.cfg
    }

    /// The normalisation scale (rad).
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Trainable parameters, in creation order.
    pub fn parameters(&self) -> Vec<Tensor> {
        self.vs.trainable_variables()
    }

    /// Number of trainable scalars.
    pub fn parameter_count(&self) -> i64 {
        self.parameters().iter().map(|p| p.numel() as i64).sum()
    }

    /// The origin of a window's normalised values: its newest sample, or 0 when not relative.
    pub fn origin(&self, window: &[f64]) -> f64 {
        self.cfg.origin(window)
    }

    /// Normalised network inputs `[n, window]` for `n` windows (flattened, oldest first), and
    /// each window's origin ([`IntentModel::origin`]).
    pub fn inputs(&self, windows: &[f64]) -> (Tensor, Vec<f64>) {
        let w = self.cfg.window;
        let n = windows.len() / w;
        let mut x = Vec::with_capacity(n * w);
        let mut last = Vec::with_capacity(n);
        for win in windows.chunks_exact(w) {
            let l = self.origin(win);
            last.push(l);
            x.extend(win.iter().map(|v| ((v - l) / self.scale) as f32));
        }
        (Tensor::from_slice(&x).view([n as i64, w as i64]), last)
    }

    /// Normalised targets `[n, lookahead]` of `n` target rows given each window's origin.
    pub fn targets(&self, targets: &[f64], last: &[f64]) -> Tensor {
        let m = self.cfg.lookahead;
        let y: Vec<f32> = targets
            .chunks_exact(m)
            .zip(last)
            .flat_map(|(row, l)| row.iter().map(move |v| ((v - l) / self.scale) as f32))
            .collect();
        Tensor::from_slice(&y).view([last.len() as i64, m as i64])
    }

    /// The network on normalised inputs.
    pub fn forward(&self, x: &Tensor) -> Tensor {
        self.net.forward(x)
    }

    /// Absolute predictions (rad), `lookahead` per window, for `n` windows (flattened).
    pub fn predict_batch(&self, windows: &[f64]) -> Vec<f64> {
        let (x, last) = self.inputs(windows);
        let y = tch::no_grad(|| self.forward(&x)).to_kind(Kind::Double);
        let y: Vec<f64> = Vec::try_from(y.flatten(0, -1)).expect("a double tensor");
        let m = self.cfg.lookahead;
        y.chunks_exact(m)
            .zip(&last)
            .flat_map(|(row, l)| row.iter().map(move |d| l + self.scale * d))
            .collect()
    }

    /// Absolute predictions (rad) of the next `lookahead` values after one window.
    pub fn predict(&self, window: &[f64]) -> Vec<f64> {
        self.predict_batch(window)
    }

    /// The weights by name, sorted.
    pub fn weights(&self) -> Vec<(String, Tensor)> {
        let mut v: Vec<(String, Tensor)> = self.vs.variables().into_iter().collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    /// Copies weights in by name; every weight must be present with its shape.
    pub fn load_weights(&mut self, get: &dyn Fn(&str) -> Option<Tensor>) -> Result<(), String> {
        let vars = self.vs.variables();
        tch::no_grad(|| {
            for (name, mut v) in vars {
                let t = get(&name).ok_or_else(|| format!("no weight '{name}'"))?;
                if t.size() != v.size() {
                    return Err(format!(
                        "weight '{name}' has shape {:?}, expected {:?}",
                        t.size(),
                        v.size()
                    ));
                }
                v.copy_(&t.to_kind(v.kind()));
            }
            Ok(())
        })
    }
}
