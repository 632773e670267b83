//! The intent predictors' shapes, without libtorch.
//!
//! Contract: [`ModelConfig`] (which network, window, lookahead, relative or absolute
//! normalisation) with the attention network's [`AttentionConfig`] and the LSTM's
//! [`LstmConfig`]; every field documented and defaulted, `validate` naming the field. Training
//! ([`super::model`], feature `torch`) and the libtorch-free forward pass ([`super::infer`]) both
//! read them.

/// Which network.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// [glove-telemanip]'s attention encoder.
    Attention,
    /// The LSTM baseline.
    Lstm,
}

impl ModelKind {
    /// Name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Attention => "attention",
            Self::Lstm => "lstm",
        }
    }

    /// Parses a name.
    pub fn parse(s: &str) -> Option<Self> {
        [Self::Attention, Self::Lstm]
            .into_iter()
            .find(|k| k.name() == s)
    }
}

/// A predictor's shape (each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelConfig {
    /// Which network (`--model`).
    pub kind: ModelKind,
    /// Samples in ([glove-telemanip]: r = 20).
    pub window: usize,
    /// Values out ([glove-telemanip]: m = 1..20; one network predicts all m).
    pub lookahead: usize,
    /// See the window relative to its newest sample and predict displacements from it (false:
    /// absolute angles in and out, both divided by the scale, as an ablation).
    pub relative: bool,
    /// The attention network's sizes.
    pub attention: AttentionConfig,
    /// The LSTM's sizes.
    pub lstm: LstmConfig,
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            kind: ModelKind::Attention,
            window: 20,
            lookahead: 20,
            relative: true,
            attention: AttentionConfig::default(),
            lstm: LstmConfig::default(),
        }
    }
}

impl ModelConfig {
    /// The origin of a window's normalised values (oldest first): its newest sample, or 0 when
    /// not relative. Training and the libtorch-free forward pass both normalise with it.
    pub fn origin(&self, window: &[f64]) -> f64 {
        if self.relative {
            window[window.len() - 1]
        } else {
            0.0
        }
    }

    /// Checks the shape; the error is (field, message).
    pub fn validate(&self) -> Result<(), (String, String)> {
        if !(1..=1000).contains(&self.window) || !(1..=1000).contains(&self.lookahead) {
            return Err((
                "model.window".into(),
                format!(
                    "window {} and lookahead {}: each must be in 1..=1000",
                    self.window, self.lookahead
                ),
            ));
        }
        match self.kind {
            ModelKind::Attention => self.attention.validate(),
            ModelKind::Lstm => self.lstm.validate(),
        }
    }
}

/// Sizes of the attention predictor (each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AttentionConfig {
    /// Width of the embedded samples.
    pub d_model: i64,
    /// Attention heads (must divide `d_model`).
    pub heads: i64,
    /// Channels of the first convolution of each block.
    pub ff: i64,
    /// Kernel of the first convolution (odd; the second is 1).
    pub kernel: i64,
    /// Encoder blocks ([glove-telemanip]: 4).
    pub blocks: usize,
    /// Width of the hidden dense layer.
    pub hidden: i64,
    /// Add a learned positional embedding (the paper adds none).
    pub positional: bool,
}

impl Default for AttentionConfig {
    fn default() -> Self {
        Self {
            d_model: 32,
            heads: 4,
            ff: 64,
            kernel: 3,
            blocks: 4,
            hidden: 64,
            positional: false,
        }
    }
}

impl AttentionConfig {
    /// Checks the sizes; the error names the field.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let bad = |f: &str, m: String| Err((format!("attention.{f}"), m));
        use crate::error::{MAX_DEPTH, MAX_WIDTH};
        for (field, w) in [
            ("d_model", self.d_model),
            ("ff", self.ff),
            ("hidden", self.hidden),
            ("heads", self.heads),
        ] {
            if !crate::error::width_ok(w) {
                return bad(field, format!("{w}: expected a width in 1..={MAX_WIDTH}"));
            }
        }
        if !crate::error::depth_ok(self.blocks as i64) {
            return bad(
                "blocks",
                format!("{}: expected a count in 1..={MAX_DEPTH}", self.blocks),
            );
        }
        if self.kernel > 63 {
            return bad("kernel", format!("{}: expected at most 63", self.kernel));
        }
        if self.d_model < 1 || self.heads < 1 || self.d_model % self.heads != 0 {
            return bad(
                "heads",
                format!(
                    "{} heads: expected a divisor of d_model ({})",
                    self.heads, self.d_model
                ),
            );
        }
        if self.kernel < 1 || self.kernel % 2 == 0 {
            return bad("kernel", format!("{}: expected an odd width", self.kernel));
        }
        if self.ff < 1 || self.hidden < 1 || self.blocks == 0 {
            return bad(
                "blocks",
                "ff, hidden and blocks must be at least 1".to_string(),
            );
        }
        Ok(())
    }
}

/// Sizes of the LSTM predictor (each field documented and defaulted).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LstmConfig {
    /// Hidden width of each LSTM layer.
    pub hidden: i64,
    /// Stacked LSTM layers.
    pub layers: i64,
    /// Width of the dense layer after the LSTM.
    pub dense: i64,
}

impl Default for LstmConfig {
    fn default() -> Self {
        Self {
            hidden: 64,
            layers: 2,
            dense: 64,
        }
    }
}

impl LstmConfig {
    /// Checks the sizes; the error names the field.
    pub fn validate(&self) -> Result<(), (String, String)> {
        use crate::error::{MAX_DEPTH, MAX_WIDTH};
        for (field, w) in [("hidden", self.hidden), ("dense", self.dense)] {
            if !crate::error::width_ok(w) {
                return Err((
                    format!("lstm.{field}"),
                    format!("{w}: expected a width in 1..={MAX_WIDTH}"),
                ));
            }
        }
        if !crate::error::depth_ok(self.layers) {
            return Err((
                "lstm.layers".into(),
                format!("{}: expected a count in 1..={MAX_DEPTH}", self.layers),
            ));
        }
        if self.hidden < 1 || self.layers < 1 || self.dense < 1 {
            return Err((
                "lstm.layers".into(),
                "hidden, layers and dense must be at least 1".into(),
            ));
        }
        Ok(())
    }
}
