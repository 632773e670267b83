//! The deterministic action of a trained Gaussian MLP policy, evaluated without libtorch.
//!
//! Contract: [`MlpMean::from_checkpoint`] reads the mean network of an on-policy checkpoint
//! (`net.pi.l0.weight`, `net.pi.l0.bias`, `net.pi.l1.*`, ... as `rl::actor_critic` names
//! them: `[out, in]` f32 weights, tanh after every layer but the last) and checks that the
//! layers chain from `obs` inputs to `act` outputs, naming the tensor and both shapes otherwise.
//! [`MlpMean::mean`] is the network's output for one normalised observation, in f32 as libtorch
//! computes it (the sums may round differently: agreement is to ~1e-6, not bit for bit). This is
//! what deployment needs: the Python extension evaluates a PPO/TRPO run's policy through it
//! without linking libtorch, and `eval-controllers --policy` uses the same code.
//! [`env_actions`] clips and scales (a run's `action_scale`) raw outputs into the env's
//! actions, for training and deployment alike.

use std::path::Path;

use nalgebra::{DMatrix, DVector};

use crate::error::Error;
use crate::run::checkpoint::RawCheckpoint;

/// The mean network of a Gaussian MLP policy.
#[derive(Debug, Clone)]
pub struct MlpMean {
    layers: Vec<(DMatrix<f32>, DVector<f32>)>,
}

impl MlpMean {
    /// Reads the layers under `prefix` (`net.pi`) of checkpoint `ck` (read from `path`) for
    /// `obs` inputs and `act` outputs; see the module docs.
    pub fn from_checkpoint(
        ck: &RawCheckpoint,
        path: &Path,
        prefix: &str,
        obs: usize,
        act: usize,
    ) -> Result<Self, Error> {
        let mut layers = Vec::new();
        let mut width = obs;
        while ck
            .tensors
            .iter()
            .any(|(n, _)| *n == format!("{prefix}.l{}.weight", layers.len()))
        {
            let name = format!("{prefix}.l{}", layers.len());
            let w = ck.raw(path, &format!("{name}.weight"))?;
            let b = ck.raw(path, &format!("{name}.bias"))?;
            let (out, inp) = match *w.shape() {
                [o, i] => (o, i),
                _ => {
                    return Err(Error::path(
                        path,
                        format!(
                            "{name}.weight has shape {:?}, expected [out, in]",
                            w.shape()
                        ),
                    ));
                }
            };
            if inp != width || b.shape() != [out] {
                return Err(Error::path(
                    path,
                    format!(
                        "{name} has weight {:?} and bias {:?}, expected [_, {width}] and [out] (another task or network size?)",
                        w.shape(),
                        b.shape()
                    ),
                ));
            }
            let f32s = |name: &str| -> Result<Vec<f32>, Error> {
                // The weights are stored as f32; f64 -> f32 gives them back exactly.
                Ok(ck.f64s(path, name)?.into_iter().map(|v| v as f32).collect())
            };
            let wm = DMatrix::from_row_slice(out, inp, &f32s(&format!("{name}.weight"))?);
            let bv = DVector::from_vec(f32s(&format!("{name}.bias"))?);
            layers.push((wm, bv));
            width = out;
        }
        if layers.is_empty() {
            return Err(Error::path(
                path,
                format!("has no tensor '{prefix}.l0.weight': not an on-policy checkpoint"),
            ));
        }
        if width != act {
            return Err(Error::path(
                path,
                format!(
                    "its policy has {width} outputs, the env {act} actions (another task or action mode?)"
                ),
            ));
        }
        Ok(Self { layers })
    }

    /// Inputs.
    pub fn input_len(&self) -> usize {
        self.layers[0].0.ncols()
    }

    /// The network's output for normalised observation `x`.
    pub fn mean(&self, x: &[f32]) -> Vec<f32> {
        let mut h = DVector::from_column_slice(x);
        let last = self.layers.len() - 1;
        for (i, (w, b)) in self.layers.iter().enumerate() {
            h = w * h + b;
            if i < last {
                h.apply(|v| *v = v.tanh());
            }
        }
        h.as_slice().to_vec()
    }
}

/// The env's actions of raw policy outputs: each of `raw` clipped to [-1, 1] into `out`, then
/// multiplied element by element by `scale` (one action after another, `scale.len()` elements
/// each; an empty `scale` multiplies nothing). Training, its evaluations and the deployed
/// policy all map actions through here.
pub fn env_actions<T: Into<f64> + Copy>(raw: &[T], scale: &[f64], out: &mut [f64]) {
    for (o, a) in out.iter_mut().zip(raw) {
        let a: f64 = (*a).into();
        *o = a.clamp(-1.0, 1.0);
    }
    if scale.is_empty() {
        return;
    }
    for chunk in out.chunks_mut(scale.len()) {
        for (a, s) in chunk.iter_mut().zip(scale) {
            *a *= s;
        }
    }
}
