//! A trained intent predictor evaluated without libtorch.
//!
//! Contract: [`IntentNet::from_checkpoint`] reads the weights of an `intent` run's checkpoint
//! (the best validation weights, `best.*`, or the current ones, `model.*`, when no evaluation
//! kept any or the run yields its last epoch's, `keep_best = false`) for the shape its [`ModelConfig`] names, checking every tensor's shape and naming the
//! tensor otherwise. [`IntentNet::predict`] maps a window of `window` values to the next
//! `lookahead` (rad) with the same normalisation as training (relative to the newest sample,
//! divided by the run's scale) and the same forward pass as libtorch's networks:
//! - LSTM: PyTorch's cell (gates i, f, g, o from `weight_ih`/`weight_hh` and both biases),
//!   `layers` stacked, the last step's output through a ReLU dense layer and a dense layer;
//! - attention: the 1-wide samples embedded, an optional positional embedding, pre-norm encoder
//!   blocks (layer norm, eps 1e-5; multi-head scaled dot-product self-attention with a residual;
//!   a zero-padded 1-D convolution over time, ReLU, the kernel-1 convolution, with a residual), a
//!   final layer norm, the sequence flattened time-major, ReLU dense, dense.
//!
//! It computes in f32 as libtorch does; the sums may round differently (agreement to ~1e-5
//! relative, not bit for bit). The predictive telemanipulation policies use it in every build, so
//! the Python extension, which does not link libtorch, drives them too.

use std::path::Path;

use nalgebra::{DMatrix, DVector};

use super::config::{ModelConfig, ModelKind};
use crate::error::Error;
use crate::run::checkpoint::RawCheckpoint;

/// Where the weights come from.
struct Source<'a> {
    ck: &'a RawCheckpoint,
    path: &'a Path,
    prefix: &'a str,
}

impl Source<'_> {
    /// Tensor `name` (under the prefix) as f32 values of exactly `shape`.
    fn get(&self, name: &str, shape: &[usize]) -> Result<Vec<f32>, Error> {
        let full = format!("{}.{name}", self.prefix);
        let raw = self.ck.raw(self.path, &full)?;
        if raw.shape() != shape {
            return Err(Error::path(
                self.path,
                format!(
                    "tensor '{full}' has shape {:?}, expected {shape:?} (another model config?)",
                    raw.shape()
                ),
            ));
        }
        // Stored as f32; f64 -> f32 gives the values back exactly.
        let values = raw
            .to_f64()
            .map_err(|e| Error::path(self.path, format!("tensor '{full}': {e}")))?;
        Ok(values.into_iter().map(|v| v as f32).collect())
    }

    /// `y = W x + b` from tensors `weight` (`[out, inp]`) and `bias` (`[out]`).
    fn dense_of(&self, weight: &str, bias: &str, inp: usize, out: usize) -> Result<Dense, Error> {
        Ok(Dense {
            w: DMatrix::from_row_slice(out, inp, &self.get(weight, &[out, inp])?),
            b: DVector::from_vec(self.get(bias, &[out])?),
        })
    }

    fn dense(&self, name: &str, inp: usize, out: usize) -> Result<Dense, Error> {
        self.dense_of(&format!("{name}.weight"), &format!("{name}.bias"), inp, out)
    }

    fn norm(&self, name: &str, d: usize) -> Result<Norm, Error> {
        Ok(Norm {
            g: DVector::from_vec(self.get(&format!("{name}.weight"), &[d])?),
            b: DVector::from_vec(self.get(&format!("{name}.bias"), &[d])?),
        })
    }
}

/// `y = W x + b`.
struct Dense {
    w: DMatrix<f32>,
    b: DVector<f32>,
}

impl Dense {
    fn apply(&self, x: &DVector<f32>) -> DVector<f32> {
        &self.w * x + &self.b
    }
}

/// Layer normalisation over one token (PyTorch's default eps).
struct Norm {
    g: DVector<f32>,
    b: DVector<f32>,
}

impl Norm {
    fn apply(&self, x: &DVector<f32>) -> DVector<f32> {
        let n = x.len() as f32;
        let mean = x.sum() / n;
        let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / n;
        let inv = 1.0 / (var + 1e-5).sqrt();
        DVector::from_iterator(
            x.len(),
            x.iter()
                .zip(self.g.iter().zip(self.b.iter()))
                .map(|(v, (g, b))| (v - mean) * inv * g + b),
        )
    }
}

fn relu(mut x: DVector<f32>) -> DVector<f32> {
    x.apply(|v| *v = v.max(0.0));
    x
}

fn sigmoid(v: f32) -> f32 {
    1.0 / (1.0 + (-v).exp())
}

struct Lstm {
    /// Per layer: input and recurrent maps (each with its bias), 4 x hidden outputs.
    layers: Vec<(Dense, Dense)>,
    hidden: usize,
    dense1: Dense,
    dense2: Dense,
}

impl Lstm {
    fn forward(&self, x: &[f32]) -> DVector<f32> {
        let hdim = self.hidden;
        let mut seq: Vec<DVector<f32>> = x.iter().map(|v| DVector::from_element(1, *v)).collect();
        for (ih, hh) in &self.layers {
            let (mut h, mut c) = (DVector::zeros(hdim), DVector::<f32>::zeros(hdim));
            let mut out = Vec::with_capacity(seq.len());
            for xt in &seq {
                let g = ih.apply(xt) + hh.apply(&h);
                for k in 0..hdim {
                    let (i, f) = (sigmoid(g[k]), sigmoid(g[hdim + k]));
                    let (cand, o) = (g[2 * hdim + k].tanh(), sigmoid(g[3 * hdim + k]));
                    c[k] = f * c[k] + i * cand;
                    h[k] = o * c[k].tanh();
                }
                out.push(h.clone());
            }
            seq = out;
        }
        let last = seq.last().cloned().unwrap_or_else(|| DVector::zeros(hdim));
        self.dense2.apply(&relu(self.dense1.apply(&last)))
    }
}

struct Block {
    norm1: Norm,
    q: Dense,
    k: Dense,
    v: Dense,
    out: Dense,
    norm2: Norm,
    /// The first convolution per kernel tap: `ff x d` each.
    conv1: Vec<DMatrix<f32>>,
    conv1_b: DVector<f32>,
    conv2: Dense,
}

struct Attention {
    embed: Dense,
    position: Option<Vec<DVector<f32>>>,
    blocks: Vec<Block>,
    norm: Norm,
    dense1: Dense,
    dense2: Dense,
    heads: usize,
}

impl Attention {
    fn forward(&self, x: &[f32]) -> DVector<f32> {
        let mut h: Vec<DVector<f32>> = x
            .iter()
            .map(|v| self.embed.apply(&DVector::from_element(1, *v)))
            .collect();
        if let Some(p) = &self.position {
            for (ht, pt) in h.iter_mut().zip(p) {
                *ht += pt;
            }
        }
        let t_len = h.len();
        for b in &self.blocks {
            let n1: Vec<_> = h.iter().map(|t| b.norm1.apply(t)).collect();
            let (q, k, v): (Vec<_>, Vec<_>, Vec<_>) = (
                n1.iter().map(|t| b.q.apply(t)).collect(),
                n1.iter().map(|t| b.k.apply(t)).collect(),
                n1.iter().map(|t| b.v.apply(t)).collect(),
            );
            let d = q[0].len();
            let dk = d / self.heads;
            let scale = (dk as f32).sqrt();
            for t in 0..t_len {
                let mut y = DVector::<f32>::zeros(d);
                for head in 0..self.heads {
                    let r = head * dk..(head + 1) * dk;
                    let scores: Vec<f32> = (0..t_len)
                        .map(|s| r.clone().map(|i| q[t][i] * k[s][i]).sum::<f32>() / scale)
                        .collect();
                    let top = scores.iter().copied().fold(f32::NEG_INFINITY, f32::max);
                    let e: Vec<f32> = scores.iter().map(|s| (s - top).exp()).collect();
                    let total: f32 = e.iter().sum();
                    for (s, es) in e.iter().enumerate() {
                        let w = es / total;
                        for i in r.clone() {
                            y[i] += w * v[s][i];
                        }
                    }
                }
                h[t] += b.out.apply(&y);
            }
            let n2: Vec<_> = h.iter().map(|t| b.norm2.apply(t)).collect();
            let pad = b.conv1.len() / 2;
            for (t, ht) in h.iter_mut().enumerate() {
                let mut c = b.conv1_b.clone();
                for (j, w) in b.conv1.iter().enumerate() {
                    // Zero padding: taps outside the window add nothing.
                    if let Some(src) = (t + j).checked_sub(pad).filter(|s| *s < t_len) {
                        c += w * &n2[src];
                    }
                }
                *ht += b.conv2.apply(&relu(c));
            }
        }
        let flat: Vec<f32> = h
            .iter()
            .flat_map(|t| self.norm.apply(t).iter().copied().collect::<Vec<_>>())
            .collect();
        self.dense2
            .apply(&relu(self.dense1.apply(&DVector::from_vec(flat))))
    }
}

enum Net {
    Lstm(Lstm),
    Attention(Attention),
}

/// A trained intent predictor; see the module docs.
pub struct IntentNet {
    cfg: ModelConfig,
    scale: f64,
    net: Net,
}

impl std::fmt::Debug for IntentNet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "IntentNet({}, window {}, lookahead {})",
            self.cfg.kind.name(),
            self.cfg.window,
            self.cfg.lookahead
        )
    }
}

impl IntentNet {
    /// The network of shape `cfg` from checkpoint `ck` (read from `path`) with normalisation
    /// `scale`, the best validation weights where `keep_best` and the checkpoint has them; see
    /// the module docs.
    pub fn from_checkpoint(
        ck: &RawCheckpoint,
        path: &Path,
        cfg: &ModelConfig,
        scale: f64,
        keep_best: bool,
    ) -> Result<Self, Error> {
        cfg.validate()
            .map_err(|(f, m)| Error::bad(format!("learner.{f}"), m))?;
        if !(scale.is_finite() && scale > 0.0) {
            return Err(Error::path(
                path,
                format!("scale {scale}: expected a positive number"),
            ));
        }
        let prefix = if keep_best && ck.tensors.iter().any(|(n, _)| n.starts_with("best.")) {
            "best"
        } else {
            "model"
        };
        let src = Source { ck, path, prefix };
        let (w, m) = (cfg.window, cfg.lookahead);
        let net = match cfg.kind {
            ModelKind::Lstm => {
                let (hd, layers) = (cfg.lstm.hidden as usize, cfg.lstm.layers as usize);
                let layers = (0..layers)
                    .map(|l| {
                        let inp = if l == 0 { 1 } else { hd };
                        let read = |kind: &str, inp: usize| {
                            let (w, b) = (
                                format!("lstm.weight_{kind}_l{l}"),
                                format!("lstm.bias_{kind}_l{l}"),
                            );
                            src.dense_of(&w, &b, inp, 4 * hd)
                        };
                        Ok((read("ih", inp)?, read("hh", hd)?))
                    })
                    .collect::<Result<Vec<_>, Error>>()?;
                let dense = cfg.lstm.dense as usize;
                Net::Lstm(Lstm {
                    layers,
                    hidden: hd,
                    dense1: src.dense("dense1", hd, dense)?,
                    dense2: src.dense("dense2", dense, m)?,
                })
            }
            ModelKind::Attention => {
                let c = &cfg.attention;
                let (d, ff, kern) = (c.d_model as usize, c.ff as usize, c.kernel as usize);
                let blocks = (0..c.blocks)
                    .map(|i| {
                        let p = |n: &str| format!("block{i}.{n}");
                        let cw = src.get(&p("conv1.weight"), &[ff, d, kern])?;
                        let conv1 = (0..kern)
                            .map(|j| {
                                DMatrix::from_fn(ff, d, |o, ch| cw[o * d * kern + ch * kern + j])
                            })
                            .collect();
                        Ok(Block {
                            norm1: src.norm(&p("norm1"), d)?,
                            q: src.dense(&p("attention.q"), d, d)?,
                            k: src.dense(&p("attention.k"), d, d)?,
                            v: src.dense(&p("attention.v"), d, d)?,
                            out: src.dense(&p("attention.out"), d, d)?,
                            norm2: src.norm(&p("norm2"), d)?,
                            conv1,
                            conv1_b: DVector::from_vec(src.get(&p("conv1.bias"), &[ff])?),
                            conv2: src.dense(&p("conv2"), ff, d)?,
                        })
                    })
                    .collect::<Result<Vec<_>, Error>>()?;
                let position = if c.positional {
                    let v = src.get("position", &[w, d])?;
                    Some(v.chunks_exact(d).map(DVector::from_column_slice).collect())
                } else {
                    None
                };
                let hidden = c.hidden as usize;
                Net::Attention(Attention {
                    embed: src.dense("embed", 1, d)?,
                    position,
                    blocks,
                    norm: src.norm("norm", d)?,
                    dense1: src.dense("dense1", w * d, hidden)?,
                    dense2: src.dense("dense2", hidden, m)?,
                    heads: c.heads as usize,
                })
            }
        };
        Ok(Self {
            cfg: cfg.clone(),
            scale,
            net,
        })
    }

    /// The shape.
    pub fn config(&self) -> &ModelConfig {
        &self.cfg
    }

    /// The normalised network output for normalised inputs `x` (`window` values).
    pub fn forward(&self, x: &[f32]) -> Vec<f32> {
        match &self.net {
            Net::Lstm(n) => n.forward(x),
            Net::Attention(n) => n.forward(x),
        }
        .as_slice()
        .to_vec()
    }

    /// Absolute predictions (rad) of the next `lookahead` values after `window` (oldest first).
    pub fn predict(&self, window: &[f64]) -> Vec<f64> {
        let origin = self.cfg.origin(window);
        let x: Vec<f32> = window
            .iter()
            .map(|v| ((v - origin) / self.scale) as f32)
            .collect();
        self.forward(&x)
            .into_iter()
            .map(|d| origin + self.scale * f64::from(d))
            .collect()
    }
}
