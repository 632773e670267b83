//! The attention intent predictor of [glove-telemanip] (Fig. 2), built from linear layers.
//!
//! Contract: [`MultiHeadAttention`] is scaled dot-product self-attention over `heads` heads
//! (Vaswani et al. 2017): per head `softmax(Q K^T / sqrt(d_k)) V`, heads concatenated and
//! projected; tch has no attention module (tch-rs issues #780, #922), so it is written here from
//! `nn::linear` and matmuls. [`AttentionNet`] maps a window `[batch, r]` to `[batch, m]`: each
//! sample embedded to `d_model` by a linear layer (no positional embedding unless
//! `positional`, as the paper adds none), `blocks` encoder blocks (pre-norm: self-attention
//! with a residual, then two 1-D convolutions over time, kernel `kernel` then 1, with a residual),
//! a final layer norm, then the two dense layers of the paper (the sequence flattened, ReLU
//! hidden layer, output width m). The convolutions' zero padding and the flattening keep the
//! order of the samples without a positional embedding.

use tch::nn::{self, Module};
use tch::{Kind, Tensor};

pub use super::config::AttentionConfig;

/// Multi-head scaled dot-product self-attention.
#[derive(Debug)]
pub struct MultiHeadAttention {
    q: nn::Linear,
    k: nn::Linear,
    v: nn::Linear,
    out: nn::Linear,
    heads: i64,
}

impl MultiHeadAttention {
    /// Attention over `d_model`-wide tokens with `heads` heads (a divisor of `d_model`).
    pub fn new(p: &nn::Path, d_model: i64, heads: i64) -> Self {
        let lin = |name: &str| nn::linear(p / name, d_model, d_model, Default::default());
        Self {
            q: lin("q"),
            k: lin("k"),
            v: lin("v"),
            out: lin("out"),
            heads,
        }
    }

    /// Attention weights `[batch, heads, T, T]` (rows sum to 1) and the output `[batch, T, d]`
    /// for tokens `x` `[batch, T, d]`.
    pub fn forward_with_weights(&self, x: &Tensor) -> (Tensor, Tensor) {
        let (b, t, d) = x.size3().expect("[batch, T, d]");
        let dk = d / self.heads;
        let split = |y: Tensor| y.view([b, t, self.heads, dk]).transpose(1, 2);
        let (q, k, v) = (
            split(self.q.forward(x)),
            split(self.k.forward(x)),
            split(self.v.forward(x)),
        );
        let scores = q.matmul(&k.transpose(-2, -1)) / (dk as f64).sqrt();
        let w = scores.softmax(-1, Kind::Float);
        let y = w.matmul(&v).transpose(1, 2).contiguous().view([b, t, d]);
        (w, self.out.forward(&y))
    }
}

impl Module for MultiHeadAttention {
    fn forward(&self, x: &Tensor) -> Tensor {
        self.forward_with_weights(x).1
    }
}

/// One encoder block: attention then convolutions, each pre-normed with a residual.
#[derive(Debug)]
struct EncoderBlock {
    norm1: nn::LayerNorm,
    attention: MultiHeadAttention,
    norm2: nn::LayerNorm,
    conv1: nn::Conv1D,
    /// The kernel-1 convolution: a linear layer over the channels at each time step, the same
    /// map; libtorch's conv1d costs ~4x a linear layer on these small inputs (measured).
    conv2: nn::Linear,
}

impl EncoderBlock {
    fn new(p: &nn::Path, c: &AttentionConfig) -> Self {
        Self {
            norm1: nn::layer_norm(p / "norm1", vec![c.d_model], Default::default()),
            attention: MultiHeadAttention::new(&(p / "attention"), c.d_model, c.heads),
            norm2: nn::layer_norm(p / "norm2", vec![c.d_model], Default::default()),
            conv1: nn::conv1d(
                p / "conv1",
                c.d_model,
                c.ff,
                c.kernel,
                nn::ConvConfig {
                    padding: c.kernel / 2,
                    ..Default::default()
                },
            ),
            conv2: nn::linear(p / "conv2", c.ff, c.d_model, Default::default()),
        }
    }

    fn forward(&self, x: &Tensor) -> Tensor {
        let h = x + self.attention.forward(&self.norm1.forward(x));
        // The first convolution runs over time: [batch, d, T].
        let c = self.norm2.forward(&h).transpose(1, 2);
        let c = self.conv1.forward(&c).relu().transpose(1, 2);
        h + self.conv2.forward(&c)
    }
}

/// The attention predictor; see the module docs.
#[derive(Debug)]
pub struct AttentionNet {
    embed: nn::Linear,
    position: Option<Tensor>,
    blocks: Vec<EncoderBlock>,
    norm: nn::LayerNorm,
    dense1: nn::Linear,
    dense2: nn::Linear,
}

impl AttentionNet {
    /// A predictor of `lookahead` values from `window` samples.
    pub fn new(p: &nn::Path, c: &AttentionConfig, window: i64, lookahead: i64) -> Self {
        Self {
            embed: nn::linear(p / "embed", 1, c.d_model, Default::default()),
            position: c
                .positional
                .then(|| p.randn("position", &[window, c.d_model], 0.0, 0.02)),
            blocks: (0..c.blocks)
                .map(|i| EncoderBlock::new(&(p / format!("block{i}")), c))
                .collect(),
            norm: nn::layer_norm(p / "norm", vec![c.d_model], Default::default()),
            dense1: nn::linear(
                p / "dense1",
                window * c.d_model,
                c.hidden,
                Default::default(),
            ),
            dense2: nn::linear(p / "dense2", c.hidden, lookahead, Default::default()),
        }
    }
}

impl Module for AttentionNet {
    fn forward(&self, x: &Tensor) -> Tensor {
        let b = x.size()[0];
        let mut h = self.embed.forward(&x.unsqueeze(-1));
        if let Some(p) = &self.position {
            h += p;
        }
        for block in &self.blocks {
            h = block.forward(&h);
        }
        let h = self.norm.forward(&h).view([b, -1]);
        self.dense2.forward(&self.dense1.forward(&h).relu())
    }
}
