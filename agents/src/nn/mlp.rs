//! A small multilayer perceptron, the building block of the learners.
//!
//! Contract: [`Mlp::new`] builds `Linear -> tanh -> ... -> Linear` layers under a `VarStore` path;
//! [`Mlp::forward`] maps `[batch, input]` to `[batch, output]`.

use tch::nn::{self, Module};

/// A tanh multilayer perceptron.
#[derive(Debug)]
pub struct Mlp {
    layers: Vec<nn::Linear>,
}

impl Mlp {
    /// Layers of the given widths: `widths[0]` inputs, `widths.last()` outputs (at least two widths).
    pub fn new(path: &nn::Path, widths: &[i64]) -> Self {
        let layers = widths
            .windows(2)
            .enumerate()
            .map(|(i, w)| nn::linear(path / format!("l{i}"), w[0], w[1], Default::default()))
            .collect();
        Self { layers }
    }

    /// Forward pass.
    pub fn forward(&self, x: &tch::Tensor) -> tch::Tensor {
        let mut h = x.shallow_clone();
        let last = self.layers.len().saturating_sub(1);
        for (i, layer) in self.layers.iter().enumerate() {
            h = layer.forward(&h);
            if i < last {
                h = h.tanh();
            }
        }
        h
    }
}
