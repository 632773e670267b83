//! The LSTM intent predictor, [glove-telemanip]'s baseline (its earlier work, Kumar et al. 2021).
//!
//! Contract: [`LstmNet`] maps a window `[batch, r]` to `[batch, m]`: the samples as a sequence
//! of 1-wide inputs through tch's `nn::lstm` (`layers` stacked, `hidden` wide), the last step's
//! output through a ReLU dense layer and a dense layer of width m: the same window, outputs,
//! normalisation and training as the attention predictor, so the two differ only in the encoder.

use tch::Tensor;
use tch::nn::{self, Module, RNN};

pub use super::config::LstmConfig;

/// The LSTM predictor; see the module docs.
#[derive(Debug)]
pub struct LstmNet {
    lstm: nn::LSTM,
    dense1: nn::Linear,
    dense2: nn::Linear,
}

impl LstmNet {
    /// A predictor of `lookahead` values.
    pub fn new(p: &nn::Path, c: &LstmConfig, lookahead: i64) -> Self {
        Self {
            lstm: nn::lstm(
                p / "lstm",
                1,
                c.hidden,
                nn::RNNConfig {
                    num_layers: c.layers,
                    batch_first: true,
                    ..Default::default()
                },
            ),
            dense1: nn::linear(p / "dense1", c.hidden, c.dense, Default::default()),
            dense2: nn::linear(p / "dense2", c.dense, lookahead, Default::default()),
        }
    }
}

impl Module for LstmNet {
    fn forward(&self, x: &Tensor) -> Tensor {
        let (out, _) = self.lstm.seq(&x.unsqueeze(-1));
        let last = out.select(1, -1);
        self.dense2.forward(&self.dense1.forward(&last).relu())
    }
}
